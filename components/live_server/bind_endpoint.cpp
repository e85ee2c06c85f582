#include "live_server/bind_endpoint.h"

#include <charconv>
#include <sstream>

#include <boost/asio/ip/address.hpp>

namespace exo::live {

namespace {
// Through a stream: GCC 12 warns (-Wrestrict, a known false positive) on concatenating strings here.
std::string said(std::string_view before, std::string_view what, std::string_view after) {
  std::ostringstream text;
  text << before << what << after;
  return text.str();
}
}  // namespace

std::optional<BindEndpoint> parse_bind_endpoint(std::string_view text, std::string& why) {
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos) {
    why = said("'", text, "' is not ADDRESS:PORT (e.g. 127.0.0.1:8765)");
    return std::nullopt;
  }
  std::string_view address = text.substr(0, colon);
  const std::string_view port_text = text.substr(colon + 1);
  if (address.size() >= 2 && address.front() == '[' && address.back() == ']') address = address.substr(1, address.size() - 2);
  boost::system::error_code error;
  (void)boost::asio::ip::make_address(std::string(address), error);
  if (address.empty() || error) {
    why = said("'", address, "' is not an IP address (e.g. 127.0.0.1, 0.0.0.0 for every interface, [::1])");
    return std::nullopt;
  }
  unsigned port = 0;
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (port_text.empty() || ec != std::errc{} || end != port_text.data() + port_text.size() || port > 65535) {
    why = said("port '", port_text, "' is not a number 0..65535");
    return std::nullopt;
  }
  return BindEndpoint{std::string(address), static_cast<std::uint16_t>(port)};
}

}  // namespace exo::live
