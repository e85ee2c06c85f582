#pragma once
/// The monitor's loop without DDS: the transport hands it the plant's sample-log batches
/// (on_batch), it keeps them in seq order (SampleLogSequencer), logs every record received, with
/// or without its own command (series.csv, the run metrics, the latency of each hop) and, step by
/// step, prints a live line and decides when the run is over from its peers' statuses
/// (PeerDirectory). At the end it writes the run folder's
/// summary and chattering files through the one builder (run_output/run_summary.h).
/// Memory is flat over a run of any length: the latencies go to fixed-size histograms
/// (metrics/latency_histogram.h) allocated at construction; logging a record allocates nothing
/// beyond the CSV line buffer's first growth.

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "closed_loop/run_metrics.h"
#include "exo_msgs/exo.h"
#include "metrics/latency_histogram.h"
#include "process_support/node_counters.h"
#include "process_support/peer_gate.h"
#include "process_support/peer_reconnect.h"
#include "process_support/peer_statuses.h"
#include "process_support/transport.h"
#include "run_output/run_output.h"
#include "run_output/run_summary.h"
#include "sliding_mode_control/reference_trajectory.h"
#include "safe_state_log.h"
#include "sample_log_reader.h"

namespace exo {

struct MonitorSettings {
  /// A gap between two end_of_run() calls longer than this is the monitor's own stall (its loop
  /// polls every 2 ms): the plant's silence is counted afresh after it.
  std::chrono::nanoseconds own_stall{std::chrono::milliseconds(100)};
  /// After the plant ended, how long to wait for the samples it logged before giving them up.
  std::chrono::nanoseconds drain{std::chrono::seconds(2)};
  std::chrono::nanoseconds live_period{std::chrono::seconds(1)};  ///< between live lines
  std::string mode = "lockstep";                                   ///< "lockstep" or "realtime"
  /// How long a plant whose statuses stayed away, and which is not dead on this host, is waited
  /// for (--reconnect-timeout; PeerReconnect). 0: lost at once, as soon as the silence limit passed.
  std::chrono::nanoseconds reconnect_timeout{0};
  /// Whether a process of a pid exists on this host (a fake in tests).
  bool (*pid_exists)(std::int64_t) noexcept = process_exists;
  /// series.csv is written (false: the run is recorded in run.mcap only, --record mcap).
  bool write_series_csv = true;
};

/// The settings of a monitor of `scenario`: its mode; the drain after the plant's end (drain_s, or
/// below 0 the default: 2 s in real time, 10 s in lockstep, where nothing may be lost); the
/// reconnect timeout; whether series.csv is written.
MonitorSettings monitor_settings(const Scenario& scenario, double reconnect_timeout_s, double drain_s,
                                 bool write_series_csv);
/// The run folder: `requested`, else runs/<scenario>-[<device>-]<mode>-<date-time> (another
/// device's monitor may start the same scenario in the same second). Created.
std::filesystem::path monitor_run_folder(const std::filesystem::path& requested, const Scenario& scenario,
                                         const MonitorSettings& settings);

enum class MonitorStatus {
  ok,
  write_failed,  ///< series.csv refused a row (counted; write_error() says why): the monitor stops logging
  foreign,       ///< the batch came from a writer other than the plant's matched at start: refused, counted
};

/// Why the run is over, or that it is not.
enum class RunEnd {
  running,
  all_samples,    ///< every sample of the scenario was accounted for
  plant_ended,    ///< the plant ended and every sample it ran was accounted for
  drain_timeout,  ///< the plant ended and its last samples did not come within the drain time
  plant_lost,     ///< the plant's statuses stayed away plant_status_silence_limit (peer_statuses.h)
  stopped,        ///< SIGINT/SIGTERM
};
std::string_view to_string(RunEnd end) noexcept;
/// The RunEnd to_string() names; nullopt for another text.
std::optional<RunEnd> run_end_from_string(std::string_view text) noexcept;

/// Sees every record the monitor logs, in seq order, as it is logged (the live view, the
/// recording's derived channels). Called on the monitor's loop thread; must not block.
class RecordListener {
 public:
  virtual ~RecordListener() = default;
  virtual void on_record(const exo_msgs::SampleLog& log, const SampleRecord& record) noexcept = 0;
};

/// Latencies of the chain, one value per logged record with its command (unknown ones counted apart).
struct LatencyLog {
  LatencyHistogram plant_to_observer, observer_compute, observer_to_controller, controller_compute,
      controller_to_plant, loop;
};

struct MonitorState {
  using Clock = std::chrono::steady_clock;
  HopClocks clocks;
  SampleLogSequencer sequencer;
  SafeStateLog safe_states;  ///< every received record's stage and applied torque
  LatencyLog latency;
  std::vector<const exo_msgs::SampleLog*> to_log;  ///< scratch of on_batch, reserved to a batch
  std::uint64_t rows = 0;                          ///< records logged, with or without their command
  std::uint64_t failed_rows = 0;                   ///< rows series.csv did not take
  std::uint64_t plant_deadline_misses = 0;         ///< the plant's cumulative counts in the last record logged
  std::uint64_t plant_watchdog_trips = 0;
  // The live line's figures since the last one.
  LatencyHistogram live_loop;
  std::array<double, 2> live_sum_sq_rad2{0.0, 0.0};
  std::uint64_t live_count = 0;
  Clock::time_point next_live{};
  std::optional<Clock::time_point> plant_ended_at;
  /// The plant's silence counts from here at the latest: start(), and again after the monitor's own
  /// loop was held up (stopped, starved): statuses that came meanwhile are still queued then.
  Clock::time_point listening_since{};
  std::optional<Clock::time_point> last_check;  ///< the previous end_of_run()
  std::int64_t plant_silence_ns = 0;  ///< how long its statuses had stayed away when it was counted lost
  PeerReconnect plant_reconnect{0};   ///< the wait for a plant whose statuses stayed away
  ReconnectEvent plant_event = ReconnectEvent::none;  ///< what the newest end_of_run() decided of it
  RunEnd end = RunEnd::running;
  bool interrupted = false;  ///< stopped, or the plant ran fewer samples than the scenario has
  /// Once over: the seq up to which the samples that never came were counted lost (the tail).
  std::optional<std::uint64_t> tail_counted_to;
};

/// The record of one sample of the plant's log as the monitor logs it (series.csv, the metrics,
/// the e-stop trigger). Without its own command (command_received false) the estimate and u_k are
/// NaN and the reference is `reference` at t_k, the controller's trajectory (the scenario's).
[[nodiscard]] SampleRecord logged_record(const exo_msgs::SampleLog& log, const ReferenceTrajectory& reference) noexcept;

class MonitorCore {
 public:
  using Clock = MonitorState::Clock;

