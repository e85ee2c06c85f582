#include "launch/launch_file.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>

#include "launch/variables.h"
#include "live_server/bind_endpoint.h"

namespace exo::launch {
namespace {

constexpr std::string_view kLaunchDir = "launch_dir";
constexpr std::string_view kBuildDir = "build_dir";
constexpr std::string_view kLocalHost = "local";

/// Walks the YAML tree; every failure names the origin, the key path and the line.
class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const YAML::Node& node, std::string_view key_path, std::string_view reason) const {
    const YAML::Mark mark = node.IsDefined() ? node.Mark() : YAML::Mark::null_mark();
    fail_at(mark.line >= 0 ? mark.line + 1 : 0, key_path, reason);
  }

  [[noreturn]] void fail_at(int line, std::string_view key_path, std::string_view reason) const {
    std::string message = origin_;
    if (!key_path.empty()) {
      message += fmt::format(": {}", key_path);
    }
    message += fmt::format(": {}", reason);
    if (line > 0) {
      message += fmt::format(" (line {})", line);
    }
    throw LaunchFileError(message);
  }

  void expect_keys(const YAML::Node& map, std::string_view key_path,
                   std::initializer_list<std::string_view> allowed) const {
    for (const auto& entry : map) {
      const std::string key = entry.first.as<std::string>();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        fail(entry.first, join(key_path, key),
             fmt::format("unknown key (expected one of: {})", fmt::join(allowed, ", ")));
      }
    }
  }

  void expect_map(const YAML::Node& node, std::string_view key_path) const {
    if (!node.IsMap()) {
      fail(node, key_path, fmt::format("expected a mapping, got {}", kind(node)));
    }
  }

  void expect_sequence(const YAML::Node& node, std::string_view key_path) const {
    if (!node.IsSequence()) {
      fail(node, key_path, fmt::format("expected a list, got {}", kind(node)));
    }
  }

  [[nodiscard]] std::string scalar(const YAML::Node& node, std::string_view key_path) const {
    if (!node.IsScalar()) {
      fail(node, key_path, fmt::format("expected a string, got {}", kind(node)));
    }
    return node.Scalar();
  }

  [[nodiscard]] double number(const YAML::Node& node, std::string_view key_path) const {
    const std::string text = scalar(node, key_path);
    errno = 0;
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(value)) {
      fail(node, key_path, fmt::format("expected a finite number, got '{}'", text));
    }
    return value;
  }

  [[nodiscard]] bool boolean(const YAML::Node& node, std::string_view key_path) const {
    const std::string text = scalar(node, key_path);
    if (text == "true" || text == "True") {
      return true;
    }
    if (text == "false" || text == "False") {
      return false;
    }
    fail(node, key_path, fmt::format("expected true or false, got '{}'", text));
  }

  [[nodiscard]] static std::string join(std::string_view parent, std::string_view key) {
    return parent.empty() ? std::string(key) : fmt::format("{}.{}", parent, key);
  }

  [[nodiscard]] static int line_of(const YAML::Node& node) {
    const YAML::Mark mark = node.Mark();
    return mark.line >= 0 ? mark.line + 1 : 0;
  }

  [[nodiscard]] const std::string& origin() const noexcept { return origin_; }

 private:
  static std::string kind(const YAML::Node& node) {
    switch (node.Type()) {
      case YAML::NodeType::Null:
        return "nothing (null)";
      case YAML::NodeType::Scalar:
        return fmt::format("the value '{}'", node.Scalar());
      case YAML::NodeType::Sequence:
        return "a list";
      case YAML::NodeType::Map:
        return "a mapping";
      case YAML::NodeType::Undefined:
        break;
    }
    return "nothing";
  }

  std::string origin_;
};

bool is_valid_process_name(std::string_view name) {
  const auto allowed = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.';
  };
  return !name.empty() && std::all_of(name.begin(), name.end(), allowed);
}

/// Expands ${...} in one value, turning a SubstitutionError into an error naming file and key.
class Expander {
 public:
  Expander(const Reader& reader, VariableResolver& resolver) : reader_(reader), resolver_(resolver) {}

