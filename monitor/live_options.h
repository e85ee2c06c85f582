#pragma once
/// exo-monitor's live-view options (--live, --live-max-rate-hz, --live-root) and the server they
/// start, shared by the live monitor and --replay --serve.

#include <filesystem>
#include <memory>
#include <ostream>
#include <string>

#include <CLI/CLI.hpp>

#include "live_server/live_server.h"

namespace exo {

struct LiveOptions {
  std::string endpoint;      ///< ADDRESS:PORT; "" = no live server
  double max_rate_hz = 60.0;  ///< per channel per client
  std::string root;          ///< the dashboard's folder; "" = <prefix>/share/exo/dashboard beside the program
};

void add_live_options(CLI::App& app, LiveOptions& options);

/// The folder the dashboard is served from: options.root, else share/exo/dashboard beside the
/// program's bin folder (a build tree and an installation alike).
std::filesystem::path dashboard_folder(const LiveOptions& options);

/// Starts the server of --live and prints where it listens (the port the system chose for 0).
/// Throws std::runtime_error naming the address if it cannot bind, std::invalid_argument for a
/// bad endpoint. A missing dashboard folder is a warning: Foxglove clients still connect.
std::unique_ptr<live::LiveServer> start_live_server(const LiveOptions& options, std::ostream& out, std::ostream& err);

}  // namespace exo
