#pragma once
/// summary.json, built in one place for exo-sim and exo-monitor: the tool, the scenario, every
/// metric, the sampled-data loop's design figures (closed_loop/loop_design.h) and the counts, plus
/// the figures only a distributed run has (the monitor's sample-log accounting, the peers'
/// counters, latency per hop, real-time settings). write_run_results() writes it together with the
/// chattering files (run_output/chattering_csv.h), so both tools leave the same derived numbers.

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "closed_loop/run_metrics.h"
#include "metrics/clock_offset.h"
#include "metrics/latency_summary.h"
#include "serialize/field.h"

namespace exo {

/// Samples first_seq .. last_seq (inclusive); `reason` names why they were not logged (gaps) and
/// is empty for torque holds.
struct SampleRange {
  std::uint64_t first_seq = 0;
  std::uint64_t last_seq = 0;
  std::string reason;
  [[nodiscard]] std::uint64_t size() const noexcept { return last_seq - first_seq + 1; }
};

/// How the monitor accounted for the plant's sample log.
struct SampleLogFigures {
  /// Samples not logged: those that never reached the monitor (the sum of the gaps). Written as
  /// both "lost_samples" and "not_received" (the one reason left).
  std::uint64_t lost_samples = 0;
  std::uint64_t no_command = 0;    ///< logged without their own command (in the run's samples, not lost)
  /// Of those, how many per reason (every reason listed, zeros too; they sum to no_command), and
  /// their runs with the reason (monitor/missing_commands.h).
  std::vector<std::pair<std::string, std::uint64_t>> no_command_reasons;
  std::vector<SampleRange> no_command_runs;
  std::uint64_t no_command_runs_not_listed = 0;  ///< runs after the listed ones (counted in the reasons)
  std::vector<SampleRange> gaps;   ///< the runs of samples not received
  std::uint64_t batches_lost = 0;
  std::uint64_t duplicates = 0;
  std::uint64_t plant_records_dropped = 0;
  std::uint64_t foreign_batches = 0;   ///< from a writer other than the plant's matched at start: refused
  std::uint64_t spoofed_statuses = 0;  ///< statuses naming the plant from another participant: ignored
  std::string run_end;                 ///< why the monitor ended ("all_samples", "plant_lost", …)
};

/// The plant's safety chain as its status reports it (docs/safety.md, "In the plant"): what it
/// refused, what its guard did, its safe states and its e-stop. Its fields are listed once, in
/// Serialize(): summary.json's "plant"."safety" object is written from that list.
struct PlantSafetyFigures {
  using PerJoint = std::array<std::uint64_t, 2>;  ///< hip, knee
  // Commands refused by the plant's admission.
  std::uint64_t non_finite_commands = 0;
  std::uint64_t stale_commands = 0;
  std::uint64_t future_commands = 0;
  std::uint64_t ancient_commands = 0;
  std::uint64_t foreign_commands = 0;
  // Ticks at which each guard action applied, per joint.
  PerJoint guard_command_not_finite_ticks{};
  PerJoint guard_state_not_finite_ticks{};
  PerJoint guard_torque_clamped_ticks{};
  PerJoint guard_rate_limited_ticks{};
  PerJoint guard_range_protection_ticks{};
  PerJoint guard_velocity_protection_ticks{};
  std::uint64_t safe_state_episodes = 0;            ///< normal -> hold/damping/off
  std::int64_t time_to_safe_state_first_ns = -1;    ///< fault onset -> damping/off, first episode; −1: none
  std::int64_t time_to_safe_state_longest_ns = -1;  ///< the longest of any episode; −1: none
  std::uint64_t safe_stage = 0;                     ///< at the status: 0 normal, 1 hold, 2 damping, 3 off
  std::uint64_t estop_engagements = 0;
  /// Accepted resets: every engagement but one still latched ended with one (the latch engages
  /// only when not engaged and a reset is accepted only when engaged; safety/estop_latch.h).
  std::uint64_t estop_resets = 0;
  bool estop_engaged = false;                       ///< the latch at the status
  std::int64_t estop_latency_max_ns = -1;           ///< e-stop received -> the tick that latched it; −1: none

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("non_finite_commands", non_finite_commands));
    a->Visit(field("stale_commands", stale_commands));
    a->Visit(field("future_commands", future_commands));
    a->Visit(field("ancient_commands", ancient_commands));
    a->Visit(field("foreign_commands", foreign_commands));
    a->Visit(field("guard_command_not_finite_ticks", guard_command_not_finite_ticks));
    a->Visit(field("guard_state_not_finite_ticks", guard_state_not_finite_ticks));
    a->Visit(field("guard_torque_clamped_ticks", guard_torque_clamped_ticks));
    a->Visit(field("guard_rate_limited_ticks", guard_rate_limited_ticks));
    a->Visit(field("guard_range_protection_ticks", guard_range_protection_ticks));
    a->Visit(field("guard_velocity_protection_ticks", guard_velocity_protection_ticks));
    a->Visit(field("safe_state_episodes", safe_state_episodes));
    a->Visit(field("time_to_safe_state_first_ns", time_to_safe_state_first_ns));
    a->Visit(field("time_to_safe_state_longest_ns", time_to_safe_state_longest_ns));
    a->Visit(field("safe_stage", safe_stage));
    a->Visit(field("estop_engagements", estop_engagements));
    a->Visit(field("estop_resets", estop_resets));
    a->Visit(field("estop_engaged", estop_engaged));
    a->Visit(field("estop_latency_max_ns", estop_latency_max_ns));
  }
};

