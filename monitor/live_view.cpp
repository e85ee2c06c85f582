#include "live_view.h"

#include <fmt/format.h>

#include "live_channels/channel_table.h"
#include "peer_snapshot.h"

namespace exo {

namespace {
constexpr std::chrono::seconds counts_period{1};
constexpr std::chrono::milliseconds status_spacing{50};
}  // namespace

LiveView::LiveView(live::LiveServer* server, RunRecorder* recorder, double sample_period_s,
                   std::uint64_t expected_samples)
    : server_(server), recorder_(recorder), decimation_(sample_period_s), expected_samples_(expected_samples) {
  if (server_ != nullptr) publisher_.emplace(*server_, sample_period_s);
  if (recorder_ != nullptr) {
    const auto table = live::channel_table();
    for (std::size_t i = 0; i < table.size() && i < recorded_.size(); ++i) {
      const auto& c = table[i];
      recorded_[i] = recorder_->add_derived_channel(c.cdr_topic, "cdr", c.ros2msg_schema_name, "ros2msg", c.ros2msg_schema);
    }
  }
}

void LiveView::on_record(const exo_msgs::SampleLog& log, const SampleRecord& record) noexcept {
  newest_t_s_ = record.t_s;
  if (!decimation_.publishes(record.k)) return;
  if (publisher_) (void)publisher_->publish_sample(record, log);
  if (recorder_ == nullptr || !recorder_->ok()) return;
  const live::SampleMessages m = live::sample_messages(record, log);
  const auto stamp = static_cast<std::int64_t>(live::timestamp_ns(record.t_s));
  this->record(m.tracking, stamp);
  this->record(m.estimates, stamp);
  this->record(m.disturbances, stamp);
  this->record(m.errors, stamp);
  this->record(m.torques, stamp);
  this->record(m.surfaces, stamp);
  this->record(m.latency, stamp);
}

void LiveView::publish_counts(const MonitorState& state) {
  const live::msg::LoopHistogram histogram = live::loop_histogram_message(state.latency.loop, newest_t_s_);
  live::MonitorLiveCounters counts;
  counts.rows = state.rows;
  counts.samples_lost = state.sequencer.lost();
  counts.expected_samples = expected_samples_;
  if (server_ != nullptr) counts.set_server_counters(server_->counters());
  const live::msg::Monitor monitor = live::monitor_message(counts);
  const auto stamp = live::timestamp_ns(newest_t_s_);
  if (publisher_) {
    (void)publisher_->publish(histogram, stamp);
    (void)publisher_->publish(monitor, stamp);
  }
  record(histogram, static_cast<std::int64_t>(stamp));
  record(monitor, static_cast<std::int64_t>(stamp));
}

void LiveView::publish_status(const exo_msgs::ProcessStatus& status) {
  // The recording has the statuses as received (exo/process_status): only the live view here.
  if (publisher_) (void)publisher_->publish_status(status, newest_t_s_);
}

void LiveView::poll(Clock::time_point now, const PeerDirectory& peers, const MonitorState& state) {
  if (now >= next_counts_) {
    publish_counts(state);
    next_counts_ = now + counts_period;
  }
  if (publisher_ && now >= next_status_) {
    const std::string_view role = PeerSnapshot::roles[next_role_];
    next_role_ = (next_role_ + 1) % PeerSnapshot::roles.size();
    if (const auto status = peers.latest(role)) publish_status(*status);
    next_status_ = now + status_spacing;
  }
}

void LiveView::flush(const MonitorState& state) { publish_counts(state); }

std::string LiveView::describe() const {
  if (server_ == nullptr) return "no live server";
  const live::LiveServerCounters c = server_->counters();
  return fmt::format(
      "{} client(s) now, {} in all ({} refused), {} messages sent; dropped: {} by decimation, {} to "
      "backpressure, {} at intake; {} stalled client(s) disconnected",
      c.clients_connected, c.clients_accepted, c.handshakes_refused, c.messages_sent, c.dropped_decimated,
      c.dropped_backpressure, c.dropped_intake_full, c.stall_disconnects);
}

}  // namespace exo
