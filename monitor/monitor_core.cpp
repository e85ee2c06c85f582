#include "monitor_core.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string_view>

#include <fmt/format.h>

#include "dds_transport/topics.h"
#include "process_support/wire.h"
#include "scenario/scenario_loader.h"

namespace exo {

namespace {

std::int64_t diff_or_unknown(std::int64_t later, std::int64_t earlier) noexcept {
  return (later > 0 && earlier > 0) ? later - earlier : -1;
}

/// `later − earlier` of two stamps of two clocks, `offset` = later's clock − earlier's; unknown (−1)
/// if a stamp is unset or the offset is not known.
std::int64_t hop_or_unknown(std::int64_t later, std::int64_t earlier, const std::optional<std::int64_t>& offset) noexcept {
  if (!offset || later <= 0 || earlier <= 0) return -1;
  const std::int64_t hop = later - earlier - *offset;
  return hop < 0 ? 0 : hop;  // within the offset's uncertainty of zero
}

/// The difference of two offsets against the monitor's clock: the first's clock against the second's.
std::optional<ClockOffset> between(const std::optional<ClockOffset>& to_peer, const std::optional<ClockOffset>& to_plant) {
  if (!to_peer || !to_plant) return std::nullopt;
  return ClockOffset{to_peer->offset_ns - to_plant->offset_ns, to_peer->uncertainty_ns + to_plant->uncertainty_ns,
                     std::min(to_peer->exchanges, to_plant->exchanges), false};
}

/// `name`'s clock against the plant's as the monitor sees both.
std::optional<ClockOffset> offset_to_plant(const PeerDirectory& peers, std::string_view name) {
  const auto peer = peers.latest(name);
  const auto plant = peers.latest("plant");
  if (!peer || !plant) return std::nullopt;
  const auto& a = peer->boot_id();
  const auto& b = plant->boot_id();
  if (a == b && a != decltype(a){}) return ClockOffset{0, 0, 0, true};
  return between(peers.clock_offset(name), peers.clock_offset("plant"));
}

bool ended_state(exo_msgs::ProcessState s) noexcept {
  return s != exo_msgs::PROCESS_STARTING && s != exo_msgs::PROCESS_RUNNING;
}

PlantSafetyFigures plant_safety_figures(const exo_msgs::ProcessStatus& p) noexcept {
  PlantSafetyFigures f;
  f.non_finite_commands = p.non_finite_inputs();
  f.stale_commands = p.stale_inputs();
  f.future_commands = p.future_inputs();
  f.ancient_commands = p.ancient_inputs();
  f.foreign_commands = p.foreign_inputs();
  f.guard_command_not_finite_ticks = p.guard_command_not_finite_ticks();
  f.guard_state_not_finite_ticks = p.guard_state_not_finite_ticks();
  f.guard_torque_clamped_ticks = p.guard_torque_clamped_ticks();
  f.guard_rate_limited_ticks = p.guard_rate_limited_ticks();
  f.guard_range_protection_ticks = p.guard_range_protection_ticks();
  f.guard_velocity_protection_ticks = p.guard_velocity_protection_ticks();
  f.safe_state_episodes = p.safe_state_episodes();
  f.time_to_safe_state_first_ns = p.time_to_safe_state_first_ns();
  f.time_to_safe_state_longest_ns = p.time_to_safe_state_max_ns();
  f.safe_stage = p.safe_stage();
  f.estop_engagements = p.estop_engagements();
  f.estop_engaged = p.estop_engaged();
  f.estop_resets = f.estop_engagements - ((f.estop_engaged && f.estop_engagements > 0) ? 1 : 0);
  f.estop_latency_max_ns = p.estop_latency_max_ns();
  return f;
}

}  // namespace

std::string_view to_string(RunEnd end) noexcept {
  switch (end) {
    case RunEnd::running: return "running";
    case RunEnd::all_samples: return "all_samples";
    case RunEnd::plant_ended: return "plant_ended";
    case RunEnd::drain_timeout: return "drain_timeout";
    case RunEnd::plant_lost: return "plant_lost";
    case RunEnd::stopped: return "stopped";
  }
  return "unknown";
}

std::optional<RunEnd> run_end_from_string(std::string_view text) noexcept {
  for (const RunEnd end : {RunEnd::running, RunEnd::all_samples, RunEnd::plant_ended, RunEnd::drain_timeout,
                           RunEnd::plant_lost, RunEnd::stopped}) {
    if (to_string(end) == text) return end;
  }
  return std::nullopt;
}

MonitorSettings monitor_settings(const Scenario& scenario, double reconnect_timeout_s, double drain_s,
                                 bool write_series_csv) {
  const bool lockstep = scenario.distributed.mode == RunMode::lockstep;
  const auto ns = [](double s) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
  };
  MonitorSettings settings;
  settings.mode = lockstep ? "lockstep" : "realtime";
  settings.reconnect_timeout = ns(reconnect_timeout_s);
  settings.drain = ns(drain_s >= 0.0 ? drain_s : lockstep ? 10.0 : 2.0);
  settings.write_series_csv = write_series_csv;
  return settings;
}

