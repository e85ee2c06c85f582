#include "live_options.h"

#include <stdexcept>

#include <fmt/format.h>

#include "live_server/bind_endpoint.h"

namespace exo {

void add_live_options(CLI::App& app, LiveOptions& options) {
  app.add_option("--live", options.endpoint,
                 "serve the run live at ADDRESS:PORT (e.g. 127.0.0.1:8765; 0.0.0.0 for every interface; port 0: "
                 "any): Foxglove WebSocket for Foxglove Studio, Lichtblick, PlotJuggler, and the dashboard over HTTP")
      ->check([](const std::string& text) {
        std::string why;
        return live::parse_bind_endpoint(text, why) ? std::string() : why;
      });
  app.add_option("--live-max-rate-hz", options.max_rate_hz, "at most this many messages per channel per client")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  app.add_option("--live-root", options.root, "the dashboard's folder (default: share/exo/dashboard of the install)");
}

std::filesystem::path dashboard_folder(const LiveOptions& options) {
  if (!options.root.empty()) return options.root;
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) return {};
  return exe.parent_path().parent_path() / "share" / "exo" / "dashboard";
}

std::unique_ptr<live::LiveServer> start_live_server(const LiveOptions& options, std::ostream& out, std::ostream& err) {
  if (options.endpoint.empty()) return nullptr;
  std::string why;
  const auto endpoint = live::parse_bind_endpoint(options.endpoint, why);
  if (!endpoint) throw std::invalid_argument("--live: " + why);
  live::LiveServerOptions server_options;
  server_options.bind_address = endpoint->address;
  server_options.port = endpoint->port;
  server_options.max_rate_hz = options.max_rate_hz;
  // Room for several hundred ms of messages if the server's thread is starved (12 per record at 1 kHz).
  server_options.intake_capacity_samples = 16384;
  // A client that stops reading shows up in the server's bounded, counted queue within about half
  // a second (the channels at 60/s are ~160 kB/s a client), not in megabytes of kernel buffer.
  server_options.socket_send_buffer_bytes = 64 * 1024;
  std::error_code error;
  const std::filesystem::path root = dashboard_folder(options);
  if (std::filesystem::is_regular_file(root / "index.html", error)) {
    server_options.static_root = root.string();
  } else {
    err << "exo-monitor: warning: no dashboard at " << root.string()
        << " (--live-root): serving the Foxglove WebSocket only\n";
  }
  auto server = std::make_unique<live::LiveServer>(server_options);
  server->start();
  const std::string host = endpoint->address.find(':') != std::string::npos ? "[" + endpoint->address + "]" : endpoint->address;
  out << fmt::format("exo-monitor: live view on http://{0}:{1}/ (Foxglove WebSocket ws://{0}:{1})\n", host,
                     server->port())
      << std::flush;
  return server;
}

}  // namespace exo
