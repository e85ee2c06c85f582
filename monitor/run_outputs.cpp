#include "run_outputs.h"

namespace exo {

RunOutputs::RunOutputs(MonitorCore& core, const Scenario& scenario, live::LiveServer* server,
                       const std::optional<RecordingOptions>& recording, const RecordedRun& run) {
  if (recording) recorder_.emplace(*recording, run);
  if (server == nullptr && !recorder_) return;
  live_.emplace(server, recorder(), scenario.sample_period_s(), scenario.sample_count());
  core.set_record_listener(&*live_);
}

}  // namespace exo
