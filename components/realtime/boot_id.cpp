#include "realtime/boot_id.h"

#include <fstream>
#include <string>

namespace exo::rt {

BootId parse_boot_id(std::string_view text) noexcept {
  BootId id{};
  std::size_t byte = 0;
  bool high = true;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '-' && (i == 8 || i == 13 || i == 18 || i == 23)) continue;
    int nibble = -1;
    if (c >= '0' && c <= '9') nibble = c - '0';
    if (c >= 'a' && c <= 'f') nibble = c - 'a' + 10;
    if (c >= 'A' && c <= 'F') nibble = c - 'A' + 10;
    if (nibble < 0 || byte >= id.size()) {
      if (c == '\n' && byte == id.size()) break;  // the file's line end
      return BootId{};
    }
    const auto value = static_cast<std::uint8_t>(nibble);
    id[byte] = high ? static_cast<std::uint8_t>(value << 4) : static_cast<std::uint8_t>(id[byte] | value);
    if (!high) ++byte;
    high = !high;
  }
  return byte == id.size() ? id : BootId{};
}

const BootId& boot_id() noexcept {
  static const BootId id = [] {
    try {
      std::ifstream in("/proc/sys/kernel/random/boot_id");
      std::string line;
      std::getline(in, line);
      return parse_boot_id(line);
    } catch (...) {
      return BootId{};
    }
  }();
  return id;
}

}  // namespace exo::rt
