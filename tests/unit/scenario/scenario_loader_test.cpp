// Bad scenario files: every error names the file, the key path and the reason.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <unistd.h>

#include "scenario/scenario.h"
#include "scenario/scenario_loader.h"

namespace exo {
namespace {

namespace fs = std::filesystem;

class BadScenarioFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // The pid keeps parallel runs of the binary apart.
    dir_ = fs::temp_directory_path() / ("exo_scenario_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    path_ = (dir_ / (std::string(info->name()) + ".yaml")).string();
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  /// Writes `yaml` to a file named after the test, loads it and returns the error message.
  std::string load_error(const std::string& yaml) {
    {
      std::ofstream out(path_);
      out << yaml;
    }
    try {
      (void)load_scenario(path_);
    } catch (const ScenarioError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no ScenarioError for:\n" << yaml;
    return {};
  }

  /// The message is "<file>: <key_path>: ..." and contains `reason`.
  void expect_error(const std::string& yaml, const std::string& key_path, const std::string& reason) {
    const std::string message = load_error(yaml);
    EXPECT_EQ(message.rfind(path_ + ": " + key_path + ": ", 0), 0U) << message;
    EXPECT_NE(message.find(reason), std::string::npos) << message;
  }

  fs::path dir_;
  std::string path_;
};

TEST_F(BadScenarioFile, UnknownTopLevelKeyIsNamedWithTheAllowedKeys) {
  expect_error("durration_s: 20\n", "durration_s", "unknown key; allowed keys of the top level: name, description, duration_s");
}

TEST_F(BadScenarioFile, UnknownNestedKeyIsNamedWithItsFullPath) {
  expect_error("plant:\n  step_load:\n    strat_s: 7\n", "plant.step_load.strat_s",
               "unknown key; allowed keys of plant.step_load: enabled, start_s, torque_Nm");
  expect_error("plant:\n  sinusoidal_load:\n    knee: {amplitude: 4}\n", "plant.sinusoidal_load.knee.amplitude",
               "unknown key");
  expect_error("metrics:\n  windows:\n    - {name: a, start_s: 0, end_s: 1, stop_s: 2}\n", "metrics.windows[0].stop_s",
               "unknown key");
}

TEST_F(BadScenarioFile, DuplicateKeyIsRejected) {
  expect_error("controller:\n  mu: 0.01\n  mu: 0.02\n", "controller.mu", "duplicate key");
}

TEST_F(BadScenarioFile, StringWhereANumberIsExpected) {
  expect_error("model:\n  m1_kg: heavy\n", "model.m1_kg", "must be a number, got 'heavy'");
  // Quoted, "3" is a string in YAML.
  expect_error("model:\n  m1_kg: \"3\"\n", "model.m1_kg", "must be a number, got the quoted string \"3\"");
  // YAML spells infinity .inf; "inf" is a plain string.
  expect_error("duration_s: inf\n", "duration_s", "must be a number, got 'inf'");
  expect_error("controller:\n  k: [10, ten]\n", "controller.k[1]", "must be a number, got 'ten'");
  expect_error("plant:\n  step_load:\n    enabled: yes\n", "plant.step_load.enabled", "must be true or false");
}

TEST_F(BadScenarioFile, ScalarOrMapWhereAListIsExpected) {
  expect_error("plant:\n  initial_state: 0.1\n", "plant.initial_state", "must be a list of 4 numbers, got '0.1'");
  expect_error("ekf:\n  measurement_noise: {hip: 1}\n", "ekf.measurement_noise", "must be a list of 2 numbers, got a map");
  expect_error("plant: 3\n", "plant", "must be a map of keys, got '3'");
  expect_error("metrics:\n  windows: all\n", "metrics.windows", "must be a list");
}

TEST_F(BadScenarioFile, WrongListLength) {
  expect_error("differentiator:\n  lambda: [40, 40, 40]\n", "differentiator.lambda",
               "must be a list of 2 numbers, got a list of 3 items");
  expect_error("ekf:\n  process_noise: [1e-6, 5e-4, 1e-6, 5e-4, 1e-2]\n", "ekf.process_noise",
               "must be a list of 6 numbers, got a list of 5 items");
}

TEST_F(BadScenarioFile, MissingFileCannotBeOpened) {
  const std::string missing = (dir_ / "does-not-exist.yaml").string();
  try {
    (void)load_scenario(missing);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(missing + ": cannot open", 0), 0U) << e.what();
  }
  try {
    (void)load_scenario(dir_.string());
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open: is a directory"), std::string::npos) << e.what();
  }
}

TEST_F(BadScenarioFile, SyntaxErrorGivesLineAndColumn) {
  // The flow list opened on line 2 is never closed; yaml-cpp notices on line 3.
  const std::string message = load_error("plant:\n  initial_state: [0.1, 0, 0.1\nduration_s: 20\n");
  EXPECT_EQ(message.rfind(path_ + ": line ", 0), 0U) << message;
  EXPECT_NE(message.find(", column "), std::string::npos) << message;
  EXPECT_NE(message.find("YAML syntax error"), std::string::npos) << message;
  expect_error("name: a\n---\nname: b\n", "(document)", "holds 2 YAML documents");
}

TEST_F(BadScenarioFile, NegativeMass) {
  expect_error("plant:\n  parameters:\n    m2_kg: -1\n", "plant.parameters.m2_kg", "must be > 0, got -1");
  expect_error("model:\n  l1_m: 0\n", "model.l1_m", "must be > 0, got 0");
  expect_error("model:\n  I2_kg_m2: -0.02\n", "model.I2_kg_m2", "must be > 0, got -0.02");
  expect_error("model:\n  gravity_m_s2: -9.81\n", "model.gravity_m_s2", "must be >= 0, got -9.81");
  // A mass profile that takes the plant's shank mass to zero.
  expect_error("plant:\n  mass_profile: {step_kg: -2.0}\n", "plant.mass_profile", "must stay > 0");
}

TEST_F(BadScenarioFile, RateMustBePositive) {
  expect_error("sample_rate_hz: 0\n", "sample_rate_hz", "must be > 0, got 0");
  expect_error("sample_rate_hz: -1000\n", "sample_rate_hz", "must be > 0, got -1000");
  expect_error("duration_s: 0\n", "duration_s", "must be > 0, got 0");
}

TEST_F(BadScenarioFile, GainsMustBePositive) {
  expect_error("differentiator:\n  rho: [300, 0]\n", "differentiator.rho[1]", "must be > 0, got 0");
  expect_error("load_observer:\n  gamma: [-40, 40]\n", "load_observer.gamma[0]", "must be > 0, got -40");
  expect_error("controller:\n  beta: [10, -1]\n", "controller.beta[1]", "must be > 0, got -1");
  expect_error("ekf:\n  measurement_noise: [0.01, 0]\n", "ekf.measurement_noise[1]", "must be > 0, got 0");
  expect_error("controller:\n  torque_limit_Nm: [50, 0]\n", "controller.torque_limit_Nm[1]", "must be > 0");
  expect_error("controller:\n  torque_limit_Nm: unlimited\n", "controller.torque_limit_Nm", "must be none or a list");
}

TEST_F(BadScenarioFile, MuMustBePositive) {
  expect_error("controller:\n  mu: 0\n", "controller.mu", "must be > 0, got 0");
  expect_error("controller:\n  mu: -0.01\n", "controller.mu", "must be > 0, got -0.01");
}

TEST_F(BadScenarioFile, NanIsRejectedAnywhere) {
  expect_error("plant:\n  initial_state: [.nan, 0, 0.1, 0]\n", "plant.initial_state[0]", "must be finite, got .nan");
  expect_error("reference:\n  knee: {offset_rad: .NaN}\n", "reference.knee.offset_rad", "must be finite, got .nan");
  expect_error("plant:\n  sinusoidal_load:\n    hip: {amplitude_Nm: .nan}\n", "plant.sinusoidal_load.hip.amplitude_Nm",
               "must be finite");
  expect_error("controller:\n  torque_limit_Nm: [.nan, 10]\n", "controller.torque_limit_Nm[0]", "must be > 0");
}

TEST_F(BadScenarioFile, InfinityIsRejectedAnywhere) {
  expect_error("duration_s: .inf\n", "duration_s", "must be finite, got .inf");
  expect_error("model:\n  m1_kg: -.inf\n", "model.m1_kg", "must be finite, got -.inf");
  expect_error("plant:\n  noise: {variance_rad2: .inf}\n", "plant.noise.variance_rad2", "must be finite, got .inf");
}

TEST_F(BadScenarioFile, FeedbackMustBeAmongTheObserversRun) {
  expect_error("observers:\n  run: [ekf]\n", "observers.feedback", "must be one of the observers in observers.run, got cascade");
  expect_error("observers:\n  run: []\n", "observers.run", "must list at least one observer");
  expect_error("observers:\n  run: [cascade, cascade]\n", "observers.run[1]", "duplicate observer cascade");
  expect_error("observers:\n  run: [luenberger]\n", "observers.run[0]", "must be one of cascade, ekf, got 'luenberger'");
  expect_error("observers:\n  feedback: kalman\n", "observers.feedback", "must be one of cascade, ekf");
}

TEST_F(BadScenarioFile, WindowOutsideTheDuration) {
  expect_error("metrics:\n  windows:\n    - {name: late, start_s: 8, end_s: 25}\n", "metrics.windows[0].end_s",
               "must be within the duration (<= 20 s), got 25");
  expect_error("metrics:\n  windows:\n    - {name: a, start_s: 0, end_s: 1}\n    - {name: b, start_s: 5, end_s: 5}\n",
               "metrics.windows[1].end_s", "must be > start_s (5), got 5");
  expect_error("metrics:\n  windows:\n    - {name: early, start_s: -1, end_s: 5}\n", "metrics.windows[0].start_s",
               "must be >= 0, got -1");
  expect_error("metrics:\n  windows:\n    - {name: a, start_s: 0, end_s: 1}\n    - {name: a, start_s: 1, end_s: 2}\n",
               "metrics.windows[1].name", "duplicate window name 'a'");
  expect_error("metrics:\n  windows:\n    - {name: a, start_s: 0}\n", "metrics.windows[0].end_s", "missing");
  // The default chattering window [2, 3) s does not fit a 2.5 s run.
  expect_error("duration_s: 2.5\n", "metrics.chattering.end_s", "must be within the duration (<= 2.5 s), got 3");
}

TEST_F(BadScenarioFile, ChatteringCutoffMustBeBelowNyquist) {
  expect_error("sample_rate_hz: 40\n", "metrics.chattering.cutoff_hz", "must be below the Nyquist frequency 20 Hz, got 20");
  expect_error("metrics:\n  chattering: {cutoff_hz: 0}\n", "metrics.chattering.cutoff_hz", "must be > 0, got 0");
  // [2, 2.003) s holds the samples k = 2000, 2001, 2002 at 1 kHz: too few for an FFT metric.
  expect_error("metrics:\n  chattering: {end_s: 2.003}\n", "metrics.chattering.end_s", "at least 4 samples, holds 3");
  // [0.1, 0.2) ms lies between two samples at 1 kHz.
  expect_error("metrics:\n  windows:\n    - {name: a, start_s: 0.0001, end_s: 0.0002}\n", "metrics.windows[0].end_s",
               "holds no sample");
}

TEST_F(BadScenarioFile, SampleCountMustBeAnInteger) {
  expect_error("duration_s: 20.0005\n", "duration_s", "must be an integer number of samples, got 20.0005 s * 1000 Hz");
  expect_error("sample_rate_hz: 333.33\n", "duration_s", "got 20 s * 333.33 Hz = 6666.59");
}

TEST_F(BadScenarioFile, IntegerFieldsMustBeIntegersInRange) {
  expect_error("plant:\n  substeps: 0\n", "plant.substeps", "must be an integer >= 1, got 0");
  expect_error("plant:\n  substeps: 2.5\n", "plant.substeps", "must be an integer, got '2.5'");
  expect_error("plant:\n  substeps: +-5\n", "plant.substeps", "must be an integer, got '+-5'");
  expect_error("duration_s: 1e300\n", "duration_s", "must hold at most 2^53 samples");
  expect_error("plant:\n  noise: {seed: -1}\n", "plant.noise.seed", "must be a non-negative integer");
  expect_error("plant:\n  noise: {seed: 1.5}\n", "plant.noise.seed", "must be a non-negative integer");
  expect_error("plant:\n  noise: {variance_rad2: -1e-6}\n", "plant.noise.variance_rad2", "must be >= 0, got -1.0e-06");
  expect_error("distributed:\n  domain_id: 233\n", "distributed.domain_id", "must be in 0..232, got 233");
  expect_error("distributed:\n  domain_id: -1\n", "distributed.domain_id", "must be in 0..232, got -1");
  expect_error("distributed:\n  mode: fast\n", "distributed.mode", "must be one of lockstep, realtime, got 'fast'");
}

TEST_F(BadScenarioFile, NameMustBeUsableInAFolderName) {
  expect_error("name: \"my run/2\"\n", "name", "must be non-empty letters, digits");
  expect_error("name: \"\"\n", "name", "must be non-empty");
}

TEST(ScenarioErrors, MessageHasTheDocumentedForm) {
  try {
    (void)parse_scenario("plant:\n  parameters:\n    m2_kg: -1\n", "scenarios/bad.yaml");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), "scenarios/bad.yaml: plant.parameters.m2_kg: must be > 0, got -1");
  }
}

