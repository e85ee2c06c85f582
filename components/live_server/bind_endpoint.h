#pragma once
/// "ADDRESS:PORT", where a live server binds (exo-monitor --live, a launch file's `live:`):
/// an IPv4 or IPv6 literal ("[::1]:8765") and a port 0..65535 (0: one the system picks).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace exo::live {

struct BindEndpoint {
  std::string address;
  std::uint16_t port = 0;
};

/// The endpoint of `text`, or nullopt with `why` saying what is wrong with it.
std::optional<BindEndpoint> parse_bind_endpoint(std::string_view text, std::string& why);

}  // namespace exo::live
