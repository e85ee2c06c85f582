#pragma once
/// A domain id private to this test process, derived from the pid as Fast DDS's own black-box
/// tests do, so parallel test runs (and a running exo system on domain 0) never see each other.

#include <unistd.h>

namespace exo::dds::testing {

/// 1 + pid mod 230: inside [1, 231], never the default domain 0.
inline int private_domain_id() { return 1 + static_cast<int>(getpid() % 230); }

}  // namespace exo::dds::testing
