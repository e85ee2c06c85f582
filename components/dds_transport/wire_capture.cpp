#include "dds_transport/wire_capture.h"

#include <vector>

namespace exo::dds {

namespace {
struct Captured {
  std::vector<std::byte> bytes;  // grows to the largest sample once, then is reused
  std::size_t size = 0;
};
thread_local Captured captured;
thread_local std::int64_t source_timestamp_ns = 0;
}  // namespace

std::span<const std::byte> captured_wire_bytes() noexcept { return {captured.bytes.data(), captured.size}; }

std::int64_t dispatched_source_timestamp_ns() noexcept { return source_timestamp_ns; }

namespace detail {

void capture_wire_bytes(const unsigned char* data, std::size_t size) noexcept {
  captured.size = 0;
  try {
    if (captured.bytes.size() < size) captured.bytes.resize(size);
  } catch (...) {
    return;  // kept empty: the recorder counts a sample it could not keep
  }
  const auto* first = reinterpret_cast<const std::byte*>(data);
  std::copy(first, first + size, captured.bytes.begin());
  captured.size = size;
}

void forget_captured_wire_bytes() noexcept { captured.size = 0; }

void set_dispatched_source_timestamp_ns(std::int64_t ns) noexcept { source_timestamp_ns = ns; }

}  // namespace detail
}  // namespace exo::dds
