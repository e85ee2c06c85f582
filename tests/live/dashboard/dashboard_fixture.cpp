// exo-dashboard-fixture: a LiveServer serving the staged dashboard folder and publishing the live
// channels' JSON forms (/exo/<name>/json, docs/dashboard.md) with a known pattern at 1 kHz, for
// the dashboard's browser test (dashboard_test.mjs). Prints "port <n>" once listening, then
// publishes for <seconds> or until stdin closes (a line "pause" on stdin stops publishing, "resume"
// starts again).
// Usage: exo-dashboard-fixture <static root> [port (0: ephemeral)] [seconds (default 120)]
//
// Sample k, t_s = k * 0.001 (timestamp k ms), w(f) = 2*pi*f*t_s (pattern.mjs computes the same):
//   e1_rad = 0.02 sin w(1),  x1_ref_rad = 0.6 sin w(0.25),      x1_rad = x1_ref_rad + e1_rad
//   e3_rad = -0.03 cos w(0.7), x3_ref_rad = 0.9 sin(w(0.25) + 1), x3_rad = x3_ref_rad + e3_rad
//   d1_Nm = 3 sin w(0.4), d1_hat_Nm the same at t_s - 0.05; d2_Nm = 2 cos w(0.3), d2_hat_Nm likewise
//   no command when k mod 2000 >= 1800: u1_Nm, u2_Nm, loop_round_trip_us null
//   u1_Nm = 12 sin w(0.25) + 2 sin w(3), u2_Nm = -8 cos w(0.25)
//   loop_round_trip_us = 200 + (37 k mod 101), deadline_misses = floor(k / 1500)
// Every 1000 samples: loop_histogram (10 µs bins of the round trips so far) and monitor (rows = k + 1,
// the server's live counters); 50, 100, 150, 200 samples later the status of plant, observer,
// controller and monitor (STARTING in the first second, then RUNNING).
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "live_server/live_server.h"

namespace {

using Json = nlohmann::ordered_json;

constexpr std::uint64_t kSamplesPerPeriodic = 1000;

double wave(double frequency_hz, double t_s) { return 2.0 * std::numbers::pi * frequency_hz * t_s; }

bool command_missing(std::uint64_t k) { return k % 2000 >= 1800; }

// NaN is JSON null: nlohmann's dump writes a non-finite double as null, as the channels promise.
double or_nan(bool missing, double value) { return missing ? std::nan("") : value; }

std::uint64_t parse_unsigned(const char* text, const char* what) {
  char* end = nullptr;
  const unsigned long long value = std::strtoull(text, &end, 10);
  if (end == text || *end != '\0') throw std::invalid_argument(std::string(what) + " must be a whole number, got \"" + text + "\"");
  return value;
}

struct Histogram {
  std::map<std::uint64_t, std::uint64_t> counts_by_bin;  // bin index (10 µs wide) -> records
  std::uint64_t samples = 0;
  double max_us = 0.0;

