#include "dds_node/node.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <stdexcept>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>

#include "dds_transport/participant.h"
#include "process_support/exit_codes.h"
#include "realtime/boot_id.h"
#include "process_support/peer_reconnect.h"
#include "realtime/clock.h"
#include "realtime/stop_signal.h"
#include "scenario/scenario_loader.h"

namespace exo {

void add_node_options(CLI::App& app, NodeOptions& o) {
  // What exo-launch's pre-flight compares on a remote host: the identity the participant announces.
  app.set_version_flag("--version", dds::build_identity());
  app.add_option("scenario", o.scenario_path, "scenario YAML file (see scenarios/ and docs/scenarios.md)")->required();
  app.add_option("--domain", o.domain_id, "DDS domain id 0..232 (default: $EXO_DOMAIN_ID, else 0)");
  app.add_option("--mode", o.mode, "run mode, overriding the scenario's distributed.mode")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--qos", o.qos_file, "Fast DDS XML profiles file (default: $EXO_QOS_FILE, else idl/qos_profiles.xml)");
  app.add_option("--peer-timeout", o.peer_timeout_s, "seconds to wait for the other processes at start")
      ->check(CLI::PositiveNumber);
  rt::add_realtime_options(app, o.realtime);
  app.add_option("--reconnect-timeout", o.reconnect_timeout_s,
                 "seconds to wait for a peer that went away and is not dead on this host (a network outage) "
                 "before ending as peer lost; 0: do not wait")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--no-monitor", o.no_monitor, "run without exo-monitor: do not wait for it (give it to every process)");
  app.add_option("--device", o.device,
                 "device name (1..32 of A-Z a-z 0-9 - _), overriding the scenario's distributed.device: "
                 "only processes of one device match each other");
  add_transport_options(app, o.transport, o.discovery_server);
  add_security_option(app, o.security_dir);
}

void add_security_option(CLI::App& app, std::optional<std::string>& security_dir) {
  app.add_option("--security", security_dir,
                 "keystore folder (exo-security create): authenticate, be permitted and encrypt with DDS Security "
                 "(docs/security.md); the process refuses to start if its files are missing, expired or unsigned")
      ->type_name("DIR");
}

void add_transport_options(CLI::App& app, dds::TransportKind& transport,
                           std::optional<dds::DiscoveryServer>& discovery_server) {
  app.add_option_function<std::string>(
         "--transport",
         [&transport](const std::string& text) {
           const auto kind = dds::parse_transport(text);
           if (!kind) {
             throw CLI::ValidationError("--transport", "'" + text + "' is not one of " + dds::transport_values);
           }
           transport = *kind;
         },
         "auto (data-sharing on one host, else UDPv4; the default) | udp (UDPv4 only, no shared memory) | "
         "shm (shared memory only: this host)")
      ->type_name("auto|shm|udp");
  app.add_option_function<std::string>(
         "--discovery-server",
         [&discovery_server](const std::string& text) {
           try {
             discovery_server = dds::parse_discovery_server(text, "--discovery-server");
           } catch (const std::invalid_argument& e) {
             throw CLI::ValidationError(e.what());
           }
         },
         "ADDRESS:PORT of a Fast DDS Discovery Server (fastdds discovery -i 0): discover peers through it, "
         "not by multicast")
      ->type_name("ADDRESS:PORT");
}

Scenario load_node_scenario(NodeOptions& o) {
  if (o.device) {
    if (const auto problem = device_name_problem(*o.device)) throw std::invalid_argument("--device: " + *problem);
  }
  Scenario s = load_scenario(o.scenario_path);
  if (o.mode == "lockstep") s.distributed.mode = RunMode::lockstep;
  if (o.mode == "realtime") s.distributed.mode = RunMode::realtime;
  if (o.device) s.distributed.device = *o.device;
  o.device = s.distributed.device;
  return s;
}

dds::ParticipantOptions participant_options(const std::string& name, const NodeOptions& o) {
  dds::ParticipantOptions p = dds::ParticipantOptions::named(name, o.domain_id);
  p.qos_file = o.qos_file;
  if (o.device) p.device = *o.device;
  p.transport = o.transport;
  p.discovery_server = o.discovery_server;
  p.security_dir = o.security_dir;
  return p;
}

NodeProfiles profiles_for(RunMode mode) noexcept {
  // The control path is best effort in both modes (reliable costs ~2.5x the round trip here);
  // lockstep gets its no-loss guarantee from the plant resending sample k until the command for k
  // arrives, with the observer and the controller answering a repeated seq from a cache.
  if (mode == RunMode::lockstep) {
    // Lockstep drives no device (the plant waits for every command): its commands keep
    // data-sharing, whose abort on a killed peer costs a test run, not a wearer.
    return {dds::profile::control_writer, dds::profile::control_reader, dds::profile::control_reader_in_order,
            dds::profile::control_reader_in_order, dds::profile::lockstep_sample_log_writer,
            dds::profile::lockstep_sample_log_reader};
  }
  return {dds::profile::control_writer, dds::profile::control_reader, dds::profile::control_reader_in_order,
          dds::profile::command_reader, dds::profile::sample_log_writer,
          dds::profile::sample_log_reader};
}

namespace {
std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

NodePresence::NodePresence(dds::DdsParticipant& participant, std::string name, const NodeCounters& counters)
    : name_(std::move(name)),
      device_(participant.device()),
      domain_id_(participant.domain_id()),
      counters_(counters),
      transport_(participant.transport()),
      secure_(participant.secure()),
      writer_(participant, dds::profile::status_writer),
      reader_(participant, dds::profile::status_reader,
              [this](const exo_msgs::ProcessStatus& s, const SampleSource& source) {
                peers_.update(s, source);
                std::lock_guard lock(tap_mutex_);
                if (status_tap_) status_tap_(s, source);
              }) {
  if (name_.size() >= 32) throw std::invalid_argument("process name '" + name_ + "' is longer than 31 characters");
  peers_.identify_as(name_, rt::boot_id());
  const auto& prefix = participant.native()->guid().guidPrefix;
  std::copy_n(prefix.value, SampleSource::prefix_size, own_.writer_guid.begin());
  publish();
  heartbeat_ = std::thread([this] { heartbeat_loop(); });
}

NodePresence::~NodePresence() {
  stop_.store(true);
  if (heartbeat_.joinable()) heartbeat_.join();
}

void NodePresence::set_state(exo_msgs::ProcessState state) {
  state_.store(state);
  publish();
}

void NodePresence::set_realtime_settings(const std::string& description_without_transport) {
  // The status carries the transport beside the real-time settings (the monitor's summary lists
  // both); a long CPU list is what gets cut to fit the 63 characters, never the transport.
  const std::string suffix =
      std::string{" transport="} + dds::to_string(transport_) + (secure_ ? " secure" : "");
  const std::string description = description_without_transport.substr(0, 63 - suffix.size()) + suffix;
  {
    std::lock_guard lock(publish_mutex_);
    realtime_settings_.fill('\0');
    std::memcpy(realtime_settings_.data(), description.data(), std::min<std::size_t>(description.size(), 63));
  }
  publish();
}

std::string NodePresence::reported_settings() {
  std::lock_guard lock(publish_mutex_);
  return std::string(realtime_settings_.data(), strnlen(realtime_settings_.data(), realtime_settings_.size()));
}

void NodePresence::publish() {
  exo_msgs::ProcessStatus s;
  s.samples_processed(counters_.samples_processed.load());
  s.deadline_misses(counters_.deadline_misses.load());
  s.non_finite_inputs(counters_.non_finite_inputs.load());
  s.stale_inputs(counters_.stale_inputs.load());
  s.lost_samples(counters_.lost_samples.load());
  s.last_seq(counters_.last_seq.load());
  s.watchdog_trips(counters_.watchdog_trips.load());
  s.failed_writes(counters_.failed_writes.load() + failed_status_writes_.load());
  s.foreign_inputs(counters_.foreign_inputs.load());
  s.future_inputs(counters_.future_inputs.load());
  s.ancient_inputs(counters_.ancient_inputs.load());
  s.implausible_inputs(counters_.implausible_inputs.load());
  s.spoofed_statuses(peers_.spoofed());
  s.run_start_ns(counters_.run_start_ns.load());
  s.run_end_ns(counters_.run_end_ns.load());
  const auto per_joint = [&](std::size_t kind) {
    return std::array<std::uint64_t, 2>{counters_.guard_ticks[kind][0].load(), counters_.guard_ticks[kind][1].load()};
  };
  s.guard_command_not_finite_ticks(per_joint(0));
  s.guard_state_not_finite_ticks(per_joint(1));
  s.guard_torque_clamped_ticks(per_joint(2));
  s.guard_rate_limited_ticks(per_joint(3));
  s.guard_range_protection_ticks(per_joint(4));
  s.guard_velocity_protection_ticks(per_joint(5));
  s.safe_state_episodes(counters_.safe_state_episodes.load());
  s.estop_engagements(counters_.estop_engagements.load());
  s.time_to_safe_state_first_ns(counters_.time_to_safe_state_first_ns.load());
  s.time_to_safe_state_max_ns(counters_.time_to_safe_state_max_ns.load());
  s.estop_latency_max_ns(counters_.estop_latency_max_ns.load());
  s.safe_stage(counters_.safe_stage.load());
  s.estop_engaged(counters_.estop_engaged.load());
  s.echoes(peers_.echoes());
  s.boot_id(rt::boot_id());
  s.timestamp_ns(rt::now_ns());
  s.pid(static_cast<std::int32_t>(getpid()));
  s.state(static_cast<exo_msgs::ProcessState>(state_.load()));
  std::array<char, 32> raw{};
  std::memcpy(raw.data(), name_.data(), std::min<std::size_t>(name_.size(), 31));
  s.process_name(raw);
  std::lock_guard lock(publish_mutex_);
  s.realtime_settings(realtime_settings_);
  if (!writer_.write(s)) failed_status_writes_.fetch_add(1);
}

void NodePresence::heartbeat_loop() {
  auto next = std::chrono::steady_clock::now();
  int ticks = 0;
  while (!stop_.load()) {
    next += std::chrono::milliseconds(100);
    std::this_thread::sleep_until(next);
    // One status a second; the 100 ms wake-up only keeps shutdown prompt.
    if (++ticks % 10 == 0) publish();
  }
}

bool NodePresence::wait_for_running(const std::vector<std::string>& names, std::chrono::duration<double> timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    bool all = true;
    for (const auto& n : names) {
      const auto st = peers_.state(n);
      all = all && st.has_value() && *st != exo_msgs::PROCESS_STARTING;
    }
    if (all) return true;
    if (rt::wait_for_stop(std::chrono::milliseconds(10))) return false;
  }
  return false;
}

void linger_for_monitor(const NodePresence& presence, std::chrono::duration<double> limit) {
  if (!presence.peers().state("monitor")) return;
  const auto until = std::chrono::steady_clock::now() + limit;
  // A monitor whose statuses stayed away as long as a lost plant's (killed or stopped) is not
  // waited for any longer; its silence counts from its newest status (it reported: above).
  const auto monitor_gone = [&] { return plant_statuses_lost(status_silence_ns(presence, "monitor", 0, steady_ns())); };
  while (!presence.ended("monitor") && std::chrono::steady_clock::now() < until && !monitor_gone() &&
         !rt::wait_for_stop(std::chrono::milliseconds(20))) {
  }
}

std::optional<std::string> silent_peer(const NodePresence& presence, const std::string& pinned_peer) {
  // A match alone is no proof that samples flow (a reader of another DDS stack, or of another
  // encoding, matches and then decodes nothing: docs/dds.md, "Wire contract"): the pinned peer's
  // own status, decoded here, is.
  const auto deadline = std::chrono::steady_clock::now() + pinned_status_wait;
  while (!presence.peers().latest(pinned_peer) && std::chrono::steady_clock::now() < deadline &&
         !rt::wait_for_stop(std::chrono::milliseconds(10))) {
  }
  if (presence.peers().latest(pinned_peer) || rt::stop_requested()) return std::nullopt;
  return "the matched " + pinned_peer + " sent no status within " +
         std::to_string(std::chrono::duration_cast<std::chrono::seconds>(pinned_status_wait).count()) +
         " s of the match: not an exo " + pinned_peer +
         ", or one whose samples cannot be decoded here (final XCDR1 types of this build: docs/dds.md, "
         "\"Wire contract\"). Refusing to start";
}

std::optional<std::string> another_of_this_role(const NodePresence& presence, const std::string& name,
                                                const std::string& program, std::chrono::milliseconds wait) {
  const auto give_up = std::chrono::steady_clock::now() + wait;
  const auto all_heard = [&] {
    return presence.status_writers_matched() > 1 &&
           presence.peers().sender_count() >= static_cast<std::size_t>(presence.status_writers_matched());
  };
  while (!all_heard() && std::chrono::steady_clock::now() < give_up &&
         !rt::wait_for_stop(std::chrono::milliseconds(5))) {
  }
  if (const auto other = presence.peers().other_sender(name, static_cast<std::int32_t>(getpid()))) {
    return "another " + program + " of device '" + presence.device() + "' (pid " + std::to_string(other->pid) +
           ", status writer " + to_string(other->source) + ") is on domain " + std::to_string(presence.domain_id()) +
           ": a second system? Refusing to start";
  }
  return std::nullopt;
}

std::optional<std::string> second_system_on_domain(const NodePresence& presence, const std::string& name,
                                                   const std::string& program, const std::string& pinned_peer) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  const auto all_heard = [&] {
    return presence.peers().latest(pinned_peer) &&
           presence.peers().sender_count() >= static_cast<std::size_t>(presence.status_writers_matched());
  };
  while (!all_heard() && std::chrono::steady_clock::now() < give_up &&
         !rt::wait_for_stop(std::chrono::milliseconds(5))) {
  }
  if (auto other = another_of_this_role(presence, name, program, std::chrono::milliseconds(0))) return other;
  if (auto silent = silent_peer(presence, pinned_peer)) return silent;
  if (const auto peer = presence.peers().latest(pinned_peer);
      peer && (peer->samples_processed() > 0 || peer->run_start_ns() != 0)) {
    return "the matched " + pinned_peer + " of device '" + presence.device() + "' (pid " +
           std::to_string(peer->pid()) + ") is already in a run (" +
           std::to_string(peer->samples_processed()) +
           " samples processed) with its own peers: a second system? Refusing to start";
  }
  return std::nullopt;
}

