// exo-live-server-fixture: a LiveServer on an ephemeral loopback port publishing two channels at
// 1 kHz with a known pattern, for the reference Foxglove client (client.mjs). Prints
// "port <n>" once listening, then publishes for <seconds> (default 30) or until stdin closes.
//
// Sample k (timestamp k ms, in ns): seq = k, hip_rad = k * 0.001, knee_rad = k * -0.002, as
//   /exo/joint_state_json  json, jsonschema: {"seq":k,"hip_rad":...,"knee_rad":...}
//   /exo/joint_state_cdr   cdr (little-endian CDR, ROS 2 style), ros2msg: uint32 seq, float64 hip_rad, float64 knee_rad
// and /exo/withdrawn, which carries nothing and is removed 300 ms after the first client connected.
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>
#include <string>
#include <thread>

#include "live_server/live_server.h"

namespace {

constexpr std::string_view kJsonSchema =
    R"({"type":"object","properties":{"seq":{"type":"integer"},"hip_rad":{"type":"number"},"knee_rad":{"type":"number"}}})";
constexpr std::string_view kRos2Msg = "uint32 seq\nfloat64 hip_rad\nfloat64 knee_rad\n";

void put_le(std::byte* out, const void* value, std::size_t size) {
  // x86-64 and aarch64 Linux are little-endian, as the CDR encapsulation below declares.
  std::memcpy(out, value, size);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    double seconds = 30.0;
    if (argc > 1) {
      char* end = nullptr;
      seconds = std::strtod(argv[1], &end);
      if (end == argv[1] || *end != '\0' || !(seconds > 0.0)) {
        std::fprintf(stderr, "exo-live-server-fixture: seconds must be a positive number, got \"%s\"\n", argv[1]);
        return 2;
      }
    }
    exo::live::LiveServerOptions options;
    options.server_name = "exo-live-server-fixture";
    exo::live::LiveServer server(options);
    const exo::live::ChannelId json_channel =
        server.add_channel("/exo/joint_state_json", "json", "exo.JointState", "jsonschema", std::string(kJsonSchema));
    const exo::live::ChannelId cdr_channel =
        server.add_channel("/exo/joint_state_cdr", "cdr", "exo_msgs/msg/JointState", "ros2msg", std::string(kRos2Msg));
    const exo::live::ChannelId withdrawn = server.add_channel("/exo/withdrawn", "json", "exo.Nothing", "jsonschema", "{}");
    server.start();
    std::printf("port %u\n", static_cast<unsigned>(server.port()));
    std::fflush(stdout);

    // Ends early when the test closes our stdin.
    std::atomic<bool> stdin_open{true};
    std::thread watcher([&] {
      while (std::fgetc(stdin) != EOF) {
      }
      stdin_open = false;
    });
    watcher.detach();

    const auto start = std::chrono::steady_clock::now();
    const auto samples = static_cast<std::uint64_t>(seconds * 1000.0);
    std::uint64_t refused = 0;
    std::array<char, 160> json{};
    std::array<std::byte, 28> cdr{};
    std::optional<std::chrono::steady_clock::time_point> first_client_seen;
    bool withdrawn_removed = false;
    for (std::uint64_t k = 0; k < samples && stdin_open.load(); ++k) {
      std::this_thread::sleep_until(start + std::chrono::milliseconds(k));
      if (!withdrawn_removed) {
        const auto now = std::chrono::steady_clock::now();
        if (!first_client_seen && server.counters().clients_accepted > 0) first_client_seen = now;
        if (first_client_seen && now - *first_client_seen >= std::chrono::milliseconds(300)) {
          server.remove_channel(withdrawn);
          withdrawn_removed = true;
        }
      }
      const double hip_rad = static_cast<double>(k) * 0.001;
      const double knee_rad = static_cast<double>(k) * -0.002;
      const std::uint64_t timestamp_ns = k * 1'000'000ull;
      const int length = std::snprintf(json.data(), json.size(), R"({"seq":%llu,"hip_rad":%.17g,"knee_rad":%.17g})",
                                       static_cast<unsigned long long>(k), hip_rad, knee_rad);
      const auto seq = static_cast<std::uint32_t>(k);
      cdr[0] = std::byte{0x00};  // encapsulation: CDR_LE
      cdr[1] = std::byte{0x01};
      put_le(cdr.data() + 4, &seq, 4);  // offset 0 of the body
      put_le(cdr.data() + 12, &hip_rad, 8);  // offset 8: float64 aligned to 8
      put_le(cdr.data() + 20, &knee_rad, 8);
      if (!server.publish(json_channel, timestamp_ns,
                          std::as_bytes(std::span<const char>(json.data(), static_cast<std::size_t>(length))))) {
        ++refused;
      }
      if (!server.publish(cdr_channel, timestamp_ns, cdr)) ++refused;
    }
    const exo::live::LiveServerCounters counters = server.counters();
    std::fprintf(stderr, "exo-live-server-fixture: refused %llu, sent %llu, decimated %llu, backpressure %llu\n",
                 static_cast<unsigned long long>(refused), static_cast<unsigned long long>(counters.messages_sent),
                 static_cast<unsigned long long>(counters.dropped_decimated),
                 static_cast<unsigned long long>(counters.dropped_backpressure));
    server.stop();
    return refused == 0 ? 0 : 1;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "exo-live-server-fixture: %s\n", error.what());
    return 1;
  }
}