  std::string operator()(const YAML::Node& node, std::string_view key_path) const {
    const std::string raw = reader_.scalar(node, key_path);
    try {
      return resolver_.expand(raw);
    } catch (const SubstitutionError& error) {
      reader_.fail(node, key_path, error.what());
    }
  }

 private:
  const Reader& reader_;
  VariableResolver& resolver_;
};

std::vector<std::pair<std::string, std::string>> parse_environment(const Reader& reader, const Expander& expand,
                                                                   const YAML::Node& env,
                                                                   const std::string& env_path);

/// A `transport:` value: what the exo programs' --transport takes (components/dds_transport,
/// transport_choice.h; the launcher links no Fast DDS, so the spellings are repeated here).
std::string parse_transport(const Reader& reader, const Expander& expand, const YAML::Node& node,
                            const std::string& key_path) {
  std::string text = expand(node, key_path);
  if (text != "auto" && text != "shm" && text != "udp") {
    reader.fail(node, key_path, fmt::format("expected auto, shm or udp, got '{}'", text));
  }
  return text;
}

ProcessSpec parse_process(const Reader& reader, const Expander& expand, const YAML::Node& node,
                          const std::string& key_path) {
  reader.expect_map(node, key_path);
  reader.expect_keys(node, key_path,
                     {"name", "command", "args", "env", "host", "working_dir", "start_delay_s", "required", "role",
                      "transport"});
  ProcessSpec spec;
  spec.key_path = key_path;
  spec.line = Reader::line_of(node);

  const auto required_key = [&](const char* key) {
    const YAML::Node value = node[key];
    if (!value) {
      reader.fail(node, Reader::join(key_path, key), "missing (required)");
    }
    return value;
  };

  spec.name = reader.scalar(required_key("name"), Reader::join(key_path, "name"));
  if (!is_valid_process_name(spec.name)) {
    reader.fail(node["name"], Reader::join(key_path, "name"),
                fmt::format("'{}' is not a valid name (letters, digits, '_', '-', '.')", spec.name));
  }
  spec.command = expand(required_key("command"), Reader::join(key_path, "command"));
  spec.command_line_number = Reader::line_of(node["command"]);
  if (spec.command.empty()) {
    reader.fail(node["command"], Reader::join(key_path, "command"), "is empty");
  }
  if (const YAML::Node args = node["args"]) {
    const std::string args_path = Reader::join(key_path, "args");
    reader.expect_sequence(args, args_path);
    for (std::size_t i = 0; i < args.size(); ++i) {
      spec.args.push_back(expand(args[i], fmt::format("{}[{}]", args_path, i)));
    }
  }
  if (const YAML::Node env = node["env"]) {
    spec.env = parse_environment(reader, expand, env, Reader::join(key_path, "env"));
  }
  if (const YAML::Node host = node["host"]) {
    spec.host = expand(host, Reader::join(key_path, "host"));
    spec.host_line_number = Reader::line_of(host);
  }
  if (const YAML::Node dir = node["working_dir"]) {
    spec.working_dir = expand(dir, Reader::join(key_path, "working_dir"));
    spec.working_dir_line_number = Reader::line_of(dir);
  }
  if (const YAML::Node delay = node["start_delay_s"]) {
    const std::string delay_path = Reader::join(key_path, "start_delay_s");
    spec.start_delay_s = reader.number(delay, delay_path);
    if (spec.start_delay_s < 0.0) {
      reader.fail(delay, delay_path, fmt::format("must be >= 0, got {}", spec.start_delay_s));
    }
  }
  if (const YAML::Node required = node["required"]) {
    spec.required = reader.boolean(required, Reader::join(key_path, "required"));
  }
  if (const YAML::Node transport = node["transport"]) {
    spec.transport = parse_transport(reader, expand, transport, Reader::join(key_path, "transport"));
  }
  if (const YAML::Node role = node["role"]) {
    const std::string role_path = Reader::join(key_path, "role");
    const std::string text = reader.scalar(role, role_path);
    if (text == "worker") {
      spec.role = ProcessRole::worker;
    } else if (text == "terminal") {
      spec.role = ProcessRole::terminal;
    } else {
      reader.fail(role, role_path, fmt::format("expected worker or terminal, got '{}'", text));
    }
  }
  return spec;
}