std::optional<int> start_when_matched(NodePresence& presence, const dds::DdsParticipant& participant,
                                      const NodeOptions& options, const std::string& program,
                                      const std::string& peers,
                                      const std::function<bool(std::chrono::nanoseconds)>& matched,
                                      const std::function<std::optional<std::string>()>& check) {
  const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(options.peer_timeout_s));
  if (!matched(timeout)) {
    if (rt::stop_requested()) return 130;
    std::cerr << program << ": error: " << peers << " did not match within " << options.peer_timeout_s << " s on "
              << participant.where() << participant.unmatched_hint() << "\n";
    presence.set_state(exo_msgs::PROCESS_FAILED);
    return exit_codes::peers_missing;
  }
  if (check) {
    if (const auto refused = check()) {
      std::cerr << program << ": error: " << *refused << "\n";
      return exit_codes::peers_missing;
    }
  }
  presence.set_state(exo_msgs::PROCESS_RUNNING);
  return std::nullopt;
}

namespace {

std::string seconds_text(std::int64_t ns) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", static_cast<double>(ns) * 1e-9);
  return text;
}

/// One watched peer's loss rules and its reconnection decision.
struct PeerWatch {
  const WatchedPeer* peer;
  PeerReconnect reconnect;
  std::string lost_because;  ///< the rule that tripped, for the lines
};

}  // namespace

