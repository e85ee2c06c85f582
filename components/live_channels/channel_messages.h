#pragma once
/// The channels exo-monitor publishes live (docs/live_channels.md): one struct per message, each
/// declaring its fields once in Serialize() (as configuration structs do, serialize/field.h), in
/// wire order, units in the names. Everything else is derived from that one list: the ros2msg
/// and JSON Schema texts, the CDR and JSON encoders (channel_codec.h), the channel table
/// (channel_table.h). Every channel exists twice on the live server:
///
///   /exo/<name>        "cdr"  with the ros2msg schema "exo_live/msg/<Name>"   (PlotJuggler, Foxglove)
///   /exo/<name>/json   "json" with the JSON Schema   "exo_live/<Name>"        (browsers)
///
/// Field types: std::uint64_t (uint64), std::int64_t (int64), double (float64), std::uint8_t
/// (uint8, also for flags), BoundedString<N> (string), BoundedArray<double|std::uint64_t, N>
/// (float64[] | uint64[]). A NaN double means unknown (JSON null). Fixed capacity throughout: a
/// message is filled and encoded without allocating.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <tuple>
#include <type_traits>

#include "serialize/field.h"

namespace exo::live {

/// A channel's two names: `name` in the topic (/exo/<name>), `type_name` in the schema names.
struct ChannelName {
  std::string_view name;
  std::string_view type_name;
};

/// A string of at most N bytes, stored inline (ros2msg `string`). Longer input is truncated.
template <std::size_t N>
struct BoundedString {
  static constexpr std::size_t capacity = N;
  std::array<char, N> chars{};
  std::size_t size = 0;

  void assign(std::string_view text) noexcept {
    size = std::min(text.size(), N);
    std::copy_n(text.data(), size, chars.data());
  }
  [[nodiscard]] std::string_view view() const noexcept { return {chars.data(), size}; }
};

/// At most N values, stored inline (ros2msg `T[]`: an unbounded sequence on the wire).
template <typename T, std::size_t N>
struct BoundedArray {
  using value_type = T;
  static constexpr std::size_t capacity = N;
  std::array<T, N> values{};
  std::size_t size = 0;

  /// Appends a value; false (and nothing changes) when full.
  bool push_back(T value) noexcept {
    if (size == N) return false;
    values[size++] = value;
    return true;
  }
};

namespace msg {

/// Joint angles against their reference; e = x − x_ref.
struct Tracking {
  static constexpr ChannelName channel{"tracking", "Tracking"};
  std::uint64_t k = 0;
  double t_s = 0.0;
  double x1_ref_rad = 0.0, x1_rad = 0.0, e1_rad = 0.0;
  double x3_ref_rad = 0.0, x3_rad = 0.0, e3_rad = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("k", k));
    a->Visit(field("t_s", t_s));
    a->Visit(field("x1_ref_rad", x1_ref_rad));
    a->Visit(field("x1_rad", x1_rad));
    a->Visit(field("e1_rad", e1_rad));
    a->Visit(field("x3_ref_rad", x3_ref_rad));
    a->Visit(field("x3_rad", x3_rad));
    a->Visit(field("e3_rad", e3_rad));
  }
};

/// The true state and the estimate the controller used (the feedback observer's).
struct Estimates {
  static constexpr ChannelName channel{"estimates", "Estimates"};
  std::uint64_t k = 0;
  double t_s = 0.0;
  double x1_rad = 0.0, x2_rad_s = 0.0, x3_rad = 0.0, x4_rad_s = 0.0;
  double x1_hat_rad = 0.0, x2_hat_rad_s = 0.0, x3_hat_rad = 0.0, x4_hat_rad_s = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("k", k));
    a->Visit(field("t_s", t_s));
    a->Visit(field("x1_rad", x1_rad));
    a->Visit(field("x2_rad_s", x2_rad_s));
    a->Visit(field("x3_rad", x3_rad));
    a->Visit(field("x4_rad_s", x4_rad_s));
    a->Visit(field("x1_hat_rad", x1_hat_rad));
    a->Visit(field("x2_hat_rad_s", x2_hat_rad_s));
    a->Visit(field("x3_hat_rad", x3_hat_rad));
    a->Visit(field("x4_hat_rad_s", x4_hat_rad_s));
  }
};