/// The keys of a `hosts` entry, declared once: the reader, the unknown-key check and the
/// required-key check all walk this table (docs/launch.md, "Remote hosts", lists the same).
enum class HostFieldKind {
  text,          ///< a non-empty string
  login,         ///< a user or an address: non-empty, no blanks, not starting with '-' (an ssh option)
  absolute_path, ///< a path starting with '/'
  optional_absolute_path,  ///< a path starting with '/', or "" for none (a variable's default)
  port,          ///< an integer 1..65535
  key_checking,  ///< yes | accept-new
  environment,   ///< a map NAME -> scalar
};

struct HostField {
  std::string_view key;
  bool required;
  HostFieldKind kind;
  std::string HostSpec::* text;  ///< where a string-valued field goes (nullptr for port, environment)
};

constexpr std::array kHostFields{
    HostField{"name", true, HostFieldKind::text, &HostSpec::name},
    HostField{"address", true, HostFieldKind::login, &HostSpec::address},
    HostField{"user", true, HostFieldKind::login, &HostSpec::user},
    HostField{"port", false, HostFieldKind::port, nullptr},
    HostField{"identity_file", true, HostFieldKind::absolute_path, &HostSpec::identity_file},
    HostField{"known_hosts_file", false, HostFieldKind::absolute_path, &HostSpec::known_hosts_file},
    HostField{"host_key_checking", false, HostFieldKind::key_checking, &HostSpec::host_key_checking},
    HostField{"working_dir", true, HostFieldKind::absolute_path, &HostSpec::working_dir},
    HostField{"bin_dir", true, HostFieldKind::absolute_path, &HostSpec::bin_dir},
    HostField{"env", false, HostFieldKind::environment, nullptr},
    HostField{"security", false, HostFieldKind::optional_absolute_path, &HostSpec::security},
};

std::vector<std::pair<std::string, std::string>> parse_environment(const Reader& reader, const Expander& expand,
                                                                   const YAML::Node& env,
                                                                   const std::string& env_path) {
  reader.expect_map(env, env_path);
  std::vector<std::pair<std::string, std::string>> entries;
  for (const auto& entry : env) {
    const std::string key = entry.first.as<std::string>();
    if (!VariableResolver::is_valid_name(key)) {
      reader.fail(entry.first, Reader::join(env_path, key), "is not a valid environment variable name");
    }
    entries.emplace_back(key, expand(entry.second, Reader::join(env_path, key)));
  }
  return entries;
}

void read_host_field(const Reader& reader, const Expander& expand, const HostField& field, const YAML::Node& value,
                     const std::string& key_path, HostSpec& host) {
  if (field.kind == HostFieldKind::environment) {
    host.env = parse_environment(reader, expand, value, key_path);
    return;
  }
  const std::string text = expand(value, key_path);
  switch (field.kind) {
    case HostFieldKind::text:
      if (text.empty()) {
        reader.fail(value, key_path, "is empty");
      }
      break;
    case HostFieldKind::login:
      if (text.empty() || text.front() == '-' ||
          text.find_first_of(" \t\n'\"\\;&|$`") != std::string::npos) {
        reader.fail(value, key_path,
                    fmt::format("'{}' is not a valid name (non-empty, no blanks or shell characters, "
                                "not starting with '-')",
                                text));
      }
      break;
    case HostFieldKind::absolute_path:
      if (text.empty() || text.front() != '/') {
        reader.fail(value, key_path, fmt::format("'{}' is not an absolute path", text));
      }
      break;
    case HostFieldKind::optional_absolute_path:
      if (!text.empty() && text.front() != '/') {
        reader.fail(value, key_path, fmt::format("'{}' is not an absolute path", text));
      }
      break;
    case HostFieldKind::port: {
      char* end = nullptr;
      errno = 0;
      const long port = std::strtol(text.c_str(), &end, 10);
      if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || port < 1 || port > 65535) {
        reader.fail(value, key_path, fmt::format("expected a port 1..65535, got '{}'", text));
      }
      host.port = static_cast<int>(port);
      return;
    }
    case HostFieldKind::key_checking:
      if (text != "yes" && text != "accept-new") {
        reader.fail(value, key_path, fmt::format("expected yes or accept-new, got '{}'", text));
      }
      break;
    case HostFieldKind::environment:
      break;
  }
  host.*field.text = text;
}

