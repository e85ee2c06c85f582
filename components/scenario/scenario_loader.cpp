#include "scenario/scenario_loader.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>

namespace exo {
namespace {

// ---------------------------------------------------------------------------------------------
// Number text. Doubles are written as the shortest text that std::from_chars reads back to the
// same bits (the std::to_chars guarantee), so parse(to_yaml(s)) reproduces s exactly.
// ---------------------------------------------------------------------------------------------

std::string format_double(double value) {
  if (std::isnan(value)) return ".nan";
  if (std::isinf(value)) return value > 0 ? ".inf" : "-.inf";
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  std::string text(buffer.data(), result.ptr);
  // "1e-06" is a float in YAML 1.2 but a string to YAML 1.1 readers (PyYAML): give it a '.'.
  const auto exponent = text.find('e');
  if (exponent != std::string::npos && text.find('.') == std::string::npos) text.insert(exponent, ".0");
  return text;
}

/// A YAML 1.2 core-schema float: decimal digits with an optional sign, point and exponent, or
/// .nan / [+-].inf. Rejects what from_chars alone would take but YAML calls a string ("inf", "nan").
std::optional<double> parse_double_text(std::string_view text) {
  if (text == ".nan" || text == ".NaN" || text == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  bool negative = false;
  if (!text.empty() && (text.front() == '+' || text.front() == '-')) {
    negative = text.front() == '-';
    text.remove_prefix(1);
  }
  if (text == ".inf" || text == ".Inf" || text == ".INF") {
    return negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  }
  if (text.empty() || !(std::isdigit(static_cast<unsigned char>(text.front())) || text.front() == '.')) {
    return std::nullopt;
  }
  for (const char c : text) {
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-')) {
      return std::nullopt;
    }
  }
  double value = 0.0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (result.ec != std::errc{} || result.ptr != text.data() + text.size()) return std::nullopt;
  return negative ? -value : value;
}

template <typename Integer>
std::optional<Integer> parse_integer_text(std::string_view text) {
  const bool explicit_plus = !text.empty() && text.front() == '+';
  if (explicit_plus) text.remove_prefix(1);
  if (text.empty() || text.front() == '+' || (explicit_plus && text.front() == '-')) return std::nullopt;
  Integer value{};
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (result.ec != std::errc{} || result.ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

// ---------------------------------------------------------------------------------------------
// Errors: "<origin>: <key.path>: <reason>".
// ---------------------------------------------------------------------------------------------

struct Location {
  const std::string& origin;
  std::string path;

  [[noreturn]] void fail(const std::string& reason) const { throw ScenarioError(origin + ": " + path + ": " + reason); }
  [[nodiscard]] Location child(std::string_view key) const {
    return {origin, path.empty() ? std::string(key) : path + "." + std::string(key)};
  }
  [[nodiscard]] Location element(std::size_t index) const { return {origin, path + "[" + std::to_string(index) + "]"}; }
};

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "no value";
  if (node.IsSequence()) return "a list of " + std::to_string(node.size()) + " items";
  if (node.IsMap()) return "a map";
  if (node.Tag() == "!") return "the quoted string \"" + node.Scalar() + "\"";
  return "'" + node.Scalar() + "'";
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Scalars and fixed-length lists.
// ---------------------------------------------------------------------------------------------

/// The text of a plain (unquoted) scalar; a quoted scalar is a string in YAML, never a number.
std::string plain_scalar(const YAML::Node& node, const Location& at, const char* expected) {
  if (!node.IsScalar() || node.Tag() == "!") at.fail(std::string("must be ") + expected + ", got " + describe(node));
  return node.Scalar();
}

double as_double(const YAML::Node& node, const Location& at) {
  const auto value = parse_double_text(plain_scalar(node, at, "a number"));
  if (!value) at.fail("must be a number, got " + describe(node));
  return *value;
}

int as_int(const YAML::Node& node, const Location& at) {
  const auto value = parse_integer_text<int>(plain_scalar(node, at, "an integer"));
  if (!value) at.fail("must be an integer, got " + describe(node));
  return *value;
}

std::uint64_t as_seed(const YAML::Node& node, const Location& at) {
  const auto value = parse_integer_text<std::uint64_t>(plain_scalar(node, at, "a non-negative integer"));
  if (!value) at.fail("must be a non-negative integer below 2^64, got " + describe(node));
  return *value;
}

bool as_bool(const YAML::Node& node, const Location& at) {
  const std::string text = plain_scalar(node, at, "true or false");
  if (text == "true" || text == "True" || text == "TRUE") return true;
  if (text == "false" || text == "False" || text == "FALSE") return false;
  at.fail("must be true or false, got " + describe(node));
}

std::string as_string(const YAML::Node& node, const Location& at) {
  if (!node.IsScalar()) at.fail("must be a string, got " + describe(node));
  return node.Scalar();
}

template <int N>
Eigen::Matrix<double, N, 1> as_vector(const YAML::Node& node, const Location& at) {
  if (!node.IsSequence() || node.size() != static_cast<std::size_t>(N)) {
    at.fail("must be a list of " + std::to_string(N) + " numbers, got " + describe(node));
  }
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) out(i) = as_double(node[static_cast<std::size_t>(i)], at.element(static_cast<std::size_t>(i)));
  return out;
}

template <typename Enum, std::size_t Count>
Enum as_enum(const YAML::Node& node, const Location& at, const std::array<std::pair<const char*, Enum>, Count>& names) {
  const std::string text = node.IsScalar() ? node.Scalar() : std::string();
  std::vector<std::string> allowed;
  for (const auto& [name, value] : names) {
    if (node.IsScalar() && text == name) return value;
    allowed.emplace_back(name);
  }
  at.fail("must be one of " + join(allowed) + ", got " + describe(node));
}

constexpr std::array<std::pair<const char*, ObserverKind>, 2> kObserverNames{{{"cascade", ObserverKind::cascade},
                                                                              {"ekf", ObserverKind::ekf}}};
constexpr std::array<std::pair<const char*, RunMode>, 2> kRunModeNames{{{"lockstep", RunMode::lockstep},
                                                                        {"realtime", RunMode::realtime}}};

// ---------------------------------------------------------------------------------------------
// A YAML map whose keys are consumed one by one; finish() reports the first key nobody asked for.
// ---------------------------------------------------------------------------------------------

class MapReader {
 public:
  MapReader(const YAML::Node& node, Location at) : at_(std::move(at)) {
    if (!node.IsMap()) at_.fail("must be a map of keys, got " + describe(node));
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar()) at_.fail("keys must be plain names, got " + describe(it->first));
      const std::string key = it->first.Scalar();
      if (std::any_of(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.key == key; })) {
        at_.child(key).fail("duplicate key");
      }
      entries_.push_back({key, it->second, false});
    }
  }

