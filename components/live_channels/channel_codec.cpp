#include "live_channels/channel_codec.h"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace exo::live {

std::string cdr_topic(const ChannelName& channel) { return fmt::format("/exo/{}", channel.name); }
std::string json_topic(const ChannelName& channel) { return fmt::format("/exo/{}/json", channel.name); }
std::string ros2msg_schema_name(const ChannelName& channel) {
  return fmt::format("exo_live/msg/{}", channel.type_name);
}
std::string json_schema_name(const ChannelName& channel) { return fmt::format("exo_live/{}", channel.type_name); }

bool is_ros2_field_name(std::string_view name) noexcept {
  const auto lower = [](char c) { return c >= 'a' && c <= 'z'; };
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (name.empty() || !lower(name.front()) || name.back() == '_') return false;
  for (std::size_t i = 1; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '_') {
      if (name[i - 1] == '_') return false;
    } else if (!lower(c) && !digit(c)) {
      return false;
    }
  }
  return true;
}

std::string ros2_field_name(std::string_view name) {
  std::string lower(name);
  for (char& c : lower) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  if (!is_ros2_field_name(lower)) {
    throw std::logic_error(fmt::format("live channels: field '{}' has no valid ROS 2 name ('{}')", name, lower));
  }
  return lower;
}

namespace codec_detail {

std::string json_schema_property(std::string_view ros2_type) {
  if (ros2_type == "uint64" || ros2_type == "uint8") return R"({"type":"integer","minimum":0})";
  if (ros2_type == "int64") return R"({"type":"integer"})";
  // Not ["number","null"]: Foxglove's JSON Schema reader takes one type per field. null = unknown.
  if (ros2_type == "float64") return R"({"type":"number","description":"null: unknown"})";
  if (ros2_type == "string") return R"({"type":"string"})";
  if (ros2_type == "float64[]") return R"({"type":"array","items":{"type":"number"}})";
  if (ros2_type == "uint64[]") return R"({"type":"array","items":{"type":"integer","minimum":0}})";
  throw std::logic_error(fmt::format("live channels: no JSON Schema for field type '{}'", ros2_type));
}

bool write_json_text(std::span<char> out, std::size_t& pos, std::string_view text) noexcept {
  if (out.size() - pos < text.size()) return false;
  std::memcpy(out.data() + pos, text.data(), text.size());
  pos += text.size();
  return true;
}

namespace {
template <typename T>
bool write_formatted(std::span<char> out, std::size_t& pos, T value) noexcept {
  const std::size_t room = out.size() - pos;
  const auto result = fmt::format_to_n(out.data() + pos, room, "{}", value);
  if (result.size > room) return false;
  pos += result.size;
  return true;
}
}  // namespace

bool write_json_uint(std::span<char> out, std::size_t& pos, std::uint64_t value) noexcept {
  return write_formatted(out, pos, value);
}
bool write_json_int(std::span<char> out, std::size_t& pos, std::int64_t value) noexcept {
  return write_formatted(out, pos, value);
}

bool write_json_double(std::span<char> out, std::size_t& pos, double value) noexcept {
  if (!std::isfinite(value)) return write_json_text(out, pos, "null");
  // fmt writes −0 as "-0", which JSON readers take for the integer 0: the sign bit would be lost.
  if (value == 0.0 && std::signbit(value)) return write_json_text(out, pos, "-0.0");
  return write_formatted(out, pos, value);
}

bool write_json_string(std::span<char> out, std::size_t& pos, std::string_view text) noexcept {
  if (!write_json_text(out, pos, "\"")) return false;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    bool ok = true;
    if (c == '"') {
      ok = write_json_text(out, pos, "\\\"");
    } else if (c == '\\') {
      ok = write_json_text(out, pos, "\\\\");
    } else if (byte < 0x20) {
      constexpr char hex[] = "0123456789abcdef";
      const char escaped[] = {'\\', 'u', '0', '0', hex[byte >> 4], hex[byte & 0xf]};
      ok = write_json_text(out, pos, std::string_view(escaped, sizeof escaped));
    } else {
      ok = write_json_text(out, pos, std::string_view(&c, 1));
    }
    if (!ok) return false;
  }
  return write_json_text(out, pos, "\"");
}

}  // namespace codec_detail
}  // namespace exo::live