HostSpec parse_host(const Reader& reader, const Expander& expand, const YAML::Node& node, const std::string& key_path) {
  reader.expect_map(node, key_path);
  std::vector<std::string_view> keys;
  for (const HostField& field : kHostFields) {
    keys.push_back(field.key);
  }
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      reader.fail(entry.first, Reader::join(key_path, key),
                  fmt::format("unknown key (expected one of: {})", fmt::join(keys, ", ")));
    }
  }
  HostSpec host;
  host.key_path = key_path;
  host.line = Reader::line_of(node);
  for (const HostField& field : kHostFields) {
    const std::string field_path = Reader::join(key_path, field.key);
    const YAML::Node value = node[std::string(field.key)];
    if (!value) {
      if (field.required) {
        reader.fail(node, field_path, "missing (required)");
      }
      continue;
    }
    read_host_field(reader, expand, field, value, field_path, host);
  }
  if (host.name == kLocalHost) {
    reader.fail(node["name"], Reader::join(key_path, "name"), "'local' is this host: it needs no entry");
  }
  if (!is_valid_process_name(host.name)) {
    reader.fail(node["name"], Reader::join(key_path, "name"),
                fmt::format("'{}' is not a valid name (letters, digits, '_', '-', '.')", host.name));
  }
  return host;
}

ShutdownPolicy parse_shutdown(const Reader& reader, const YAML::Node& node) {
  constexpr std::string_view path = "shutdown";
  reader.expect_map(node, path);
  reader.expect_keys(node, path, {"grace_period_s", "terminate_timeout_s", "clean_shm"});
  ShutdownPolicy policy;
  const auto positive = [&](const char* key, double& out) {
    if (const YAML::Node value = node[key]) {
      const std::string key_path = Reader::join(path, key);
      out = reader.number(value, key_path);
      if (out <= 0.0) {
        reader.fail(value, key_path, fmt::format("must be > 0, got {}", out));
      }
      return true;
    }
    return false;
  };
  positive("grace_period_s", policy.grace_period_s);
  if (!positive("terminate_timeout_s", policy.terminate_timeout_s)) {
    policy.terminate_timeout_s = policy.grace_period_s;
  }
  if (const YAML::Node clean = node["clean_shm"]) {
    policy.clean_shm = reader.boolean(clean, Reader::join(path, "clean_shm"));
  }
  return policy;
}

constexpr std::string_view kDiscoveryServerName = "discovery_server";

/// The exo programs that make a DDS participant, so take --transport and --discovery-server.
bool makes_participant(const ProcessSpec& spec) {
  static constexpr std::array<std::string_view, 6> programs{"exo-plant",   "exo-observer", "exo-controller",
                                                            "exo-monitor", "exo-estop",    "exo-doctor"};
  const std::string file = std::filesystem::path(spec.command).filename().string();
  return std::find(programs.begin(), programs.end(), file) != programs.end();
}