  /// Creates series.csv (unless settings say not) and scenario.yaml in `folder`. Throws std::runtime_error naming a file it
  /// cannot write. `counters` are the monitor's own, reported in its status.
  MonitorCore(const Scenario& scenario, const MonitorSettings& settings, const std::filesystem::path& folder,
              NodeCounters& counters);

  /// The plant's sample-log writer matched at start: from then on only its batches are logged.
  void accept_from(const SampleSource& plant_log_writer) noexcept { gate_.accept_from(plant_log_writer); }
  /// This process's own participant: a plant on its host whose pid is gone is dead, never waited for.
  void set_own_participant(const SampleSource& own) noexcept { own_ = own; }
  /// The first writer whose batches were refused, once there was one (for the one warning).
  [[nodiscard]] const SampleSource* first_foreign() const noexcept { return gate_.first_foreign(); }

  /// Starts the live-line clock and the plant's status-silence count.
  void start(Clock::time_point now) noexcept;
  /// A batch from the transport with its writer: refused as foreign (counted in
  /// counters.foreign_inputs, nothing logged) unless it comes from the writer of accept_from();
  /// otherwise on_batch(batch).
  MonitorStatus on_batch(const exo_msgs::SampleLogBatch& batch, const SampleSource& source) noexcept;
  /// read -> update -> write: sequences one batch and logs every record it makes ready.
  MonitorStatus on_batch(const exo_msgs::SampleLogBatch& batch) noexcept;
  /// If a live line is due at `now`: writes it to `out` (t, tracking RMS since the last line, loop
  /// latency, plant misses, lost samples, watchdog) and returns true.
  bool live_line(Clock::time_point now, std::ostream& out) noexcept;
  /// Takes the peers' clocks as they stand (between batches; about once a second is enough).
  void update_clocks(const PeerDirectory& peers);
  /// Uses these clocks from now on (a replay: the ones the live run took at this point).
  void set_clocks(const HopClocks& clocks) noexcept { state_.clocks = clocks; }
  /// Ends the run as a recording says the live one ended (end, interrupted, the tail counted lost
  /// up to `tail_counted_to`), instead of end_of_run().
  void conclude(RunEnd end, bool interrupted, std::optional<std::uint64_t> tail_counted_to,
                std::int64_t plant_silence_ns) noexcept;
  /// Sees every record logged from now on (null: none). Not owned.
  void set_record_listener(RecordListener* listener) noexcept { listener_ = listener; }
  /// Whether the run is over at `now` (stop signal, every sample, the plant ended and drained, or
  /// its drain timed out, or the plant lost: its statuses away longer than
  /// plant_status_silence_limit, the observer's and the controller's rule, counted while the
  /// monitor itself runs: after its own stall the count starts again). Once over, the missing
  /// tail is accounted as a gap (not_received, up to the scenario's end for a lost plant) and it
  /// stays over. Only statuses from the plant's own participant count (PeerDirectory as trusted).
  /// A plant whose statuses stayed away is lost at once if it is dead on this host (its pid gone),
  /// else waited for up to settings.reconnect_timeout: state().plant_event says lost / back /
  /// dead / timed_out at the poll that decided it, and the run goes on if it came back.
  RunEnd end_of_run(Clock::time_point now, const PeerDirectory& peers, bool stop_requested) noexcept;

