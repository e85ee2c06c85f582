// The live server against real clients over loopback: Beast WebSocket clients speaking the
// Foxglove protocol, a client that upgrades and then never reads, and plain HTTP GETs.
#include "live_server/live_server.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#pragma GCC diagnostic pop
#include <nlohmann/json.hpp>

#include "allocation_guard.h"

namespace exo::live {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace fs = std::filesystem;
using tcp = asio::ip::tcp;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

std::vector<std::byte> payload_for(std::uint64_t k, std::size_t size) {
  std::vector<std::byte> bytes(size);
  for (std::size_t i = 0; i < size; ++i) bytes[i] = static_cast<std::byte>((k + i) & 0xFF);
  return bytes;
}

std::uint32_t read_u32_le(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}
std::uint64_t read_u64_le(const std::string& s, std::size_t at) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}

struct Frame {
  std::string bytes;
  bool binary = false;
};

// A Foxglove client on Beast; every read has a deadline so a server bug fails the test, not CTest.
class TestClient {
 public:
  explicit TestClient(int receive_buffer_bytes = 0) : receive_buffer_bytes_(receive_buffer_bytes) {}

  // Returns the negotiated subprotocol; throws beast::system_error when the upgrade is refused.
  std::string connect(std::uint16_t port, const std::optional<std::string>& offered) {
    tcp::socket& socket = ws_.next_layer();
    socket.open(tcp::v4());
    if (receive_buffer_bytes_ > 0) socket.set_option(asio::socket_base::receive_buffer_size(receive_buffer_bytes_));
    socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    ws_.set_option(websocket::stream_base::decorator([offered](websocket::request_type& request) {
      if (offered) request.set(http::field::sec_websocket_protocol, *offered);
    }));
    ws_.handshake(response_, "127.0.0.1:" + std::to_string(port), "/");
    return std::string(response_[http::field::sec_websocket_protocol]);
  }

  std::optional<Frame> read(std::chrono::milliseconds timeout) {
    beast::flat_buffer buffer;
    bool done = false;
    boost::system::error_code error;
    ws_.async_read(buffer, [&](const boost::system::error_code& e, std::size_t) {
      error = e;
      done = true;
    });
    io_.restart();
    io_.run_for(timeout);
    if (!done) {
      ws_.next_layer().cancel();
      io_.restart();
      io_.run();
      broken_ = true;  // a cancelled read leaves the stream unusable
      return std::nullopt;
    }
    if (error) {
      closed_ = true;
      return std::nullopt;
    }
    return Frame{beast::buffers_to_string(buffer.data()), ws_.got_binary()};
  }

  json read_json(std::chrono::milliseconds timeout = 2s) {
    const std::optional<Frame> frame = read(timeout);
    if (!frame) throw std::runtime_error("no frame within the timeout");
    if (frame->binary) throw std::runtime_error("expected a text frame, got binary");
    return json::parse(frame->bytes);
  }

  // Reads text frames until one with this op.
  json read_op(const std::string& op, std::chrono::milliseconds timeout = 2s) {
    const Clock::time_point end = Clock::now() + timeout;
    while (Clock::now() < end) {
      const std::optional<Frame> frame = read(std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()));
      if (!frame) break;
      if (frame->binary) continue;
      json message = json::parse(frame->bytes);
      if (message.value("op", "") == op) return message;
    }
    throw std::runtime_error("no \"" + op + "\" message within the timeout");
  }

  void send_json(const json& message) {
    ws_.text(true);
    ws_.write(asio::buffer(message.dump()));
  }

  void subscribe(std::uint32_t id, ChannelId channel) {
    send_json({{"op", "subscribe"}, {"subscriptions", json::array({{{"id", id}, {"channelId", channel}}})}});
  }

  // Reads whatever is still buffered; true once the server has closed the connection.
  bool closed_within(std::chrono::milliseconds timeout) {
    const Clock::time_point end = Clock::now() + timeout;
    while (!closed_ && !broken_ && Clock::now() < end) {
      read(std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()));
    }
    return closed_;
  }


 private:
  int receive_buffer_bytes_;
  asio::io_context io_;
  websocket::stream<tcp::socket> ws_{io_};
  websocket::response_type response_;
  bool closed_ = false;
  bool broken_ = false;
};

