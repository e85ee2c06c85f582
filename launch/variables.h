#pragma once
/// ${...} substitution in launch files (docs/launch.md "Variables"):
///   ${name}              a variable of the file (or --set), or a built-in (launch_dir, build_dir)
///   ${env:NAME}          the launcher's environment; an error if unset
///   ${env:NAME:-text}    the same, with a fallback when unset or empty
///   $${                  a literal "${" (a lone '$' is kept as is, so shell code like $$ or $1 passes)
/// Variables may refer to other variables; a cycle is an error.

#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace exo::launch {

/// A substitution problem; the message is the reason only (the caller adds file and key).
class SubstitutionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct VariableDefinition {
  std::string name;
  std::string raw_value;  ///< before substitution
  std::string key_path;   ///< where it was defined ("variables.scenario", "--set scenario", "built-in")
};

class VariableResolver {
 public:
  using EnvironmentLookup = std::function<std::optional<std::string>(const std::string&)>;

  /// `definitions` in declaration order; later entries with the same name replace earlier ones.
  explicit VariableResolver(std::vector<VariableDefinition> definitions,
                            EnvironmentLookup environment = process_environment);

  /// Expands every reference in `text`. Throws SubstitutionError.
  [[nodiscard]] std::string expand(std::string_view text);
  /// The fully expanded value of a defined variable. Throws SubstitutionError.
  [[nodiscard]] const std::string& value(const std::string& name);
  /// Where `name` was defined, or nullptr.
  [[nodiscard]] const VariableDefinition* definition(const std::string& name) const;
  /// Names in declaration order.
  [[nodiscard]] const std::vector<std::string>& names() const noexcept { return order_; }

  static std::optional<std::string> process_environment(const std::string& name);
  static bool is_valid_name(std::string_view name) noexcept;

 private:
  std::string expand_reference(std::string_view inner);

  std::map<std::string, VariableDefinition, std::less<>> definitions_;
  std::vector<std::string> order_;
  std::map<std::string, std::string, std::less<>> resolved_;
  std::vector<std::string> resolving_;  ///< the chain being expanded, to report cycles
  EnvironmentLookup environment_;
};

}  // namespace exo::launch
