#include "dds_plant_transport.h"

#include <thread>

#include "dds_node/reactive_node.h"
#include "dds_transport/process_names.h"
#include "realtime/clock.h"

namespace exo {

DdsPlantTransport::DdsPlantTransport(const NodeOptions& options, RunMode mode, const rt::RealtimeOptions& rt_options,
                                     const std::string& realtime_settings)
    : participant_(participant_options(process::plant, options)),
      measurements_(participant_, profiles_for(mode).control_writer),
      log_(participant_, profiles_for(mode).log_writer, mode == RunMode::lockstep, rt_options.cpu_affinity),
      commands_(participant_, profiles_for(mode).command_reader,
                [this](const exo_msgs::TorqueCommand& c, const SampleSource& source) { on_command(c, source); }),
      estops_(participant_, dds::profile::estop_reader, [this](const exo_msgs::EStopRequest& r) { on_estop(r); }),
      presence_(participant_, process::plant, counters_) {
  presence_.set_realtime_settings(realtime_settings);
}

DdsPlantTransport::~DdsPlantTransport() { deliver_commands_to(nullptr); }

void DdsPlantTransport::on_command(const exo_msgs::TorqueCommand& command, const SampleSource& source) noexcept {
  const std::int64_t received_ns = rt::now_ns();
  calls_in_progress_.fetch_add(1);
  if (PlantCore* core = core_.load()) core->on_command(command, received_ns, source);
  calls_in_progress_.fetch_sub(1);
}

void DdsPlantTransport::on_estop(const exo_msgs::EStopRequest& request) noexcept {
  const std::int64_t received_ns = rt::now_ns();
  calls_in_progress_.fetch_add(1);
  if (PlantCore* core = core_.load()) core->request_estop(request.engage(), received_ns);
  calls_in_progress_.fetch_sub(1);
}

void DdsPlantTransport::deliver_commands_to(PlantCore* core) {
  core_.store(core);
  while (calls_in_progress_.load() != 0) std::this_thread::sleep_for(std::chrono::microseconds(50));
}

bool DdsPlantTransport::wait_for_matched(std::chrono::nanoseconds timeout, bool with_monitor) {
  return measurements_.writer().wait_for_matched(1, timeout) && commands_.wait_for_matched(1, timeout) &&
         (!with_monitor || log_.wait_for_matched(timeout));
}

std::optional<std::string> DdsPlantTransport::pin_peers(bool with_monitor, SampleSource& controller_writer) {
  // The same rule as the observer's and the controller's (reactive_node.h), pinned before the
  // plant reports RUNNING: the controller's writer must be found, its GUID is what commands are
  // judged by. A reader list may still be empty a moment after its count rose (the listener runs
  // later, on a loaded host seconds later): then its statuses are not pinned, but two refuse the
  // start.
  if (auto refused = detail::exactly_one(commands_.matched_writers(),
                                         "writers", dds::topic::torque_command, controller_writer,
                                         participant_.device())) {
    return refused;
  }
  presence_.trust(process::controller, controller_writer);
  const auto pin_reader = [&](std::vector<SampleSource> found, const char* topic,
                              const char* name) -> std::optional<std::string> {
    SampleSource reader;
    if (found.empty()) return std::nullopt;
    if (auto refused = detail::exactly_one(found, "readers", topic, reader, participant_.device())) return refused;
    presence_.trust(name, reader);
    return std::nullopt;
  };
  if (auto refused = pin_reader(measurements_.writer().matched_readers(),
                                dds::topic::joint_measurement, process::observer)) {
    return refused;
  }
  if (with_monitor) {
    if (auto refused = pin_reader(log_.matched_readers(),
                                  dds::topic::sample_log, process::monitor)) {
      return refused;
    }
  }
  return second_system_on_domain(presence_, process::plant, process::plant_program, process::controller);
}

std::string DdsPlantTransport::where() const { return participant_.where(); }

}  // namespace exo
