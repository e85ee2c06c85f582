#include "monitor_run.h"

#include <chrono>
#include <vector>

#include <fmt/format.h>

#include "process_support/exit_codes.h"
#include "process_support/peer_statuses.h"
#include "realtime/stop_signal.h"

namespace exo {

namespace {

/// Drains and logs what the listener queued; false once series.csv refused a row.
bool log_pending(const MonitorRun& run, std::vector<SourcedBatch>& batches, bool& foreign_reported,
                 std::ostream& err) {
  run.batches.drain(batches);
  for (const auto& b : batches) {
    const MonitorStatus status = run.core.on_batch(b.batch, b.source);
    if (run.recorder != nullptr) run.recorder->record_batch(b.wire, b.source, b.publish_ns, status != MonitorStatus::foreign);
    if (status == MonitorStatus::foreign) {
      if (!foreign_reported) {
        foreign_reported = true;
        err << "exo-monitor: warning: sample-log batches from writer " << to_string(b.source)
            << ", not the matched plant's " << to_string(run.plant) << ": refused as foreign (counted)\n"
            << std::flush;
      }
      continue;  // neither logged nor seen by the e-stop trigger
    }
    if (run.hooks != nullptr) run.hooks->on_batch(b.batch);
    if (status == MonitorStatus::write_failed) return false;
  }
  return true;
}

/// Records the statuses the tap queued (in arrival order, between the batches of the same pass).
void record_statuses(const MonitorRun& run, std::vector<ReceivedStatus>& statuses) {
  if (run.recorder == nullptr || run.statuses == nullptr) return;
  run.statuses->drain(statuses);
  for (const auto& s : statuses) run.recorder->record_status(s.wire, s.source, s.publish_ns);
}

void update_clocks(const MonitorRun& run) {
  run.core.update_clocks(run.peers);
  if (run.recorder != nullptr) run.recorder->record_clocks(run.core.state().clocks);
}

/// The recorder's first failure, once.
void report_recording_error(const MonitorRun& run, bool& reported, std::ostream& err) {
  if (reported || run.recorder == nullptr || run.recorder->ok()) return;
  reported = true;
  err << "exo-monitor: error: " << run.recorder->error() << " (recording stopped after "
      << run.recorder->statistics().message_count << " messages; series.csv goes on)\n"
      << std::flush;
}

// The offsets change with each status exchange (about once a second).
constexpr std::chrono::milliseconds clock_update_period{500};
/// The one line when the plant is lost and is waited for, and the one when it is back.
void report_plant_event(const MonitorCore& core, const SampleSource& plant, std::ostream& err) {
  const MonitorState& s = core.state();
  if (s.plant_event == ReconnectEvent::lost) {
    err << "exo-monitor: warning: lost the plant (no status for "
        << std::chrono::milliseconds(plant_status_silence_limit).count() << " ms): waiting up to "
        << fmt::format("{:.1f}", static_cast<double>(s.plant_reconnect.timeout_ns()) * 1e-9) << " s for it ("
        << to_string(plant) << ") to come back\n"
        << std::flush;
  } else if (s.plant_event == ReconnectEvent::back) {
    err << "exo-monitor: the plant is back (the same participant " << to_string(plant) << ") after an outage of "
        << fmt::format("{:.1f}", static_cast<double>(s.plant_reconnect.outage_ns()) * 1e-9) << " s\n"
        << std::flush;
  }
}

}  // namespace

int run_monitor(const MonitorRun& run, std::ostream& out, std::ostream& err) {
  MonitorCore& core = run.core;
  std::vector<SourcedBatch> batches;
  std::vector<ReceivedStatus> statuses;
  bool foreign_reported = false;
  bool recording_error_reported = false;
  core.start(std::chrono::steady_clock::now());
  update_clocks(run);
  auto next_clock_update = std::chrono::steady_clock::now() + clock_update_period;
  for (;;) {
    record_statuses(run, statuses);
    if (!log_pending(run, batches, foreign_reported, err)) {
      run.logging_stopped.store(true, std::memory_order_relaxed);
      // Reported once, at the first failed write; the run's other processes go on without the monitor.
      err << "exo-monitor: error: "
          << (core.write_error().empty() ? (run.folder / "series.csv").string() + ": a row could not be formatted"
                                         : core.write_error())
          << " (logging stopped after " << core.state().rows << " samples)\n"
          << std::flush;
      break;
    }
    if (run.hooks != nullptr) run.hooks->poll(run.peers);
    const auto now = std::chrono::steady_clock::now();
    if (run.live != nullptr) run.live->poll(now, run.peers, core.state());
    report_recording_error(run, recording_error_reported, err);
    if (now >= next_clock_update) {
      update_clocks(run);
      next_clock_update = now + clock_update_period;
    }
    core.live_line(now, out);
    const RunEnd end = core.end_of_run(now, run.peers, rt::stop_requested());
    report_plant_event(core, run.plant, err);
    if (end != RunEnd::running) break;
    (void)rt::wait_for_stop(std::chrono::milliseconds(2));  // a poll period: stop is read above
  }
  const bool logging_stopped = run.logging_stopped.load();

  // The counters in the summary are the peers' final ones: wait (briefly) for their FINISHED status.
  const auto status_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!logging_stopped && !core.state().interrupted && std::chrono::steady_clock::now() < status_deadline &&
         !MonitorCore::peers_final(run.peers)) {
    if (run.live != nullptr) run.live->poll(std::chrono::steady_clock::now(), run.peers, core.state());
    if (rt::wait_for_stop(std::chrono::milliseconds(10))) break;
  }
  const bool plant_lost = core.state().end == RunEnd::plant_lost;
  // A plant gone before its first record never ran with this monitor: it refused its own start (a
  // second system's plant), so this monitor did not start either (exit 3, as the observer's and
  // the controller's same rule, components/dds_node).
  const bool never_started = plant_lost && core.state().rows == 0;
  if (never_started) {
    err << "exo-monitor: error: the matched peers left before the first sample (the plant: no status for "
        << core.state().plant_silence_ns / 1'000'000 << " ms): refused at its start? Not starting\n"
        << std::flush;
  } else if (plant_lost) {
    err << "exo-monitor: error: peer lost: no status from the matched plant for "
        << core.state().plant_silence_ns / 1'000'000 << " ms (limit "
        << std::chrono::milliseconds(plant_status_silence_limit).count() << " ms)"
        << (core.state().plant_event == ReconnectEvent::dead ? std::string("; the plant (on this host) no longer exists")
            : core.state().plant_reconnect.timeout_ns() > 0
                ? fmt::format("; it did not come back within {:.1f} s (--reconnect-timeout)",
                              static_cast<double>(core.state().plant_reconnect.waited_ns(0)) * 1e-9)
                : std::string())
        << "; "
        << core.state().sequencer.next_seq() << " of " << core.expected_samples()
        << " samples had come, the rest are counted lost\n"
        << std::flush;
  }
  // The summary and the recording's end both come from this one view of the peers.
  const PeerSnapshot peers = PeerSnapshot::of(run.peers);
  bool recording_failed = false;
  if (run.recorder != nullptr) {
    record_statuses(run, statuses);
    const MonitorState& s = core.state();
    recording_failed = !run.recorder->finish(
        peers, RecordedEnd{std::string(to_string(s.end)), s.interrupted, s.tail_counted_to, s.plant_silence_ns});
    report_recording_error(run, recording_error_reported, err);
  }
  const RunResults results = core.finish(peers, run.domain_id, run.realtime_settings);
  if (run.live != nullptr) {
    run.live->flush(core.state());
    if (run.live->serving()) out << "exo-monitor: live view: " << run.live->describe() << "\n";
  }
  const bool io_failed = logging_stopped || recording_failed || !results.errors.empty() ||
                         (run.hooks != nullptr && run.hooks->failed());
  run.peers.report_state(io_failed || plant_lost ? exo_msgs::PROCESS_FAILED : exo_msgs::PROCESS_FINISHED);
  MonitorCore::print_report(results.summary, out);
  for (const auto& error : results.errors) err << "exo-monitor: error: " << error << "\n";
  if (run.recorder != nullptr && !recording_failed) {
    const auto& st = run.recorder->statistics();
    out << fmt::format("exo-monitor: wrote {} ({} messages, {:.1f} MB)\n", run.recorder->path().string(),
                       st.message_count, static_cast<double>(st.bytes_written) * 1e-6);
  }
  if (results.summary_written) {
    out << "exo-monitor: wrote " << (run.folder / "summary.json").string() << "\n" << std::flush;
  } else {
    err << "exo-monitor: summary.json could not be written to " << run.folder.string() << "; the summary follows:\n"
        << results.summary.dump(2) << "\n";
  }
  if (io_failed) return exit_codes::io_error;
  if (never_started) return exit_codes::peers_missing;
  if (plant_lost) return exit_codes::peer_lost;
  return core.state().interrupted ? exit_codes::interrupted : exit_codes::finished;
}

}  // namespace exo