// Connects, reads serverInfo and the first advertise, subscribes; returns once the server has
// surely processed the subscribe (a status reply to a deliberately unknown op orders it).
void connect_and_subscribe(TestClient& client, std::uint16_t port, const std::vector<std::pair<std::uint32_t, ChannelId>>& subs) {
  client.connect(port, "foxglove.websocket.v1");
  client.read_op("serverInfo");
  client.read_op("advertise");
  for (const auto& [id, channel] : subs) client.subscribe(id, channel);
  client.send_json({{"op", "exoBarrier"}});
  client.read_op("status");
}

// The HTTP status of a hand-written upgrade request offering these subprotocols.
unsigned upgrade_status(std::uint16_t port, const std::optional<std::string>& offered) {
  asio::io_context io;
  tcp::socket socket(io);
  socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  http::request<http::empty_body> request{http::verb::get, "/", 11};
  request.set(http::field::host, "127.0.0.1");
  request.set(http::field::upgrade, "websocket");
  request.set(http::field::connection, "Upgrade");
  request.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
  request.set(http::field::sec_websocket_version, "13");
  if (offered) request.set(http::field::sec_websocket_protocol, *offered);
  http::write(socket, request);
  beast::flat_buffer buffer;
  http::response<http::string_body> response;
  http::read(socket, buffer, response);
  return response.result_int();
}

LiveServerOptions loopback_options() {
  LiveServerOptions options;
  options.bind_address = "127.0.0.1";
  options.port = 0;
  return options;
}

TEST(LiveServer, ReportsTheEphemeralPortItBound) {
  LiveServer server(loopback_options());
  EXPECT_EQ(server.port(), 0);
  server.start();
  EXPECT_GT(server.port(), 0);
  server.stop();
  EXPECT_EQ(server.port(), 0);
  server.stop();  // idempotent
}

TEST(LiveServer, RejectsBadOptionsNamingThem) {
  LiveServerOptions options = loopback_options();
  options.max_rate_hz = 0.0;
  try {
    LiveServer server(options);
    FAIL() << "max_rate_hz 0 accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("max_rate_hz"), std::string::npos) << error.what();
  }
  options = loopback_options();
  options.max_queue_bytes = 10;
  EXPECT_THROW(LiveServer{options}, std::invalid_argument);
  options = loopback_options();
  options.bind_address = "not-an-address";
  LiveServer server(options);
  EXPECT_THROW(server.start(), std::runtime_error);
}

TEST(LiveServer, NegotiatesWhicheverFoxgloveSubprotocolTheClientOffers) {
  LiveServer server(loopback_options());
  server.start();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"foxglove.websocket.v1", "foxglove.websocket.v1"},
      {"foxglove.sdk.v1", "foxglove.sdk.v1"},
      {"mqtt, foxglove.sdk.v1", "foxglove.sdk.v1"},
      {"foxglove.websocket.v1, foxglove.sdk.v1", "foxglove.websocket.v1"},
  };
  for (const auto& [offered, expected] : cases) {
    TestClient client;
    EXPECT_EQ(client.connect(server.port(), offered), expected) << "offered " << offered;
    const json info = client.read_json();
    EXPECT_EQ(info["op"], "serverInfo") << "offered " << offered;
  }
  EXPECT_EQ(server.counters().clients_accepted, cases.size());
  EXPECT_EQ(server.counters().handshakes_refused, 0u);
}

TEST(LiveServer, RefusesAnUpgradeOfferingNoneOfItsSubprotocols) {
  LiveServer server(loopback_options());
  server.start();
  for (const std::optional<std::string>& offered : {std::optional<std::string>("mqtt, foxglove.websocket.v2"),
                                                    std::optional<std::string>()}) {
    TestClient client;
    EXPECT_THROW(client.connect(server.port(), offered), beast::system_error);
    EXPECT_EQ(upgrade_status(server.port(), offered), 400u);
  }
  EXPECT_EQ(server.counters().handshakes_refused, 4u);
  EXPECT_EQ(server.counters().clients_accepted, 0u);
  EXPECT_EQ(server.counters().clients_connected, 0u);
}

