#include "monitor_options.h"

#include <memory>
#include <stdexcept>

#include "monitor_replay.h"
#include "process_support/exit_codes.h"
#include "realtime/stop_signal.h"

namespace exo {

mcap::Compression MonitorOptions::mcap_compression() const {
  return *mcap::compression_from_name(compression == "none" ? "" : compression);
}

void add_monitor_options(CLI::App& app, MonitorOptions& o) {
  app.add_option("-o,--output", o.output, "run folder to write (default: runs/<scenario>-<mode>-<date-time>)");
  app.add_option("--drain", o.drain_s, "seconds to wait for the last samples after the plant finished")
      ->check(CLI::NonNegativeNumber);  // default: 2 s realtime, 10 s lockstep (nothing may be lost there)
  app.add_flag("--estop-keys", o.estop.keys,
               "read e-stop commands from stdin: e (estop) engages the plant's latch, r (reset) resets it");
  app.add_option("--estop-on-tracking-error-rad", o.estop.tracking_error_rad,
                 "engage the plant's e-stop at a logged sample whose |x1 - x1_ref| or |x3 - x3_ref| exceeds this")
      ->check(CLI::PositiveNumber);
  app.add_option("--estop-arm-after-s", o.estop.arm_after_s,
                 "with --estop-on-tracking-error-rad: ignore the run before this time (its initial convergence)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--record", o.record, "what the run folder keeps: both (series.csv and run.mcap), csv or mcap")
      ->check(CLI::IsMember({"both", "csv", "mcap"}))
      ->capture_default_str();
  o.compression = mcap::compression_available(mcap::Compression::zstd) ? "zstd" : "none";
  app.add_option("--mcap-compression", o.compression, "run.mcap's chunk compression: none, zstd or lz4")
      ->check(CLI::IsMember({"none", "zstd", "lz4"}))
      ->capture_default_str();
  add_live_options(app, o.live);
  // A replay takes its scenario from the recording: the positional scenario is needed only without it.
  app.get_option("scenario")->required(false);
  app.add_option("--replay", o.replay,
                 "recompute a run folder (series.csv, summary.json) offline from a recorded run.mcap; -o names the "
                 "folder (default: replay/ beside the file)");
  app.add_flag("--serve", o.serve,
               "with --replay: play the recording to the live view (--live, default 127.0.0.1:8765) and keep serving "
               "it after the end until Ctrl-C");
  app.add_option("--speed", o.speed, "with --replay --serve: the playback's pace, a factor of the run's (1: its own) or max")
      ->check([](const std::string& text) {
        if (text == "max") return std::string();
        try {
          std::size_t used = 0;
          const double v = std::stod(text, &used);
          if (used == text.size() && v > 0.0 && v <= 1000.0) return std::string();
        } catch (const std::exception&) {
        }
        return "'" + text + "' is not a factor in (0, 1000] or max";
      })
      ->capture_default_str();
}

std::optional<std::string> refused_monitor_options(const MonitorOptions& o, bool has_scenario, bool speed_given) {
  if (o.replay.empty() && !has_scenario) return "scenario is required (or --replay run.mcap)";
  if (o.replay.empty() && (o.serve || speed_given)) return "--serve and --speed go with --replay";
  if (!o.replay.empty() && !o.serve && !o.live.endpoint.empty()) {
    return "--live with --replay serves the replay only with --serve";
  }
  if (!mcap::compression_available(o.mcap_compression())) {
    return "--mcap-compression " + o.compression + ": this build has no " + o.compression +
           " (install its -dev package and rebuild)";
  }
  return std::nullopt;
}

int replay_from_options(MonitorOptions o, std::ostream& out, std::ostream& err) {
  rt::install_stop_signal_handlers();
  std::unique_ptr<live::LiveServer> server;
  if (o.serve) {
    if (o.live.endpoint.empty()) o.live.endpoint = "127.0.0.1:8765";
    try {
      server = start_live_server(o.live, out, err);
    } catch (const std::exception& e) {
      err << "exo-monitor: error: --live: " << e.what() << "\n";
      return exit_codes::io_error;
    }
  }
  return replay_recording({o.replay, o.output, server.get(), o.speed == "max" ? 0.0 : std::stod(o.speed)}, out, err);
}

}  // namespace exo