int serve_until_plant_ends(NodePresence& presence, const NodeCounters& counters, const NodeOptions& options,
                           const std::string& program, const std::vector<WatchedPeer>& peers,
                           const std::function<void()>& poll) {
  const std::int64_t serving_since_ns = steady_ns();
  const auto timeout_ns = static_cast<std::int64_t>(std::llround(options.reconnect_timeout_s * 1e9));
  std::vector<PeerWatch> watches;
  watches.reserve(peers.size());
  for (const auto& p : peers) watches.push_back(PeerWatch{&p, PeerReconnect(timeout_ns), {}});
  std::optional<std::string> lost;
  while (!presence.ended("plant") && !rt::wait_for_stop(std::chrono::milliseconds(20))) {
    if (poll) poll();
    const std::int64_t now = steady_ns();
    for (auto& w : watches) {
      const WatchedPeer& p = *w.peer;
      const std::int64_t silent_ns = status_silence_ns(presence, p.name, serving_since_ns, now);
      std::optional<std::pair<std::string, std::int64_t>> rule = p.writer_lost ? p.writer_lost() : std::nullopt;
      if (!rule && p.name == "plant" && plant_statuses_lost(silent_ns)) {
        rule = std::pair{"no status from the matched plant for " + std::to_string(silent_ns / 1'000'000) + " ms",
                         now - silent_ns};
      }
      // Back: its writer matched again and a status of its own heard within the silence limit.
      const auto heard_ns = presence.last_heard_ns(p.name);
      const bool present = (!p.writer_alive || p.writer_alive()) && heard_ns && !plant_statuses_lost(now - *heard_ns);
      const bool judged = rule || w.reconnect.waiting();
      const auto status = judged ? presence.latest(p.name) : std::nullopt;
      const bool dead = status && dead_on_this_host(p.participant, presence.own_participant(), status->pid(), process_exists);
      // A peer gone before the first sample refused its own start: never waited for.
      const bool never_started = counters.samples_processed.load() == 0;
      if (rule && never_started && !w.reconnect.waiting()) {
        lost = rule->first;
        break;
      }
      if (rule && !w.reconnect.waiting()) w.lost_because = rule->first;
      const std::int64_t gone_since = rule ? rule->second : now;
      switch (w.reconnect.update(rule.has_value(), present, dead, gone_since, now)) {
        case ReconnectEvent::none: break;
        case ReconnectEvent::lost:
          std::cerr << program << ": warning: lost the " << p.name << " (" << w.lost_because
                    << "): waiting up to " << options.reconnect_timeout_s << " s for it (" << to_string(p.participant)
                    << ") to come back\n"
                    << std::flush;
          break;
        case ReconnectEvent::back:
          std::cerr << program << ": the " << p.name << " is back (the same participant " << to_string(p.participant)
                    << ") after an outage of " << seconds_text(w.reconnect.outage_ns()) << " s\n"
                    << std::flush;
          break;
        case ReconnectEvent::dead:
          lost = w.lost_because + "; the " + p.name + " (pid " + std::to_string(status ? status->pid() : 0) +
                 ", on this host) no longer exists" +
                 (w.reconnect.waited_ns(now) > 0 ? " (waited " + seconds_text(w.reconnect.waited_ns(now)) + " s)" : "");
          break;
        case ReconnectEvent::timed_out:
          lost = w.lost_because + (timeout_ns > 0 ? "; the " + p.name + " " + to_string(p.participant) +
                                                        " did not come back within " +
                                                        seconds_text(w.reconnect.waited_ns(now)) + " s (--reconnect-timeout)"
                                                  : std::string());
          break;
      }
      if (lost) break;
    }
    if (lost) break;
  }
  // A peer gone before a single sample came never ran with this process: it refused its own
  // start (a second system's plant), so this one did not start either.
  const bool never_started = lost && counters.samples_processed.load() == 0;
  if (never_started) {
    std::cerr << program << ": error: the matched peers left before the first sample (" << *lost
              << "): refused at their start? Not starting\n"
              << std::flush;
  } else if (lost) {
    std::cerr << program << ": error: peer lost: " << *lost << "\n" << std::flush;
  }
  presence.set_state(lost ? exo_msgs::PROCESS_FAILED : exo_msgs::PROCESS_FINISHED);
  if (!lost) linger_for_monitor(presence);
  std::uint64_t reconnections = 0;
  for (const auto& w : watches) reconnections += w.reconnect.reconnections();
  std::cout << program << ": " << counters.samples_processed.load() << " samples, lost " << counters.lost_samples.load()
            << ", stale " << counters.stale_inputs.load() << ", non-finite " << counters.non_finite_inputs.load()
            << ", failed writes " << counters.failed_writes.load() << " (statuses " << presence.failed_status_writes()
            << "), foreign " << counters.foreign_inputs.load() << ", future " << counters.future_inputs.load()
            << ", ancient " << counters.ancient_inputs.load() << ", implausible "
            << counters.implausible_inputs.load() << ", spoofed statuses " << presence.peers().spoofed()
            << ", reconnections " << reconnections << "\n"
            << std::flush;
  if (rt::stop_requested()) return exit_codes::interrupted;
  if (never_started) return exit_codes::peers_missing;
  return lost ? exit_codes::peer_lost : exit_codes::finished;
}

}  // namespace exo