TEST(LiveServer, SendsServerInfoThenAdvertiseOnConnectAndAdvertisesLaterChannels) {
  LiveServerOptions options = loopback_options();
  options.server_name = "exo-monitor test";
  LiveServer server(options);
  const ChannelId json_channel = server.add_channel("/exo/state_json", "json", "exo.State", "jsonschema",
                                                    R"({"type":"object","properties":{"x":{"type":"number"}}})");
  const ChannelId cdr_channel = server.add_channel("/exo/state", "cdr", "exo_msgs/msg/State", "ros2msg", "float64 x\n");
  server.start();
  TestClient client;
  client.connect(server.port(), "foxglove.sdk.v1");

  const json info = client.read_json();
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "exo-monitor test");
  EXPECT_TRUE(info["capabilities"].is_array());
  EXPECT_TRUE(info.contains("sessionId"));

  const json advertise = client.read_json();
  ASSERT_EQ(advertise["op"], "advertise");
  ASSERT_EQ(advertise["channels"].size(), 2u);
  const json& first = advertise["channels"][0];
  EXPECT_EQ(first["id"], json_channel);
  EXPECT_EQ(first["topic"], "/exo/state_json");
  EXPECT_EQ(first["encoding"], "json");
  EXPECT_EQ(first["schemaName"], "exo.State");
  EXPECT_EQ(first["schemaEncoding"], "jsonschema");
  EXPECT_EQ(first["schema"], R"({"type":"object","properties":{"x":{"type":"number"}}})");
  const json& second = advertise["channels"][1];
  EXPECT_EQ(second["id"], cdr_channel);
  EXPECT_EQ(second["encoding"], "cdr");
  EXPECT_EQ(second["schemaEncoding"], "ros2msg");
  EXPECT_EQ(second["schema"], "float64 x\n");

  const ChannelId late = server.add_channel("/exo/late", "json", "exo.Late", "jsonschema", "{}");
  const json later = client.read_op("advertise");
  ASSERT_EQ(later["channels"].size(), 1u);
  EXPECT_EQ(later["channels"][0]["id"], late);
  EXPECT_EQ(later["channels"][0]["topic"], "/exo/late");
}

TEST(LiveServer, SubscriberReceivesMessageDataWithItsIdTheTimestampAndThePayload) {
  LiveServer server(loopback_options());
  server.add_channel("/a", "json", "A", "jsonschema", "{}");
  const ChannelId channel = server.add_channel("/b", "cdr", "B", "ros2msg", "uint8[] data\n");
  server.start();
  TestClient client;
  connect_and_subscribe(client, server.port(), {{42, channel}});

  std::map<std::uint64_t, std::vector<std::byte>> published;
  for (std::uint64_t k = 0; k < 5; ++k) {
    const std::uint64_t timestamp_ns = 1'000'000'000ull * 1700000000ull + k * 123'456'789ull;
    published[timestamp_ns] = payload_for(k, 100 + k);
    ASSERT_TRUE(server.publish(channel, timestamp_ns, published[timestamp_ns]));
    const std::optional<Frame> frame = client.read(2s);
    ASSERT_TRUE(frame) << "sample " << k;
    ASSERT_TRUE(frame->binary);
    ASSERT_EQ(frame->bytes.size(), 13 + published[timestamp_ns].size());
    EXPECT_EQ(static_cast<unsigned char>(frame->bytes[0]), 0x01);
    EXPECT_EQ(read_u32_le(frame->bytes, 1), 42u);
    EXPECT_EQ(read_u64_le(frame->bytes, 5), timestamp_ns);
    EXPECT_EQ(std::memcmp(frame->bytes.data() + 13, published[timestamp_ns].data(), published[timestamp_ns].size()), 0);
    std::this_thread::sleep_for(20ms);  // past the 60 Hz interval, so none is decimated
  }
  EXPECT_EQ(server.counters().messages_sent, 5u);
  EXPECT_EQ(server.counters().dropped_decimated, 0u);
}

