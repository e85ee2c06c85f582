#pragma once
/// What each live channel's message holds, from what the monitor has: a logged record and its
/// exo_msgs::SampleLog, the loop round-trip histogram, a process's status, the monitor's counts.
/// Pure and allocation-free (the monitor calls them on its intake thread).

#include <cstdint>

#include "closed_loop/closed_loop.h"
#include "exo_msgs/exo.h"
#include "live_channels/channel_messages.h"
#include "live_server/live_server.h"
#include "metrics/latency_histogram.h"

namespace exo::live {

/// The per-sample messages of one logged record.
struct SampleMessages {
  msg::Tracking tracking;
  msg::Estimates estimates;
  msg::Disturbances disturbances;
  msg::Errors errors;
  msg::Torques torques;
  msg::Surfaces surfaces;
  msg::Latency latency;
};

/// The values series.csv writes for `record` (RunCsvWriter): the estimate is the feedback
/// observer's (record.observer.feedback); a record without its command (command_received false)
/// has NaN estimate, u and s and torque_saturated 0, whatever the record holds there; the
/// reference, the truth and what was applied are the record's. The latency fields are the log's:
/// loop_round_trip_ns −1 (never) is NaN, the counts are the plant's cumulative ones.
SampleMessages sample_messages(const SampleRecord& record, const exo_msgs::SampleLog& log) noexcept;

/// The histogram's summary() (samples, p50, p99, max) and its non-empty buckets, upper edge in µs.
/// When more buckets are non-empty than LoopHistogram::max_bins, runs of 2, 4, 8, … adjacent
/// buckets are merged until they fit. Values past the histogram's range (overflow()) are a last
/// bin whose upper edge is the exact maximum.
msg::LoopHistogram loop_histogram_message(const LatencyHistogram& histogram, double t_s) noexcept;

/// "STARTING", "RUNNING", "FINISHED", "FAILED" ("UNKNOWN" for any other value).
std::string_view process_state_name(exo_msgs::ProcessState state) noexcept;

/// The status fields of the Status channel; role = process_name, up to its NUL.
msg::Status status_message(const exo_msgs::ProcessStatus& status) noexcept;

/// What the Monitor channel reports: the monitor's own counts and the live server's.
struct MonitorLiveCounters {
  std::uint64_t rows = 0;              ///< records logged
  std::uint64_t samples_lost = 0;      ///< records the monitor never received
  std::uint64_t expected_samples = 0;  ///< the run's sample count
  std::uint64_t live_clients = 0;      ///< LiveServerCounters::clients_connected
  std::uint64_t live_dropped_decimated = 0;
  std::uint64_t live_dropped_backpressure = 0;
  std::uint64_t live_stall_disconnects = 0;
  std::uint64_t live_messages_sent = 0;

  /// Copies the live_* counts from the server's.
  void set_server_counters(const LiveServerCounters& server) noexcept {
    live_clients = server.clients_connected;
    live_dropped_decimated = server.dropped_decimated;
    live_dropped_backpressure = server.dropped_backpressure;
    live_stall_disconnects = server.stall_disconnects;
    live_messages_sent = server.messages_sent;
  }
};

msg::Monitor monitor_message(const MonitorLiveCounters& counters) noexcept;

}  // namespace exo::live