TEST(ScenarioErrors, AcceptedSpellingsParseToTheirValues) {
  const Scenario s = parse_scenario(
      "duration_s: +10\nsample_rate_hz: 1.0e3\nplant: {substeps: +20, noise: {seed: 18446744073709551615}}\n"
      "controller: {torque_limit_Nm: [.inf, 40], mu: 5E-2}\nobservers: {run: [ekf, cascade], feedback: ekf}\n"
      "distributed: {mode: lockstep, domain_id: 7}\n",
      "spellings");
  EXPECT_EQ(s.duration_s, 10.0);
  EXPECT_EQ(s.sample_rate_hz, 1000.0);
  EXPECT_EQ(s.plant.substeps, 20);
  EXPECT_EQ(s.plant.noise.seed, std::numeric_limits<std::uint64_t>::max());
  EXPECT_TRUE(std::isinf(s.controller.torque_limit_Nm(0)));
  EXPECT_EQ(s.controller.torque_limit_Nm(1), 40.0);
  EXPECT_EQ(s.controller.mu, 0.05);
  EXPECT_TRUE(s.observers.run_cascade && s.observers.run_ekf);
  EXPECT_EQ(s.observers.feedback, ObserverKind::ekf);
  EXPECT_EQ(s.distributed.mode, RunMode::lockstep);
  EXPECT_EQ(s.distributed.domain_id, 7);
  EXPECT_TRUE(s.source_path.empty());  // parsed from text, not loaded from a file
  const Scenario unlimited = parse_scenario("controller: {torque_limit_Nm: none}\n", "none");
  EXPECT_TRUE(std::isinf(unlimited.controller.torque_limit_Nm(0)) && std::isinf(unlimited.controller.torque_limit_Nm(1)));
}