  /// The value under `key` if present; `key` becomes one of the allowed keys either way.
  std::optional<YAML::Node> take(std::string_view key) {
    allowed_.emplace_back(key);
    for (auto& entry : entries_) {
      if (entry.key == key) {
        entry.consumed = true;
        return entry.value;
      }
    }
    return std::nullopt;
  }

  /// Like take(), but the key must be present.
  YAML::Node require(std::string_view key, const std::string& why) {
    auto value = take(key);
    if (!value) at(key).fail("missing (" + why + ")");
    return *value;
  }

  void finish() const {
    for (const auto& entry : entries_) {
      if (!entry.consumed) {
        const std::string where = at_.path.empty() ? "the top level" : at_.path;
        at(entry.key).fail("unknown key; allowed keys of " + where + ": " + join(allowed_));
      }
    }
  }

  [[nodiscard]] Location at(std::string_view key) const { return at_.child(key); }

  void read(std::string_view key, double& out) {
    if (auto node = take(key)) out = as_double(*node, at(key));
  }
  void read(std::string_view key, int& out) {
    if (auto node = take(key)) out = as_int(*node, at(key));
  }
  void read(std::string_view key, bool& out) {
    if (auto node = take(key)) out = as_bool(*node, at(key));
  }
  void read(std::string_view key, std::string& out) {
    if (auto node = take(key)) out = as_string(*node, at(key));
  }
  template <int N>
  void read(std::string_view key, Eigen::Matrix<double, N, 1>& out) {
    if (auto node = take(key)) out = as_vector<N>(*node, at(key));
  }
  /// Reads the nested map under `key`, if present, with `body(MapReader&)`.
  template <typename Body>
  void read_map(std::string_view key, Body&& body) {
    if (auto node = take(key)) {
      MapReader child(*node, at(key));
      body(child);
      child.finish();
    }
  }

 private:
  struct Entry {
    std::string key;
    YAML::Node value;
    bool consumed;
  };
  Location at_;
  std::vector<Entry> entries_;
  std::vector<std::string> allowed_;
};

// ---------------------------------------------------------------------------------------------
// The schema (docs/scenarios.md). Each reader only converts types; ranges are validate()'s job.
// ---------------------------------------------------------------------------------------------

void read_model(MapReader& r, ModelParameters& p) {
  r.read("m1_kg", p.m1);
  r.read("m2_kg", p.m2);
  r.read("l1_m", p.l1);
  r.read("l2_m", p.l2);
  r.read("ds1_m", p.ds1);
  r.read("ds2_m", p.ds2);
  r.read("I1_kg_m2", p.I1);
  r.read("I2_kg_m2", p.I2);
  r.read("gravity_m_s2", p.gravity);
}

void read_sinusoid_joint(MapReader& r, SinusoidalLoadJoint& joint) {
  r.read("enabled", joint.enabled);
  r.read("amplitude_Nm", joint.amplitude_Nm);
  r.read("frequency_hz", joint.frequency_hz);
  r.read("offset_Nm", joint.offset_Nm);
  r.read("start_s", joint.start_s);
}