std::filesystem::path monitor_run_folder(const std::filesystem::path& requested, const Scenario& scenario,
                                         const MonitorSettings& settings) {
  const bool default_device = scenario.distributed.device == dds::default_device;
  return make_run_folder(requested, scenario.name,
                         default_device ? settings.mode : scenario.distributed.device + "-" + settings.mode);
}

MonitorCore::MonitorCore(const Scenario& scenario, const MonitorSettings& settings, const std::filesystem::path& folder,
                         NodeCounters& counters)
    : scenario_(scenario),
      settings_(settings),
      folder_(folder),
      counters_(counters),
      gate_(counters.foreign_inputs),
      expected_(scenario.sample_count()),
      csv_(settings.write_series_csv ? std::optional<RunCsvWriter>(std::in_place, folder / "series.csv", scenario)
                                     : std::nullopt),
      metrics_(scenario),
      reference_(scenario.reference) {
  write_file_atomically(folder / "scenario.yaml", scenario_to_yaml(scenario));
  state_.to_log.reserve(exo_msgs::SAMPLE_LOG_BATCH_CAPACITY);
  state_.plant_reconnect = PeerReconnect(settings.reconnect_timeout.count());
}

void MonitorCore::start(Clock::time_point now) noexcept {
  state_.next_live = now + settings_.live_period;
  state_.listening_since = now;
}

SampleRecord logged_record(const exo_msgs::SampleLog& log, const ReferenceTrajectory& reference) noexcept {
  SampleRecord r = wire::record(log);
  if (log.command_received()) return r;
  // No command reached the plant for this sample: the estimate and u_k are unknown. The reference
  // is the scenario's nominal one at t_k, the path the run was to follow (the controller's own,
  // after a safe state, blends back from the state: docs/safety.md "Bumpless return to control").
  r.command_received = false;
  const double unknown = std::numeric_limits<double>::quiet_NaN();
  for (StateEstimate* e : {&r.observer.feedback, &r.observer.cascade, &r.observer.ekf}) {
    e->x_hat.setConstant(unknown);
    e->z_hat.setConstant(unknown);
    e->zeta_hat.setConstant(unknown);
    e->d_hat.setConstant(unknown);
  }
  r.control.torque_Nm.setConstant(unknown);
  r.control.sliding_surface.setConstant(unknown);
  r.control.saturated = false;
  r.control.reference = reference.at(r.t_s);
  return r;
}

