// exo-monitor: subscribes to the plant's sample log (every sample: truth, estimate, command and
// their timestamps, in batches) and to every process's status; its core (monitor_core.h) writes
// the run folder exo-sim writes plus latency figures per hop and for the loop, deadline misses and
// lost samples, and a live status line about once a second. In real time its stream is best
// effort and written by a background thread of the plant, so a slow or stopped monitor loses
// samples (and says which) but never delays the control path. It logs only the plant's
// sample-log writer it matched at start (any other writer's batches are refused and counted) and
// trusts only that participant's statuses; a plant whose statuses stay away
// plant_status_silence_limit is lost at once if it is dead on this host, else waited for up to
// --reconnect-timeout (a network outage); once lost: exit 4, the run folder written with what came.
// It records run.mcap (run_recorder.h: the log and statuses as received), serves the run live with
// --live (live_view.h) and, with --replay, recomputes a run folder from a recording instead
// (monitor_replay.h).
#include <iostream>
#include <optional>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "dds_node/node.h"
#include "dds_transport/exo_types.h"
#include "dds_transport/participant.h"
#include "monitor_core.h"
#include "monitor_estop.h"
#include "monitor_options.h"
#include "monitor_intake.h"
#include "monitor_run.h"
#include "run_outputs.h"
#include "scenario/scenario_loader.h"
#include "process_support/exit_codes.h"
#include "realtime/stop_signal.h"
#include "run_output/run_output.h"

int main(int argc, char** argv) {
  CLI::App app{"exo-monitor: logs a distributed exo run (the run folder of exo-sim plus latency figures)\n"
               "and shows a live status line about once a second."};
  exo::NodeOptions options;
  exo::add_node_options(app, options);
  exo::MonitorOptions monitor;
  exo::add_monitor_options(app, monitor);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints the message (or the help)
    return rc == 0 ? exo::exit_codes::finished : exo::exit_codes::bad_input;
  }

  if (const auto refused =
          exo::refused_monitor_options(monitor, !options.scenario_path.empty(), !app.get_option("--speed")->empty())) {
    std::cerr << "exo-monitor: error: " << *refused << "\n";
    return exo::exit_codes::bad_input;
  }
  if (!monitor.replay.empty()) return exo::replay_from_options(monitor, std::cout, std::cerr);

  try {
    const exo::Scenario scenario = exo::load_node_scenario(options);
    exo::rt::install_stop_signal_handlers();
    const exo::MonitorSettings settings =
        exo::monitor_settings(scenario, options.reconnect_timeout_s, monitor.drain_s, monitor.writes_csv());
    // Up before the peers: a dashboard opened now shows the run from its first sample.
    std::unique_ptr<exo::live::LiveServer> live_server;
    try {
      live_server = exo::start_live_server(monitor.live, std::cout, std::cerr);
    } catch (const std::runtime_error& e) {  // the port is taken, the address is not this host's
      std::cerr << "exo-monitor: error: --live: " << e.what() << "\n";
      return exo::exit_codes::io_error;
    }
    const exo::rt::RealtimeReport rt_report = exo::rt::apply_realtime_options(exo::realtime_options(options), std::cerr);
    const std::filesystem::path folder = exo::monitor_run_folder(monitor.output, scenario, settings);
    exo::NodeCounters counters;
    exo::MonitorCore core(scenario, settings, folder, counters);

    exo::dds::DdsParticipant participant(exo::participant_options("monitor", options));
    exo::NodePresence presence(participant, "monitor", counters);
    presence.set_realtime_settings(exo::rt::describe(rt_report));
    // A reliable reader that joins a running lockstep log and leaves again was seen to stall that
    // run for good (Fast DDS 2.9, data-sharing): a second monitor of this device is refused from
    // the statuses before it subscribes to the log (the checks after the match stay).
    if (const auto refused = exo::another_of_this_role(presence, "monitor", "exo-monitor", std::chrono::milliseconds(500))) {
      std::cerr << "exo-monitor: error: " << *refused << "\n";
      return exo::exit_codes::peers_missing;
    }
    exo::MonitorIntake intake(participant, presence, exo::profiles_for(scenario.distributed.mode).log_reader,
                              monitor.records_mcap());
    std::optional<exo::MonitorEStop> estop;
    if (monitor.estop.any()) estop.emplace(participant, monitor.estop, scenario.reference, std::cout);

    const exo::MonitorIntake::PlantPin pin = intake.pin_plant(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(options.peer_timeout_s)));
    if (pin.refused) {
      if (pin.timed_out && exo::rt::stop_requested()) return exo::exit_codes::interrupted;
      std::cerr << "exo-monitor: error: " << *pin.refused << "\n";
      if (pin.report_failed) presence.set_state(exo_msgs::PROCESS_FAILED);
      return exo::exit_codes::peers_missing;
    }
    core.accept_from(pin.plant);
    core.set_own_participant(presence.own_participant());
    exo::RunOutputs outputs(core, scenario, live_server.get(),
                            monitor.records_mcap()
                                ? std::optional<exo::RecordingOptions>({folder / "run.mcap", monitor.mcap_compression()})
                                : std::nullopt,
                            {exo::scenario_to_yaml(scenario), scenario.source_path, settings.mode,
                             participant.domain_id(), participant.device(), pin.plant, presence.reported_settings()});
    intake.mark_running();
    presence.set_state(exo_msgs::PROCESS_RUNNING);
    std::cout << fmt::format("exo-monitor: logging '{}' ({}) on {} -> {}; plant log writer {}\n", scenario.name,
                             settings.mode, participant.where(), folder.string(), exo::to_string(pin.plant))
              << std::flush;

    return exo::run_monitor({core, presence, intake.batches(), intake.logging_stopped(), estop ? &*estop : nullptr,
                             pin.plant, folder, participant.domain_id(), presence.reported_settings(),
                             outputs.recorder(), &intake.statuses(), outputs.live()},
                            std::cout, std::cerr);
  } catch (const exo::dds::DdsSetupError& e) {
    std::cerr << "exo-monitor: error: " << e.what() << "\n";
    return exo::exit_codes::io_error;
  } catch (const std::exception& e) {
    std::cerr << "exo-monitor: error: " << e.what() << "\n";
    return exo::exit_codes::bad_input;
  }
}