void read_plant(MapReader& r, PlantConfig& plant, const ModelParameters& nominal) {
  // An absent key of plant.parameters (or the whole block) means "as the nominal model".
  plant.parameters = nominal;
  r.read_map("parameters", [&](MapReader& m) { read_model(m, plant.parameters); });
  r.read("initial_state", plant.initial_state);
  r.read("substeps", plant.substeps);
  r.read_map("step_load", [&](MapReader& m) {
    m.read("enabled", plant.step_load.enabled);
    m.read("start_s", plant.step_load.start_s);
    m.read("torque_Nm", plant.step_load.torque_Nm);
  });
  r.read_map("sinusoidal_load", [&](MapReader& m) {
    m.read_map("hip", [&](MapReader& j) { read_sinusoid_joint(j, plant.sinusoidal_load.hip); });
    m.read_map("knee", [&](MapReader& j) { read_sinusoid_joint(j, plant.sinusoidal_load.knee); });
  });
  r.read_map("interaction", [&](MapReader& m) {
    InteractionParameters& q = plant.interaction.parameters;
    m.read("enabled", plant.interaction.enabled);
    m.read("start_s", plant.interaction.start_s);
    m.read("k11", q.k11);
    m.read("k12", q.k12);
    m.read("k21", q.k21);
    m.read("k22", q.k22);
    m.read("tau11_s", q.tau11);
    m.read("tau12_s", q.tau12);
    m.read("tau21_s", q.tau21);
    m.read("tau22_s", q.tau22);
    m.read("x0_m", q.x0);
  });
  r.read_map("mass_profile", [&](MapReader& m) {
    m.read("ramp_kg", plant.mass_profile.ramp_kg);
    m.read("ramp_start_s", plant.mass_profile.ramp_start_s);
    m.read("ramp_end_s", plant.mass_profile.ramp_end_s);
    m.read("step_kg", plant.mass_profile.step_kg);
    m.read("step_time_s", plant.mass_profile.step_time_s);
  });
  r.read_map("noise", [&](MapReader& m) {
    m.read("variance_rad2", plant.noise.variance_rad2);
    if (auto seed = m.take("seed")) plant.noise.seed = as_seed(*seed, m.at("seed"));
  });
}

void read_observers(MapReader& r, ObserverSelection& observers) {
  if (auto run = r.take("run")) {
    const Location at = r.at("run");
    if (!run->IsSequence()) at.fail("must be a list of observers (cascade, ekf), got " + describe(*run));
    observers.run_cascade = false;
    observers.run_ekf = false;
    for (std::size_t i = 0; i < run->size(); ++i) {
      const ObserverKind kind = as_enum((*run)[i], at.element(i), kObserverNames);
      bool& flag = kind == ObserverKind::cascade ? observers.run_cascade : observers.run_ekf;
      if (flag) at.element(i).fail(std::string("duplicate observer ") + to_string(kind));
      flag = true;
    }
  }
  if (auto feedback = r.take("feedback")) observers.feedback = as_enum(*feedback, r.at("feedback"), kObserverNames);
}

void read_controller(MapReader& r, SlidingModeControllerGains& gains) {
  r.read("beta", gains.beta);
  r.read("k", gains.k);
  r.read("mu", gains.mu);
  if (auto limit = r.take("torque_limit_Nm")) {
    if (limit->IsScalar() && limit->Tag() != "!" && limit->Scalar() == "none") {
      gains.torque_limit_Nm.setConstant(std::numeric_limits<double>::infinity());
    } else if (limit->IsSequence()) {
      gains.torque_limit_Nm = as_vector<2>(*limit, r.at("torque_limit_Nm"));
    } else {
      r.at("torque_limit_Nm").fail("must be none or a list of 2 numbers, got " + describe(*limit));
    }
  }
}

void read_reference_joint(MapReader& r, SinusoidalReference& joint) {
  r.read("amplitude_rad", joint.amplitude_rad);
  r.read("angular_frequency_rad_s", joint.angular_frequency_rad_s);
  r.read("offset_rad", joint.offset_rad);
}

void read_metrics(MapReader& r, MetricsConfig& metrics) {
  if (auto windows = r.take("windows")) {
    const Location at = r.at("windows");
    if (!windows->IsSequence()) at.fail("must be a list of {name, start_s, end_s}, got " + describe(*windows));
    metrics.windows.clear();
    for (std::size_t i = 0; i < windows->size(); ++i) {
      MapReader w((*windows)[i], at.element(i));
      TimeWindow window;
      const char* why = "each window needs name, start_s and end_s";
      window.name = as_string(w.require("name", why), w.at("name"));
      window.start_s = as_double(w.require("start_s", why), w.at("start_s"));
      window.end_s = as_double(w.require("end_s", why), w.at("end_s"));
      w.finish();
      metrics.windows.push_back(std::move(window));
    }
  }
  r.read_map("chattering", [&](MapReader& m) {
    m.read("start_s", metrics.chattering.start_s);
    m.read("end_s", metrics.chattering.end_s);
    m.read("cutoff_hz", metrics.chattering.cutoff_hz);
  });
}

