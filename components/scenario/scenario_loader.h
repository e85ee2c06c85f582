#pragma once
/// Reads a scenario YAML file (schema: docs/scenarios.md) and validates it. Every error names the
/// file, the key path and the reason: an unknown key, a wrong type, a missing file, a value out of
/// range (negative mass, rate <= 0, gain <= 0, NaN...).

#include <stdexcept>
#include <string>

#include "scenario/scenario.h"

namespace exo {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws ScenarioError "<file>: <key.path>: <reason>".
Scenario load_scenario(const std::string& path);
/// Parses YAML text; `origin` names it in errors.
Scenario parse_scenario(const std::string& yaml_text, const std::string& origin);
/// Validates ranges of a scenario built in code; throws ScenarioError naming the field.
void validate_scenario(const Scenario& scenario);
/// The resolved scenario as YAML (every key, defaults filled in), for --print-scenario and run folders.
std::string scenario_to_yaml(const Scenario& scenario);

const char* to_string(RunMode mode) noexcept;
const char* to_string(ObserverKind kind) noexcept;

}  // namespace exo
