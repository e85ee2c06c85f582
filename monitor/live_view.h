#pragma once
/// The monitor's live view: what it logs, as the live channels (docs/live_channels.md), to the
/// live server (exo-monitor --live: Foxglove Studio, Lichtblick, PlotJuggler, the dashboard) and
/// into run.mcap as derived channels, so a layout that shows a live run shows its file too.
/// Off the control path: on_record() runs on the monitor's loop as it logs each record, encodes
/// into fixed buffers and hands the messages to the server's ring (never waiting for a client:
/// components/live_server); the recorder writes the CDR forms.

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "live_channels/channel_codec.h"
#include "live_channels/channel_inputs.h"
#include "live_channels/live_publisher.h"
#include "live_server/live_server.h"
#include "monitor_core.h"
#include "process_support/transport.h"
#include "run_recorder.h"

namespace exo {

class LiveView final : public RecordListener {
 public:
  using Clock = std::chrono::steady_clock;
  /// `server` null: no live server; `recorder` null: no derived channels in a recording. Neither
  /// is owned. Throws what LivePublisher's construction throws.
  LiveView(live::LiveServer* server, RunRecorder* recorder, double sample_period_s, std::uint64_t expected_samples);

  void on_record(const exo_msgs::SampleLog& log, const SampleRecord& record) noexcept override;
  /// Once per loop pass: about once a second the loop round-trip histogram and the monitor's
  /// counts; the statuses one role per pass at most every 50 ms (the server sends a client only
  /// the newest sample of a channel per interval, so four statuses at once would show one).
  void poll(Clock::time_point now, const PeerDirectory& peers, const MonitorState& state);
  /// Publishes the histogram and the counts now (the run's end; the statuses keep their pace).
  void flush(const MonitorState& state);
  /// Whether there is a live server (else only run.mcap's derived channels).
  [[nodiscard]] bool serving() const noexcept { return server_ != nullptr; }
  /// "N clients (M ever), K messages sent, ... dropped": the closing line's figures.
  [[nodiscard]] std::string describe() const;

 private:
  void publish_counts(const MonitorState& state);
  /// The message's CDR form into run.mcap, on its live channel's recorded channel.
  template <class M>
  void record(const M& message, std::int64_t timestamp_ns) noexcept {
    if (recorder_ == nullptr || !recorder_->ok()) return;
    const std::size_t bytes = live::encode_cdr(message, std::span<std::byte>(buffer_));
    if (bytes > 0) recorder_->record_derived(recorded_[live::channel_index_v<M>], timestamp_ns, {buffer_.data(), bytes});
  }
  void publish_status(const exo_msgs::ProcessStatus& status);

  live::LiveServer* server_;
  RunRecorder* recorder_;
  std::optional<live::LivePublisher> publisher_;
  live::SampleDecimation decimation_;
  std::uint64_t expected_samples_;
  std::array<std::uint16_t, live::channel_count> recorded_{};  ///< run.mcap channel of each live channel (cdr)
  std::array<std::byte, live::LivePublisher::buffer_bytes> buffer_{};
  double newest_t_s_ = 0.0;
  Clock::time_point next_counts_{};
  Clock::time_point next_status_{};
  std::size_t next_role_ = 0;
};

}  // namespace exo