bool MonitorCore::log(const exo_msgs::SampleLog& log) noexcept {
  MonitorState& s = state_;
  const SampleRecord r = logged_record(log, reference_);
  bool written = !csv_;
  try {
    if (csv_) written = csv_->write(r);
  } catch (...) {
    // the line buffer could not grow: the row is lost
  }
  if (listener_ != nullptr) listener_->on_record(log, r);
  metrics_.add(r);
  ++s.rows;
  if (log.command_received()) {
    // The chain's stamps travel with the command: a sample without one has no latencies.
    const auto& c = log.command();
    const auto& e = c.estimate();
    LatencyLog& l = s.latency;
    // Each hop's two stamps are of two processes' clocks: corrected by their offset (HopClocks).
    const auto of = [](const std::optional<ClockOffset>& o) -> std::optional<std::int64_t> {
      if (!o) return std::nullopt;
      return o->offset_ns;
    };
    const auto observer = of(s.clocks.observer);
    const auto controller = of(s.clocks.controller);
    const auto controller_to_observer =
        observer && controller ? std::optional<std::int64_t>(*controller - *observer) : std::nullopt;
    const auto plant_to_controller = controller ? std::optional<std::int64_t>(-*controller) : std::nullopt;
    l.plant_to_observer.add(hop_or_unknown(e.observer_receive_ns(), log.plant_publish_ns(), observer));
    l.observer_compute.add(diff_or_unknown(e.observer_publish_ns(), e.observer_receive_ns()));
    l.observer_to_controller.add(
        hop_or_unknown(c.controller_receive_ns(), e.observer_publish_ns(), controller_to_observer));
    l.controller_compute.add(diff_or_unknown(c.controller_publish_ns(), c.controller_receive_ns()));
    l.controller_to_plant.add(hop_or_unknown(log.command_receive_ns(), c.controller_publish_ns(), plant_to_controller));
    l.loop.add(log.loop_round_trip_ns());
    s.live_loop.add(log.loop_round_trip_ns());
  }
  s.plant_deadline_misses = log.deadline_misses();
  s.plant_watchdog_trips = log.watchdog_trips();
  for (int i = 0; i < 2; ++i) {
    const double err = r.plant.x(i == 0 ? 0 : 2) - r.control.reference.position_rad(i);
    s.live_sum_sq_rad2[static_cast<std::size_t>(i)] += err * err;
  }
  ++s.live_count;
  counters_.samples_processed.store(s.rows, std::memory_order_relaxed);
  counters_.last_seq.store(r.k, std::memory_order_relaxed);
  return written;
}

MonitorStatus MonitorCore::on_batch(const exo_msgs::SampleLogBatch& batch, const SampleSource& source) noexcept {
  if (!gate_.admit(source)) return MonitorStatus::foreign;
  return on_batch(batch);
}

MonitorStatus MonitorCore::on_batch(const exo_msgs::SampleLogBatch& batch) noexcept {
  MonitorState& s = state_;
  s.to_log.clear();
  try {
    s.sequencer.add(batch, s.to_log);
  } catch (...) {
    // A gap or hold list could not grow; the records already sequenced are still logged.
  }
  try {
    for (const auto& r : batch.samples()) s.safe_states.add(r);
  } catch (...) {
    // A new episode could not be listed; the plant's own counters still count it.
  }
  std::uint64_t failed = 0;
  for (const exo_msgs::SampleLog* r : s.to_log) failed += log(*r) ? 0 : 1;
  // The stream's error flag is sticky: once set, no row of this batch is known to be written.
  if (csv_ && csv_->failed()) failed = s.to_log.size();
  s.to_log.clear();
  counters_.lost_samples.store(s.sequencer.lost(), std::memory_order_relaxed);
  if (failed == 0) return MonitorStatus::ok;
  s.failed_rows += failed;
  counters_.failed_writes.store(s.failed_rows, std::memory_order_relaxed);
  return MonitorStatus::write_failed;
}

bool MonitorCore::live_line(Clock::time_point now, std::ostream& out) noexcept {
  MonitorState& s = state_;
  if (now < s.next_live) return false;
  try {
    const LatencySummary loop = s.live_loop.summary();
    const double t_s = static_cast<double>(s.sequencer.next_seq()) * scenario_.sample_period_s();
    const double n = static_cast<double>(s.live_count);
    const double hip = s.live_count ? std::sqrt(s.live_sum_sq_rad2[0] / n) : 0.0;
    const double knee = s.live_count ? std::sqrt(s.live_sum_sq_rad2[1] / n) : 0.0;
    out << fmt::format(
               "exo-monitor: t {:6.2f} s | tracking rms (last s) hip {:.2e} knee {:.2e} rad | loop p50 {:.0f} p99 "
               "{:.0f} max {:.0f} µs | misses {} | lost {}{}\n",
               t_s, hip, knee, loop.p50_us, loop.p99_us, loop.max_us, s.plant_deadline_misses, s.sequencer.lost(),
               s.plant_watchdog_trips > 0 ? fmt::format(" | WATCHDOG {} ticks", s.plant_watchdog_trips)
                                          : std::string())
        << std::flush;
  } catch (...) {
    // The line could not be formatted (no memory): skipped, the figures restart below.
  }
  s.live_loop.reset();
  s.live_sum_sq_rad2 = {0.0, 0.0};
  s.live_count = 0;
  s.next_live += settings_.live_period;
  if (s.next_live < now) s.next_live = now + settings_.live_period;
  return true;
}