  void add(double round_trip_us) {
    ++counts_by_bin[static_cast<std::uint64_t>(round_trip_us / 10.0)];
    ++samples;
    max_us = std::max(max_us, round_trip_us);
  }
  // The upper edge of the bin holding the given quantile.
  [[nodiscard]] double quantile_us(double q) const {
    std::uint64_t seen = 0;
    for (const auto& [bin, count] : counts_by_bin) {
      seen += count;
      if (static_cast<double>(seen) >= q * static_cast<double>(samples)) return static_cast<double>(bin + 1) * 10.0;
    }
    return std::nan("");
  }
};

const char* const kRoles[] = {"plant", "observer", "controller", "monitor"};
const char* const kRealtimeSettings[] = {"SCHED_FIFO priority 80, CPU 1, memory locked",
                                         "SCHED_FIFO priority 79, CPU 1, memory locked",
                                         "SCHED_FIFO priority 78, CPU 1, memory locked", "none (best effort)"};

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc < 2 || argc > 4) {
      std::fprintf(stderr, "usage: exo-dashboard-fixture <static root> [port] [seconds]\n");
      return 2;
    }
    exo::live::LiveServerOptions options;
    options.server_name = "exo-dashboard-fixture";
    options.static_root = argv[1];
    // Six samples a millisecond: a ring of 8192 rides out 1.3 s of the io thread starved of the
    // CPU (a loaded 2-core machine), where the default 1024 would refuse samples after 170 ms.
    options.intake_capacity_samples = 8192;
    options.max_payload_bytes = 2048;
    if (argc > 2) {
      const std::uint64_t port = parse_unsigned(argv[2], "port");
      if (port > 65535) throw std::invalid_argument("port must be at most 65535, got " + std::to_string(port));
      options.port = static_cast<std::uint16_t>(port);
    }
    const std::uint64_t seconds = argc > 3 ? parse_unsigned(argv[3], "seconds") : 120;

    exo::live::LiveServer server(options);
    const auto channel = [&](const std::string& name, const std::string& type_name) {
      return server.add_channel("/exo/" + name + "/json", "json", "exo_live/" + type_name, "jsonschema",
                                R"({"type":"object"})");
    };
    const exo::live::ChannelId tracking = channel("tracking", "Tracking");
    const exo::live::ChannelId estimates = channel("estimates", "Estimates");
    const exo::live::ChannelId disturbances = channel("disturbances", "Disturbances");
    const exo::live::ChannelId torques = channel("torques", "Torques");
    const exo::live::ChannelId surfaces = channel("surfaces", "Surfaces");
    const exo::live::ChannelId latency = channel("latency", "Latency");
    const exo::live::ChannelId loop_histogram = channel("loop_histogram", "LoopHistogram");
    const exo::live::ChannelId status = channel("status", "Status");
    const exo::live::ChannelId monitor = channel("monitor", "Monitor");
    // A CDR twin, as the monitor advertises: the dashboard must leave it alone. Nothing is published on it.
    server.add_channel("/exo/tracking", "cdr", "exo_live/msg/Tracking", "ros2msg", "uint64 k\nfloat64 t_s\n");
    server.start();
    std::printf("port %u\n", static_cast<unsigned>(server.port()));
    std::fflush(stdout);

    // Ends early when the test closes our stdin; a line "pause" stops publishing (the samples go
    // on being computed), "resume" starts again.
    std::atomic<bool> stdin_open{true};
    std::atomic<bool> paused{false};
    std::thread watcher([&] {
      std::array<char, 64> line{};
      while (std::fgets(line.data(), static_cast<int>(line.size()), stdin) != nullptr) {
        const std::string command(line.data());
        if (command == "pause\n") paused = true;
        if (command == "resume\n") paused = false;
      }
      stdin_open = false;
    });
    watcher.detach();

    std::uint64_t refused = 0;
    const auto publish = [&](exo::live::ChannelId id, std::uint64_t k, const Json& message) {
      if (paused.load()) return;
      const std::string text = message.dump();
      if (!server.publish(id, k * 1'000'000ull, std::as_bytes(std::span<const char>(text.data(), text.size())))) ++refused;
    };

    Histogram histogram;
    const auto start = std::chrono::steady_clock::now();
    const std::uint64_t samples = seconds * 1000;
    for (std::uint64_t k = 0; k < samples && stdin_open.load(); ++k) {
      std::this_thread::sleep_until(start + std::chrono::milliseconds(k));
      const double t_s = static_cast<double>(k) * 0.001;
      const bool missing = command_missing(k);

      const double x1_ref_rad = 0.6 * std::sin(wave(0.25, t_s));
      const double e1_rad = 0.02 * std::sin(wave(1.0, t_s));
      const double x3_ref_rad = 0.9 * std::sin(wave(0.25, t_s) + 1.0);
      const double e3_rad = -0.03 * std::cos(wave(0.7, t_s));
      publish(tracking, k, Json{{"k", k}, {"t_s", t_s}, {"x1_ref_rad", x1_ref_rad}, {"x1_rad", x1_ref_rad + e1_rad},
                                {"e1_rad", e1_rad}, {"x3_ref_rad", x3_ref_rad}, {"x3_rad", x3_ref_rad + e3_rad},
                                {"e3_rad", e3_rad}});
      publish(estimates, k, Json{{"k", k}, {"t_s", t_s}, {"x1_rad", x1_ref_rad + e1_rad}, {"x2_rad_s", 0.0},
                                 {"x3_rad", x3_ref_rad + e3_rad}, {"x4_rad_s", 0.0}, {"x1_hat_rad", x1_ref_rad},
                                 {"x2_hat_rad_s", 0.0}, {"x3_hat_rad", x3_ref_rad}, {"x4_hat_rad_s", 0.0}});
      publish(disturbances, k, Json{{"k", k}, {"t_s", t_s}, {"d1_Nm", 3.0 * std::sin(wave(0.4, t_s))},
                                    {"d2_Nm", 2.0 * std::cos(wave(0.3, t_s))},
                                    {"d1_hat_Nm", 3.0 * std::sin(wave(0.4, t_s - 0.05))},
                                    {"d2_hat_Nm", 2.0 * std::cos(wave(0.3, t_s - 0.05))}});
      const double u1_Nm = 12.0 * std::sin(wave(0.25, t_s)) + 2.0 * std::sin(wave(3.0, t_s));
      const double u2_Nm = -8.0 * std::cos(wave(0.25, t_s));
      publish(torques, k, Json{{"k", k}, {"t_s", t_s}, {"u1_Nm", or_nan(missing, u1_Nm)}, {"u2_Nm", or_nan(missing, u2_Nm)},
                               {"applied_u1_Nm", missing ? 0.0 : u1_Nm}, {"applied_u2_Nm", missing ? 0.0 : u2_Nm},
                               {"torque_saturated", 0}, {"safe_stage", 0}});
      publish(surfaces, k, Json{{"k", k}, {"t_s", t_s}, {"s1_rad_s", 0.1 * std::sin(wave(2.0, t_s))},
                                {"s2_rad_s", 0.1 * std::cos(wave(2.0, t_s))}});
      const double round_trip_us = 200.0 + static_cast<double>((37 * k) % 101);
      if (!missing) histogram.add(round_trip_us);
      const std::uint64_t deadline_misses = k / 1500;
      publish(latency, k, Json{{"k", k}, {"t_s", t_s}, {"loop_round_trip_us", or_nan(missing, round_trip_us)},
                               {"command_received", missing ? 0 : 1}, {"command_on_time", missing ? 0 : 1},
                               {"deadline_misses", deadline_misses}, {"watchdog_trips", 0}});

      // The server sends a client only the newest sample of a channel per 1/60 s: the roles'
      // statuses go 50 ms apart so that each one reaches the page.
      const std::uint64_t phase = k % kSamplesPerPeriodic;
      if (phase % 50 == 0 && phase / 50 >= 1 && phase / 50 <= std::size(kRoles)) {
        const std::size_t role = phase / 50 - 1;
        publish(status, k, Json{{"role", kRoles[role]}, {"state", k < kSamplesPerPeriodic ? "STARTING" : "RUNNING"},
                                {"realtime_settings", kRealtimeSettings[role]},
                                {"pid", static_cast<std::int64_t>(getpid())}, {"samples_processed", k + 1},
                                {"deadline_misses", role == 0 ? deadline_misses : 0}, {"lost_samples", 0},
                                {"watchdog_trips", 0}, {"failed_writes", 0}, {"foreign_inputs", 0}, {"safe_stage", 0},
                                {"estop_engaged", 0}});
      }
      if (phase != 0) continue;
      Json bin_upper_us = Json::array();
      Json counts = Json::array();
      for (const auto& [bin, count] : histogram.counts_by_bin) {
        bin_upper_us.push_back(static_cast<double>(bin + 1) * 10.0);
        counts.push_back(count);
      }
      publish(loop_histogram, k, Json{{"t_s", t_s}, {"samples", histogram.samples}, {"p50_us", histogram.quantile_us(0.5)},
                                      {"p99_us", histogram.quantile_us(0.99)}, {"max_us", histogram.max_us},
                                      {"bin_upper_us", bin_upper_us}, {"counts", counts}});
      const exo::live::LiveServerCounters live = server.counters();
      publish(monitor, k, Json{{"rows", k + 1}, {"samples_lost", 0}, {"expected_samples", k + 1},
                               {"live_clients", live.clients_connected},
                               {"live_dropped_decimated", live.dropped_decimated},
                               {"live_dropped_backpressure", live.dropped_backpressure},
                               {"live_stall_disconnects", live.stall_disconnects},
                               {"live_messages_sent", live.messages_sent}});
    }
    const exo::live::LiveServerCounters counters = server.counters();
    std::fprintf(stderr, "exo-dashboard-fixture: refused %llu, sent %llu, http requests %llu\n",
                 static_cast<unsigned long long>(refused), static_cast<unsigned long long>(counters.messages_sent),
                 static_cast<unsigned long long>(counters.http_requests));
    server.stop();
    return refused == 0 ? 0 : 1;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "exo-dashboard-fixture: %s\n", error.what());
    return 1;
  }
}
