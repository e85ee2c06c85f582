#include "monitor_intake.h"

#include <fmt/format.h>

#include "cdr_codec.h"
#include "dds_node/reactive_node.h"

namespace exo {

MonitorIntake::MonitorIntake(dds::DdsParticipant& participant, NodePresence& presence, const char* profile, bool record)
    : participant_(participant),
      presence_(presence),
      record_(record),
      logs_(participant, profile, [this](const exo_msgs::SampleLogBatch& b, const SampleSource& source) {
        if (logging_stopped_.load(std::memory_order_relaxed)) return;
        SourcedBatch sourced{b, source, {}, dds::dispatched_source_timestamp_ns()};
        if (record_) {
          const auto wire = dds::captured_wire_bytes();
          sourced.wire.assign(wire.begin(), wire.end());
        }
        batches_.push(sourced);
      }) {
  if (!record_) return;
  presence_.set_status_tap([this](const exo_msgs::ProcessStatus& status, const SampleSource& source) {
    if (!running_.load(std::memory_order_relaxed)) return;
    const auto wire = dds::captured_wire_bytes();
    // A status is a plain type: over data-sharing Fast DDS copies it without a decode, so nothing
    // was captured. Its CDR is then its own encoding, the same bytes (plain: the memory layout is
    // the CDR layout).
    statuses_.push({wire.empty() ? cdr_encode(status) : std::vector<std::byte>(wire.begin(), wire.end()), source,
                    dds::dispatched_source_timestamp_ns()});
  });
}

MonitorIntake::~MonitorIntake() {
  if (record_) presence_.set_status_tap({});  // the tap uses this object's mailbox
}

MonitorIntake::PlantPin MonitorIntake::pin_plant(std::chrono::nanoseconds timeout) {
  PlantPin pin;
  if (!logs_.wait_for_matched(1, timeout)) {
    pin.timed_out = pin.report_failed = true;
    pin.refused = fmt::format("exo-plant did not match within {} s on {}{}",
                              std::chrono::duration<double>(timeout).count(), participant_.where(),
                              participant_.unmatched_hint());
    return pin;
  }
  // Exactly one plant, pinned: its log writer's batches and its participant's statuses only.
  pin.refused = detail::exactly_one(logs_.matched_writers(), "writers",
                                    dds::TopicTraits<exo_msgs::SampleLogBatch>::topic_name, pin.plant,
                                    participant_.device());
  if (pin.refused) {
    pin.report_failed = true;
    return pin;
  }
  presence_.trust("plant", pin.plant);
  // A second monitor would hold a lockstep run (the plant's log is lossless to every reader):
  // refused like a second control process, before it reports RUNNING.
  pin.refused = second_system_on_domain(presence_, "monitor", "exo-monitor", "plant");
  if (pin.refused) return pin;
  std::vector<SourcedBatch> early;
  batches_.drain(early);
  if (!early.empty()) {
    pin.refused = fmt::format(
        "the matched plant's sample log already runs (seq {} came before this monitor was ready): it is another "
        "run's. Refusing to start",
        early.front().batch.samples().empty() ? 0 : early.front().batch.samples().front().truth().seq());
  }
  return pin;
}

}  // namespace exo
