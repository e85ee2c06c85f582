#pragma once
/// Schemas and encoders of the live channels, all derived from each message's Serialize()
/// (channel_messages.h).
///
/// - ros2msg_schema<M>(): the ROS 2 .msg text, one "<type> <name>\n" line per field, the name in
///   lower case (ros2_field_name: ROS 2 and Foxglove's .msg parser accept only
///   `[a-z](_?[a-z0-9]+)*`), so d1_Nm is d1_nm in the CDR encoding and d1_Nm in the JSON one.
/// - json_schema<M>(): a JSON Schema object with every field required and nothing else allowed.
/// - encode_cdr(message, out): ROS 2 CDR: the encapsulation header 00 01 00 00 (CDR, little
///   endian), then each field in order, aligned to its size relative to the byte after the header;
///   a sequence is a uint32 count, then (only if non-empty) its elements aligned to their size; a
///   string is a uint32 length including the NUL, the bytes, the NUL.
/// - encode_json(message, out): one object, the fields in order; a double in its shortest form
///   that reads back to the same bits (fmt "{}"; -0 as "-0.0"), NaN and ±Inf as null; strings
///   escaped (quote, backslash, control characters).
/// The encoders write into the caller's buffer, allocate nothing and return the bytes written,
/// or 0 when the buffer is too small (nothing useful is left in it then).

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

#include "live_channels/channel_messages.h"

namespace exo::live {

template <typename T>
struct FieldType;
template <>
struct FieldType<std::uint64_t> {
  static constexpr std::string_view ros2 = "uint64";
};
template <>
struct FieldType<std::int64_t> {
  static constexpr std::string_view ros2 = "int64";
};
template <>
struct FieldType<double> {
  static constexpr std::string_view ros2 = "float64";
};
template <>
struct FieldType<std::uint8_t> {
  static constexpr std::string_view ros2 = "uint8";
};
template <std::size_t N>
struct FieldType<BoundedString<N>> {
  static constexpr std::string_view ros2 = "string";
};
template <std::size_t N>
struct FieldType<BoundedArray<double, N>> {
  static constexpr std::string_view ros2 = "float64[]";
};
template <std::size_t N>
struct FieldType<BoundedArray<std::uint64_t, N>> {
  static constexpr std::string_view ros2 = "uint64[]";
};

/// One field as the schemas describe it.
struct FieldDescription {
  std::string_view name;       ///< as in the JSON encoding (series.csv's column where it is one)
  std::string ros2_name;       ///< as in the ros2msg schema and the CDR encoding: lower case
  std::string_view ros2_type;  ///< "uint64", "float64[]", "string", ...
};

/// A field's ros2msg name: `name` in lower case. Throws std::logic_error naming the field if the
/// result is not a valid ROS 2 field name.
std::string ros2_field_name(std::string_view name);
/// Whether `name` matches ROS 2's field name rule, [a-z](_?[a-z0-9]+)*.
bool is_ros2_field_name(std::string_view name) noexcept;

namespace codec_detail {

template <typename T>
inline constexpr bool is_string_v = false;
template <std::size_t N>
inline constexpr bool is_string_v<BoundedString<N>> = true;
template <typename T>
inline constexpr bool is_array_v = false;
template <typename T, std::size_t N>
inline constexpr bool is_array_v<BoundedArray<T, N>> = true;

/// Calls f(name, ros2_type) per field of M, in order.
template <typename F>
struct DescribingArchive {
  F f;
  template <typename T>
  void Visit(const Field<T>& field) {
    f(std::string_view(field.name), FieldType<T>::ros2);
  }
};

/// The JSON Schema of one field.
std::string json_schema_property(std::string_view ros2_type);

/// Writes `text` as a JSON string (quoted, escaped) at out[pos]; false if it does not fit.
bool write_json_string(std::span<char> out, std::size_t& pos, std::string_view text) noexcept;
/// Writes a double (shortest round trip; non-finite as null); false if it does not fit.
bool write_json_double(std::span<char> out, std::size_t& pos, double value) noexcept;
bool write_json_uint(std::span<char> out, std::size_t& pos, std::uint64_t value) noexcept;
bool write_json_int(std::span<char> out, std::size_t& pos, std::int64_t value) noexcept;
bool write_json_text(std::span<char> out, std::size_t& pos, std::string_view text) noexcept;

class CdrArchive {
 public:
  static constexpr std::size_t header_bytes = 4;

  explicit CdrArchive(std::span<std::byte> out) noexcept : out_(out) {
    if (out_.size() < header_bytes) {
      ok_ = false;
      return;
    }
    // Encapsulation: CDR_LE (0x0001), options 0.
    out_[0] = std::byte{0x00};
    out_[1] = std::byte{0x01};
    out_[2] = std::byte{0x00};
    out_[3] = std::byte{0x00};
  }

  template <typename T>
  void Visit(const Field<T>& field) noexcept {
    put(field.value);
  }

  [[nodiscard]] std::size_t size() const noexcept { return ok_ ? pos_ : 0; }

