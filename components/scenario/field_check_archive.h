#pragma once
/// Checks every declared field (serialize/field.h) against its Check, naming the key path in the
/// error; internal to components/scenario. Rules that relate several fields (a window inside the
/// duration, the feedback observer among those run...) are validate_scenario()'s.

#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "scenario/scenario.h"
#include "scenario/yaml_text.h"
#include "serialize/field.h"

namespace exo {

class FieldCheckArchive {
 public:
  explicit FieldCheckArchive(const std::string& origin) : at_{origin, ""} {}

  template <HasFields T>
  void check(const T& value) {
    visit_fields(*this, value);
  }

  template <typename T>
  void Visit(const Field<T>& f) {
    const yaml_text::Location at = at_.child(f.name);
    const T& value = f.value;
    if constexpr (HasFields<T>) {
      nested(at, value);
    } else if constexpr (FieldStructList<T>) {
      for (std::size_t i = 0; i < value.size(); ++i) nested(at.element(i), value[i]);
    } else if constexpr (FixedVector<T>) {
      for (int i = 0; i < T::RowsAtCompileTime; ++i) check_number(at.element(static_cast<std::size_t>(i)), value(i), f.check);
    } else if constexpr (std::is_same_v<T, double>) {
      check_number(at, value, f.check);
    } else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      if (f.check == Check::in_range && (static_cast<std::int64_t>(value) < f.min || static_cast<std::int64_t>(value) > f.max)) {
        at.fail(yaml_text::integer_range_reason(f.min, f.max, std::to_string(value)));
      }
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (f.check == Check::non_empty && value.empty()) at.fail("must not be empty");
      if (f.check == Check::file_name && !yaml_text::is_plain_name(value)) {
        at.fail("must be non-empty letters, digits, '-', '_' or '.', got '" + value + "'");
      }
      if (f.check == Check::device_name) {
        if (const auto problem = device_name_problem(value)) at.fail(*problem);
      }
    } else if constexpr (std::is_enum_v<T>) {
      bool known = false;
      for (const auto& entry : enum_names(T{})) known = known || entry.value == value;
      if (!known) at.fail("must be one of " + yaml_text::join(yaml_text::enum_spellings<T>()));
    }
  }
  template <typename T>
  void Visit(const Flattened<T>& f) {
    visit_fields(*this, f.value);
  }
  template <std::size_t N>
  void Visit(const FlagList<N>& f) {
    if (f.check != Check::at_least_one) return;
    std::vector<std::string> names;
    bool any = false;
    for (const Flag& flag : f.flags) {
      names.emplace_back(flag.name);
      any = any || flag.value;
    }
    if (!any) at_.child(f.name).fail("must list at least one of " + yaml_text::join(names));
  }

 private:
  template <typename T>
  void nested(const yaml_text::Location& at, const T& value) {
    const std::string outer = at_.path;
    at_.path = at.path;
    visit_fields(*this, value);
    at_.path = outer;
  }

  static void check_number(const yaml_text::Location& at, double v, Check check) {
    using yaml_text::format_double;
    switch (check) {
      case Check::any:  // a number is finite unless its field says otherwise (docs/scenarios.md)
      case Check::finite:
      case Check::positive:
      case Check::non_negative:
        if (!std::isfinite(v)) at.fail("must be finite, got " + format_double(v));
        if (check == Check::positive && !(v > 0.0)) at.fail("must be > 0, got " + format_double(v));
        if (check == Check::non_negative && !(v >= 0.0)) at.fail("must be >= 0, got " + format_double(v));
        break;
      case Check::positive_or_none:
        if (!(v > 0.0)) at.fail("must be > 0 (or .inf), got " + format_double(v));  // +inf passes, NaN does not
        break;
      default:
        break;
    }
  }

  yaml_text::Location at_;
};

}  // namespace exo
