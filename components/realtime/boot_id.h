#pragma once
/// Which boot of which host this process runs on: processes with the same boot id read the same
/// CLOCK_MONOTONIC (network namespaces and containers of one host included), so their stamps
/// compare directly; others need a clock offset (metrics/clock_offset.h).

#include <array>
#include <cstdint>
#include <string_view>

namespace exo::rt {

using BootId = std::array<std::uint8_t, 16>;

/// The 16 bytes of a "xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx" UUID; all zero if `text` is not one.
[[nodiscard]] BootId parse_boot_id(std::string_view text) noexcept;

/// This host's boot id (/proc/sys/kernel/random/boot_id), read once; all zero where it cannot
/// be read (then no peer is taken to share the clock).
[[nodiscard]] const BootId& boot_id() noexcept;

}  // namespace exo::rt
