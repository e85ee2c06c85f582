#pragma once
/// What a live run writes beside series.csv and summary.json, attached to its MonitorCore:
/// run.mcap (run_recorder.h) and the live view (live_view.h), which also puts the derived
/// channels into run.mcap. Either may be absent.

#include <optional>

#include "live_server/live_server.h"
#include "live_view.h"
#include "monitor_core.h"
#include "run_recorder.h"

namespace exo {

class RunOutputs {
 public:
  /// Creates run.mcap if `recording` is given (throws what RunRecorder throws) and, with a server
  /// or a recording, the live view, as `core`'s record listener. `server` is not owned.
  RunOutputs(MonitorCore& core, const Scenario& scenario, live::LiveServer* server,
             const std::optional<RecordingOptions>& recording, const RecordedRun& run);
  RunOutputs(const RunOutputs&) = delete;
  RunOutputs& operator=(const RunOutputs&) = delete;

  [[nodiscard]] RunRecorder* recorder() noexcept { return recorder_ ? &*recorder_ : nullptr; }
  [[nodiscard]] LiveView* live() noexcept { return live_ ? &*live_ : nullptr; }

 private:
  std::optional<RunRecorder> recorder_;
  std::optional<LiveView> live_;  // after the recorder: it writes into it
};

}  // namespace exo
