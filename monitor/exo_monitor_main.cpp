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
#include <atomic>
#include <iostream>
#include <optional>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "batch_mailbox.h"
#include "dds_node/node.h"
#include "dds_node/reactive_node.h"
#include "dds_transport/exo_types.h"
#include "dds_transport/participant.h"
#include "monitor_core.h"
#include "monitor_estop.h"
#include "cdr_codec.h"
#include "dds_transport/wire_capture.h"
#include "monitor_options.h"
#include "monitor_run.h"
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
    const bool lockstep = scenario.distributed.mode == exo::RunMode::lockstep;
    exo::MonitorSettings settings;
    settings.mode = lockstep ? "lockstep" : "realtime";
    settings.reconnect_timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(options.reconnect_timeout_s));
    settings.drain = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(monitor.drain_s >= 0.0 ? monitor.drain_s : lockstep ? 10.0 : 2.0));
    const exo::NodeProfiles profiles = exo::profiles_for(scenario.distributed.mode);
    // Up before the peers: a dashboard opened now shows the run from its first sample.
    std::unique_ptr<exo::live::LiveServer> live_server;
    try {
      live_server = exo::start_live_server(monitor.live, std::cout, std::cerr);
    } catch (const std::runtime_error& e) {  // the port is taken, the address is not this host's
      std::cerr << "exo-monitor: error: --live: " << e.what() << "\n";
      return exo::exit_codes::io_error;
    }
    const exo::rt::RealtimeReport rt_report = exo::rt::apply_realtime_options(exo::realtime_options(options), std::cerr);
    // Another device's monitor may start the same scenario in the same second: its default folder
    // is named after its device too.
    const std::filesystem::path folder = exo::make_run_folder(
        monitor.output, scenario.name,
        scenario.distributed.device == exo::dds::default_device ? settings.mode
                                                                : scenario.distributed.device + "-" + settings.mode);
    settings.write_series_csv = monitor.writes_csv();
    exo::NodeCounters counters;
    exo::MonitorCore core(scenario, settings, folder, counters);

    // Before the participant: the status tap uses them until the presence is gone.
    exo::Mailbox<exo::ReceivedStatus> status_box;
    std::atomic<bool> running{false};  // statuses are recorded from RUNNING on, as the batches are
    exo::dds::DdsParticipant participant(exo::participant_options("monitor", options));
    exo::NodePresence presence(participant, "monitor", counters);
    presence.set_realtime_settings(exo::rt::describe(rt_report));
    // A reliable reader that joins a running lockstep log and leaves again was seen to stall that
    // run for good (Fast DDS 2.9, data-sharing): a second monitor of this device is refused from
    // the statuses before it subscribes to the log (the check after the match below stays).
    if (const auto refused = exo::another_of_this_role(presence, "monitor", "exo-monitor", std::chrono::milliseconds(500))) {
      std::cerr << "exo-monitor: error: " << *refused << "\n";
      return exo::exit_codes::peers_missing;
    }
    const bool recording = monitor.records_mcap();
    exo::Mailbox<exo::SourcedBatch> batch_box;
    std::atomic<bool> logging_stopped{false};  // monitor_run.h MonitorRun::logging_stopped
    if (recording) {
      presence.set_status_tap([&](const exo_msgs::ProcessStatus& status, const exo::SampleSource& source) {
        if (!running.load(std::memory_order_relaxed)) return;
        const auto wire = exo::dds::captured_wire_bytes();
        // A status is a plain type: over data-sharing Fast DDS copies it without a decode, so
        // nothing was captured. Its CDR is then its own encoding, the same bytes (plain: the
        // memory layout is the CDR layout).
        status_box.push({wire.empty() ? exo::cdr_encode(status) : std::vector<std::byte>(wire.begin(), wire.end()),
                         source, exo::dds::dispatched_source_timestamp_ns()});
      });
    }
    exo::dds::Reader<exo_msgs::SampleLogBatch, exo::dds::WireCapturing<exo_msgs::SampleLogBatchPubSubType>> logs(
        participant, profiles.log_reader, [&](const exo_msgs::SampleLogBatch& b, const exo::SampleSource& source) {
          if (logging_stopped.load(std::memory_order_relaxed)) return;
          exo::SourcedBatch sourced{b, source, {}, exo::dds::dispatched_source_timestamp_ns()};
          if (recording) {
            const auto wire = exo::dds::captured_wire_bytes();
            sourced.wire.assign(wire.begin(), wire.end());
          }
          batch_box.push(sourced);
        });
    std::optional<exo::MonitorEStop> estop;
    if (monitor.estop.any()) estop.emplace(participant, monitor.estop, scenario.reference, std::cout);

    const auto timeout = std::chrono::duration<double>(options.peer_timeout_s);
    if (!logs.wait_for_matched(1, std::chrono::duration_cast<std::chrono::nanoseconds>(timeout))) {
      if (exo::rt::stop_requested()) return exo::exit_codes::interrupted;
      std::cerr << "exo-monitor: error: exo-plant did not match within " << options.peer_timeout_s << " s on "
                << participant.where() << participant.unmatched_hint() << "\n";
      presence.set_state(exo_msgs::PROCESS_FAILED);
      return exo::exit_codes::peers_missing;
    }
    // Exactly one plant, pinned: its log writer's batches and its participant's statuses only.
    exo::SampleSource plant;
    if (const auto refused = exo::detail::exactly_one(
            logs.matched_writers(), "writers",
            exo::dds::TopicTraits<exo_msgs::SampleLogBatch>::topic_name, plant, participant.device())) {
      std::cerr << "exo-monitor: error: " << *refused << "\n";
      presence.set_state(exo_msgs::PROCESS_FAILED);
      return exo::exit_codes::peers_missing;
    }
    core.accept_from(plant);
    core.set_own_participant(presence.own_participant());
    presence.trust("plant", plant);
    // A second monitor would hold a lockstep run (the plant's log is lossless to every reader):
    // refused like a second control process, before it reports RUNNING. A plant logs only once
    // its monitor is RUNNING, so a batch that came before that is another run's.
    auto refused = exo::second_system_on_domain(presence, "monitor", "exo-monitor", "plant");
    std::vector<exo::SourcedBatch> early;
    batch_box.drain(early);
    if (!refused && !early.empty()) {
      refused = fmt::format("the matched plant's sample log already runs (seq {} came before this monitor was "
                            "ready): it is another run's. Refusing to start",
                            early.front().batch.samples().empty() ? 0 : early.front().batch.samples().front().truth().seq());
    }
    if (refused) {
      std::cerr << "exo-monitor: error: " << *refused << "\n";
      return exo::exit_codes::peers_missing;
    }
    std::optional<exo::RunRecorder> recorder;
    if (recording) {
      recorder.emplace(exo::RecordingOptions{folder / "run.mcap", monitor.mcap_compression()},
                       exo::RecordedRun{exo::scenario_to_yaml(scenario), scenario.source_path, settings.mode, participant.domain_id(),
                                        participant.device(), plant, presence.reported_settings()});
    }
    std::optional<exo::LiveView> live_view;
    if (live_server || recorder) {
      live_view.emplace(live_server.get(), recorder ? &*recorder : nullptr, scenario.sample_period_s(),
                        scenario.sample_count());
      core.set_record_listener(&*live_view);
    }
    running.store(true);
    presence.set_state(exo_msgs::PROCESS_RUNNING);
    std::cout << fmt::format("exo-monitor: logging '{}' ({}) on {} -> {}; plant log writer {}\n",
                             scenario.name, settings.mode, participant.where(), folder.string(),
                             exo::to_string(plant))
              << std::flush;

    return exo::run_monitor({core, presence, batch_box, logging_stopped, estop ? &*estop : nullptr, plant, folder,
                             participant.domain_id(), presence.reported_settings(),
                             recorder ? &*recorder : nullptr, &status_box, live_view ? &*live_view : nullptr},
                            std::cout, std::cerr);
  } catch (const exo::dds::DdsSetupError& e) {
    std::cerr << "exo-monitor: error: " << e.what() << "\n";
    return exo::exit_codes::io_error;
  } catch (const std::exception& e) {
    std::cerr << "exo-monitor: error: " << e.what() << "\n";
    return exo::exit_codes::bad_input;
  }
}