void MonitorCore::update_clocks(const PeerDirectory& peers) {
  state_.clocks.observer = offset_to_plant(peers, "observer");
  state_.clocks.controller = offset_to_plant(peers, "controller");
  state_.clocks.observer_exchanged = between(peers.exchanged_clock_offset("observer"), peers.exchanged_clock_offset("plant"));
  state_.clocks.controller_exchanged =
      between(peers.exchanged_clock_offset("controller"), peers.exchanged_clock_offset("plant"));
}

RunEnd MonitorCore::end_of_run(Clock::time_point now, const PeerDirectory& peers, bool stop_requested) noexcept {
  MonitorState& s = state_;
  if (s.end != RunEnd::running) return s.end;
  if (stop_requested) {
    s.interrupted = true;
    return s.end = RunEnd::stopped;
  }
  if (s.sequencer.next_seq() >= expected_) return s.end = RunEnd::all_samples;
  if (!peers.ended("plant")) {
    if (s.last_check && now - *s.last_check > settings_.own_stall) s.listening_since = now;
    s.last_check = now;
    const auto steady_ns = [](Clock::time_point t) {
      return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
    };
    const std::int64_t now_ns = steady_ns(now);
    const std::int64_t silence_ns = status_silence_ns(peers, "plant", steady_ns(s.listening_since), now_ns);
    const bool silent = plant_statuses_lost(silence_ns);
    const auto plant = silent || s.plant_reconnect.waiting() ? peers.latest("plant") : std::nullopt;
    const bool dead = plant && settings_.pid_exists != nullptr &&
                      dead_on_this_host(gate_.peer(), own_, plant->pid(), settings_.pid_exists);
    // Back only on a status heard within the limit (not on the silence count restarted after the
    // monitor's own stall).
    const auto heard_ns = peers.last_heard_ns("plant");
    const bool present = heard_ns && !plant_statuses_lost(now_ns - *heard_ns);
    s.plant_event = s.plant_reconnect.update(silent, present, dead, now_ns - silence_ns, now_ns);
    if (s.plant_event != ReconnectEvent::dead && s.plant_event != ReconnectEvent::timed_out) return RunEnd::running;
    s.plant_silence_ns = silence_ns;
    s.tail_counted_to = expected_;
    try {
      s.sequencer.finish(expected_);  // what the plant never sent is not_received, to the scenario's end
    } catch (...) {
      // The tail's gap could not be listed; the lost count below still comes from the sequencer.
    }
    counters_.lost_samples.store(s.sequencer.lost(), std::memory_order_relaxed);
    s.interrupted = true;
    return s.end = RunEnd::plant_lost;
  }
  if (!s.plant_ended_at) s.plant_ended_at = now;
  const auto plant = peers.latest("plant");
  const std::uint64_t plant_end = plant ? plant->samples_processed() : expected_;
  RunEnd end = RunEnd::running;
  if (s.sequencer.next_seq() >= plant_end) {
    end = RunEnd::plant_ended;
  } else if (now - *s.plant_ended_at > settings_.drain) {
    end = RunEnd::drain_timeout;
  } else {
    return RunEnd::running;
  }
  s.tail_counted_to = std::min(plant_end, expected_);
  try {
    s.sequencer.finish(std::min(plant_end, expected_));
  } catch (...) {
    // The tail's gap could not be listed; the lost count below still comes from the sequencer.
  }
  counters_.lost_samples.store(s.sequencer.lost(), std::memory_order_relaxed);
  s.interrupted = plant_end < expected_;  // a plant stopped early (its SIGINT came first) cut the run short
  return s.end = end;
}