/// `discovery_server: {host, port, address, command}` as the service process that runs it.
ProcessSpec parse_discovery_server(const Reader& reader, const Expander& expand, const YAML::Node& node,
                                   const LaunchPlan& plan) {
  constexpr std::string_view path = "discovery_server";
  reader.expect_map(node, path);
  reader.expect_keys(node, path, {"host", "port", "address", "command"});
  ProcessSpec spec;
  spec.name = std::string(kDiscoveryServerName);
  spec.key_path = std::string(path);
  spec.line = Reader::line_of(node);
  spec.role = ProcessRole::service;
  spec.required = true;
  if (const YAML::Node host = node["host"]) {
    spec.host = expand(host, Reader::join(path, "host"));
    spec.host_line_number = Reader::line_of(host);
  }
  const HostSpec* remote = plan.find_host(spec.host);
  if (spec.host != kLocalHost && remote == nullptr) {
    reader.fail(node["host"], Reader::join(path, "host"),
                fmt::format("unknown host '{}' (local or a name under `hosts`)", spec.host));
  }
  long port = 11811;
  if (const YAML::Node value = node["port"]) {
    const std::string text = expand(value, Reader::join(path, "port"));
    char* end = nullptr;
    errno = 0;
    port = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || port < 1 || port > 65535) {
      reader.fail(value, Reader::join(path, "port"), fmt::format("expected a port 1..65535, got '{}'", text));
    }
  }
  std::string address;
  if (const YAML::Node value = node["address"]) {
    address = expand(value, Reader::join(path, "address"));
    if (address.empty() || address.find_first_of(" \t:'\"\\;&|$`") != std::string::npos || address.front() == '-') {
      reader.fail(value, Reader::join(path, "address"), fmt::format("'{}' is not an IPv4 address or host name", address));
    }
  } else if (remote != nullptr) {
    address = remote->address;
  } else {
    const auto elsewhere = [](const ProcessSpec& p) { return p.host != kLocalHost; };
    if (std::any_of(plan.processes.begin(), plan.processes.end(), elsewhere) || (plan.estop && elsewhere(*plan.estop))) {
      reader.fail(node, Reader::join(path, "address"),
                  "missing: processes run on other hosts, so give the address they reach this host at");
    }
    address = "127.0.0.1";
  }
  // Debian's fastdds-tools puts it in /usr/bin; a remote command without '/' would be looked up
  // in the host's bin_dir (exo's programs), so the remote default is the full path.
  spec.command = remote != nullptr ? "/usr/bin/fastdds" : "fastdds";
  if (const YAML::Node command = node["command"]) {
    spec.command = expand(command, Reader::join(path, "command"));
    spec.command_line_number = Reader::line_of(command);
  }
  spec.args = {"discovery", "-i", "0", "-l", address, "-p", std::to_string(port)};
  return spec;
}

/// Appends --transport (its own `transport:`, else the file's for an exo program) and
/// --discovery-server (exo programs) to `spec.args`; refuses args that give them already.
void add_dds_options(const Reader& reader, const LaunchPlan& plan, ProcessSpec& spec) {
  const auto append = [&](std::string_view option, const std::string& value, std::string_view setting) {
    if (std::find(spec.args.begin(), spec.args.end(), option) != spec.args.end()) {
      reader.fail_at(spec.line, Reader::join(spec.key_path, "args"),
                     fmt::format("gives {} while the launch file's `{}` applies: use one", option, setting));
    }
    spec.args.emplace_back(option);
    spec.args.push_back(value);
  };
  const bool exo_program = makes_participant(spec);
  const std::string transport = !spec.transport.empty() ? spec.transport : exo_program ? plan.transport : "";
  if (!transport.empty()) {
    if (transport == "shm" && plan.discovery_server) {
      reader.fail_at(spec.line, spec.transport.empty() ? "transport" : Reader::join(spec.key_path, "transport"),
                     "shm cannot reach the discovery server (it listens on UDP): use auto or udp");
    }
    append("--transport", transport, spec.transport.empty() ? "transport" : Reader::join(spec.key_path, "transport"));
  }
  if (plan.discovery_server && exo_program) {
    append("--discovery-server", *plan.discovery_server, "discovery_server");
  }
  if (!plan.live.empty() && std::filesystem::path(spec.command).filename() == "exo-monitor") {
    append("--live", plan.live, "live");
  }
  // The keystore as the process's host sees it: the host's own `security:`, else the file's.
  const HostSpec* host = plan.find_host(spec.host);
  if (exo_program && host != nullptr && !host->security.empty()) {
    append("--security", host->security, Reader::join(host->key_path, "security"));
  } else if (exo_program && !plan.security.empty()) {
    append("--security", plan.security, "security");
  }
}

}  // namespace

bool LaunchPlan::has_terminal_process() const noexcept {
  return std::any_of(processes.begin(), processes.end(),
                     [](const ProcessSpec& p) { return p.role == ProcessRole::terminal; });
}

const HostSpec* LaunchPlan::find_host(std::string_view host_name) const noexcept {
  const auto found = std::find_if(hosts.begin(), hosts.end(), [&](const HostSpec& h) { return h.name == host_name; });
  return found == hosts.end() ? nullptr : &*found;
}

const char* to_string(ProcessRole role) noexcept {
  switch (role) {
    case ProcessRole::worker:
      return "worker";
    case ProcessRole::terminal:
      return "terminal";
    case ProcessRole::service:
      return "service";
  }
  return "?";
}

