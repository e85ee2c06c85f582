#pragma once
/// exo-monitor's loop once it is RUNNING, behind the transport interface (no Fast DDS): drain the
/// batches the listener queued -> MonitorCore -> live line and end-of-run check, then the wait for
/// the peers' final statuses, the run folder and the exit code. exo_monitor_main.cpp wires DDS to it.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "batch_mailbox.h"
#include "exo_msgs/exo.h"
#include "monitor_core.h"
#include "process_support/transport.h"
#include "live_view.h"
#include "run_recorder.h"

namespace exo {

/// A sample-log batch with the writer it came from, as the listener queues it.
struct SourcedBatch {
  exo_msgs::SampleLogBatch batch;
  SampleSource source;
  std::vector<std::byte> wire;  ///< its payload as received, for run.mcap (empty without a recorder)
  std::int64_t publish_ns = 0;  ///< the writer's source timestamp
};

/// A process status as received, for run.mcap.
struct ReceivedStatus {
  std::vector<std::byte> wire;
  SampleSource source;
  std::int64_t publish_ns = 0;
};

/// What the operator's e-stop adds to the loop (monitor_estop.h implements it over DDS).
class MonitorLoopHooks {
 public:
  virtual ~MonitorLoopHooks() = default;
  /// Every batch from the matched plant, after the core logged it.
  virtual void on_batch(const exo_msgs::SampleLogBatch& batch) = 0;
  /// Once per loop pass.
  virtual void poll(const PeerDirectory& peers) = 0;
  /// A request it could not write (the run then ends with exit_codes::io_error).
  [[nodiscard]] virtual bool failed() const noexcept = 0;
};

struct MonitorRun {
  MonitorCore& core;
  PeerDirectory& peers;
  Mailbox<SourcedBatch>& batches;
  /// Set at series.csv's first failed write: the listener then drops batches (still taking them,
  /// so a lockstep plant is never held by a monitor that stopped logging) and nothing piles up.
  std::atomic<bool>& logging_stopped;
  MonitorLoopHooks* hooks = nullptr;  ///< null: no e-stop options
  SampleSource plant;                 ///< the plant's log writer matched at start
  std::filesystem::path folder;
  int domain_id = 0;
  std::string realtime_settings;
  RunRecorder* recorder = nullptr;              ///< null: no run.mcap
  Mailbox<ReceivedStatus>* statuses = nullptr;  ///< what the status tap queued, for the recorder
  LiveView* live = nullptr;                     ///< null: no live view (and no derived channels)
};

/// Runs until the run ends (the plant's end, its loss, a stop signal or a failed write), writes the
/// run folder and returns the process's exit code (components/process_support/exit_codes.h).
int run_monitor(const MonitorRun& run, std::ostream& out, std::ostream& err);

}  // namespace exo