void MonitorCore::conclude(RunEnd end, bool interrupted, std::optional<std::uint64_t> tail_counted_to,
                           std::int64_t plant_silence_ns) noexcept {
  MonitorState& s = state_;
  s.end = end;
  s.interrupted = interrupted;
  s.plant_silence_ns = plant_silence_ns;
  s.tail_counted_to = tail_counted_to;
  if (tail_counted_to) {
    try {
      s.sequencer.finish(*tail_counted_to);
    } catch (...) {
      // As in end_of_run(): the tail's gap could not be listed; the lost count still comes.
    }
  }
  counters_.lost_samples.store(s.sequencer.lost(), std::memory_order_relaxed);
}

bool MonitorCore::peers_final(const PeerDirectory& peers) {
  return peers.ended("plant") && peers.ended("observer") && peers.ended("controller");
}

RunSummary MonitorCore::summary(const PeerDirectory& peers, int domain_id, const std::string& realtime_settings) const {
  const MonitorState& s = state_;
  const SampleLogSequencer& q = s.sequencer;
  RunSummary run;
  run.tool = "exo-monitor";
  run.mode = settings_.mode;
  run.samples = s.rows;
  run.interrupted = s.interrupted;
  DistributedFigures& d = run.distributed.emplace();
  d.domain_id = domain_id;
  d.expected_samples = expected_;

  SampleLogFigures& log = d.sample_log;
  log.lost_samples = q.lost();
  log.no_command = q.no_command();
  // Whatever end the run took, a sample still waiting for a later command gets none now.
  MissingCommands missing = q.missing_commands();
  missing.finish();
  for (std::size_t i = 0; i < missing_command_reason_count; ++i) {
    const auto reason = static_cast<MissingCommandReason>(i);
    log.no_command_reasons.emplace_back(std::string(to_string(reason)), missing.count(reason));
  }
  for (const MissingCommandRun& r : missing.runs()) {
    log.no_command_runs.push_back({r.first_seq, r.last_seq, std::string(to_string(r.reason))});
  }
  log.no_command_runs_not_listed = missing.runs_not_listed();
  for (const LogGap& g : q.gaps()) log.gaps.push_back({g.first_seq, g.last_seq, "not_received"});
  log.batches_lost = q.batches_lost();
  log.duplicates = q.duplicates();
  log.plant_records_dropped = q.plant_records_dropped();
  log.foreign_batches = counters_.foreign_inputs.load(std::memory_order_relaxed);
  log.spoofed_statuses = peers.spoofed_statuses();
  log.run_end = std::string(to_string(s.end));

  // The plant's final status is exact; without it, the cumulative counts in the last record logged.
  const auto plant = peers.latest("plant");
  const bool plant_final = plant && ended_state(plant->state());
  d.plant.final_status = plant_final;
  d.plant.deadline_misses = plant_final ? plant->deadline_misses() : s.plant_deadline_misses;
  d.plant.watchdog_trips = plant_final ? plant->watchdog_trips() : s.plant_watchdog_trips;
  if (plant) {
    d.plant.samples = plant->samples_processed();
    d.plant.run_start_ns = plant->run_start_ns();
    d.plant.run_end_ns = plant->run_end_ns();
    d.plant.safety = plant_safety_figures(*plant);
  }
  for (const TorqueHold& h : q.holds()) d.plant.holds.push_back({h.first_seq, h.last_seq, {}});
  d.plant.safe_state_log = s.safe_states.episodes();

  for (const char* name : {"observer", "controller"}) {
    if (const auto p = peers.latest(name)) {
      (std::string_view(name) == "observer" ? d.observer : d.controller) =
          PeerFigures{p->samples_processed(), p->lost_samples(), p->stale_inputs(), p->non_finite_inputs()};
    }
  }
  for (const char* name : {"plant", "observer", "controller"}) {
    if (const auto p = peers.latest(name)) {
      const auto& raw = p->realtime_settings();
      d.realtime_settings[name] = std::string(raw.data(), strnlen(raw.data(), raw.size()));
    }
  }
  d.realtime_settings["monitor"] = realtime_settings;

  d.clocks = s.clocks;
  const LatencyLog& l = s.latency;
  d.latency = {l.loop.summary(),
               l.plant_to_observer.summary(),
               l.observer_compute.summary(),
               l.observer_to_controller.summary(),
               l.controller_compute.summary(),
               l.controller_to_plant.summary()};
  return run;
}

