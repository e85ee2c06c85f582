#pragma once
/// Test helper: every field of a Scenario as (key path, exact text), written out by hand so that it
/// does not depend on scenario_to_yaml(). Doubles are printed in hexadecimal, so equal text means
/// equal bits; the key paths follow the YAML schema (docs/scenarios.md).

#include <array>
#include <charconv>
#include <map>
#include <string>

#include "scenario/scenario.h"
#include "scenario/scenario_loader.h"

namespace exo::test {

using FieldMap = std::map<std::string, std::string>;

inline std::string exact_text(double value) {
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, std::chars_format::hex);
  return std::string(buffer.data(), result.ptr);
}

class FieldCollector {
 public:
  void add(const std::string& key, double v) { fields_[key] = exact_text(v); }
  void add(const std::string& key, bool v) { fields_[key] = v ? "true" : "false"; }
  void add(const std::string& key, int v) { fields_[key] = std::to_string(v); }
  void add(const std::string& key, std::uint64_t v) { fields_[key] = std::to_string(v); }
  void add(const std::string& key, const std::string& v) { fields_[key] = v; }
  template <int N>
  void add(const std::string& key, const Eigen::Matrix<double, N, 1>& v) {
    for (int i = 0; i < N; ++i) add(key + "[" + std::to_string(i) + "]", v(i));
  }
  void add_model(const std::string& prefix, const ModelParameters& p) {
    add(prefix + ".m1_kg", p.m1);
    add(prefix + ".m2_kg", p.m2);
    add(prefix + ".l1_m", p.l1);
    add(prefix + ".l2_m", p.l2);
    add(prefix + ".ds1_m", p.ds1);
    add(prefix + ".ds2_m", p.ds2);
    add(prefix + ".I1_kg_m2", p.I1);
    add(prefix + ".I2_kg_m2", p.I2);
    add(prefix + ".gravity_m_s2", p.gravity);
  }
  void add_sinusoid(const std::string& prefix, const SinusoidalLoadJoint& j) {
    add(prefix + ".enabled", j.enabled);
    add(prefix + ".amplitude_Nm", j.amplitude_Nm);
    add(prefix + ".frequency_hz", j.frequency_hz);
    add(prefix + ".offset_Nm", j.offset_Nm);
    add(prefix + ".start_s", j.start_s);
  }
  void add_reference(const std::string& prefix, const SinusoidalReference& r) {
    add(prefix + ".amplitude_rad", r.amplitude_rad);
    add(prefix + ".angular_frequency_rad_s", r.angular_frequency_rad_s);
    add(prefix + ".offset_rad", r.offset_rad);
  }
  [[nodiscard]] const FieldMap& fields() const { return fields_; }

 private:
  FieldMap fields_;
};

/// Every configuration field (source_path, which records where it came from, is left out).
inline FieldMap scenario_fields(const Scenario& s) {
  FieldCollector c;
  c.add("name", s.name);
  c.add("description", s.description);
  c.add("duration_s", s.duration_s);
  c.add("sample_rate_hz", s.sample_rate_hz);
  c.add_model("model", s.nominal);

  const PlantConfig& p = s.plant;
  c.add_model("plant.parameters", p.parameters);
  c.add("plant.initial_state", p.initial_state);
  c.add("plant.substeps", p.substeps);
  c.add("plant.step_load.enabled", p.step_load.enabled);
  c.add("plant.step_load.start_s", p.step_load.start_s);
  c.add("plant.step_load.torque_Nm", p.step_load.torque_Nm);
  c.add_sinusoid("plant.sinusoidal_load.hip", p.sinusoidal_load.hip);
  c.add_sinusoid("plant.sinusoidal_load.knee", p.sinusoidal_load.knee);
  c.add("plant.interaction.enabled", p.interaction.enabled);
  c.add("plant.interaction.start_s", p.interaction.start_s);
  const InteractionParameters& q = p.interaction.parameters;
  c.add("plant.interaction.k11", q.k11);
  c.add("plant.interaction.k12", q.k12);
  c.add("plant.interaction.k21", q.k21);
  c.add("plant.interaction.k22", q.k22);
  c.add("plant.interaction.tau11_s", q.tau11);
  c.add("plant.interaction.tau12_s", q.tau12);
  c.add("plant.interaction.tau21_s", q.tau21);
  c.add("plant.interaction.tau22_s", q.tau22);
  c.add("plant.interaction.x0_m", q.x0);
  c.add("plant.mass_profile.ramp_kg", p.mass_profile.ramp_kg);
  c.add("plant.mass_profile.ramp_start_s", p.mass_profile.ramp_start_s);
  c.add("plant.mass_profile.ramp_end_s", p.mass_profile.ramp_end_s);
  c.add("plant.mass_profile.step_kg", p.mass_profile.step_kg);
  c.add("plant.mass_profile.step_time_s", p.mass_profile.step_time_s);
  c.add("plant.noise.variance_rad2", p.noise.variance_rad2);
  c.add("plant.noise.seed", p.noise.seed);

  c.add("differentiator.lambda", s.cascade.differentiator.lambda);
  c.add("differentiator.rho", s.cascade.differentiator.rho);
  c.add("differentiator.initial_state", s.cascade.differentiator.initial_state);
  c.add("load_observer.gamma", s.cascade.load_observer.gamma);
  c.add("load_observer.sigma", s.cascade.load_observer.sigma);
  c.add("load_observer.initial_z", s.cascade.load_observer.initial_z);
  c.add("load_observer.initial_zeta", s.cascade.load_observer.initial_zeta);
  c.add("ekf.process_noise", s.ekf.process_noise_diagonal);
  c.add("ekf.measurement_noise", s.ekf.measurement_noise_diagonal);
  c.add("ekf.initial_state", s.ekf.initial_state);
  c.add("ekf.initial_covariance", s.ekf.initial_covariance_diagonal);

  c.add("observers.run_cascade", s.observers.run_cascade);
  c.add("observers.run_ekf", s.observers.run_ekf);
  c.add("observers.feedback", std::string(to_string(s.observers.feedback)));

  c.add("controller.beta", s.controller.beta);
  c.add("controller.k", s.controller.k);
  c.add("controller.mu", s.controller.mu);
  c.add("controller.torque_limit_Nm", s.controller.torque_limit_Nm);

  c.add_reference("reference.hip", s.reference.hip);
  c.add_reference("reference.knee", s.reference.knee);

  c.add("metrics.windows.count", static_cast<int>(s.metrics.windows.size()));
  for (std::size_t i = 0; i < s.metrics.windows.size(); ++i) {
    const std::string prefix = "metrics.windows[" + std::to_string(i) + "]";
    c.add(prefix + ".name", s.metrics.windows[i].name);
    c.add(prefix + ".start_s", s.metrics.windows[i].start_s);
    c.add(prefix + ".end_s", s.metrics.windows[i].end_s);
  }
  c.add("metrics.chattering.start_s", s.metrics.chattering.start_s);
  c.add("metrics.chattering.end_s", s.metrics.chattering.end_s);
  c.add("metrics.chattering.cutoff_hz", s.metrics.chattering.cutoff_hz);

  c.add("distributed.mode", std::string(to_string(s.distributed.mode)));
  c.add("distributed.domain_id", s.distributed.domain_id);
  return c.fields();
}

}  // namespace exo::test
