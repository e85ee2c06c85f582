#pragma once
// An independent ROS 2 CDR (little endian) reader for the tests: it knows nothing of the encoder,
// only the wire rules (docs/live_channels.md): a 4-byte encapsulation header, then each value
// aligned to its size relative to the byte after the header.

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace exo::live::testing {

class CdrTestReader {
 public:
  explicit CdrTestReader(std::span<const std::byte> bytes) : bytes_(bytes) {
    if (bytes.size() < 4) throw std::runtime_error("shorter than the encapsulation header");
  }
  [[nodiscard]] std::vector<std::uint8_t> header() const {
    return {byte(0), byte(1), byte(2), byte(3)};
  }
  std::uint8_t u8() { return static_cast<std::uint8_t>(unsigned_le(1)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(unsigned_le(4)); }
  std::uint64_t u64() { return unsigned_le(8); }
  std::int64_t i64() { return static_cast<std::int64_t>(unsigned_le(8)); }
  double f64() {
    const std::uint64_t bits = unsigned_le(8);
    double value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
  }
  std::string string() {
    const std::uint32_t length = u32();
    if (length == 0) throw std::runtime_error("a string's length counts its NUL: 0 is invalid");
    need(length);
    std::string text(reinterpret_cast<const char*>(bytes_.data() + pos_), length - 1);
    if (byte(pos_ + length - 1) != 0) throw std::runtime_error("string without its NUL");
    pos_ += length;
    return text;
  }
  [[nodiscard]] std::size_t position() const noexcept { return pos_; }
  [[nodiscard]] bool at_end() const noexcept { return pos_ == bytes_.size(); }
  /// The padding bytes skipped so far must all be zero.
  [[nodiscard]] bool padding_was_zero() const noexcept { return padding_zero_; }

 private:
  [[nodiscard]] std::uint8_t byte(std::size_t i) const { return static_cast<std::uint8_t>(bytes_[i]); }
  void need(std::size_t n) const {
    if (bytes_.size() - pos_ < n) throw std::runtime_error("read past the end");
  }
  std::uint64_t unsigned_le(std::size_t n) {
    while ((pos_ - 4) % n != 0) {
      need(1);
      padding_zero_ = padding_zero_ && byte(pos_) == 0;
      ++pos_;
    }
    need(n);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= std::uint64_t{byte(pos_ + i)} << (8 * i);
    pos_ += n;
    return v;
  }

  std::span<const std::byte> bytes_;
  std::size_t pos_ = 4;
  bool padding_zero_ = true;
};

}  // namespace exo::live::testing
