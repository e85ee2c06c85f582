#pragma once
/// Publishes the live channels (docs/live_channels.md) on a LiveServer: registers every channel in
/// both encodings at construction, then encodes each message into fixed member buffers and hands
/// it to LiveServer::publish() with the run's own time t_s as the timestamp (ns). Nothing here
/// allocates after construction; the calls are for one thread (the monitor's intake), as the
/// buffers are the object's.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "live_channels/channel_codec.h"
#include "live_channels/channel_inputs.h"
#include "live_channels/channel_messages.h"
#include "live_server/live_server.h"

namespace exo::live {

/// Which records go live: every one up to max_rate_hz, every n-th above, n = ⌈(1/Ts)/max_rate_hz⌉,
/// chosen by k (k mod n = 0) so that a live run and its replay publish the same records.
class SampleDecimation {
 public:
  static constexpr double max_rate_hz = 1000.0;
  /// Throws std::invalid_argument naming sample_period_s if it is not finite and > 0.
  explicit SampleDecimation(double sample_period_s);
  [[nodiscard]] std::uint64_t every() const noexcept { return every_; }
  [[nodiscard]] bool publishes(std::uint64_t k) const noexcept { return k % every_ == 0; }

 private:
  std::uint64_t every_;
};

/// The message timestamp of run time t_s: t_s in ns, rounded; 0 for a negative or non-finite t_s.
std::uint64_t timestamp_ns(double t_s) noexcept;

struct LivePublisherCounters {
  std::uint64_t records_published = 0;  ///< records whose six channels were handed to the server
  std::uint64_t records_decimated = 0;  ///< records SampleDecimation left out
  std::uint64_t encode_failures = 0;    ///< messages longer than the buffers (not expected: sized for the worst case)
  std::uint64_t publish_refused = 0;    ///< messages LiveServer::publish() refused (ring full, too long)
};

class LivePublisher {
 public:
  /// The buffers' size: every channel's longest message fits (tested), and so does
  /// LiveServerOptions::max_payload_bytes' default.
  static constexpr std::size_t buffer_bytes = 4096;

  /// Registers the 2 × channel_count channels on `server` (which must outlive this). Throws what
  /// LiveServer::add_channel throws (std::length_error past its max_channels), and
  /// std::invalid_argument for a bad sample_period_s.
  LivePublisher(LiveServer& server, double sample_period_s);

  /// The six per-sample channels of one logged record (sample_messages()), if the decimation
  /// publishes record.k. False if a message was refused or did not fit (counted).
  bool publish_sample(const SampleRecord& record, const exo_msgs::SampleLog& log) noexcept;
  /// The loop round trips so far; t_s is that of the newest record.
  bool publish_histogram(const LatencyHistogram& loop, double t_s) noexcept;
  /// One process's status, stamped with the newest record's t_s.
  bool publish_status(const exo_msgs::ProcessStatus& status, double t_s) noexcept;
  /// The monitor's counts, stamped with the newest record's t_s.
  bool publish_monitor(const MonitorLiveCounters& counters, double t_s) noexcept;

  /// Encodes and publishes one message on its two channels.
  template <typename M>
  bool publish(const M& message, std::uint64_t timestamp_ns) noexcept;

  [[nodiscard]] const SampleDecimation& decimation() const noexcept { return decimation_; }
  [[nodiscard]] const LivePublisherCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] ChannelId cdr_channel(std::size_t index) const noexcept { return cdr_channels_[index]; }
  [[nodiscard]] ChannelId json_channel(std::size_t index) const noexcept { return json_channels_[index]; }

 private:
  bool hand_over(ChannelId channel, std::uint64_t timestamp_ns, const std::byte* data, std::size_t bytes) noexcept;

  LiveServer& server_;
  SampleDecimation decimation_;
  std::array<ChannelId, channel_count> cdr_channels_{};
  std::array<ChannelId, channel_count> json_channels_{};
  LivePublisherCounters counters_;
  std::array<std::byte, buffer_bytes> cdr_buffer_{};
  std::array<char, buffer_bytes> json_buffer_{};
};

template <typename M>
bool LivePublisher::publish(const M& message, std::uint64_t timestamp_ns) noexcept {
  constexpr std::size_t index = channel_index_v<M>;
  const std::size_t cdr_bytes = encode_cdr(message, std::span<std::byte>(cdr_buffer_));
  const bool cdr_ok = hand_over(cdr_channels_[index], timestamp_ns, cdr_buffer_.data(), cdr_bytes);
  const std::size_t json_bytes = encode_json(message, std::span<char>(json_buffer_));
  const bool json_ok = hand_over(json_channels_[index], timestamp_ns,
                                 reinterpret_cast<const std::byte*>(json_buffer_.data()), json_bytes);
  return cdr_ok && json_ok;
}

}  // namespace exo::live
