#pragma once
/// A scenario: everything one run needs, every field defaulting to the paper's value
/// (docs/model.md §Parameters, §Scenarios). Loaded and validated by scenario_loader.h; this header is pure data.
/// Each struct declares its YAML keys once in Serialize() (serialize/field.h); the reader, the
/// writer, the range checks and the tests' field table all follow those declarations.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ekf/extended_kalman_filter.h"
#include "load_observer/cascade_observer.h"
#include "metrics/chattering.h"
#include "metrics/error_metrics.h"
#include "model/model.h"
#include "plant_simulation/plant_simulation.h"
#include "safety/safety_config.h"
#include "serialize/field.h"
#include "sliding_mode_control/sliding_mode_controller.h"

namespace exo {

enum class ObserverKind { cascade, ekf };
enum class RunMode { lockstep, realtime };

constexpr std::array<EnumName<ObserverKind>, 2> enum_names(ObserverKind /*tag*/) noexcept {
  return {{{"cascade", ObserverKind::cascade}, {"ekf", ObserverKind::ekf}}};
}
constexpr std::array<EnumName<RunMode>, 2> enum_names(RunMode /*tag*/) noexcept {
  return {{{"lockstep", RunMode::lockstep}, {"realtime", RunMode::realtime}}};
}

struct ObserverSelection {
  bool run_cascade = true;
  bool run_ekf = false;
  ObserverKind feedback = ObserverKind::cascade;  ///< whose estimate the controller uses

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(flag_list("run", Check::at_least_one, Flag{"cascade", run_cascade}, Flag{"ekf", run_ekf}));
    a->Visit(field("feedback", feedback));
  }
};

struct MetricsConfig {
  std::vector<TimeWindow> windows;  ///< empty: "all" [0, T) and "settled" [2 s, T)
  ChatteringSettings chattering;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("windows", windows));
    a->Visit(field("chattering", chattering));
  }
};

/// The longest device name (distributed.device, --device): it is part of a DDS partition name.
inline constexpr std::size_t kMaxDeviceNameLength = 32;
/// Why `name` is no device name ("must be 1..32 letters, digits, '-' or '_', got 'a b'"); nullopt
/// if it is one. The caller prefixes the key or option it came from.
[[nodiscard]] std::optional<std::string> device_name_problem(std::string_view name);

/// Settings of the distributed run; ignored by exo-sim.
struct DistributedConfig {
  /// The largest DDS domain id whose RTPS default ports (7400 + 250·id + offsets) stay below 65536.
  static constexpr int kMaxDomainId = 232;

  RunMode mode = RunMode::realtime;
  int domain_id = 0;
  /// Which exoskeleton: every DDS endpoint of the run is in its partition, so devices sharing one
  /// domain never match each other (docs/dds.md, "Devices").
  std::string device = "exo";

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("mode", mode));
    a->Visit(field("domain_id", domain_id, 0, kMaxDomainId));
    a->Visit(field("device", device, Check::device_name));
  }
};

struct Scenario {
  std::string name = "nominal";
  std::string description;
  std::string source_path;  ///< the file it was loaded from ("" if built in code)

  double duration_s = 20.0;
  double sample_rate_hz = 1000.0;

  ModelParameters nominal;  ///< what the observer and controller believe
  PlantConfig plant;        ///< the true plant, loads and noise
  ObserverSelection observers;
  CascadeObserverConfig cascade;
  ExtendedKalmanFilterConfig ekf;
  SlidingModeControllerGains controller;
  ReferenceConfig reference;
  MetricsConfig metrics;
  DistributedConfig distributed;
  SafetyConfig safety;  ///< the plant's safety chain (docs/safety.md)

  /// The keys in docs/scenarios.md order; `source_path` is where the scenario came from, not a key.
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("name", name, Check::file_name));  // it names run folders
    a->Visit(field("description", description));
    a->Visit(field("duration_s", duration_s, Check::positive));
    a->Visit(field("sample_rate_hz", sample_rate_hz, Check::positive));
    a->Visit(field("model", nominal));
    a->Visit(field("plant", plant));
    a->Visit(flattened(cascade));  // differentiator, load_observer
    a->Visit(field("ekf", ekf));
    a->Visit(field("observers", observers));
    a->Visit(field("controller", controller));
    a->Visit(field("reference", reference));
    a->Visit(field("metrics", metrics));
    a->Visit(field("distributed", distributed));
    a->Visit(field("safety", safety));
  }

  [[nodiscard]] double sample_period_s() const noexcept { return 1.0 / sample_rate_hz; }
  /// Number of samples k = 0 .. N−1 in a run of duration_s.
  [[nodiscard]] std::uint64_t sample_count() const noexcept;
  /// The metric windows in effect (the defaults when none are configured).
  [[nodiscard]] std::vector<TimeWindow> effective_windows() const;
};

}  // namespace exo
