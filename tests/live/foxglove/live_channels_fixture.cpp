// exo-live-channels-fixture: LivePublisher (components/live_channels) on a LiveServer on an
// ephemeral loopback port, publishing records at 1 kHz with a known pattern, for the reference
// Foxglove client (channels_client.mjs). Prints "port <n>" once listening, then publishes for
// <seconds> (default 30) or until stdin closes.
//
// Record k (t_s = k·0.001, in double arithmetic the client repeats):
//   x = (t·0.5, t·−0.25, t·0.75, 1/(k+1)), reference = (t·0.4, t·0.8), d = (t·2, −t)
//   estimate: x̂ = x + 0.001, d̂ = (t·2 + 0.01, −t − 0.01); u = (t·3, t·−3), s = (t·0.1, t·−0.1),
//   saturated when k mod 7 = 0; applied = u·0.5, stage normal.
//   k mod 3 = 1: no command (estimate, u, s unknown; applied 0, stage hold; round trip −1);
//   else loop round trip 100000 + k ns, on time unless k mod 4 = 0.
//   deadline_misses = ⌊k/100⌋, watchdog_trips = ⌊k/1000⌋.
// Every 100 records: the round-trip histogram, the plant's status (pid 4242, samples k+1,
// realtime_settings with a quote and a backslash), the monitor's counts (rows k+1, samples_lost
// ⌊(k+1)/3⌋, expected_samples 30000, and the server's).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <string>
#include <thread>

#include "live_channels/live_publisher.h"

namespace {

exo::SampleRecord record(std::uint64_t k) {
  exo::SampleRecord r;
  const double t = static_cast<double>(k) * 0.001;
  r.k = k;
  r.t_s = t;
  r.plant.k = k;
  r.plant.t_s = t;
  r.plant.x = exo::Vec4(t * 0.5, t * -0.25, t * 0.75, 1.0 / static_cast<double>(k + 1));
  r.plant.disturbance_Nm = exo::Vec2(t * 2.0, -t);
  r.control.reference.position_rad = exo::Vec2(t * 0.4, t * 0.8);
  r.command_received = k % 3 != 1;
  r.observer.feedback.x_hat = r.plant.x + exo::Vec4::Constant(0.001);
  r.observer.feedback.d_hat = exo::Vec2(t * 2.0 + 0.01, -t - 0.01);
  r.control.torque_Nm = exo::Vec2(t * 3.0, t * -3.0);
  r.control.sliding_surface = exo::Vec2(t * 0.1, t * -0.1);
  r.control.saturated = k % 7 == 0;
  if (r.command_received) {
    r.applied.torque_Nm = r.control.torque_Nm * 0.5;
    r.applied.stage = exo::SafeStage::normal;
  } else {
    r.applied.torque_Nm = exo::Vec2::Zero();
    r.applied.stage = exo::SafeStage::hold;
  }
  return r;
}

exo_msgs::SampleLog log_of(std::uint64_t k) {
  exo_msgs::SampleLog log;
  const bool received = k % 3 != 1;
  log.command_received(received);
  log.command_on_time(received && k % 4 != 0);
  log.loop_round_trip_ns(received ? static_cast<std::int64_t>(100'000 + k) : -1);
  log.deadline_misses(k / 100);
  log.watchdog_trips(k / 1000);
  return log;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    double seconds = 30.0;
    if (argc > 1) {
      char* end = nullptr;
      seconds = std::strtod(argv[1], &end);
      if (end == argv[1] || *end != '\0' || !(seconds > 0.0)) {
        std::fprintf(stderr, "exo-live-channels-fixture: seconds must be a positive number, got \"%s\"\n", argv[1]);
        return 2;
      }
    }
    exo::live::LiveServerOptions options;
    options.server_name = "exo-live-channels-fixture";
    exo::live::LiveServer server(options);
    exo::live::LivePublisher publisher(server, 0.001);
    server.start();
    std::printf("port %u\n", static_cast<unsigned>(server.port()));
    std::fflush(stdout);

    std::atomic<bool> stdin_open{true};
    std::thread watcher([&] {
      while (std::fgetc(stdin) != EOF) {
      }
      stdin_open = false;
    });
    watcher.detach();

    exo::LatencyHistogram loop;
    exo_msgs::ProcessStatus status;
    std::array<char, 32> name{};
    std::copy_n("plant", 5, name.begin());
    status.process_name(name);
    std::array<char, 64> settings{};
    const std::string text = "fifo=80 \"quoted\" back\\slash";
    std::copy(text.begin(), text.end(), settings.begin());
    status.realtime_settings(settings);
    status.state(exo_msgs::PROCESS_RUNNING);
    status.pid(4242);

    const auto start = std::chrono::steady_clock::now();
    const auto samples = static_cast<std::uint64_t>(seconds * 1000.0);
    bool all_published = true;
    for (std::uint64_t k = 0; k < samples && stdin_open.load(); ++k) {
      std::this_thread::sleep_until(start + std::chrono::milliseconds(k));
      const exo::SampleRecord r = record(k);
      const exo_msgs::SampleLog log = log_of(k);
      loop.add(log.loop_round_trip_ns());
      all_published = publisher.publish_sample(r, log) && all_published;
      if (k % 100 == 99) {
        all_published = publisher.publish_histogram(loop, r.t_s) && all_published;
        status.samples_processed(k + 1);
        all_published = publisher.publish_status(status, r.t_s) && all_published;
        exo::live::MonitorLiveCounters counts;
        counts.rows = k + 1;
        counts.samples_lost = (k + 1) / 3;
        counts.expected_samples = 30'000;
        counts.set_server_counters(server.counters());
        all_published = publisher.publish_monitor(counts, r.t_s) && all_published;
      }
    }
    const exo::live::LivePublisherCounters& c = publisher.counters();
    std::fprintf(stderr, "exo-live-channels-fixture: records %llu, refused %llu, encode failures %llu\n",
                 static_cast<unsigned long long>(c.records_published), static_cast<unsigned long long>(c.publish_refused),
                 static_cast<unsigned long long>(c.encode_failures));
    server.stop();
    return all_published ? 0 : 1;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "exo-live-channels-fixture: %s\n", error.what());
    return 1;
  }
}
