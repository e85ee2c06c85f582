#pragma once
/// exo-monitor's DDS side: the plant's sample log reader (with each batch's wire bytes when the
/// run is recorded) and the status tap, queueing both for the monitor's loop (monitor_run.h), and
/// the start checks on the matched plant. Everything here runs on Fast DDS's listener threads or
/// before the run; the loop itself is run_monitor()'s.

#include <atomic>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "batch_mailbox.h"
#include "dds_node/node.h"
#include "dds_transport/endpoint.h"
#include "dds_transport/exo_types.h"
#include "dds_transport/wire_capture.h"
#include "monitor_run.h"

namespace exo {

class MonitorIntake {
 public:
  /// Subscribes to the sample log with `profile`; with `record`, keeps each batch's and (through
  /// `presence`'s tap) each status's bytes, from mark_running() on.
  MonitorIntake(dds::DdsParticipant& participant, NodePresence& presence, const char* profile, bool record);
  ~MonitorIntake();
  MonitorIntake(const MonitorIntake&) = delete;
  MonitorIntake& operator=(const MonitorIntake&) = delete;

  /// The plant this monitor logs, or why it does not start.
  struct PlantPin {
    SampleSource plant;
    std::optional<std::string> refused;
    bool timed_out = false;     ///< no plant matched within the timeout
    bool report_failed = false;  ///< this monitor's own failure (no plant, several): say FAILED
  };
  /// Waits for the plant's log writer; then exactly one must be there, of this device, with no
  /// second system on the domain and no batch come yet (a plant logs only once its monitor is
  /// RUNNING: an earlier batch is another run's). Pins and trusts the plant.
  PlantPin pin_plant(std::chrono::nanoseconds timeout);
  /// From here on the statuses are kept too (the batches are the run's from the start).
  void mark_running() noexcept { running_.store(true); }

  Mailbox<SourcedBatch>& batches() noexcept { return batches_; }
  Mailbox<ReceivedStatus>& statuses() noexcept { return statuses_; }
  std::atomic<bool>& logging_stopped() noexcept { return logging_stopped_; }

 private:
  dds::DdsParticipant& participant_;
  NodePresence& presence_;
  const bool record_;
  Mailbox<SourcedBatch> batches_;
  Mailbox<ReceivedStatus> statuses_;
  std::atomic<bool> logging_stopped_{false};  // MonitorRun::logging_stopped
  std::atomic<bool> running_{false};
  dds::Reader<exo_msgs::SampleLogBatch, dds::WireCapturing<exo_msgs::SampleLogBatchPubSubType>> logs_;
};

}  // namespace exo
