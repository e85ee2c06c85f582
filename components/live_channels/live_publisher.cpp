#include "live_channels/live_publisher.h"

#include <cmath>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

#include "live_channels/channel_codec.h"

namespace exo::live {

namespace {
std::uint64_t records_per_publication(double sample_period_s) {
  if (!std::isfinite(sample_period_s) || sample_period_s <= 0.0) {
    throw std::invalid_argument(
        fmt::format("live channels: sample_period_s must be finite and > 0, got {}", sample_period_s));
  }
  const double ratio = 1.0 / (sample_period_s * SampleDecimation::max_rate_hz);
  // The tolerance keeps exactly 1 kHz (1/(0.001·1000) may round above 1) at every record.
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(ratio - 1e-9)));
}
}  // namespace

SampleDecimation::SampleDecimation(double sample_period_s) : every_(records_per_publication(sample_period_s)) {}

std::uint64_t timestamp_ns(double t_s) noexcept {
  if (!std::isfinite(t_s) || t_s <= 0.0) return 0;
  return static_cast<std::uint64_t>(std::llround(t_s * 1e9));
}

LivePublisher::LivePublisher(LiveServer& server, double sample_period_s)
    : server_(server), decimation_(sample_period_s) {
  [this]<typename... Ms>(std::tuple<Ms...>*) {
    ((cdr_channels_[channel_index_v<Ms>] =
          server_.add_channel(cdr_topic(Ms::channel), "cdr", ros2msg_schema_name(Ms::channel), "ros2msg",
                              ros2msg_schema<Ms>()),
      json_channels_[channel_index_v<Ms>] =
          server_.add_channel(json_topic(Ms::channel), "json", json_schema_name(Ms::channel), "jsonschema",
                              json_schema<Ms>())),
     ...);
  }(static_cast<AllChannels*>(nullptr));
}

bool LivePublisher::hand_over(ChannelId channel, std::uint64_t stamp_ns, const std::byte* data,
                              std::size_t bytes) noexcept {
  if (bytes == 0) {
    ++counters_.encode_failures;
    return false;
  }
  if (!server_.publish(channel, stamp_ns, std::span<const std::byte>(data, bytes))) {
    ++counters_.publish_refused;
    return false;
  }
  return true;
}

bool LivePublisher::publish_sample(const SampleRecord& record, const exo_msgs::SampleLog& log) noexcept {
  if (!decimation_.publishes(record.k)) {
    ++counters_.records_decimated;
    return true;
  }
  const SampleMessages m = sample_messages(record, log);
  const std::uint64_t stamp = timestamp_ns(record.t_s);
  bool ok = publish(m.tracking, stamp);
  ok = publish(m.estimates, stamp) && ok;
  ok = publish(m.disturbances, stamp) && ok;
  ok = publish(m.errors, stamp) && ok;
  ok = publish(m.torques, stamp) && ok;
  ok = publish(m.surfaces, stamp) && ok;
  ok = publish(m.latency, stamp) && ok;
  ++counters_.records_published;
  return ok;
}

bool LivePublisher::publish_histogram(const LatencyHistogram& loop, double t_s) noexcept {
  return publish(loop_histogram_message(loop, t_s), timestamp_ns(t_s));
}

bool LivePublisher::publish_status(const exo_msgs::ProcessStatus& status, double t_s) noexcept {
  return publish(status_message(status), timestamp_ns(t_s));
}

bool LivePublisher::publish_monitor(const MonitorLiveCounters& counters, double t_s) noexcept {
  return publish(monitor_message(counters), timestamp_ns(t_s));
}

}  // namespace exo::live