/// The true total disturbance and the feedback observer's estimate of it.
struct Disturbances {
  static constexpr ChannelName channel{"disturbances", "Disturbances"};
  std::uint64_t k = 0;
  double t_s = 0.0;
  double d1_Nm = 0.0, d2_Nm = 0.0, d1_hat_Nm = 0.0, d2_hat_Nm = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("k", k));
    a->Visit(field("t_s", t_s));
    a->Visit(field("d1_Nm", d1_Nm));
    a->Visit(field("d2_Nm", d2_Nm));
    a->Visit(field("d1_hat_Nm", d1_hat_Nm));
    a->Visit(field("d2_hat_Nm", d2_hat_Nm));
  }
};

/// The monitor's derived errors of one record, as its summary's metrics take them: tracking
/// e = x − x_ref, and the feedback observer's state and disturbance errors x̂ − x, d̂ − d.
struct Errors {
  static constexpr ChannelName channel{"errors", "Errors"};
  std::uint64_t k = 0;
  double t_s = 0.0;
  double e1_rad = 0.0, e3_rad = 0.0;
  double x1_error_rad = 0.0, x2_error_rad_s = 0.0, x3_error_rad = 0.0, x4_error_rad_s = 0.0;
  double d1_error_Nm = 0.0, d2_error_Nm = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("k", k));
    a->Visit(field("t_s", t_s));
    a->Visit(field("e1_rad", e1_rad));
    a->Visit(field("e3_rad", e3_rad));
    a->Visit(field("x1_error_rad", x1_error_rad));
    a->Visit(field("x2_error_rad_s", x2_error_rad_s));
    a->Visit(field("x3_error_rad", x3_error_rad));
    a->Visit(field("x4_error_rad_s", x4_error_rad_s));
    a->Visit(field("d1_error_Nm", d1_error_Nm));
    a->Visit(field("d2_error_Nm", d2_error_Nm));
  }
};

/// The commanded torque u_k and what the plant's safety chain applied over [t_k, t_{k+1}].
struct Torques {
  static constexpr ChannelName channel{"torques", "Torques"};
  std::uint64_t k = 0;
  double t_s = 0.0;
  double u1_Nm = 0.0, u2_Nm = 0.0, applied_u1_Nm = 0.0, applied_u2_Nm = 0.0;
  std::uint8_t torque_saturated = 0;
  std::uint8_t safe_stage = 0;  ///< SafeStage: 0 normal, 1 hold, 2 damping, 3 off

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("k", k));
    a->Visit(field("t_s", t_s));
    a->Visit(field("u1_Nm", u1_Nm));
    a->Visit(field("u2_Nm", u2_Nm));
    a->Visit(field("applied_u1_Nm", applied_u1_Nm));
    a->Visit(field("applied_u2_Nm", applied_u2_Nm));
    a->Visit(field("torque_saturated", torque_saturated));
    a->Visit(field("safe_stage", safe_stage));
  }
};

/// The controller's sliding surfaces s_k.
struct Surfaces {
  static constexpr ChannelName channel{"surfaces", "Surfaces"};
  std::uint64_t k = 0;
  double t_s = 0.0;
  double s1_rad_s = 0.0, s2_rad_s = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("k", k));
    a->Visit(field("t_s", t_s));
    a->Visit(field("s1_rad_s", s1_rad_s));
    a->Visit(field("s2_rad_s", s2_rad_s));
  }
};

/// The plant's loop timing in one record (its clock alone); the counts are cumulative.
struct Latency {
  static constexpr ChannelName channel{"latency", "Latency"};
  std::uint64_t k = 0;
  double t_s = 0.0;
  double loop_round_trip_us = 0.0;  ///< NaN: no command for this sample
  std::uint8_t command_received = 0;
  std::uint8_t command_on_time = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t watchdog_trips = 0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("k", k));
    a->Visit(field("t_s", t_s));
    a->Visit(field("loop_round_trip_us", loop_round_trip_us));
    a->Visit(field("command_received", command_received));
    a->Visit(field("command_on_time", command_on_time));
    a->Visit(field("deadline_misses", deadline_misses));
    a->Visit(field("watchdog_trips", watchdog_trips));
  }
};