/// One run of samples outside normal in the plant's sample log (the monitor's SafeStateLog).
struct SafeStateEpisode {
  std::uint64_t first_seq = 0;                          ///< its first sample
  std::array<std::int64_t, 3> stage_first_seq{-1, -1, -1};  ///< hold, damping, off: first sample; −1 not reached
  std::int64_t normal_again_seq = -1;                   ///< the first sample back in normal; −1: never
  std::array<std::array<double, 2>, 3> max_abs_torque_Nm{};  ///< per stage (hold, damping, off), per joint
  std::array<std::uint64_t, 3> guarded_samples{};  ///< per stage: samples at which the guard changed the torque
  std::uint64_t samples = 0;                       ///< samples of it the monitor received
};

/// summary.json's "plant"."safety" object: one key per field of PlantSafetyFigures::Serialize.
nlohmann::json plant_safety_json(const PlantSafetyFigures& safety);

/// The plant's counters: from its final status when `final_status`, else the last ones logged.
struct PlantFigures {
  bool final_status = false;
  std::uint64_t deadline_misses = 0;
  std::uint64_t watchdog_trips = 0;
  std::uint64_t samples = 0;  ///< as the plant's status reports them (0 without a status)
  std::int64_t run_start_ns = 0;
  std::int64_t run_end_ns = 0;
  std::vector<SampleRange> holds;  ///< runs of samples without an on-time command
  /// From the plant's newest status (its final one when `final_status`); none without a status.
  std::optional<PlantSafetyFigures> safety;
  std::vector<SafeStateEpisode> safe_state_log;  ///< from the sample log, every received record
};

struct PeerFigures {
  std::uint64_t samples = 0;
  std::uint64_t lost_samples = 0;
  std::uint64_t stale_inputs = 0;
  std::uint64_t non_finite_inputs = 0;
};

/// Latency percentiles of the chain, one sample per logged record.
struct LatencyFigures {
  LatencySummary loop_round_trip, plant_to_observer, observer_compute, observer_to_controller, controller_compute,
      controller_to_plant;
};

/// The observer's and the controller's clocks against the plant's (peer − plant), which the
/// hops' stamps need: exact on one host, else estimated (metrics/clock_offset.h; docs/dds.md, "Clocks across hosts"); nullopt while unknown
/// (then the hops that need it are counted as unknown).
struct HopClocks {
  std::optional<ClockOffset> observer;
  std::optional<ClockOffset> controller;
  /// The same from the monitor's status exchanges alone, also on one host: there the true offset
  /// is 0 and must lie within the bound (a check of the exchange itself).
  std::optional<ClockOffset> observer_exchanged;
  std::optional<ClockOffset> controller_exchanged;
};

struct DistributedFigures {
  int domain_id = 0;
  HopClocks clocks;
  std::uint64_t expected_samples = 0;
  SampleLogFigures sample_log;
  PlantFigures plant;
  std::optional<PeerFigures> observer;
  std::optional<PeerFigures> controller;
  LatencyFigures latency;
  std::map<std::string, std::string> realtime_settings;  ///< process name -> its settings line
};

struct RunSummary {
  std::string tool;  ///< "exo-sim", "exo-monitor"
  std::string mode;  ///< "in-process", "lockstep", "realtime"
  std::uint64_t samples = 0;
  bool interrupted = false;
  std::optional<double> wall_time_s;  ///< exo-sim: its wall time (and so its speed)
  std::optional<DistributedFigures> distributed;
  /// The first failed write of series.csv ("<path>: <reason>"): the run stopped there; empty if none.
  std::string output_error;
};

/// summary.json's content.
nlohmann::json run_summary_json(const RunSummary& run, const Scenario& scenario, const RunMetrics& metrics);

/// What write_run_results() left: the summary, whether summary.json holds it, and every file it
/// could not write.
struct RunResults {
  nlohmann::json summary;
  bool summary_written = false;
  std::vector<std::string> errors;  ///< "<file>: <the system's reason>", one per file not written
};

/// Writes summary.json, then chattering_spectrum.csv and chattering_hf.csv into `folder` (each
/// through a temporary file and a rename). summary.json goes first (it is small: on a nearly full
/// disk it is the one to keep); a file that cannot be written does not stop the others.
RunResults write_run_results(const std::filesystem::path& folder, const RunSummary& run, const Scenario& scenario,
                             const RunMetrics& metrics);

}  // namespace exo