TEST(LiveServer, RemovedChannelIsUnadvertisedRefusedAndNotOfferedToNewClients) {
  LiveServer server(loopback_options());
  const ChannelId kept = server.add_channel("/kept", "json", "K", "jsonschema", "{}");
  const ChannelId removed = server.add_channel("/removed", "json", "R", "jsonschema", "{}");
  server.start();
  TestClient client;
  connect_and_subscribe(client, server.port(), {{1, removed}});
  server.remove_channel(removed);
  server.remove_channel(removed);  // twice: nothing more
  const json unadvertise = client.read_op("unadvertise");
  EXPECT_EQ(unadvertise["channelIds"], json::array({removed}));
  EXPECT_FALSE(server.publish(removed, 1, payload_for(1, 4)));
  EXPECT_EQ(server.counters().publish_rejected, 1u);
  EXPECT_THROW(server.remove_channel(removed + 5), std::out_of_range);

  TestClient late;
  late.connect(server.port(), "foxglove.sdk.v1");
  late.read_op("serverInfo");
  const json advertise = late.read_op("advertise");
  ASSERT_EQ(advertise["channels"].size(), 1u);
  EXPECT_EQ(advertise["channels"][0]["id"], kept);
  late.subscribe(1, removed);
  EXPECT_EQ(late.read_op("status")["level"], 2);
}

TEST(LiveServer, RepliesWithAnErrorStatusToABadSubscribe) {
  LiveServer server(loopback_options());
  server.add_channel("/a", "json", "A", "jsonschema", "{}");
  server.start();
  TestClient client;
  client.connect(server.port(), "foxglove.websocket.v1");
  client.read_op("advertise");
  client.subscribe(1, 7);
  const json status = client.read_op("status");
  EXPECT_EQ(status["level"], 2);
  EXPECT_NE(status["message"].get<std::string>().find("channel 7"), std::string::npos) << status.dump();
  client.send_json({{"op", "subscribe"}, {"subscriptions", json::array({{{"id", 1}, {"channelId", 0}}, {{"id", 1}, {"channelId", 0}}})}});
  EXPECT_EQ(client.read_op("status")["level"], 2);  // the second reuses the id
}

TEST(LiveServer, RefusesUnknownChannelsAndOversizedPayloadsAtPublish) {
  LiveServerOptions options = loopback_options();
  options.max_payload_bytes = 16;
  LiveServer server(options);
  const ChannelId channel = server.add_channel("/a", "json", "A", "jsonschema", "{}");
  const std::vector<std::byte> small(16), big(17);
  EXPECT_TRUE(server.publish(channel, 1, small));
  EXPECT_FALSE(server.publish(channel, 1, big));
  EXPECT_FALSE(server.publish(channel + 1, 1, small));
  EXPECT_EQ(server.counters().publish_rejected, 2u);
}

// The producer's side allocates nothing once running, with clients subscribed and data flowing.
TEST(LiveServer, PublishAllocatesNothingWhileClientsReceive) {
  LiveServer server(loopback_options());
  const ChannelId channel = server.add_channel("/a", "cdr", "A", "ros2msg", "uint8[] data\n");
  server.start();
  TestClient client;
  connect_and_subscribe(client, server.port(), {{1, channel}});
  std::atomic<std::uint64_t> frames{0};
  std::thread reader([&] {
    while (client.read(1s)) frames.fetch_add(1);
  });
  const std::vector<std::byte> payload = payload_for(1, 512);
  std::size_t allocations = 0;
  int accepted = 0;
  {
    exo::testing::AllocationGuard guard;
    const Clock::time_point start = Clock::now();
    for (int k = 0; k < 500; ++k) {
      std::this_thread::sleep_until(start + std::chrono::milliseconds(k));
      if (server.publish(channel, static_cast<std::uint64_t>(k), payload)) ++accepted;
    }
    allocations = guard.allocations();
  }
  server.stop();
  reader.join();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(accepted, 500);
  EXPECT_GT(frames.load(), 10u);  // the samples did flow
}