TEST(ScenarioValidation, ChecksScenariosBuiltInCode) {
  const auto message_of = [](const Scenario& s) -> std::string {
    try {
      validate_scenario(s);
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return "(no error)";
  };
  Scenario s;
  EXPECT_EQ(message_of(s), "(no error)");

  Scenario bad_mass = s;
  bad_mass.nominal.m1 = -3.0;
  EXPECT_EQ(message_of(bad_mass), "scenario 'nominal': model.m1_kg: must be > 0, got -3");

  Scenario nan_mu = s;
  nan_mu.controller.mu = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message_of(nan_mu), "scenario 'nominal': controller.mu: must be finite, got .nan");

  Scenario no_cascade = s;
  no_cascade.observers.run_cascade = false;
  no_cascade.observers.run_ekf = true;
  EXPECT_NE(message_of(no_cascade).find("observers.feedback: must be one of the observers"), std::string::npos);

  Scenario far_domain = s;
  far_domain.distributed.domain_id = 300;
  far_domain.source_path = "scenarios/x.yaml";  // a loaded scenario is named by its file
  EXPECT_EQ(message_of(far_domain), "scenarios/x.yaml: distributed.domain_id: must be in 0..232, got 300");

  Scenario few_substeps = s;
  few_substeps.plant.substeps = 0;
  EXPECT_NE(message_of(few_substeps).find("plant.substeps: must be an integer >= 1"), std::string::npos);

  Scenario inverted_ramp = s;
  inverted_ramp.plant.mass_profile.ramp_end_s = inverted_ramp.plant.mass_profile.ramp_start_s;
  EXPECT_NE(message_of(inverted_ramp).find("plant.mass_profile.ramp_end_s: must be > ramp_start_s"), std::string::npos);
}

}  // namespace
}  // namespace exo
