#pragma once
/// Configuration fields declared once, after Drake's Serialize/DRAKE_NVP. A configuration struct
/// lists its keys in one member template,
///
///   template <class Archive>
///   void Serialize(Archive* a) {
///     a->Visit(field("m1_kg", m1, Check::positive));  // key (units in the name), value, rule
///   }
///
/// and every archive walks that one list: the scenario YAML reader and writer and the range
/// checker (components/scenario), the unit tests' field table. A new gain is one line in its
/// struct's Serialize().
/// Header-only and dependency-free, so the math components declare their fields without I/O.
///
/// An archive implements Visit(const Field<T>&), Visit(const Flattened<T>&) and
/// Visit(const FlagList<N>&). Value types: bool, int, std::uint64_t, double, fixed-size column
/// vectors (Eigen::Matrix<double, N, 1>), enums with enum_names(), structs with Serialize(), and
/// std::vector of such structs.

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace exo {

/// What a field's value must satisfy (docs/scenarios.md, "Keys"); vectors: every element.
enum class Check : std::uint8_t {
  any,               ///< no rule; but a number is always finite unless positive_or_none
  finite,            ///< finite
  positive,          ///< finite and > 0
  non_negative,      ///< finite and >= 0
  positive_or_none,  ///< > 0 or +inf; all elements +inf is written and read as `none`
  non_empty,         ///< a string with at least one character
  file_name,         ///< a non-empty string of letters, digits, '-', '_' and '.'
  device_name,       ///< 1..32 letters, digits, '-' and '_' (scenario.h, device_name_problem)
  in_range,          ///< an integer in [min, max]
  at_least_one,      ///< a flag list with at least one flag set
};

/// One key and the member it names. Archives that only read values (writers, checkers) receive
/// the member through visit_fields(const T&) below; they never modify it.
template <typename T>
struct Field {
  const char* name;
  T& value;
  Check check = Check::any;
  std::int64_t min = 0;  ///< Check::in_range only
  std::int64_t max = 0;
  bool run_time = false;  ///< a time within the run, s (time_field): rescaled when a run is shortened
};

template <typename T>
constexpr Field<T> field(const char* name, T& value, Check check = Check::any) noexcept {
  return {name, value, check};
}

/// A time within the run, s (an event's start, a window's bound): a shortened copy of a scenario
/// (shorten_scenario) rescales every such field by the same factor.
template <typename T>
constexpr Field<T> time_field(const char* name, T& value, Check check) noexcept {
  return {name, value, check, 0, 0, true};
}

/// An integer field in [min, max].
template <typename T>
constexpr Field<T> field(const char* name, T& value, std::int64_t min, std::int64_t max) noexcept {
  static_assert(std::is_integral_v<T>, "a range of values is for integer fields");
  return {name, value, Check::in_range, min, max};
}

/// A member struct whose fields are keys of the enclosing map (no nested map of its own).
template <typename T>
struct Flattened {
  T& value;
};

template <typename T>
constexpr Flattened<T> flattened(T& value) noexcept {
  return {value};
}

/// One name of a flag list and the flag it sets.
struct Flag {
  const char* name;
  bool& value;
};

/// A list of names, each setting one flag (`run: [cascade, ekf]`); the order of `flags` is the
/// order written.
template <std::size_t N>
struct FlagList {
  const char* name;
  Check check;
  std::array<Flag, N> flags;
};

template <typename... Flags>
constexpr FlagList<sizeof...(Flags)> flag_list(const char* name, Check check, Flags... flags) noexcept {
  return {name, check, {flags...}};
}

/// An enum's spellings: an enum field's type E needs `constexpr std::array<EnumName<E>, N>
/// enum_names(E)` beside it (found by argument-dependent lookup).
template <typename E>
struct EnumName {
  const char* name;
  E value;
};

// ---- what archives dispatch on ----

namespace field_detail {
struct AnyArchive;
template <typename T>
struct is_vector : std::false_type {};
template <typename T, typename A>
struct is_vector<std::vector<T, A>> : std::true_type {};
}  // namespace field_detail

/// A struct that declares its fields.
template <typename T>
concept HasFields = requires(T& value, field_detail::AnyArchive* archive) { value.Serialize(archive); };

/// A fixed-size column vector of doubles (Eigen::Matrix<double, N, 1>), without naming Eigen.
template <typename T>
concept FixedVector = requires(const T& v) {
  { T::RowsAtCompileTime } -> std::convertible_to<int>;
  { v(0) } -> std::convertible_to<double>;
} && T::ColsAtCompileTime == 1 && T::RowsAtCompileTime > 0;

/// A std::vector of structs that declare their fields.
template <typename T>
concept FieldStructList = field_detail::is_vector<T>::value && HasFields<typename T::value_type>;

/// Visits `value`'s fields with an archive that does not modify them. Serialize() is non-const so
/// that one declaration also serves the reader; writing through `value` here would be undefined.
template <typename Archive, HasFields T>
void visit_fields(Archive& archive, const T& value) {
  const_cast<T&>(value).Serialize(&archive);
}

}  // namespace exo
