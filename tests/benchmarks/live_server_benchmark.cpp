// What LiveServer::publish() costs the producer (exo-monitor's intake), measured around the call
// alone at a paced 1 kHz per channel with the io thread draining and Foxglove clients subscribed, and
// the raw cost of the intake ring.
// Run: build/release/bin/exo-live-server-benchmark
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#pragma GCC diagnostic pop

#include "live_server/live_server.h"
#include "live_server/sample_intake.h"

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

// A subscribed Foxglove client reading on its own thread until the server closes it.
class ReadingClient {
 public:
  ReadingClient(std::uint16_t port, exo::live::ChannelId channel) {
    ws_.next_layer().connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    ws_.set_option(websocket::stream_base::decorator([](websocket::request_type& request) {
      request.set(beast::http::field::sec_websocket_protocol, "foxglove.websocket.v1");
    }));
    ws_.handshake("127.0.0.1", "/");
    ws_.text(true);
    ws_.write(asio::buffer(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":)" + std::to_string(channel) + "}]}"));
    reader_ = std::thread([this] {
      beast::flat_buffer buffer;
      boost::system::error_code error;
      while (!error) {
        ws_.read(buffer, error);
        buffer.consume(buffer.size());
      }
    });
  }
  ~ReadingClient() { reader_.join(); }
  ReadingClient(const ReadingClient&) = delete;
  ReadingClient& operator=(const ReadingClient&) = delete;

 private:
  asio::io_context io_;
  websocket::stream<tcp::socket> ws_{io_};
  std::thread reader_;
};

// Args: payload bytes, subscribed clients. Each iteration is one publish() at a 1 ms pace, timed
// around the call only (manual time), so the figure is the producer's cost in steady state.
void BM_PublishPacedWithClients(benchmark::State& state) {
  const auto payload_bytes = static_cast<std::size_t>(state.range(0));
  const auto client_count = static_cast<int>(state.range(1));
  exo::live::LiveServerOptions options;
  options.max_payload_bytes = 4096;
  auto server = std::make_unique<exo::live::LiveServer>(options);
  const exo::live::ChannelId channel = server->add_channel("/bench", "cdr", "Bench", "ros2msg", "uint8[] data\n");
  server->start();
  std::vector<std::unique_ptr<ReadingClient>> clients;
  for (int i = 0; i < client_count; ++i) clients.push_back(std::make_unique<ReadingClient>(server->port(), channel));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));

  const std::vector<std::byte> payload(payload_bytes, std::byte{0x5a});
  std::uint64_t k = 0;
  std::int64_t worst_ns = 0;
  Clock::time_point due = Clock::now();
  for (auto _ : state) {
    due += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(due);
    const Clock::time_point before = Clock::now();
    const bool accepted = server->publish(channel, ++k, payload);
    const Clock::duration took = Clock::now() - before;
    benchmark::DoNotOptimize(accepted);
    worst_ns = std::max<std::int64_t>(worst_ns, std::chrono::duration_cast<std::chrono::nanoseconds>(took).count());
    state.SetIterationTime(std::chrono::duration<double>(took).count());
  }
  const exo::live::LiveServerCounters counters = server->counters();
  state.counters["worst_ns"] = static_cast<double>(worst_ns);
  state.counters["refused"] = static_cast<double>(counters.dropped_intake_full + counters.publish_rejected);
  state.counters["sent"] = static_cast<double>(counters.messages_sent);
  server.reset();  // closes the clients, whose readers then end
  clients.clear();
}
BENCHMARK(BM_PublishPacedWithClients)
    ->ArgsProduct({{64, 1024, 4096}, {0, 2}})
    ->UseManualTime()
    ->Unit(benchmark::kNanosecond)
    ->Iterations(2000);

// The ring alone, unpaced and warm: one push (what publish() adds to it: the channel check and
// a counter) and the io thread's pop, on one thread so the figure does not depend on a second
// free core.
void BM_SampleIntakePushPop(benchmark::State& state) {
  const auto payload_bytes = static_cast<std::size_t>(state.range(0));
  exo::live::SampleIntake intake(1024, 4096);
  const std::vector<std::byte> payload(payload_bytes, std::byte{0x5a});
  exo::live::SampleIntake::Sample sample;
  std::uint64_t k = 0;
  for (auto _ : state) {
    const bool pushed = intake.push(1, ++k, payload);
    const bool popped = intake.pop(sample);
    benchmark::DoNotOptimize(pushed);
    benchmark::DoNotOptimize(popped);
    benchmark::DoNotOptimize(sample.payload.data());
  }
}
BENCHMARK(BM_SampleIntakePushPop)->Arg(64)->Arg(1024)->Arg(4096)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