void read_scenario(MapReader& r, Scenario& s) {
  r.read("name", s.name);
  r.read("description", s.description);
  r.read("duration_s", s.duration_s);
  r.read("sample_rate_hz", s.sample_rate_hz);
  r.read_map("model", [&](MapReader& m) { read_model(m, s.nominal); });
  // After model: plant.parameters default to the nominal values just read.
  s.plant.parameters = s.nominal;
  r.read_map("plant", [&](MapReader& m) { read_plant(m, s.plant, s.nominal); });
  r.read_map("differentiator", [&](MapReader& m) {
    m.read("lambda", s.cascade.differentiator.lambda);
    m.read("rho", s.cascade.differentiator.rho);
    m.read("initial_state", s.cascade.differentiator.initial_state);
  });
  r.read_map("load_observer", [&](MapReader& m) {
    m.read("gamma", s.cascade.load_observer.gamma);
    m.read("sigma", s.cascade.load_observer.sigma);
    m.read("initial_z", s.cascade.load_observer.initial_z);
    m.read("initial_zeta", s.cascade.load_observer.initial_zeta);
  });
  r.read_map("ekf", [&](MapReader& m) {
    m.read("process_noise", s.ekf.process_noise_diagonal);
    m.read("measurement_noise", s.ekf.measurement_noise_diagonal);
    m.read("initial_state", s.ekf.initial_state);
    m.read("initial_covariance", s.ekf.initial_covariance_diagonal);
  });
  r.read_map("observers", [&](MapReader& m) { read_observers(m, s.observers); });
  r.read_map("controller", [&](MapReader& m) { read_controller(m, s.controller); });
  r.read_map("reference", [&](MapReader& m) {
    m.read_map("hip", [&](MapReader& j) { read_reference_joint(j, s.reference.hip); });
    m.read_map("knee", [&](MapReader& j) { read_reference_joint(j, s.reference.knee); });
  });
  r.read_map("metrics", [&](MapReader& m) { read_metrics(m, s.metrics); });
  r.read_map("distributed", [&](MapReader& m) {
    if (auto mode = m.take("mode")) s.distributed.mode = as_enum(*mode, m.at("mode"), kRunModeNames);
    m.read("domain_id", s.distributed.domain_id);
  });
}

// ---------------------------------------------------------------------------------------------
// Validation: the ranges of docs/scenarios.md, with the YAML key paths in the messages.
// ---------------------------------------------------------------------------------------------

// A sample count counts as an integer within this relative tolerance (1e-9 of a sample for runs of
// up to 1 s·Hz; relative beyond, so that rounding of large products is not mistaken for a fraction).
constexpr double kSampleCountTolerance = 1e-9;
// Fewer samples than this and chattering_metrics() refuses the window (metrics/chattering.h).
constexpr double kMinChatteringSamples = 4.0;

/// Samples k with t_k in [start, end): the metrics' convention [ceil(start·Fs − 1e-9), ceil(end·Fs − 1e-9)).
double samples_in_window(double start_s, double end_s, double sample_rate_hz) {
  return static_cast<double>(sample_index_at_or_after(end_s, sample_rate_hz)) -
         static_cast<double>(sample_index_at_or_after(start_s, sample_rate_hz));
}
// The largest DDS domain id whose RTPS default ports (7400 + 250·id + offsets) stay below 65536.
constexpr int kMaxDomainId = 232;

class Checker {
 public:
  explicit Checker(const std::string& origin) : origin_(origin) {}

  [[nodiscard]] Location at(const std::string& path) const { return {origin_, path}; }

  void finite(const std::string& path, double v) const {
    if (!std::isfinite(v)) at(path).fail("must be finite, got " + format_double(v));
  }
  void positive(const std::string& path, double v) const {
    finite(path, v);
    if (!(v > 0.0)) at(path).fail("must be > 0, got " + format_double(v));
  }
  void non_negative(const std::string& path, double v) const {
    finite(path, v);
    if (!(v >= 0.0)) at(path).fail("must be >= 0, got " + format_double(v));
  }
  template <int N>
  void finite(const std::string& path, const Eigen::Matrix<double, N, 1>& v) const {
    for (int i = 0; i < N; ++i) finite(element(path, i), v(i));
  }
  template <int N>
  void positive(const std::string& path, const Eigen::Matrix<double, N, 1>& v) const {
    for (int i = 0; i < N; ++i) positive(element(path, i), v(i));
  }
  template <int N>
  void non_negative(const std::string& path, const Eigen::Matrix<double, N, 1>& v) const {
    for (int i = 0; i < N; ++i) non_negative(element(path, i), v(i));
  }

  /// [start, end) with 0 <= start < end <= duration.
  void window(const std::string& path, double start_s, double end_s, double duration_s) const {
    non_negative(path + ".start_s", start_s);
    finite(path + ".end_s", end_s);
    if (!(end_s > start_s)) {
      at(path + ".end_s").fail("must be > start_s (" + format_double(start_s) + "), got " + format_double(end_s));
    }
    if (end_s > duration_s) {
      at(path + ".end_s").fail("must be within the duration (<= " + format_double(duration_s) + " s), got " +
                               format_double(end_s));
    }
  }

  static std::string element(const std::string& path, int i) { return path + "[" + std::to_string(i) + "]"; }

 private:
  const std::string& origin_;
};

