#pragma once
/// exo-monitor's own options besides the node's (components/dds_node): the run folder, the
/// e-stop, the recording (--record, --mcap-compression), the live view (live_options.h) and
/// --replay [--serve --speed]; their cross-checks, and the replay's whole path.

#include <optional>
#include <ostream>
#include <string>

#include <CLI/CLI.hpp>

#include "live_options.h"
#include "mcap/compression.h"
#include "monitor_estop.h"

namespace exo {

struct MonitorOptions {
  std::string output;
  double drain_s = -1.0;  ///< < 0: 2 s realtime, 10 s lockstep
  MonitorEStopOptions estop;
  std::string record = "both";  ///< both, csv, mcap
  std::string compression;      ///< none, zstd, lz4 (default: zstd where the build has it)
  LiveOptions live;
  std::string replay;   ///< run.mcap to replay; "" = a live run
  bool serve = false;   ///< with replay: to the live view
  std::string speed = "1";

  [[nodiscard]] bool writes_csv() const noexcept { return record != "mcap"; }
  [[nodiscard]] bool records_mcap() const noexcept { return record != "csv"; }
  [[nodiscard]] mcap::Compression mcap_compression() const;
};

/// Adds them to `app`; makes the node options' positional scenario optional (a replay takes the
/// recording's).
void add_monitor_options(CLI::App& app, MonitorOptions& options);

/// The checks between options (a live run needs a scenario, --serve needs --replay, the build has
/// the compression): the message for the first that fails, else nullopt.
std::optional<std::string> refused_monitor_options(const MonitorOptions& options, bool has_scenario,
                                                   bool speed_given);

/// --replay: the live view's server if --serve, then replay_recording (monitor_replay.h). Exit code.
int replay_from_options(MonitorOptions options, std::ostream& out, std::ostream& err);

}  // namespace exo