LaunchPlan load_launch_file(const std::string& path, const LoadOptions& options) {
  std::ifstream file(path);
  if (!file) {
    throw LaunchFileError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  }
  if (std::filesystem::is_directory(path)) {
    throw LaunchFileError(fmt::format("{}: is a directory, expected a launch file", path));
  }
  std::ostringstream text;
  text << file.rdbuf();
  std::error_code ignored;
  const std::filesystem::path absolute = std::filesystem::absolute(path, ignored);
  std::string launch_dir = absolute.parent_path().lexically_normal().string();
  if (launch_dir.size() > 1 && launch_dir.back() == '/') {
    launch_dir.pop_back();
  }
  return parse_launch_file(text.str(), path, launch_dir, options);
}

LaunchPlan parse_launch_file(const std::string& yaml_text, const std::string& origin,
                             const std::string& launch_dir, const LoadOptions& options) {
  const Reader reader(origin);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& error) {
    reader.fail_at(error.mark.line >= 0 ? error.mark.line + 1 : 0, "", fmt::format("invalid YAML: {}", error.msg));
  }
  if (!root || root.IsNull()) {
    reader.fail_at(0, "", "is empty, expected a launch file (see docs/launch.md)");
  }
  reader.expect_map(root, "");
  reader.expect_keys(root, "",
                     {"name", "variables", "hosts", "processes", "shutdown", "estop", "transport", "discovery_server", "security",
                      "live"});

  LaunchPlan plan;
  plan.source_path = origin;
  if (const YAML::Node name = root["name"]) {
    plan.name = reader.scalar(name, "name");
  } else {
    reader.fail(root, "name", "missing (required)");
  }

  // Variables: built-ins, then the file's, then --set (which may only replace a known name).
  std::vector<VariableDefinition> definitions{
      {std::string(kLaunchDir), launch_dir, "built-in"},
      {std::string(kBuildDir), options.build_dir, "built-in"},
  };
  std::vector<std::string> origins{"built-in", "built-in"};
  if (const YAML::Node variables = root["variables"]) {
    reader.expect_map(variables, "variables");
    for (const auto& entry : variables) {
      const std::string name = entry.first.as<std::string>();
      const std::string key_path = Reader::join("variables", name);
      if (!VariableResolver::is_valid_name(name)) {
        reader.fail(entry.first, key_path, "is not a valid variable name (letters, digits, '_')");
      }
      if (name == kLaunchDir || name == kBuildDir) {
        reader.fail(entry.first, key_path, "is a built-in variable (override it with --set instead)");
      }
      definitions.push_back({name, reader.scalar(entry.second, key_path), key_path});
    }
  }
  std::set<std::string> known;
  for (const auto& definition : definitions) {
    known.insert(definition.name);
  }
  std::set<std::string> overridden;
  for (const auto& [key, value] : options.overrides) {
    if (!known.contains(key)) {
      std::vector<std::string> names;
      for (const auto& definition : definitions) {
        names.push_back(definition.name);
      }
      reader.fail_at(0, fmt::format("--set {}", key),
                     fmt::format("unknown variable (known: {})", fmt::join(names, ", ")));
    }
    definitions.push_back({key, value, fmt::format("--set {}", key)});
    overridden.insert(key);
  }
  VariableResolver resolver(definitions);
  for (const std::string& name : resolver.names()) {
    std::string value;
    try {
      value = resolver.value(name);
    } catch (const SubstitutionError& error) {
      reader.fail_at(0, resolver.definition(name)->key_path, error.what());
    }
    const bool builtin = name == kLaunchDir || name == kBuildDir;
    plan.variables.push_back(
        {name, std::move(value), overridden.contains(name) ? "--set" : (builtin ? "built-in" : "variables")});
  }

  const Expander expand(reader, resolver);
  if (const YAML::Node hosts = root["hosts"]) {
    reader.expect_sequence(hosts, "hosts");
    std::set<std::string> host_names;
    for (std::size_t i = 0; i < hosts.size(); ++i) {
      HostSpec host = parse_host(reader, expand, hosts[i], fmt::format("hosts[{}]", i));
      if (!host_names.insert(host.name).second) {
        reader.fail(hosts[i]["name"], fmt::format("hosts[{}].name", i),
                    fmt::format("'{}' is used by another host", host.name));
      }
      plan.hosts.push_back(std::move(host));
    }
  }
  const auto check_host = [&](const ProcessSpec& spec) {
    if (spec.host == kLocalHost || plan.find_host(spec.host) != nullptr) {
      return;
    }
    std::vector<std::string> known_hosts{std::string(kLocalHost)};
    for (const HostSpec& host : plan.hosts) {
      known_hosts.push_back(host.name);
    }
    reader.fail_at(spec.host_line_number, Reader::join(spec.key_path, "host"),
                   fmt::format("unknown host '{}' (known: {}; a remote host is declared under `hosts`)", spec.host,
                               fmt::join(known_hosts, ", ")));
  };
  const YAML::Node processes = root["processes"];
  if (!processes) {
    reader.fail(root, "processes", "missing (required)");
  }
  reader.expect_sequence(processes, "processes");
  if (processes.size() == 0) {
    reader.fail(processes, "processes", "is empty, expected at least one process");
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < processes.size(); ++i) {
    ProcessSpec spec = parse_process(reader, expand, processes[i], fmt::format("processes[{}]", i));
    if (!names.insert(spec.name).second) {
      reader.fail(processes[i]["name"], fmt::format("processes[{}].name", i),
                  fmt::format("'{}' is used by another process", spec.name));
    }
    check_host(spec);
    plan.processes.push_back(std::move(spec));
  }

  if (const YAML::Node shutdown = root["shutdown"]) {
    plan.shutdown = parse_shutdown(reader, shutdown);
  }
  if (const YAML::Node estop = root["estop"]) {
    // Started on the operator's demand, never at a time and never the end of the run.
    for (const char* key : {"start_delay_s", "required", "role"}) {
      if (estop.IsMap() && estop[key]) {
        reader.fail(estop[key], Reader::join("estop", key), "not allowed: the e-stop command runs on demand, optional");
      }
    }
    ProcessSpec spec = parse_process(reader, expand, estop, "estop");
    if (names.contains(spec.name)) {
      reader.fail(estop["name"], "estop.name", fmt::format("'{}' is used by a process", spec.name));
    }
    spec.required = false;
    check_host(spec);
    plan.estop = std::move(spec);
  }
  if (const YAML::Node transport = root["transport"]) {
    plan.transport = parse_transport(reader, expand, transport, "transport");
  }
  if (const YAML::Node security = root["security"]) {
    plan.security = expand(security, "security");  // "" = none (a variable's default)
    if (!plan.security.empty() && plan.security.front() != '/') {
      reader.fail(security, "security", fmt::format("'{}' is not an absolute path (write ${{launch_dir}}/...)", plan.security));
    }
  }
  if (const YAML::Node live = root["live"]) {
    plan.live = expand(live, "live");  // "" = none (a variable's default)
    std::string why;
    if (!plan.live.empty() && !live::parse_bind_endpoint(plan.live, why)) reader.fail(live, "live", why);
  }
  std::optional<ProcessSpec> server;
  if (const YAML::Node node = root["discovery_server"]) {
    server = parse_discovery_server(reader, expand, node, plan);
    if (names.contains(server->name) || (plan.estop && plan.estop->name == server->name)) {
      reader.fail(node, "discovery_server",
                  fmt::format("'{}' is the discovery server's process name, and a process uses it", server->name));
    }
    plan.discovery_server = server->args[4] + ":" + server->args[6];  // -l ADDRESS -p PORT
    // `fastdds discovery` runs without an identity: secure clients would never authenticate it.
    const bool secure = !plan.security.empty() ||
                        std::any_of(plan.hosts.begin(), plan.hosts.end(), [](const HostSpec& h) { return !h.security.empty(); });
    if (secure) {
      reader.fail(node, "discovery_server",
                  "not with security: the discovery server has no identity, so secure processes cannot "
                  "authenticate it (docs/security.md); use multicast discovery");
    }
  }
  for (ProcessSpec& spec : plan.processes) {
    add_dds_options(reader, plan, spec);
  }
  if (plan.estop) {
    add_dds_options(reader, plan, *plan.estop);
  }
  if (server) {
    plan.processes.insert(plan.processes.begin(), std::move(*server));
  }
  return plan;
}

}  // namespace exo::launch