 private:
  void align(std::size_t n) noexcept {
    const std::size_t misalignment = (pos_ - header_bytes) % n;
    if (misalignment != 0) zeros(n - misalignment);
  }
  void zeros(std::size_t n) noexcept {
    if (!room(n)) return;
    std::memset(out_.data() + pos_, 0, n);
    pos_ += n;
  }
  bool room(std::size_t n) noexcept {
    if (ok_ && out_.size() - pos_ >= n) return true;
    ok_ = false;
    return false;
  }
  /// An unsigned integer of `bytes` bytes, little endian, aligned to its size.
  void put_le(std::uint64_t bits, std::size_t bytes) noexcept {
    align(bytes);
    if (!room(bytes)) return;
    for (std::size_t i = 0; i < bytes; ++i) out_[pos_ + i] = static_cast<std::byte>((bits >> (8 * i)) & 0xffu);
    pos_ += bytes;
  }
  void put(std::uint64_t v) noexcept { put_le(v, 8); }
  void put(std::int64_t v) noexcept { put_le(static_cast<std::uint64_t>(v), 8); }
  void put(double v) noexcept { put_le(std::bit_cast<std::uint64_t>(v), 8); }
  void put(std::uint8_t v) noexcept { put_le(v, 1); }
  template <std::size_t N>
  void put(const BoundedString<N>& s) noexcept {
    put_le(static_cast<std::uint32_t>(s.size + 1), 4);
    if (!room(s.size + 1)) return;
    std::memcpy(out_.data() + pos_, s.chars.data(), s.size);
    out_[pos_ + s.size] = std::byte{0};
    pos_ += s.size + 1;
  }
  template <typename T, std::size_t N>
  void put(const BoundedArray<T, N>& a) noexcept {
    put_le(static_cast<std::uint32_t>(a.size), 4);
    for (std::size_t i = 0; i < a.size; ++i) put(a.values[i]);
  }

  std::span<std::byte> out_;
  std::size_t pos_ = header_bytes;
  bool ok_ = true;
};

class JsonArchive {
 public:
  explicit JsonArchive(std::span<char> out) noexcept : out_(out) { ok_ = write_json_text(out_, pos_, "{"); }

  template <typename T>
  void Visit(const Field<T>& field) noexcept {
    if (!ok_) return;
    ok_ = write_json_text(out_, pos_, first_ ? "\"" : ",\"") && write_json_text(out_, pos_, field.name) &&
          write_json_text(out_, pos_, "\":") && put(field.value);
    first_ = false;
  }

  /// Closes the object; the bytes written or 0.
  [[nodiscard]] std::size_t finish() noexcept {
    ok_ = ok_ && write_json_text(out_, pos_, "}");
    return ok_ ? pos_ : 0;
  }

 private:
  bool put(std::uint64_t v) noexcept { return write_json_uint(out_, pos_, v); }
  bool put(std::int64_t v) noexcept { return write_json_int(out_, pos_, v); }
  bool put(std::uint8_t v) noexcept { return write_json_uint(out_, pos_, v); }
  bool put(double v) noexcept { return write_json_double(out_, pos_, v); }
  template <std::size_t N>
  bool put(const BoundedString<N>& s) noexcept {
    return write_json_string(out_, pos_, s.view());
  }
  template <typename T, std::size_t N>
  bool put(const BoundedArray<T, N>& a) noexcept {
    if (!write_json_text(out_, pos_, "[")) return false;
    for (std::size_t i = 0; i < a.size; ++i) {
      if (i > 0 && !write_json_text(out_, pos_, ",")) return false;
      if (!put(a.values[i])) return false;
    }
    return write_json_text(out_, pos_, "]");
  }

  std::span<char> out_;
  std::size_t pos_ = 0;
  bool ok_ = true;
  bool first_ = true;
};

}  // namespace codec_detail

/// The topic of a channel's CDR encoding, "/exo/<name>", and of its JSON one, "/exo/<name>/json".
std::string cdr_topic(const ChannelName& channel);
std::string json_topic(const ChannelName& channel);
/// "exo_live/msg/<Name>" (ros2msg) and "exo_live/<Name>" (JSON Schema).
std::string ros2msg_schema_name(const ChannelName& channel);
std::string json_schema_name(const ChannelName& channel);

/// Calls f(name, ros2_type) for every field of M, in wire order.
template <typename M, typename F>
void for_each_field(F&& f) {
  codec_detail::DescribingArchive<F&> archive{f};
  M message{};
  message.Serialize(&archive);
}

/// The ros2msg text of M: "uint64 k\nfloat64 t_s\n...", names in lower case.
template <typename M>
std::string ros2msg_schema() {
  std::string text;
  for_each_field<M>([&text](std::string_view name, std::string_view type) {
    text.append(type).append(" ").append(ros2_field_name(name)).append("\n");
  });
  return text;
}

/// The JSON Schema of M's JSON encoding (float64 fields are null when unknown).
template <typename M>
std::string json_schema() {
  std::string properties;
  std::string required;
  for_each_field<M>([&](std::string_view name, std::string_view type) {
    if (!properties.empty()) {
      properties += ",";
      required += ",";
    }
    properties.append("\"").append(name).append("\":").append(codec_detail::json_schema_property(type));
    required.append("\"").append(name).append("\"");
  });
  return std::string("{\"$schema\":\"https://json-schema.org/draft/2020-12/schema\",\"title\":\"") +
         json_schema_name(M::channel) + "\",\"type\":\"object\",\"properties\":{" + properties +
         "},\"required\":[" + required + "],\"additionalProperties\":false}";
}

/// Encodes `message` as ROS 2 CDR into `out`; the bytes written, 0 if `out` is too small.
template <typename M>
std::size_t encode_cdr(const M& message, std::span<std::byte> out) noexcept {
  codec_detail::CdrArchive archive(out);
  visit_fields(archive, message);
  return archive.size();
}

/// Encodes `message` as one JSON object into `out`; the bytes written, 0 if `out` is too small.
template <typename M>
std::size_t encode_json(const M& message, std::span<char> out) noexcept {
  codec_detail::JsonArchive archive(out);
  visit_fields(archive, message);
  return archive.finish();
}

}  // namespace exo::live