TEST(LiveServer, UnsubscribeStopsTheStream) {
  LiveServer server(loopback_options());
  const ChannelId channel = server.add_channel("/a", "json", "A", "jsonschema", "{}");
  server.start();
  TestClient client;
  connect_and_subscribe(client, server.port(), {{3, channel}});
  client.send_json({{"op", "unsubscribe"}, {"subscriptionIds", json::array({3})}});
  client.send_json({{"op", "exoBarrier"}});
  client.read_op("status");
  for (int k = 0; k < 10; ++k) {
    server.publish(channel, static_cast<std::uint64_t>(k), payload_for(static_cast<std::uint64_t>(k), 4));
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_FALSE(client.read(200ms));
  EXPECT_EQ(server.counters().messages_sent, 0u);
}

// Publish two channels at 1 kHz for 1 s: each subscription gets at most one sample per 1/60 s
// (the newest), so about 60, and the rest is counted as decimated.
TEST(LiveServer, DecimatesAKilohertzStreamToMaxRatePerChannel) {
  LiveServer server(loopback_options());
  const ChannelId a = server.add_channel("/a", "json", "A", "jsonschema", "{}");
  const ChannelId b = server.add_channel("/b", "cdr", "B", "ros2msg", "uint8[] data\n");
  server.start();
  TestClient client;
  connect_and_subscribe(client, server.port(), {{10, a}, {11, b}});

  std::map<std::uint32_t, std::vector<std::uint64_t>> received;
  std::atomic<bool> reading{true};
  std::thread reader([&] {
    while (reading.load()) {
      const std::optional<Frame> frame = client.read(500ms);
      if (!frame) break;
      if (frame->binary) received[read_u32_le(frame->bytes, 1)].push_back(read_u64_le(frame->bytes, 5));
    }
  });
  constexpr int kSamples = 1000;
  const Clock::time_point start = Clock::now();
  for (int k = 0; k < kSamples; ++k) {
    std::this_thread::sleep_until(start + std::chrono::milliseconds(k));
    const auto timestamp_ns = static_cast<std::uint64_t>(k) * 1'000'000ull;
    server.publish(a, timestamp_ns, payload_for(static_cast<std::uint64_t>(k), 32));
    server.publish(b, timestamp_ns, payload_for(static_cast<std::uint64_t>(k), 64));
  }
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
  std::this_thread::sleep_for(50ms);
  reader.join();  // its next read times out once the stream has stopped
  reading = false;

  // Sends are at least 1/60 s apart and the last one comes at most an interval after the last
  // publish: floor(elapsed * 60) + 2 at most.
  const auto bound = static_cast<std::size_t>(elapsed_s * 60.0) + 2;
  for (const std::uint32_t id : {10u, 11u}) {
    const std::vector<std::uint64_t>& stamps = received[id];
    std::printf("subscription %u: %zu samples of %d in %.3f s (bound %zu)\n", id, stamps.size(), kSamples, elapsed_s, bound);
    EXPECT_LE(stamps.size(), bound) << "subscription " << id;
    EXPECT_GE(stamps.size(), 30u) << "subscription " << id << ": decimation must thin the stream, not stop it";
    EXPECT_TRUE(std::is_sorted(stamps.begin(), stamps.end()));
  }
  const LiveServerCounters counters = server.counters();
  EXPECT_EQ(counters.messages_sent, received[10].size() + received[11].size());
  EXPECT_EQ(counters.dropped_backpressure, 0u);
  // Every published sample was either sent or decimated, but for those after the last send.
  EXPECT_GE(counters.dropped_decimated + counters.messages_sent, 2u * kSamples - 2u * 20u);
  EXPECT_LE(counters.dropped_decimated + counters.messages_sent, 2u * kSamples);
}

// A client that upgrades, subscribes and never reads again must not slow the producer: publish()
// only copies into the ring. Its queue fills (samples dropped, counted), and once its socket has
// made no progress for stall_timeout it is disconnected (counted), while a reading client keeps
// receiving throughout.
TEST(LiveServer, StalledClientDoesNotSlowPublishAndIsDisconnected) {
  LiveServerOptions options = loopback_options();
  options.max_queue_bytes = 64 * 1024;
  options.max_payload_bytes = 2048;
  options.stall_timeout = 2s;
  options.socket_send_buffer_bytes = 4096;
  LiveServer server(options);
  const ChannelId a = server.add_channel("/a", "cdr", "A", "ros2msg", "uint8[] data\n");
  const ChannelId b = server.add_channel("/b", "cdr", "B", "ros2msg", "uint8[] data\n");
  server.start();

  TestClient stalled(/*receive_buffer_bytes=*/4096);
  connect_and_subscribe(stalled, server.port(), {{1, a}, {2, b}});
  TestClient healthy;
  connect_and_subscribe(healthy, server.port(), {{1, a}});
  std::atomic<std::uint64_t> healthy_frames{0};
  std::set<std::string> healthy_status_ids;  // written by the reader, read after it joined
  std::thread reader([&] {
    while (true) {
      const std::optional<Frame> frame = healthy.read(1s);
      if (!frame) break;
      if (frame->binary) {
        healthy_frames.fetch_add(1);
      } else {
        const json message = json::parse(frame->bytes);
        if (message.value("op", "") == "status") healthy_status_ids.insert(message.value("id", ""));
      }
    }
  });

  constexpr int kSamples = 10'000;  // 10 s at 1 kHz
  const std::vector<std::byte> payload = payload_for(7, 2048);
  std::vector<std::int64_t> publish_ns;
  publish_ns.reserve(kSamples);
  int refused = 0;
  std::int64_t max_lateness_ns = 0;
  const Clock::time_point start = Clock::now();
  for (int k = 0; k < kSamples; ++k) {
    const Clock::time_point due = start + std::chrono::milliseconds(k);
    std::this_thread::sleep_until(due);
    const Clock::time_point before = Clock::now();
    max_lateness_ns = std::max<std::int64_t>(max_lateness_ns, (before - due).count());
    const auto timestamp_ns = static_cast<std::uint64_t>(k) * 1'000'000ull;
    if (!server.publish(a, timestamp_ns, payload)) ++refused;
    if (!server.publish(b, timestamp_ns, payload)) ++refused;
    publish_ns.push_back((Clock::now() - before).count() / 2);
  }
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
  const LiveServerCounters counters = server.counters();
  server.stop();  // ends the healthy reader too
  reader.join();

  std::vector<std::int64_t> sorted = publish_ns;
  std::sort(sorted.begin(), sorted.end());
  std::printf("publish() over %d x2 samples with a stalled client: median %lld ns, p99 %lld ns, max %lld ns; "
              "producer max lateness %.3f ms; run %.3f s\n",
              kSamples, static_cast<long long>(sorted[sorted.size() / 2]),
              static_cast<long long>(sorted[sorted.size() * 99 / 100]), static_cast<long long>(sorted.back()),
              static_cast<double>(max_lateness_ns) / 1e6, elapsed_s);
  std::printf("counters: sent %llu, decimated %llu, backpressure %llu, intake full %llu, stall disconnects %llu, "
              "healthy client frames %llu\n",
              static_cast<unsigned long long>(counters.messages_sent),
              static_cast<unsigned long long>(counters.dropped_decimated),
              static_cast<unsigned long long>(counters.dropped_backpressure),
              static_cast<unsigned long long>(counters.dropped_intake_full),
              static_cast<unsigned long long>(counters.stall_disconnects),
              static_cast<unsigned long long>(healthy_frames.load()));

  // Every publish returned; the producer kept its 1 kHz schedule (generously: a loaded 2-core
  // host may stall it, but never by a client's doing).
  EXPECT_EQ(publish_ns.size(), static_cast<std::size_t>(kSamples));
  EXPECT_LT(elapsed_s, 12.0);
  EXPECT_EQ(static_cast<std::uint64_t>(refused), counters.dropped_intake_full);
  // The stalled client was dropped for backpressure, then disconnected; the healthy one stayed.
  EXPECT_GT(counters.dropped_backpressure, 0u);
  EXPECT_EQ(counters.stall_disconnects, 1u);
  EXPECT_EQ(counters.clients_connected, 1u);
  EXPECT_GT(healthy_frames.load(), 300u);  // ~600 at 60 Hz over 10 s
  EXPECT_EQ(healthy_status_ids.count("exo.live.backpressure"), 0u) << "the reading client lost samples";
}

// A client that pauses reading loses samples but stays connected, and is told so by a status.
TEST(LiveServer, SlowClientIsToldItLostSamplesAndStaysConnected) {
  LiveServerOptions options = loopback_options();
  options.max_queue_bytes = 16 * 1024;
  options.max_payload_bytes = 2048;
  options.stall_timeout = 10s;
  options.socket_send_buffer_bytes = 4096;
  LiveServer server(options);
  const ChannelId channel = server.add_channel("/a", "cdr", "A", "ros2msg", "uint8[] data\n");
  server.start();
  TestClient slow(/*receive_buffer_bytes=*/4096);
  connect_and_subscribe(slow, server.port(), {{1, channel}});
  const std::vector<std::byte> payload = payload_for(3, 2048);
  const Clock::time_point start = Clock::now();
  for (int k = 0; k < 1500; ++k) {  // 1.5 s at 1 kHz, not read meanwhile
    std::this_thread::sleep_until(start + std::chrono::milliseconds(k));
    server.publish(channel, static_cast<std::uint64_t>(k), payload);
  }
  std::optional<json> status;
  std::uint64_t frames = 0;
  while (const std::optional<Frame> frame = slow.read(1s)) {
    if (frame->binary) {
      ++frames;
      continue;
    }
    const json message = json::parse(frame->bytes);
    if (message.value("op", "") == "status" && message.value("id", "") == "exo.live.backpressure") status = message;
  }
  ASSERT_TRUE(status) << "no backpressure status";
  EXPECT_EQ((*status)["level"], 1);
  EXPECT_NE((*status)["message"].get<std::string>().find("dropped"), std::string::npos);
  EXPECT_GT(frames, 0u);
  const LiveServerCounters counters = server.counters();
  EXPECT_GT(counters.dropped_backpressure, 0u);
  EXPECT_EQ(counters.stall_disconnects, 0u);
  EXPECT_EQ(counters.clients_connected, 1u);
}

TEST(LiveServer, StopClosesConnectedClientsAndDestroyingARunningServerIsSafe) {
  auto server = std::make_unique<LiveServer>(loopback_options());
  const ChannelId channel = server->add_channel("/a", "json", "A", "jsonschema", "{}");
  server->start();
  TestClient first;
  connect_and_subscribe(first, server->port(), {{1, channel}});
  TestClient second;
  second.connect(server->port(), "foxglove.sdk.v1");
  second.read_op("serverInfo");  // sent once the server counted the client, not at the 101
  EXPECT_EQ(server->counters().clients_connected, 2u);
  server->stop();
  EXPECT_EQ(server->counters().clients_connected, 0u);
  EXPECT_TRUE(first.closed_within(2s)) << "the socket was not closed";

  auto running = std::make_unique<LiveServer>(loopback_options());
  running->start();
  TestClient third;
  third.connect(running->port(), "foxglove.websocket.v1");
  running.reset();
  EXPECT_TRUE(third.closed_within(2s));
}

// --- HTTP --------------------------------------------------------------------------------------

struct HttpReply {
  unsigned status = 0;
  std::string content_type;
  std::string body;
  std::string content_length;
};

// Sends the target verbatim, as a browser or curl --path-as-is would.
HttpReply http_get(std::uint16_t port, const std::string& target, http::verb verb = http::verb::get) {
  asio::io_context io;
  tcp::socket socket(io);
  socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  http::request<http::empty_body> request{verb, target, 11};
  request.set(http::field::host, "127.0.0.1");
  http::write(socket, request);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.skip(verb == http::verb::head);  // a HEAD reply announces a body it does not carry
  http::read(socket, buffer, parser);
  const http::response<http::string_body>& response = parser.get();
  return {response.result_int(), std::string(response[http::field::content_type]), response.body(),
          std::string(response[http::field::content_length])};
}

class LiveServerHttp : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "exo_live_http_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    base_ = pattern;
    fs::create_directories(base_ / "www" / "lib");
    files_ = {{"index.html", "<!doctype html><title>exo</title>"},
              {"lib/app.js", "console.log('exo');"},
              {"style.css", "body{}"},
              {"layout.json", "{\"panels\":[]}"},
              {"logo.png", std::string("\x89PNG\r\n\x1a\n", 8)},
              {"icon.svg", "<svg xmlns=\"http://www.w3.org/2000/svg\"/>"}};
    for (const auto& [name, text] : files_) std::ofstream(base_ / "www" / name, std::ios::binary) << text;
    std::ofstream(base_ / "secret.txt") << "secret";
    LiveServerOptions options = loopback_options();
    options.static_root = (base_ / "www").string();
    server_ = std::make_unique<LiveServer>(options);
    server_->start();
  }
  void TearDown() override {
    server_.reset();
    fs::remove_all(base_);
  }

  fs::path base_;
  std::map<std::string, std::string> files_;
  std::unique_ptr<LiveServer> server_;
};

