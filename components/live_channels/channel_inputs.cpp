#include "live_channels/channel_inputs.h"

#include <algorithm>
#include <cstring>
#include <limits>

namespace exo::live {

SampleMessages sample_messages(const SampleRecord& r, const exo_msgs::SampleLog& log) noexcept {
  constexpr double unknown = std::numeric_limits<double>::quiet_NaN();
  const bool commanded = r.command_received;
  const Vec2& ref = r.control.reference.position_rad;
  const Vec4& x = r.plant.x;
  const StateEstimate& e = r.observer.feedback;
  SampleMessages m;

  m.tracking = {r.k, r.t_s, ref(0), x(0), x(0) - ref(0), ref(1), x(2), x(2) - ref(1)};

  m.estimates = {r.k,      r.t_s,    x(0), x(1), x(2), x(3), commanded ? e.x_hat(0) : unknown,
                 commanded ? e.x_hat(1) : unknown, commanded ? e.x_hat(2) : unknown,
                 commanded ? e.x_hat(3) : unknown};

  m.disturbances = {r.k, r.t_s, r.plant.disturbance_Nm(0), r.plant.disturbance_Nm(1),
                    commanded ? e.d_hat(0) : unknown, commanded ? e.d_hat(1) : unknown};

  // NaN without a command: the estimate is unknown there, as in the summary's error metrics.
  m.errors = {r.k,
              r.t_s,
              m.tracking.e1_rad,
              m.tracking.e3_rad,
              m.estimates.x1_hat_rad - x(0),
              m.estimates.x2_hat_rad_s - x(1),
              m.estimates.x3_hat_rad - x(2),
              m.estimates.x4_hat_rad_s - x(3),
              m.disturbances.d1_hat_Nm - r.plant.disturbance_Nm(0),
              m.disturbances.d2_hat_Nm - r.plant.disturbance_Nm(1)};

  m.torques.k = r.k;
  m.torques.t_s = r.t_s;
  m.torques.u1_Nm = commanded ? r.control.torque_Nm(0) : unknown;
  m.torques.u2_Nm = commanded ? r.control.torque_Nm(1) : unknown;
  m.torques.applied_u1_Nm = r.applied.torque_Nm(0);
  m.torques.applied_u2_Nm = r.applied.torque_Nm(1);
  m.torques.torque_saturated = commanded && r.control.saturated ? 1 : 0;
  m.torques.safe_stage = static_cast<std::uint8_t>(r.applied.stage);

  m.surfaces = {r.k, r.t_s, commanded ? r.control.sliding_surface(0) : unknown,
                commanded ? r.control.sliding_surface(1) : unknown};

  m.latency.k = r.k;
  m.latency.t_s = r.t_s;
  m.latency.loop_round_trip_us =
      log.loop_round_trip_ns() < 0 ? unknown : static_cast<double>(log.loop_round_trip_ns()) / 1000.0;
  m.latency.command_received = log.command_received() ? 1 : 0;
  m.latency.command_on_time = log.command_on_time() ? 1 : 0;
  m.latency.deadline_misses = log.deadline_misses();
  m.latency.watchdog_trips = log.watchdog_trips();
  return m;
}

msg::LoopHistogram loop_histogram_message(const LatencyHistogram& h, double t_s) noexcept {
  msg::LoopHistogram m;
  m.t_s = t_s;
  const LatencySummary summary = h.summary();
  m.samples = summary.samples;
  m.p50_us = summary.p50_us;
  m.p99_us = summary.p99_us;
  m.max_us = summary.max_us;

  const bool overflow = h.overflow() > 0;
  const std::size_t bucket_bins = msg::LoopHistogram::max_bins - (overflow ? 1 : 0);
  // The smallest run of 2^j adjacent buckets (aligned) that leaves at most bucket_bins non-empty.
  std::uint64_t width = 1;
  for (;; width *= 2) {
    std::size_t non_empty = 0;
    for (std::uint64_t first = 0; first < LatencyHistogram::bucket_count; first += width) {
      const std::uint64_t end = std::min(first + width, LatencyHistogram::bucket_count);
      for (std::uint64_t b = first; b < end; ++b) {
        if (h.bucket_value_count(b) != 0) {
          ++non_empty;
          break;
        }
      }
    }
    if (non_empty <= bucket_bins || width >= LatencyHistogram::bucket_count) break;
  }
  for (std::uint64_t first = 0; first < LatencyHistogram::bucket_count; first += width) {
    const std::uint64_t end = std::min(first + width, LatencyHistogram::bucket_count);
    std::uint64_t count = 0;
    for (std::uint64_t b = first; b < end; ++b) count += h.bucket_value_count(b);
    if (count == 0) continue;
    m.bin_upper_us.push_back(static_cast<double>(LatencyHistogram::bucket_upper_ns(end - 1)) / 1000.0);
    m.counts.push_back(count);
  }
  if (overflow) {
    m.bin_upper_us.push_back(static_cast<double>(h.max_ns()) / 1000.0);
    m.counts.push_back(h.overflow());
  }
  return m;
}

std::string_view process_state_name(exo_msgs::ProcessState state) noexcept {
  switch (state) {
    case exo_msgs::PROCESS_STARTING:
      return "STARTING";
    case exo_msgs::PROCESS_RUNNING:
      return "RUNNING";
    case exo_msgs::PROCESS_FINISHED:
      return "FINISHED";
    case exo_msgs::PROCESS_FAILED:
      return "FAILED";
  }
  return "UNKNOWN";
}

namespace {
template <std::size_t N>
std::string_view up_to_nul(const std::array<char, N>& chars) noexcept {
  const auto end = std::find(chars.begin(), chars.end(), '\0');
  return {chars.data(), static_cast<std::size_t>(end - chars.begin())};
}
}  // namespace

msg::Status status_message(const exo_msgs::ProcessStatus& s) noexcept {
  msg::Status m;
  m.role.assign(up_to_nul(s.process_name()));
  m.state.assign(process_state_name(s.state()));
  m.realtime_settings.assign(up_to_nul(s.realtime_settings()));
  m.pid = s.pid();
  m.samples_processed = s.samples_processed();
  m.deadline_misses = s.deadline_misses();
  m.lost_samples = s.lost_samples();
  m.watchdog_trips = s.watchdog_trips();
  m.failed_writes = s.failed_writes();
  m.foreign_inputs = s.foreign_inputs();
  m.safe_stage = s.safe_stage();
  m.estop_engaged = s.estop_engaged() ? 1 : 0;
  return m;
}

msg::Monitor monitor_message(const MonitorLiveCounters& c) noexcept {
  return {c.rows,
          c.samples_lost,
          c.expected_samples,
          c.live_clients,
          c.live_dropped_decimated,
          c.live_dropped_backpressure,
          c.live_stall_disconnects,
          c.live_messages_sent};
}

}  // namespace exo::live