RunResults MonitorCore::finish(const PeerDirectory& peers, int domain_id, const std::string& realtime_settings) {
  const bool series_written = !csv_ || csv_->close();
  RunSummary run = summary(peers, domain_id, realtime_settings);
  if (!series_written) {
    run.output_error = csv_->error();
    run.interrupted = true;  // logging stopped at the failed write: the run folder holds part of the run
  }
  return write_run_results(folder_, run, scenario_, metrics_);
}

void MonitorCore::print_report(const nlohmann::json& summary, std::ostream& out) {
  const auto& mon = summary["monitor"];
  std::string why;  // the reasons met, e.g. ": command_lost 3, estimate_lost 2"
  for (const auto& [reason, count] : mon["no_command_reasons"].items()) {
    if (count.get<std::uint64_t>() > 0) why += fmt::format("{} {} {}", why.empty() ? ":" : ",", reason, count.get<std::uint64_t>());
  }
  out << fmt::format(
      "exo-monitor: {} of {} samples logged{} ({} without their own command{}), {} not received in {} gap(s), plant "
      "deadline misses {}, foreign batches {}, spoofed statuses {}, end {}\n",
      summary["samples"].get<std::uint64_t>(), summary["expected_samples"].get<std::uint64_t>(),
      summary["interrupted"].get<bool>() ? " (interrupted)" : "", mon["no_command"].get<std::uint64_t>(), why,
      mon["not_received"].get<std::uint64_t>(), mon["gaps"].size(),
      summary["plant"]["deadline_misses"].get<std::uint64_t>(), mon["foreign_batches"].get<std::uint64_t>(),
      mon["spoofed_statuses"].get<std::uint64_t>(), mon["run_end"].get<std::string>());
  if (summary["plant"].contains("safety")) {
    const auto& p = summary["plant"]["safety"];
    const auto ms = [](const nlohmann::json& ns) {
      return ns.get<std::int64_t>() < 0 ? std::string("-") : fmt::format("{:.1f}", 1e-6 * ns.get<double>());
    };
    out << fmt::format(
        "exo-monitor: plant{}: safe state {} episode(s), time to safe state first {} ms, longest {} ms, stage {}; "
        "e-stop {} engagement(s), {} reset(s); commands refused: non-finite {}, stale {}, future {}, ancient {}, "
        "foreign {}\n",
        summary["plant"]["final_status"].get<bool>() ? " (final status)" : " (last status, not final)",
        p["safe_state_episodes"].get<std::uint64_t>(), ms(p["time_to_safe_state_first_ns"]),
        ms(p["time_to_safe_state_longest_ns"]), p["safe_stage"].get<std::uint64_t>(),
        p["estop_engagements"].get<std::uint64_t>(), p["estop_resets"].get<std::uint64_t>(),
        p["non_finite_commands"].get<std::uint64_t>(), p["stale_commands"].get<std::uint64_t>(),
        p["future_commands"].get<std::uint64_t>(), p["ancient_commands"].get<std::uint64_t>(),
        p["foreign_commands"].get<std::uint64_t>());
  }
  const auto& loop = summary["latency"]["loop_round_trip"];
  out << fmt::format("exo-monitor: loop round trip p50 {:.1f} µs, p90 {:.1f}, p99 {:.1f}, p99.9 {:.1f}, max {:.1f} µs\n",
                     loop["p50_us"].get<double>(), loop["p90_us"].get<double>(), loop["p99_us"].get<double>(),
                     loop["p99_9_us"].get<double>(), loop["max_us"].get<double>());
  const auto& windows = summary["metrics"]["windows"];
  for (auto it = windows.begin(); it != windows.end(); ++it) {
    const auto& ch = it.value()["channels"];
    std::string line = fmt::format("exo-monitor:   {:<12} tracking rms hip {:.3e} knee {:.3e} rad", it.key(),
                                   ch["tracking_x1_rad"]["rms"].get<double>(), ch["tracking_x3_rad"]["rms"].get<double>());
    if (ch.contains("cascade_d1_Nm")) {
      line += fmt::format(" | d̂ error rms {:.3e} {:.3e} N·m", ch["cascade_d1_Nm"]["rms"].get<double>(),
                          ch["cascade_d2_Nm"]["rms"].get<double>());
    }
    out << line << "\n";
  }
}

}  // namespace exo