TEST_F(LiveServerHttp, ServesStaticFilesWithTheirContentTypes) {
  const std::map<std::string, std::string> types = {
      {"index.html", "text/html; charset=utf-8"}, {"lib/app.js", "text/javascript; charset=utf-8"},
      {"style.css", "text/css; charset=utf-8"},   {"layout.json", "application/json"},
      {"logo.png", "image/png"},                  {"icon.svg", "image/svg+xml"}};
  for (const auto& [name, text] : files_) {
    const HttpReply reply = http_get(server_->port(), "/" + name);
    EXPECT_EQ(reply.status, 200u) << name;
    EXPECT_EQ(reply.content_type, types.at(name)) << name;
    EXPECT_EQ(reply.body, text) << name;
  }
  const HttpReply index = http_get(server_->port(), "/");
  EXPECT_EQ(index.status, 200u);
  EXPECT_EQ(index.body, files_.at("index.html"));
  EXPECT_EQ(http_get(server_->port(), "/missing.html").status, 404u);
  EXPECT_EQ(server_->counters().http_requests, files_.size() + 2);
}

TEST_F(LiveServerHttp, RefusesPathTraversalAndAbsolutePaths) {
  const std::uint16_t port = server_->port();
  for (const std::string target : {"/../secret.txt", "/lib/../../secret.txt", "/%2e%2e/secret.txt", "/..%2fsecret.txt",
                                   "/lib/..%5c..%5csecret.txt"}) {
    const HttpReply reply = http_get(port, target);
    EXPECT_EQ(reply.status, 400u) << target;
    EXPECT_EQ(reply.body.find("secret"), std::string::npos) << target;
  }
  const std::string absolute = (base_ / "secret.txt").string();
  for (const std::string& target : {std::string("/").append(absolute), std::string("//etc/passwd")}) {
    const HttpReply reply = http_get(port, target);
    EXPECT_EQ(reply.status, 404u) << target;
    EXPECT_EQ(reply.body.find("secret"), std::string::npos) << target;
  }
  EXPECT_EQ(http_get(port, absolute.substr(1)).status, 400u);  // not an origin-form target
}

