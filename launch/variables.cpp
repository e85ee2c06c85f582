#include "launch/variables.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>

namespace exo::launch {

VariableResolver::VariableResolver(std::vector<VariableDefinition> definitions,
                                   EnvironmentLookup environment)
    : environment_(std::move(environment)) {
  for (auto& definition : definitions) {
    const std::string name = definition.name;
    if (!definitions_.contains(name)) {
      order_.push_back(name);
    }
    definitions_.insert_or_assign(name, std::move(definition));
  }
}

std::optional<std::string> VariableResolver::process_environment(const std::string& name) {
  const char* value = std::getenv(name.c_str());
  if (value == nullptr) {
    return std::nullopt;
  }
  return std::string(value);
}

bool VariableResolver::is_valid_name(std::string_view name) noexcept {
  if (name.empty()) {
    return false;
  }
  const auto is_alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  const auto is_alnum = [&](char c) { return is_alpha(c) || (c >= '0' && c <= '9'); };
  return is_alpha(name.front()) && std::all_of(name.begin() + 1, name.end(), is_alnum);
}

const VariableDefinition* VariableResolver::definition(const std::string& name) const {
  const auto found = definitions_.find(name);
  return found == definitions_.end() ? nullptr : &found->second;
}

std::string VariableResolver::expand(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] != '$') {
      out.push_back(text[i++]);
      continue;
    }
    if (text.substr(i, 3) == "$${") {  // escaped: a literal "${"
      out += "${";
      i += 3;
      continue;
    }
    if (text.substr(i, 2) != "${") {  // a lone '$' (shell code): kept
      out.push_back(text[i++]);
      continue;
    }
    const std::size_t close = text.find('}', i + 2);
    if (close == std::string_view::npos) {
      throw SubstitutionError(fmt::format("unterminated '${{' in '{}'", text));
    }
    out += expand_reference(text.substr(i + 2, close - i - 2));
    i = close + 1;
  }
  return out;
}

std::string VariableResolver::expand_reference(std::string_view inner) {
  constexpr std::string_view env_prefix = "env:";
  if (inner.starts_with(env_prefix)) {
    std::string_view name = inner.substr(env_prefix.size());
    std::optional<std::string_view> fallback;
    if (const auto dash = name.find(":-"); dash != std::string_view::npos) {
      fallback = name.substr(dash + 2);
      name = name.substr(0, dash);
    }
    if (!is_valid_name(name)) {
      throw SubstitutionError(fmt::format("invalid environment variable name in '${{{}}}'", inner));
    }
    const auto value = environment_(std::string(name));
    if (fallback && (!value || value->empty())) {
      return std::string(*fallback);
    }
    if (!value) {
      throw SubstitutionError(fmt::format(
          "environment variable '{}' is not set (use ${{env:{}:-default}} for a fallback)", name, name));
    }
    return *value;
  }
  if (!is_valid_name(inner)) {
    throw SubstitutionError(fmt::format("invalid variable reference '${{{}}}'", inner));
  }
  return value(std::string(inner));
}

const std::string& VariableResolver::value(const std::string& name) {
  if (const auto done = resolved_.find(name); done != resolved_.end()) {
    return done->second;
  }
  const auto found = definitions_.find(name);
  if (found == definitions_.end()) {
    throw SubstitutionError(fmt::format("unknown variable '{}' (defined: {})", name, fmt::join(order_, ", ")));
  }
  if (std::find(resolving_.begin(), resolving_.end(), name) != resolving_.end()) {
    resolving_.push_back(name);
    const std::string chain = fmt::format("{}", fmt::join(resolving_, " -> "));
    resolving_.clear();
    throw SubstitutionError(fmt::format("cyclic variable reference {}", chain));
  }
  resolving_.push_back(name);
  std::string expanded;
  try {
    expanded = expand(found->second.raw_value);
  } catch (const SubstitutionError& error) {
    resolving_.clear();
    // Name the definition that failed, not only the place that used it.
    const std::string_view reason = error.what();
    if (reason.find(" (in ") != std::string_view::npos) {
      throw;
    }
    throw SubstitutionError(fmt::format("{} (in {})", reason, found->second.key_path));
  }
  resolving_.pop_back();
  return resolved_.emplace(name, std::move(expanded)).first->second;
}

}  // namespace exo::launch