void validate_model(const Checker& c, const std::string& prefix, const ModelParameters& p) {
  c.positive(prefix + ".m1_kg", p.m1);
  c.positive(prefix + ".m2_kg", p.m2);
  c.positive(prefix + ".l1_m", p.l1);
  c.positive(prefix + ".l2_m", p.l2);
  c.positive(prefix + ".ds1_m", p.ds1);
  c.positive(prefix + ".ds2_m", p.ds2);
  c.positive(prefix + ".I1_kg_m2", p.I1);
  c.positive(prefix + ".I2_kg_m2", p.I2);
  c.non_negative(prefix + ".gravity_m_s2", p.gravity);
}

void validate_sinusoid_joint(const Checker& c, const std::string& prefix, const SinusoidalLoadJoint& j) {
  c.finite(prefix + ".amplitude_Nm", j.amplitude_Nm);
  c.non_negative(prefix + ".frequency_hz", j.frequency_hz);
  c.finite(prefix + ".offset_Nm", j.offset_Nm);
  c.non_negative(prefix + ".start_s", j.start_s);
}

void validate_plant(const Checker& c, const PlantConfig& plant) {
  validate_model(c, "plant.parameters", plant.parameters);
  c.finite("plant.initial_state", plant.initial_state);
  if (plant.substeps < 1) c.at("plant.substeps").fail("must be an integer >= 1, got " + std::to_string(plant.substeps));
  c.non_negative("plant.step_load.start_s", plant.step_load.start_s);
  c.finite("plant.step_load.torque_Nm", plant.step_load.torque_Nm);
  validate_sinusoid_joint(c, "plant.sinusoidal_load.hip", plant.sinusoidal_load.hip);
  validate_sinusoid_joint(c, "plant.sinusoidal_load.knee", plant.sinusoidal_load.knee);

  const InteractionParameters& q = plant.interaction.parameters;
  c.non_negative("plant.interaction.start_s", plant.interaction.start_s);
  c.non_negative("plant.interaction.k11", q.k11);
  c.non_negative("plant.interaction.k12", q.k12);
  c.non_negative("plant.interaction.k21", q.k21);
  c.non_negative("plant.interaction.k22", q.k22);
  c.non_negative("plant.interaction.tau11_s", q.tau11);
  c.non_negative("plant.interaction.tau12_s", q.tau12);
  c.non_negative("plant.interaction.tau21_s", q.tau21);
  c.non_negative("plant.interaction.tau22_s", q.tau22);
  c.finite("plant.interaction.x0_m", q.x0);

  const MassProfile& mass = plant.mass_profile;
  c.finite("plant.mass_profile.ramp_kg", mass.ramp_kg);
  c.finite("plant.mass_profile.ramp_start_s", mass.ramp_start_s);
  c.finite("plant.mass_profile.ramp_end_s", mass.ramp_end_s);
  c.finite("plant.mass_profile.step_kg", mass.step_kg);
  c.finite("plant.mass_profile.step_time_s", mass.step_time_s);
  if (!(mass.ramp_end_s > mass.ramp_start_s)) {
    c.at("plant.mass_profile.ramp_end_s")
        .fail("must be > ramp_start_s (" + format_double(mass.ramp_start_s) + "), got " + format_double(mass.ramp_end_s));
  }
  // m2(t) >= m2 + min(ramp, 0) + min(step, 0) for every t (plant_simulation.h, MassProfile).
  const double lowest_m2_kg = plant.parameters.m2 + std::min(mass.ramp_kg, 0.0) + std::min(mass.step_kg, 0.0);
  if (!(lowest_m2_kg > 0.0)) {
    c.at("plant.mass_profile").fail("the shank mass m2 + ramp_kg + step_kg must stay > 0, reaches " +
                                    format_double(lowest_m2_kg) + " kg");
  }
  c.non_negative("plant.noise.variance_rad2", plant.noise.variance_rad2);
}

void validate_sample_count(const Checker& c, const Scenario& s) {
  const double samples = s.duration_s * s.sample_rate_hz;
  const double nearest = std::round(samples);
  if (!(std::abs(samples - nearest) <= kSampleCountTolerance * std::max(1.0, nearest))) {
    c.at("duration_s").fail("duration_s * sample_rate_hz must be an integer number of samples, got " +
                            format_double(s.duration_s) + " s * " + format_double(s.sample_rate_hz) +
                            " Hz = " + format_double(samples));
  }
  if (nearest < 1.0) c.at("duration_s").fail("must hold at least one sample, got " + format_double(s.duration_s));
  // Beyond 2^53 the sample index k is no longer exact as a double (t_k = k·Ts).
  if (nearest > 9007199254740992.0) c.at("duration_s").fail("must hold at most 2^53 samples, got " + format_double(samples));
}

