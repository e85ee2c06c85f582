// exo-estop: the operator's e-stop. Writes one EStopRequest (engage or reset) on exo/estop
// (reliable, transient-local; components/estop_request, shared with exo-monitor) and waits until
// the plant's status shows the latch in the requested state; exo-launch runs it for its e/r keys.
// It joins the partition of --device only, so it reaches that device's plant and no other.
// Exit 0 once the plant acknowledged, 3 if no plant did within --timeout-s, 2 for bad options, 7
// if the request could not be written (process_support/exit_codes.h).
#include <chrono>
#include <cstring>
#include <iostream>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "dds_node/node.h"
#include "dds_transport/exo_types.h"
#include "dds_transport/participant.h"
#include "dds_transport/process_names.h"
#include "estop_request/estop_request.h"
#include "process_support/exit_codes.h"
#include "safety/safe_state_supervisor.h"
#include "scenario/scenario.h"

namespace {

/// The newest status the plant published (the listener writes it, main reads it).
class PlantStatus {
 public:
  void update(const exo_msgs::ProcessStatus& s) {
    if (std::strncmp(s.process_name().data(), exo::process::plant, s.process_name().size()) != 0) return;
    const std::lock_guard lock(mutex_);
    latest_ = s;
  }
  [[nodiscard]] std::optional<exo_msgs::ProcessStatus> latest() const {
    const std::lock_guard lock(mutex_);
    return latest_;
  }

 private:
  mutable std::mutex mutex_;
  std::optional<exo_msgs::ProcessStatus> latest_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"exo-estop: engage or reset the plant's e-stop latch, and wait for the plant to acknowledge it."};
  std::string action;
  int domain = 0;
  std::string reason;
  std::string qos_file;
  std::string device = exo::dds::default_device;
  double timeout_s = 10.0;
  exo::dds::TransportKind transport = exo::dds::TransportKind::automatic;
  std::optional<exo::dds::DiscoveryServer> discovery_server;
  app.set_version_flag("--version", exo::dds::build_identity());  // compared by exo-launch's pre-flight
  app.add_option("action", action, "engage | reset")->required()->check(CLI::IsMember({"engage", "reset"}));
  app.add_option("--domain", domain, "DDS domain of the run")->required()->check(CLI::Range(0, 232));
  app.add_option("--device", device, "the device whose plant to reach (its distributed.device or --device)")
      ->capture_default_str();
  app.add_option("--reason", reason, "free text for the plant's log (at most 63 bytes are sent)");
  app.add_option("--qos-file", qos_file, "QoS profiles (default: $EXO_QOS_FILE, then the project's)");
  app.add_option("--timeout-s", timeout_s, "how long to wait for the plant's acknowledgement")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  exo::add_transport_options(app, transport, discovery_server);
  std::optional<std::string> security_dir;
  exo::add_security_option(app, security_dir);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? exo::exit_codes::finished : exo::exit_codes::bad_input;
  }
  if (const auto problem = exo::device_name_problem(device)) {
    std::cerr << "exo-estop: error: --device: " << *problem << "\n";
    return exo::exit_codes::bad_input;
  }
  const bool engage = action == "engage";

  try {
    exo::dds::ParticipantOptions participant_options = exo::dds::ParticipantOptions::named("estop", domain);
    participant_options.qos_file = qos_file;
    participant_options.device = device;
    participant_options.transport = transport;
    participant_options.discovery_server = discovery_server;
    participant_options.security_dir = security_dir;
    participant_options.security_role = "operator";
    exo::dds::DdsParticipant participant(participant_options);
    PlantStatus plant;
    exo::dds::Reader<exo_msgs::ProcessStatus> statuses(
        participant, exo::dds::profile::status_reader, [&plant](const exo_msgs::ProcessStatus& s) { plant.update(s); });
    exo::EStopSender sender(participant);

    const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(timeout_s));
    const std::int64_t deadline_ns = exo::estop_clock_ns() + timeout.count();
    if (!sender.wait_for_plant(timeout)) {
      std::cerr << "exo-estop: error: no plant of device '" << device << "' subscribed to the e-stop on domain "
                << domain << " within " << timeout_s << " s\n";
      return exo::exit_codes::peers_missing;
    }
    const std::optional<exo_msgs::EStopRequest> sent =
        sender.send(engage ? exo::EStopAction::engage : exo::EStopAction::reset, reason);
    if (!sent) {
      std::cerr << "exo-estop: error: the e-stop request could not be written\n";
      return exo::exit_codes::io_error;
    }
    const exo_msgs::EStopRequest& request = *sent;
    std::cout << fmt::format("exo-estop: {} sent to device '{}' on {}{}\n", action, device, participant.where(),
                             reason.empty() ? std::string() : " (" + reason + ")")
              << std::flush;

    // Acknowledged: a plant status written after the request with the latch as asked.
    while (exo::estop_clock_ns() < deadline_ns) {
      if (const auto s = plant.latest(); s && exo::acknowledges(*s, request)) {
        const double ms = 1e-6 * static_cast<double>(s->timestamp_ns() - request.sender_ns());
        std::cout << fmt::format("exo-estop: the plant acknowledged: e-stop {}, safe stage {}, {} engagement(s), "
                                 "latched in max {:.3f} ms (plant clock); status {:.0f} ms after the request\n",
                                 engage ? "latched" : "released", exo::to_string(static_cast<exo::SafeStage>(s->safe_stage())),
                                 s->estop_engagements(), 1e-6 * static_cast<double>(s->estop_latency_max_ns()), ms)
                  << std::flush;
        return exo::exit_codes::finished;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::cerr << "exo-estop: error: the plant did not acknowledge the " << action << " within " << timeout_s
              << " s\n";
    return exo::exit_codes::peers_missing;
  } catch (const std::invalid_argument& e) {
    std::cerr << "exo-estop: error: " << e.what() << "\n";
    return exo::exit_codes::bad_input;
  } catch (const std::exception& e) {
    std::cerr << "exo-estop: error: " << e.what() << "\n";
    return exo::exit_codes::io_error;
  }
}