/// The run's loop round trips so far: percentiles as LatencyHistogram::summary() gives them and
/// its non-empty buckets, adjacent ones merged when there are more than fit (channel_inputs.h).
struct LoopHistogram {
  static constexpr ChannelName channel{"loop_histogram", "LoopHistogram"};
  static constexpr std::size_t max_bins = 64;
  double t_s = 0.0;  ///< of the newest record
  std::uint64_t samples = 0;
  double p50_us = 0.0, p99_us = 0.0, max_us = 0.0;
  BoundedArray<double, max_bins> bin_upper_us;  ///< each bin's upper edge; it starts at the previous one's
  BoundedArray<std::uint64_t, max_bins> counts;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("t_s", t_s));
    a->Visit(field("samples", samples));
    a->Visit(field("p50_us", p50_us));
    a->Visit(field("p99_us", p99_us));
    a->Visit(field("max_us", max_us));
    a->Visit(field("bin_upper_us", bin_upper_us));
    a->Visit(field("counts", counts));
  }
};

/// One process's newest exo_msgs::ProcessStatus.
struct Status {
  static constexpr ChannelName channel{"status", "Status"};
  BoundedString<32> role;               ///< "plant", "observer", "controller", "monitor"
  BoundedString<16> state;              ///< STARTING, RUNNING, FINISHED, FAILED
  BoundedString<64> realtime_settings;  ///< the real-time options in effect
  std::int64_t pid = 0;
  std::uint64_t samples_processed = 0, deadline_misses = 0, lost_samples = 0, watchdog_trips = 0;
  std::uint64_t failed_writes = 0, foreign_inputs = 0;
  std::uint8_t safe_stage = 0;
  std::uint8_t estop_engaged = 0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("role", role));
    a->Visit(field("state", state));
    a->Visit(field("realtime_settings", realtime_settings));
    a->Visit(field("pid", pid));
    a->Visit(field("samples_processed", samples_processed));
    a->Visit(field("deadline_misses", deadline_misses));
    a->Visit(field("lost_samples", lost_samples));
    a->Visit(field("watchdog_trips", watchdog_trips));
    a->Visit(field("failed_writes", failed_writes));
    a->Visit(field("foreign_inputs", foreign_inputs));
    a->Visit(field("safe_stage", safe_stage));
    a->Visit(field("estop_engaged", estop_engaged));
  }
};

/// The monitor's own counts and the live server's.
struct Monitor {
  static constexpr ChannelName channel{"monitor", "Monitor"};
  std::uint64_t rows = 0;  ///< records logged
  std::uint64_t samples_lost = 0, expected_samples = 0;
  std::uint64_t live_clients = 0, live_dropped_decimated = 0, live_dropped_backpressure = 0;
  std::uint64_t live_stall_disconnects = 0, live_messages_sent = 0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(field("rows", rows));
    a->Visit(field("samples_lost", samples_lost));
    a->Visit(field("expected_samples", expected_samples));
    a->Visit(field("live_clients", live_clients));
    a->Visit(field("live_dropped_decimated", live_dropped_decimated));
    a->Visit(field("live_dropped_backpressure", live_dropped_backpressure));
    a->Visit(field("live_stall_disconnects", live_stall_disconnects));
    a->Visit(field("live_messages_sent", live_messages_sent));
  }
};

}  // namespace msg

/// The channels, in the order they are registered: one message per logged record, then the
/// periodic ones.
using SampleChannels = std::tuple<msg::Tracking, msg::Estimates, msg::Disturbances, msg::Errors, msg::Torques,
                                  msg::Surfaces, msg::Latency>;
using PeriodicChannels = std::tuple<msg::LoopHistogram, msg::Status, msg::Monitor>;
using AllChannels = std::tuple<msg::Tracking, msg::Estimates, msg::Disturbances, msg::Errors, msg::Torques,
                               msg::Surfaces, msg::Latency, msg::LoopHistogram, msg::Status, msg::Monitor>;

/// The index of message type M in AllChannels.
template <typename M, typename Tuple = AllChannels>
struct channel_index;
template <typename M, typename... Ms>
struct channel_index<M, std::tuple<Ms...>> {
  static constexpr std::size_t value = [] {
    constexpr std::array<bool, sizeof...(Ms)> same{std::is_same_v<M, Ms>...};
    return static_cast<std::size_t>(std::find(same.begin(), same.end(), true) - same.begin());
  }();
  static_assert(value < sizeof...(Ms), "not a channel message");
};
template <typename M>
inline constexpr std::size_t channel_index_v = channel_index<M>::value;
inline constexpr std::size_t channel_count = std::tuple_size_v<AllChannels>;

}  // namespace exo::live