void validate_metrics(const Checker& c, const Scenario& s) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < s.metrics.windows.size(); ++i) {
    const TimeWindow& w = s.metrics.windows[i];
    const std::string path = "metrics.windows[" + std::to_string(i) + "]";
    if (w.name.empty()) c.at(path + ".name").fail("must not be empty");
    if (std::find(names.begin(), names.end(), w.name) != names.end()) {
      c.at(path + ".name").fail("duplicate window name '" + w.name + "'");
    }
    names.push_back(w.name);
    c.window(path, w.start_s, w.end_s, s.duration_s);
    if (samples_in_window(w.start_s, w.end_s, s.sample_rate_hz) < 1.0) {
      c.at(path + ".end_s").fail("the window holds no sample at " + format_double(s.sample_rate_hz) + " Hz");
    }
  }
  const ChatteringSettings& ch = s.metrics.chattering;
  c.window("metrics.chattering", ch.start_s, ch.end_s, s.duration_s);
  const double nyquist_hz = 0.5 * s.sample_rate_hz;
  c.positive("metrics.chattering.cutoff_hz", ch.cutoff_hz);
  if (!(ch.cutoff_hz < nyquist_hz)) {
    c.at("metrics.chattering.cutoff_hz")
        .fail("must be below the Nyquist frequency " + format_double(nyquist_hz) + " Hz, got " + format_double(ch.cutoff_hz));
  }
  const double chattering_samples = samples_in_window(ch.start_s, ch.end_s, s.sample_rate_hz);
  if (chattering_samples < kMinChatteringSamples) {
    c.at("metrics.chattering.end_s").fail("the window must hold at least 4 samples, holds " + format_double(chattering_samples));
  }
}

bool is_plain_name(std::string_view text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.';
  });
}

void validate(const Scenario& s, const std::string& origin) {
  const Checker c(origin);
  // The name becomes part of run-folder names: keep it to a safe file-name alphabet.
  if (!is_plain_name(s.name)) c.at("name").fail("must be non-empty letters, digits, '-', '_' or '.', got '" + s.name + "'");
  c.positive("duration_s", s.duration_s);
  c.positive("sample_rate_hz", s.sample_rate_hz);
  validate_sample_count(c, s);

  validate_model(c, "model", s.nominal);
  validate_plant(c, s.plant);

  c.positive("differentiator.lambda", s.cascade.differentiator.lambda);
  c.positive("differentiator.rho", s.cascade.differentiator.rho);
  c.finite("differentiator.initial_state", s.cascade.differentiator.initial_state);
  c.positive("load_observer.gamma", s.cascade.load_observer.gamma);
  c.positive("load_observer.sigma", s.cascade.load_observer.sigma);
  c.finite("load_observer.initial_z", s.cascade.load_observer.initial_z);
  c.finite("load_observer.initial_zeta", s.cascade.load_observer.initial_zeta);

  c.non_negative("ekf.process_noise", s.ekf.process_noise_diagonal);
  c.positive("ekf.measurement_noise", s.ekf.measurement_noise_diagonal);
  c.finite("ekf.initial_state", s.ekf.initial_state);
  c.non_negative("ekf.initial_covariance", s.ekf.initial_covariance_diagonal);

  const ObserverSelection& obs = s.observers;
  if (!obs.run_cascade && !obs.run_ekf) c.at("observers.run").fail("must list at least one observer (cascade, ekf)");
  if (obs.feedback != ObserverKind::cascade && obs.feedback != ObserverKind::ekf) {
    c.at("observers.feedback").fail("must be cascade or ekf");
  }
  const bool feedback_runs = obs.feedback == ObserverKind::cascade ? obs.run_cascade : obs.run_ekf;
  if (!feedback_runs) {
    c.at("observers.feedback").fail(std::string("must be one of the observers in observers.run, got ") + to_string(obs.feedback));
  }

  c.positive("controller.beta", s.controller.beta);
  c.positive("controller.k", s.controller.k);
  c.positive("controller.mu", s.controller.mu);
  for (int i = 0; i < 2; ++i) {
    const double limit = s.controller.torque_limit_Nm(i);
    if (!(limit > 0.0)) {  // +inf (no limit) passes; NaN does not
      c.at(Checker::element("controller.torque_limit_Nm", i)).fail("must be > 0 (or .inf), got " + format_double(limit));
    }
  }

  for (const auto& [joint, reference] : {std::pair{"hip", s.reference.hip}, std::pair{"knee", s.reference.knee}}) {
    const std::string prefix = std::string("reference.") + joint;
    c.finite(prefix + ".amplitude_rad", reference.amplitude_rad);
    c.non_negative(prefix + ".angular_frequency_rad_s", reference.angular_frequency_rad_s);
    c.finite(prefix + ".offset_rad", reference.offset_rad);
  }

  validate_metrics(c, s);

  if (s.distributed.mode != RunMode::lockstep && s.distributed.mode != RunMode::realtime) {
    c.at("distributed.mode").fail("must be lockstep or realtime");
  }
  if (s.distributed.domain_id < 0 || s.distributed.domain_id > kMaxDomainId) {
    c.at("distributed.domain_id").fail("must be in 0.." + std::to_string(kMaxDomainId) + ", got " +
                                       std::to_string(s.distributed.domain_id));
  }
}

// ---------------------------------------------------------------------------------------------
// Writing.
// ---------------------------------------------------------------------------------------------

