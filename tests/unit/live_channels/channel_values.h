#pragma once
// Test helpers: a message's field values as an ordered list (read through its Serialize(), the
// table under test, so that checks compare values by name), and a seeded filler.

#include <cmath>
#include <cstring>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include "live_channels/channel_codec.h"

namespace exo::live::testing {

using Value = std::variant<std::uint64_t, std::int64_t, double, std::uint8_t, std::string, std::vector<double>,
                           std::vector<std::uint64_t>>;

struct NamedValue {
  std::string name;
  Value value;
};

class ValueCollector {
 public:
  template <typename T>
  void Visit(const Field<T>& f) {
    values.push_back({f.name, convert(f.value)});
  }
  std::vector<NamedValue> values;

 private:
  template <typename T>
  static Value convert(const T& v) {
    return Value(std::in_place_type<T>, v);
  }
  template <std::size_t N>
  static Value convert(const BoundedString<N>& s) {
    return std::string(s.view());
  }
  template <typename T, std::size_t N>
  static Value convert(const BoundedArray<T, N>& a) {
    return std::vector<T>(a.values.begin(), a.values.begin() + static_cast<std::ptrdiff_t>(a.size));
  }
};

template <typename M>
std::vector<NamedValue> values_of(const M& message) {
  ValueCollector collector;
  visit_fields(collector, message);
  return collector.values;
}

/// Fills every field with seeded values: doubles of any magnitude and sign, with NaN, ±Inf and −0
/// among them; integers over their whole range; strings with quotes, backslashes and control
/// characters; arrays of any length up to their capacity (full when `full`).
class Filler {
 public:
  explicit Filler(std::uint32_t seed, bool full = false) : random_(seed), full_(full) {}

  template <typename T>
  void Visit(const Field<T>& f) {
    fill(f.value);
  }

 private:
  void fill(std::uint64_t& v) { v = random_(); }
  void fill(std::int64_t& v) { v = static_cast<std::int64_t>(random_()); }
  void fill(std::uint8_t& v) { v = static_cast<std::uint8_t>(random_()); }
  void fill(double& v) {
    switch (random_() % 8) {
      case 0:
        v = std::numeric_limits<double>::quiet_NaN();
        return;
      case 1:
        v = (random_() % 2 ? 1 : -1) * std::numeric_limits<double>::infinity();
        return;
      case 2:
        v = -0.0;
        return;
      default: {
        // Any finite double: random bits until finite.
        std::uint64_t bits;
        do {
          bits = random_();
          std::memcpy(&v, &bits, sizeof v);
        } while (!std::isfinite(v));
      }
    }
  }
  template <std::size_t N>
  void fill(BoundedString<N>& s) {
    static constexpr char alphabet[] = "abcXYZ019 _-=\"\\/\n\t\x01\x1f{}";
    std::string text;
    const std::size_t size = full_ ? N : random_() % (N + 1);
    for (std::size_t i = 0; i < size; ++i) text += alphabet[random_() % (sizeof alphabet - 1)];
    s.assign(text);
  }
  template <typename T, std::size_t N>
  void fill(BoundedArray<T, N>& a) {
    a.size = 0;
    const std::size_t size = full_ ? N : random_() % (N + 1);
    for (std::size_t i = 0; i < size; ++i) {
      T value{};
      fill(value);
      a.push_back(value);
    }
  }

  std::mt19937_64 random_;
  bool full_;
};

template <typename M>
M filled(std::uint32_t seed, bool full = false) {
  M message{};
  Filler filler(seed, full);
  message.Serialize(&filler);
  return message;
}

}  // namespace exo::live::testing
