// exo-plant: the simulated exoskeleton. Publishes the joint measurement y_k and the truth at every
// sample, applies the latest torque command with a zero-order hold.
//   lockstep: sample k+1 is produced only after the command for k arrived (deterministic).
//   realtime: ticks on CLOCK_MONOTONIC at Fs (absolute-time sleeps), counts deadline misses (no
//             command for k by tick k+1) and measures the loop round trip on its own clock.
// Step order: docs/design.md. The physics is exo::PlantSimulation, exactly as in exo-sim.
#include <atomic>
#include <iostream>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "closed_loop/closed_loop.h"
#include "dds_transport/exo_types.h"
#include "process_support/latest_value.h"
#include "process_support/node.h"
#include "process_support/wire.h"
#include "realtime/clock.h"
#include "realtime/periodic_ticker.h"
#include "realtime/stop_signal.h"
#include "scenario/scenario_loader.h"

namespace {

/// The newest command as the listener saw it, with the plant-clock time it was taken.
struct ReceivedCommand {
  std::uint64_t seq = 0;
  double torque_Nm[2] = {0.0, 0.0};
  std::int64_t receive_ns = 0;
};

constexpr std::uint64_t no_sequence = exo::dds::no_sequence;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"exo-plant: the simulated two-joint exoskeleton as a DDS process.\n"
               "Publishes joint measurements and the plant truth, applies torque commands (zero-order hold)."};
  exo::NodeOptions options;
  exo::add_node_options(app, options);
  CLI11_PARSE(app, argc, argv);
  const bool no_monitor = options.no_monitor;

  try {
    const exo::Scenario scenario = exo::load_node_scenario(options);
    exo::rt::install_stop_signal_handlers();
    const exo::rt::RealtimeReport rt_report = exo::rt::apply_realtime_options(exo::realtime_options(options), std::cerr);
    const bool lockstep = scenario.distributed.mode == exo::RunMode::lockstep;
    const exo::NodeProfiles profiles = exo::profiles_for(scenario.distributed.mode);

    exo::dds::DdsParticipant participant(exo::participant_options("plant", options));
    exo::dds::Writer<exo_msgs::JointMeasurement> measurements(participant, profiles.control_writer);
    exo::dds::Writer<exo_msgs::PlantTruth> truths(participant, profiles.monitor_writer);
    exo::NodeCounters counters;
    exo::LatestValue<ReceivedCommand> latest_command;
    bool have_command = false;
    std::uint64_t newest_command_seq = 0;  // touched by the listener thread only
    exo::dds::Reader<exo_msgs::TorqueCommand> commands(
        participant, profiles.control_reader, [&](const exo_msgs::TorqueCommand& c) {
          const std::int64_t now = exo::rt::now_ns();
          if (!exo::wire::finite(c)) {
            counters.non_finite_inputs.fetch_add(1, std::memory_order_relaxed);
            return;
          }
          // A late or repeated answer (e.g. the cache's reply to a resent sample) must never
          // replace a newer command.
          if (have_command && c.seq() <= newest_command_seq) {
            counters.stale_inputs.fetch_add(1, std::memory_order_relaxed);
            return;
          }
          have_command = true;
          newest_command_seq = c.seq();
          ReceivedCommand r;
          r.seq = c.seq();
          r.torque_Nm[0] = c.torque_Nm()[0];
          r.torque_Nm[1] = c.torque_Nm()[1];
          r.receive_ns = now;
          latest_command.store(r);
        });
    exo::NodePresence presence(participant, "plant", counters);
    presence.set_realtime_settings(exo::rt::describe(rt_report));

    // Start only when every reader matched (best-effort samples before matching are dropped).
    const auto timeout = std::chrono::duration<double>(options.peer_timeout_s);
    const auto timeout_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout);
    std::vector<std::string> peers = {"observer", "controller"};
    if (!no_monitor) peers.emplace_back("monitor");
    const bool matched = measurements.wait_for_matched(2, timeout_ns) && commands.wait_for_matched(1, timeout_ns) &&
                         (no_monitor || truths.wait_for_matched(1, timeout_ns));
    presence.set_state(exo_msgs::PROCESS_RUNNING);
    if (!matched || !presence.wait_for_running(peers, timeout)) {
      if (exo::rt::stop_requested()) return 130;
      std::cerr << "exo-plant: error: peers did not come up within " << options.peer_timeout_s
                << " s (need exo-observer, exo-controller" << (no_monitor ? "" : ", exo-monitor") << " on domain "
                << participant.domain_id() << ")\n";
      presence.set_state(exo_msgs::PROCESS_FAILED);
      return 3;
    }

    const exo::PlantSimulation plant = exo::make_plant(scenario);
    exo::PlantSimulation::State state = plant.initial_state();
    const std::uint64_t n = scenario.sample_count();
    const std::int64_t period_ns = std::llround(1e9 * scenario.sample_period_s());
    std::vector<std::int64_t> publish_ns(n, 0);
    std::vector<std::int64_t> round_trip_ns(n, -1);
    std::cout << fmt::format("exo-plant: running '{}' {} at {:.0f} Hz for {} s on domain {} ({})\n", scenario.name,
                             lockstep ? "lockstep" : "realtime", scenario.sample_rate_hz, scenario.duration_s,
                             participant.domain_id(), exo::rt::describe(rt_report))
              << std::flush;

    exo::rt::PeriodicTicker ticker(period_ns, exo::rt::now_ns() + 5'000'000);
    std::uint64_t applied_seq = no_sequence;
    constexpr std::int64_t resend_after_ns = 20'000'000;
    std::uint64_t resends = 0;
    exo_msgs::JointMeasurement last_measurement;
    std::uint64_t misses = 0;
    std::uint64_t k = 0;
    bool peer_lost = false;
    exo::Vec2 torque = exo::Vec2::Zero();
    for (; k < n; ++k) {
      if (exo::rt::stop_requested()) break;
      std::int64_t receive_ns = 0;
      if (lockstep) {
        // Wait for the command answering sample k−1. The control path is best effort, so a
        // sample lost on the way is resent after resend_after_ns; the observer and the controller
        // answer a repeated seq from their cache, so a resend never steps them twice.
        const std::int64_t give_up = exo::rt::now_ns() + timeout_ns.count();
        std::int64_t resend_at = exo::rt::now_ns() + resend_after_ns;
        ReceivedCommand c;
        while (k > 0) {
          const std::uint32_t seen = latest_command.stores();
          if (latest_command.load(c) && c.seq == k - 1) break;
          if (exo::rt::stop_requested() || exo::rt::now_ns() > give_up) break;
          if (!latest_command.wait_for_store(seen, 2'000'000) && exo::rt::now_ns() >= resend_at) {
            (void)measurements.write(last_measurement);
            ++resends;
            resend_at = exo::rt::now_ns() + resend_after_ns;
          }
        }
        if (k > 0 && c.seq != k - 1) {
          peer_lost = !exo::rt::stop_requested();
          break;
        }
        if (k > 0) {
          torque = {c.torque_Nm[0], c.torque_Nm[1]};
          applied_seq = c.seq;
          receive_ns = c.receive_ns;
        }
      } else {
        (void)ticker.wait_next();
        ReceivedCommand c;
        if (k > 0) {
          if (latest_command.load(c)) {
            torque = {c.torque_Nm[0], c.torque_Nm[1]};  // zero-order hold of the newest command
            applied_seq = c.seq;
          }
          if (applied_seq == k - 1) {
            receive_ns = c.receive_ns;
          } else {
            ++misses;
            counters.deadline_misses.store(misses, std::memory_order_relaxed);
          }
        }
      }
      if (k > 0) {
        plant.advance(state, torque);
        if (receive_ns != 0) round_trip_ns[k - 1] = receive_ns - publish_ns[k - 1];
      }
      const exo::PlantSample sample = plant.sample(state);
      exo_msgs::JointMeasurement m = exo::wire::measurement(sample, applied_seq);
      publish_ns[k] = exo::rt::now_ns();
      m.plant_publish_ns(publish_ns[k]);
      (void)measurements.write(m);
      last_measurement = m;

      exo_msgs::PlantTruth t = exo::wire::truth(sample);
      t.deadline_misses(misses);
      t.plant_publish_ns(publish_ns[k]);
      t.plant_receive_ns(receive_ns);
      t.loop_round_trip_ns(k > 0 ? round_trip_ns[k - 1] : -1);
      (void)truths.write(t);
      counters.samples_processed.store(k + 1, std::memory_order_relaxed);
      counters.last_seq.store(k, std::memory_order_relaxed);
    }

    const bool interrupted = k < n && !peer_lost;
    presence.set_state(peer_lost ? exo_msgs::PROCESS_FAILED : exo_msgs::PROCESS_FINISHED);
    // Keep the writers alive until the monitor has its data (reliable resends in lockstep).
    if (!no_monitor && !interrupted) exo::linger_for_monitor(presence);

    const exo::LatencySummary rtt = exo::summarize_latencies_ns(round_trip_ns);
    std::cout << fmt::format(
                     "exo-plant: {} {} samples, deadline misses {} ({:.3f} %), loop round trip p50 {:.1f} µs, p99 {:.1f} "
                     "µs, max {:.1f} µs (plant clock, {} samples){}\n",
                     interrupted ? "stopped after" : (peer_lost ? "LOST THE CONTROLLER after" : "finished"), k, misses,
                     k > 0 ? 100.0 * static_cast<double>(misses) / static_cast<double>(k) : 0.0, rtt.p50_us, rtt.p99_us,
                     rtt.max_us, rtt.samples, lockstep ? fmt::format(", {} resends", resends) : std::string())
              << std::flush;
    if (peer_lost) {
      std::cerr << "exo-plant: error: no command for sample " << (k - 1) << " within " << options.peer_timeout_s << " s\n";
      return 4;
    }
    return interrupted ? 130 : 0;
  } catch (const std::exception& e) {
    std::cerr << "exo-plant: error: " << e.what() << "\n";
    return 2;
  }
}
