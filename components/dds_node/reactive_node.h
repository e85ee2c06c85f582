#pragma once
/// The Fast DDS side of a reactive process (exo-observer, exo-controller): its input reader's
/// listener hands every sample, with its sender, to a ReactiveCore (process_support/reactive_core.h),
/// which writes its answer through a DdsOutbox from that listener, so the chain adds no queueing.
/// Around it: the real-time options, the status heartbeat (NodePresence), the start once reader
/// and writer matched exactly one peer each (pinned: docs/design.md, "Peers"), and the end after
/// the matched plant's, or on a lost peer, with the summary line.

#include <chrono>
#include <iostream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dds_node/dds_transport_ports.h"
#include "dds_node/node.h"
#include "dds_transport/abandoned_shared_memory.h"
#include "dds_transport/exo_types.h"
#include "dds_transport/process_names.h"
#include "process_support/exit_codes.h"
#include "process_support/reactive_core.h"
#include "realtime/clock.h"
#include "realtime/stop_signal.h"

namespace exo {

/// How long the upstream writer must stay not alive before the process ends as peer lost.
inline constexpr std::chrono::seconds upstream_loss_confirmation{1};

/// Who a reactive process is on the domain.
struct ReactiveNodeIdentity {
  const char* name;      ///< its status name, process_names.h ("observer")
  const char* program;   ///< its program ("exo-observer"), the prefix of its lines
  const char* peers;     ///< whom its reader and writer wait for, for the error line
  bool every_sample;     ///< reads every sample of a burst in order (else the newest only)
  const char* upstream;  ///< the status name of its input's writer ("plant" for the observer)
  /// True if the plant is the writer of its input (observer); else the plant is the reader of
  /// its output (controller: the plant's command reader).
  bool plant_is_upstream;
};

namespace detail {

inline std::string guid_list(const std::vector<SampleSource>& sources) {
  std::string text;
  for (const auto& s : sources) text += (text.empty() ? "" : ", ") + to_string(s);
  return text;
}

/// Exactly one endpoint on `topic`: nullopt and `chosen` set; else the refusal naming them all
/// and the `device` whose partition they matched in.
inline std::optional<std::string> exactly_one(const std::vector<SampleSource>& found, const char* what,
                                              const char* topic, SampleSource& chosen, const std::string& device) {
  if (found.size() == 1) {
    chosen = found.front();
    return std::nullopt;
  }
  return std::to_string(found.size()) + " " + what + " matched on topic '" + topic + "' where exactly one belongs (" +
         guid_list(found) + "): another system of device '" + device + "' on this domain? Refusing to start";
}

}  // namespace detail

/// Runs `stepper` as the reactive process `identity` until the matched plant ended.
/// `describe(stepper)` says what it runs, for the ready line "<program>: ready on domain D, transport T: <what>
/// (<rt settings>)". Returns the exit code: 0; 3 if its peers did not match within
/// --peer-timeout or more than one writer of its input (or reader of its output, for the plant's
/// side) matched; 4 if the upstream writer was unmatched or the plant's statuses stopped
/// (plant_status_silence_limit), or 3 if that happened before the first sample (they refused their
/// start); 130 after SIGINT/SIGTERM. A peer that went away while not dead on this host is waited
/// for up to --reconnect-timeout (serve_until_plant_ends). Throws at set-up (bad options, DDS
/// entities not creatable).
template <class Stepper, class Describe>
int run_reactive_node(const ReactiveNodeIdentity& identity, const NodeOptions& options, const Scenario& scenario,
                      Stepper stepper, Describe describe) {
  using Input = typename Stepper::Input;
  using Output = typename Stepper::Output;
  rt::install_stop_signal_handlers();
  dds::end_on_abandoned_shared_memory(identity.program, exit_codes::peer_lost);
  const rt::RealtimeReport rt_report = rt::apply_realtime_options(realtime_options(options), std::cerr);
  const NodeProfiles profiles = profiles_for(scenario.distributed.mode);
  const char* input_topic = dds::TopicTraits<Input>::topic_name;
  const char* output_topic = dds::TopicTraits<Output>::topic_name;

  dds::DdsParticipant participant(participant_options(identity.name, options));
  NodeCounters counters;
  DdsOutbox<Output> outbox(participant, profiles.control_writer);
  ReactiveCore<Stepper> core(std::move(stepper), outbox, counters, &rt::now_ns);
  dds::Reader<Input> inputs(participant,
                            identity.every_sample ? profiles.control_reader_in_order : profiles.control_reader,
                            [&core](const Input& input, const SampleSource& source) {
                              core.on_input(input, rt::now_ns(), source);
                            });
  NodePresence presence(participant, identity.name, counters);
  presence.set_realtime_settings(rt::describe(rt_report));

  SampleSource upstream;
  SampleSource plant;
  const auto pin_peers = [&]() -> std::optional<std::string> {
    if (auto refused = detail::exactly_one(inputs.matched_writers(),
                                           "writers", input_topic, upstream, participant.device())) {
      return refused;
    }
    plant = upstream;
    if (!identity.plant_is_upstream) {
      if (auto refused = detail::exactly_one(
              outbox.writer().matched_readers(), "readers", output_topic,
              plant, participant.device())) {
        return refused;
      }
      presence.trust(identity.upstream, upstream);
    }
    presence.trust(process::plant, plant);
    if (auto refused = second_system_on_domain(presence, identity.name, identity.program, process::plant)) {
      return refused;
    }
    if (!identity.plant_is_upstream) {
      if (auto refused = silent_peer(presence, identity.upstream)) return refused;
    }
    core.accept_from(upstream);
    return std::nullopt;
  };
  if (const auto failed = start_when_matched(presence, participant, options, identity.program, identity.peers,
                                             [&](auto timeout) {
                                               return inputs.wait_for_matched(1, timeout) &&
                                                      outbox.writer().wait_for_matched(1, timeout);
                                             },
                                             pin_peers)) {
    return *failed;
  }
  std::cout << identity.program << ": ready on " << participant.where() << ": "
            << describe(core.stepper()) << " (" << rt::describe(rt_report) << "); peer " << identity.upstream
            << " " << to_string(upstream) << ", plant participant " << to_string(plant) << "\n"
            << std::flush;

  bool warned_foreign = false;
  const auto warn_once = [&] {
    if (warned_foreign) return;
    if (const SampleSource* foreign = core.first_foreign(); foreign != nullptr && core.has_peer()) {
      warned_foreign = true;
      std::cerr << identity.program << ": warning: samples on topic '" << input_topic << "' from writer "
                << to_string(*foreign) << ", not the matched " << identity.upstream << " " << to_string(upstream)
                << ": refused as foreign (counted)\n"
                << std::flush;
    }
  };
  // A writer unmatched (its participant's 4 s lease lapsed) for upstream_loss_confirmation in a
  // row is lost; the control path has no lease of its own (docs/dds.md, "Liveliness").
  std::optional<std::chrono::steady_clock::time_point> not_alive_since;
  const auto upstream_lost = [&]() -> std::optional<std::pair<std::string, std::int64_t>> {
    const auto now = std::chrono::steady_clock::now();
    if (inputs.writer_alive(upstream)) {
      not_alive_since.reset();
      return std::nullopt;
    }
    if (!not_alive_since) not_alive_since = now;
    if (now - *not_alive_since < upstream_loss_confirmation) return std::nullopt;
    const auto not_alive_ms = std::chrono::duration_cast<std::chrono::milliseconds>(now - *not_alive_since).count();
    return std::pair{"the " + std::string(identity.upstream) + "'s writer " + to_string(upstream) + " on topic '" +
                         input_topic + "' was unmatched, and stayed so for " + std::to_string(not_alive_ms) + " ms",
                     std::chrono::duration_cast<std::chrono::nanoseconds>(not_alive_since->time_since_epoch()).count()};
  };
  const auto upstream_alive = [&] { return inputs.writer_alive(upstream); };
  // The observer's upstream is the plant (one peer, both rules); the controller's is the observer,
  // and the plant (the reader of its commands) is watched by its statuses.
  std::vector<WatchedPeer> watched{WatchedPeer{identity.upstream, upstream, upstream_lost, upstream_alive}};
  if (!identity.plant_is_upstream) watched.push_back(WatchedPeer{process::plant, plant, {}, {}});
  return serve_until_plant_ends(presence, counters, options, identity.program, watched, warn_once);
}

}  // namespace exo