TEST_F(LiveServerHttp, AnswersHeadWithTheLengthAndRefusesOtherMethods) {
  const HttpReply head = http_get(server_->port(), "/style.css", http::verb::head);
  EXPECT_EQ(head.status, 200u);
  EXPECT_EQ(head.content_type, "text/css; charset=utf-8");
  EXPECT_EQ(head.content_length, std::to_string(files_.at("style.css").size()));
  EXPECT_TRUE(head.body.empty());
  EXPECT_EQ(http_get(server_->port(), "/style.css", http::verb::post).status, 405u);
  EXPECT_EQ(http_get(server_->port(), "/style.css", http::verb::delete_).status, 405u);
}

TEST_F(LiveServerHttp, WebSocketAndHttpShareThePort) {
  TestClient client;
  EXPECT_EQ(client.connect(server_->port(), "foxglove.websocket.v1"), "foxglove.websocket.v1");
  EXPECT_EQ(client.read_json()["op"], "serverInfo");
  EXPECT_EQ(http_get(server_->port(), "/index.html").status, 200u);
}

TEST(LiveServerHttpNoRoot, ServesNothingWithoutAStaticRoot) {
  LiveServer server(loopback_options());
  server.start();
  EXPECT_EQ(http_get(server.port(), "/index.html").status, 404u);
}

}  // namespace
}  // namespace exo::live