  /// Whether every peer (plant, observer, controller) reported FINISHED or FAILED: their counters are final.
  [[nodiscard]] static bool peers_final(const PeerDirectory& peers);
  /// The run's summary (the peers' newest statuses; `realtime_settings` is the monitor's own).
  [[nodiscard]] RunSummary summary(const PeerDirectory& peers, int domain_id,
                                   const std::string& realtime_settings) const;
  /// Closes series.csv and writes summary.json and the chattering files: the summary, whether
  /// summary.json holds it, and every file not written (series.csv's failure is in the summary's
  /// output_error).
  RunResults finish(const PeerDirectory& peers, int domain_id, const std::string& realtime_settings);
  /// series.csv's first failed write, "<path>: <the system's reason>"; empty while none failed.
  [[nodiscard]] const std::string& write_error() const noexcept { return csv_ ? csv_->error() : no_error_; }
  /// The closing lines on the terminal: samples logged and lost, loop latency, tracking per window.
  static void print_report(const nlohmann::json& summary, std::ostream& out);

  [[nodiscard]] const MonitorState& state() const noexcept { return state_; }
  [[nodiscard]] const RunMetrics& metrics() const noexcept { return metrics_; }
  [[nodiscard]] std::uint64_t expected_samples() const noexcept { return expected_; }

 private:
  /// Logs one record (with or without its command); false if its CSV row could not be written.
  bool log(const exo_msgs::SampleLog& record) noexcept;

  const Scenario& scenario_;
  MonitorSettings settings_;
  std::filesystem::path folder_;
  NodeCounters& counters_;
  PeerGate gate_;
  SampleSource own_;
  std::uint64_t expected_;
  std::optional<RunCsvWriter> csv_;  ///< absent without series.csv
  std::string no_error_;
  RecordListener* listener_ = nullptr;
  RunMetrics metrics_;
  ReferenceTrajectory reference_;  ///< the controller's x_ref(t), for the samples without a command
  MonitorState state_;
};

}  // namespace exo