std::string double_quoted(std::string_view text) {
  std::string out = "\"";
  for (const char ch : text) {
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20) {
          constexpr std::string_view kHex = "0123456789abcdef";
          const auto byte = static_cast<unsigned char>(ch);
          out += "\\x";
          out += kHex[byte >> 4U];
          out += kHex[byte & 0xFU];
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

/// Plain when it cannot be mistaken for another YAML type, quoted otherwise.
std::string name_text(const std::string& text) {
  static const std::array<std::string_view, 10> kReserved{"true", "false", "null", "yes", "no",
                                                          "on",   "off",   "none", "y",   "n"};
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  const bool plain = is_plain_name(text) && std::isalpha(static_cast<unsigned char>(text.front())) &&
                     std::find(kReserved.begin(), kReserved.end(), lower) == kReserved.end();
  return plain ? text : double_quoted(text);
}

template <int N>
std::string vector_text(const Eigen::Matrix<double, N, 1>& v) {
  std::string out = "[";
  for (int i = 0; i < N; ++i) out += (i == 0 ? "" : ", ") + format_double(v(i));
  return out + "]";
}

class YamlWriter {
 public:
  void comment(std::string_view text) { out_ += "# " + std::string(text) + "\n"; }
  void section(std::string_view key) {
    indent();
    out_ += std::string(key) + ":\n";
    ++depth_;
  }
  void end() { --depth_; }
  void value(std::string_view key, const std::string& text) {
    indent();
    out_ += std::string(key) + ": " + text + "\n";
  }
  void value(std::string_view key, double v) { value(key, format_double(v)); }
  void value(std::string_view key, bool v) { value(key, std::string(v ? "true" : "false")); }
  void raw(const std::string& line) {
    indent();
    out_ += line + "\n";
  }
  [[nodiscard]] const std::string& text() const noexcept { return out_; }

 private:
  void indent() { out_.append(static_cast<std::size_t>(2 * depth_), ' '); }
  std::string out_;
  int depth_ = 0;
};

void write_model(YamlWriter& w, const ModelParameters& p) {
  w.value("m1_kg", p.m1);
  w.value("m2_kg", p.m2);
  w.value("l1_m", p.l1);
  w.value("l2_m", p.l2);
  w.value("ds1_m", p.ds1);
  w.value("ds2_m", p.ds2);
  w.value("I1_kg_m2", p.I1);
  w.value("I2_kg_m2", p.I2);
  w.value("gravity_m_s2", p.gravity);
}

void write_sinusoid_joint(YamlWriter& w, std::string_view key, const SinusoidalLoadJoint& j) {
  w.section(key);
  w.value("enabled", j.enabled);
  w.value("amplitude_Nm", j.amplitude_Nm);
  w.value("frequency_hz", j.frequency_hz);
  w.value("offset_Nm", j.offset_Nm);
  w.value("start_s", j.start_s);
  w.end();
}

void write_plant(YamlWriter& w, const PlantConfig& plant) {
  w.section("plant");
  w.section("parameters");
  write_model(w, plant.parameters);
  w.end();
  w.value("initial_state", vector_text(plant.initial_state));
  w.value("substeps", std::to_string(plant.substeps));
  w.section("step_load");
  w.value("enabled", plant.step_load.enabled);
  w.value("start_s", plant.step_load.start_s);
  w.value("torque_Nm", vector_text(plant.step_load.torque_Nm));
  w.end();
  w.section("sinusoidal_load");
  write_sinusoid_joint(w, "hip", plant.sinusoidal_load.hip);
  write_sinusoid_joint(w, "knee", plant.sinusoidal_load.knee);
  w.end();
  const InteractionParameters& q = plant.interaction.parameters;
  w.section("interaction");
  w.value("enabled", plant.interaction.enabled);
  w.value("start_s", plant.interaction.start_s);
  w.value("k11", q.k11);
  w.value("k12", q.k12);
  w.value("k21", q.k21);
  w.value("k22", q.k22);
  w.value("tau11_s", q.tau11);
  w.value("tau12_s", q.tau12);
  w.value("tau21_s", q.tau21);
  w.value("tau22_s", q.tau22);
  w.value("x0_m", q.x0);
  w.end();
  w.section("mass_profile");
  w.value("ramp_kg", plant.mass_profile.ramp_kg);
  w.value("ramp_start_s", plant.mass_profile.ramp_start_s);
  w.value("ramp_end_s", plant.mass_profile.ramp_end_s);
  w.value("step_kg", plant.mass_profile.step_kg);
  w.value("step_time_s", plant.mass_profile.step_time_s);
  w.end();
  w.section("noise");
  w.value("variance_rad2", plant.noise.variance_rad2);
  w.value("seed", std::to_string(plant.noise.seed));
  w.end();
  w.end();
}

void write_metrics(YamlWriter& w, const Scenario& s) {
  w.section("metrics");
  if (s.metrics.windows.empty()) {
    std::string defaults;
    for (const TimeWindow& window : s.effective_windows()) {
      defaults += (defaults.empty() ? "" : ", ") + window.name + " [" + format_double(window.start_s) + ", " +
                  format_double(window.end_s) + ")";
    }
    w.value("windows", "[]  # none configured: the defaults apply, " + defaults);
  } else {
    w.section("windows");
    for (const TimeWindow& window : s.metrics.windows) {
      w.raw("- {name: " + name_text(window.name) + ", start_s: " + format_double(window.start_s) +
            ", end_s: " + format_double(window.end_s) + "}");
    }
    w.end();
  }
  w.section("chattering");
  w.value("start_s", s.metrics.chattering.start_s);
  w.value("end_s", s.metrics.chattering.end_s);
  w.value("cutoff_hz", s.metrics.chattering.cutoff_hz);
  w.end();
  w.end();
}

std::string torque_limit_text(const Vec2& limit) {
  if (std::isinf(limit(0)) && limit(0) > 0 && std::isinf(limit(1)) && limit(1) > 0) return "none";
  return vector_text(limit);
}

}  // namespace

const char* to_string(RunMode mode) noexcept {
  switch (mode) {
    case RunMode::lockstep: return "lockstep";
    case RunMode::realtime: return "realtime";
  }
  return "unknown";
}

const char* to_string(ObserverKind kind) noexcept {
  switch (kind) {
    case ObserverKind::cascade: return "cascade";
    case ObserverKind::ekf: return "ekf";
  }
  return "unknown";
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& origin) {
  Scenario scenario;
  try {
    const std::vector<YAML::Node> documents = YAML::LoadAll(yaml_text);
    if (documents.size() > 1) {
      throw ScenarioError(origin + ": (document): holds " + std::to_string(documents.size()) +
                          " YAML documents, expected one");
    }
    // An empty file (or only comments) is the nominal scenario with every default.
    if (!documents.empty() && !documents.front().IsNull()) {
      MapReader top(documents.front(), Location{origin, ""});
      read_scenario(top, scenario);
      top.finish();
    }
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(origin + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                        std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(origin + ": (document): YAML error: " + e.what());
  }
  validate(scenario, origin);
  return scenario;
}

Scenario load_scenario(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ScenarioError(path + ": cannot open: is a directory");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int error = errno;
    throw ScenarioError(path + ": cannot open: " +
                        (error != 0 ? std::generic_category().message(error) : std::string("unreadable")));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path + ": cannot open: read error");
  Scenario scenario = parse_scenario(text.str(), path);
  scenario.source_path = path;
  return scenario;
}

void validate_scenario(const Scenario& scenario) {
  validate(scenario, scenario.source_path.empty() ? std::string("scenario '" + scenario.name + "'") : scenario.source_path);
}

std::string scenario_to_yaml(const Scenario& s) {
  YamlWriter w;
  w.comment("Resolved scenario: every key with the value in effect (schema: docs/scenarios.md).");
  if (!s.source_path.empty()) w.comment("Loaded from " + s.source_path);
  w.value("name", name_text(s.name));
  w.value("description", double_quoted(s.description));
  w.value("duration_s", s.duration_s);
  w.value("sample_rate_hz", s.sample_rate_hz);

  w.section("model");
  write_model(w, s.nominal);
  w.end();
  write_plant(w, s.plant);

  w.section("differentiator");
  w.value("lambda", vector_text(s.cascade.differentiator.lambda));
  w.value("rho", vector_text(s.cascade.differentiator.rho));
  w.value("initial_state", vector_text(s.cascade.differentiator.initial_state));
  w.end();
  w.section("load_observer");
  w.value("gamma", vector_text(s.cascade.load_observer.gamma));
  w.value("sigma", vector_text(s.cascade.load_observer.sigma));
  w.value("initial_z", vector_text(s.cascade.load_observer.initial_z));
  w.value("initial_zeta", vector_text(s.cascade.load_observer.initial_zeta));
  w.end();
  w.section("ekf");
  w.value("process_noise", vector_text(s.ekf.process_noise_diagonal));
  w.value("measurement_noise", vector_text(s.ekf.measurement_noise_diagonal));
  w.value("initial_state", vector_text(s.ekf.initial_state));
  w.value("initial_covariance", vector_text(s.ekf.initial_covariance_diagonal));
  w.end();

  w.section("observers");
  std::string run;
  if (s.observers.run_cascade) run += "cascade";
  if (s.observers.run_ekf) run += std::string(run.empty() ? "" : ", ") + "ekf";
  w.value("run", "[" + run + "]");
  w.value("feedback", std::string(to_string(s.observers.feedback)));
  w.end();

  w.section("controller");
  w.value("beta", vector_text(s.controller.beta));
  w.value("k", vector_text(s.controller.k));
  w.value("mu", s.controller.mu);
  w.value("torque_limit_Nm", torque_limit_text(s.controller.torque_limit_Nm));
  w.end();

  w.section("reference");
  for (const auto& [joint, reference] : {std::pair{"hip", s.reference.hip}, std::pair{"knee", s.reference.knee}}) {
    w.section(joint);
    w.value("amplitude_rad", reference.amplitude_rad);
    w.value("angular_frequency_rad_s", reference.angular_frequency_rad_s);
    w.value("offset_rad", reference.offset_rad);
    w.end();
  }
  w.end();

  write_metrics(w, s);

  w.section("distributed");
  w.value("mode", std::string(to_string(s.distributed.mode)));
  w.value("domain_id", std::to_string(s.distributed.domain_id));
  w.end();
  return w.text();
}

}  // namespace exo
