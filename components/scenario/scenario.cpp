#include "scenario/scenario.h"

#include <algorithm>
#include <cmath>

namespace exo {

namespace {
// The "settled" default window starts after the observers' transient (docs/model.md §Scenarios: metrics from 2 s).
constexpr double kSettledStart_s = 2.0;
}  // namespace

std::optional<std::string> device_name_problem(std::string_view name) {
  // ASCII only, whatever the locale: the name is part of a DDS partition name.
  const bool allowed = std::all_of(name.begin(), name.end(), [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '-' || ch == '_';
  });
  if (!name.empty() && name.size() <= kMaxDeviceNameLength && allowed) return std::nullopt;
  const std::string length =
      name.size() > kMaxDeviceNameLength ? " (" + std::to_string(name.size()) + " characters)" : "";
  return "must be 1.." + std::to_string(kMaxDeviceNameLength) + " letters, digits, '-' or '_', got '" +
         std::string(name) + "'" + length;
}

std::uint64_t Scenario::sample_count() const noexcept {
  // validate_scenario() guarantees duration·Fs is a positive integer to within 1e-9.
  const long long count = std::llround(duration_s * sample_rate_hz);
  return count > 0 ? static_cast<std::uint64_t>(count) : 0U;
}

std::vector<TimeWindow> Scenario::effective_windows() const {
  if (!metrics.windows.empty()) return metrics.windows;
  std::vector<TimeWindow> windows{{"all", 0.0, duration_s}};
  if (duration_s > kSettledStart_s) windows.push_back({"settled", kSettledStart_s, duration_s});
  return windows;
}

}  // namespace exo
