#pragma once
/// A Foxglove WebSocket protocol (v1) server for watching a run live in Foxglove Studio,
/// Lichtblick or PlotJuggler, and a plain HTTP file server for a dashboard, on one port.
///
/// It is off the control path by construction: publish() copies the sample into a bounded ring
/// (components/live_server/sample_intake.h) and returns; everything else happens on the server's
/// own io thread. Per client and channel the io thread sends at most one sample per
/// 1/max_rate_hz (the newest of the interval) and holds at most max_queue_bytes; what does not fit
/// is dropped and counted, and a client whose socket makes no progress for stall_timeout is
/// disconnected and counted. No DDS.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace exo::live {

using ChannelId = std::uint32_t;

namespace detail {
struct ServerState;
}

struct LiveServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 0;          ///< 0: an ephemeral port, see LiveServer::port()
  std::string static_root;         ///< folder served over HTTP GET; "" serves nothing
  std::string server_name = "exo-monitor";
  std::size_t max_queue_bytes = 1u << 20;  ///< per client: frames waiting for its socket
  double max_rate_hz = 60.0;               ///< per channel per client
  std::chrono::milliseconds stall_timeout{3000};  ///< no write progress this long: disconnect
  std::size_t intake_capacity_samples = 1024;     ///< publish() -> io thread ring
  std::size_t max_payload_bytes = 4096;           ///< larger samples are refused by publish()
  std::size_t max_channels = 64;
  /// SO_SNDBUF of each client socket (0: the kernel's default). A small buffer makes a stalled
  /// client show up as queued bytes here, where it is bounded and counted, not in the kernel.
  int socket_send_buffer_bytes = 0;
};

struct LiveServerCounters {
  std::uint64_t clients_connected = 0;      ///< WebSocket clients now
  std::uint64_t clients_accepted = 0;       ///< WebSocket clients ever
  std::uint64_t handshakes_refused = 0;     ///< upgrades offering none of our subprotocols
  std::uint64_t messages_sent = 0;          ///< Message Data frames written to a socket
  std::uint64_t dropped_decimated = 0;      ///< samples a subscriber skipped by max_rate_hz
  std::uint64_t dropped_backpressure = 0;   ///< samples dropped: the client's queue was full
  std::uint64_t dropped_intake_full = 0;    ///< publish() refused: the ring was full
  std::uint64_t publish_rejected = 0;       ///< publish() refused: unknown or removed channel, or too long
  std::uint64_t stall_disconnects = 0;      ///< clients closed for making no progress
  std::uint64_t http_requests = 0;          ///< plain HTTP requests answered
};

class LiveServer {
 public:
  /// Allocates the intake ring and channel table. Throws std::invalid_argument naming the option
  /// (max_rate_hz, max_queue_bytes, max_channels, ...) if it is out of range.
  explicit LiveServer(LiveServerOptions options);
  /// Stops the server (closing every client) if it runs.
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  /// Binds, listens and starts the io thread. Throws std::runtime_error naming the address and
  /// port if binding fails, std::logic_error if called twice.
  void start();
  /// Closes the listener and every client, joins the io thread. Idempotent.
  void stop();
  /// The bound port once started (the ephemeral one when options.port was 0), else 0.
  [[nodiscard]] std::uint16_t port() const noexcept;

  /// Registers a channel, before or after start(); connected clients get an advertise for it.
  /// The strings are passed through to clients: e.g. ("json", "jsonschema", <JSON Schema>) or
  /// ("cdr", "ros2msg", <.msg text>). Throws std::length_error past max_channels. Not for the
  /// producer's hot path (it allocates and locks).
  ChannelId add_channel(std::string topic, std::string encoding, std::string schema_name,
                        std::string schema_encoding, std::string schema_text);

  /// Withdraws a channel: publish() refuses it from then on, connected clients get an unadvertise
  /// within one tick and lose their subscriptions to it. Its id is not reused. Throws
  /// std::out_of_range for an id add_channel never returned; removing twice does nothing.
  void remove_channel(ChannelId channel);

  /// Hands one sample to the io thread. Never blocks on a client, never allocates: it copies into
  /// the ring or, when the ring is full, the channel is unknown or removed or the payload is longer than
  /// max_payload_bytes, returns false and counts it. Callable before start() (samples wait in
  /// the ring) and from several threads (they serialize for one copy).
  bool publish(ChannelId channel, std::uint64_t timestamp_ns, std::span<const std::byte> payload) noexcept;

  [[nodiscard]] LiveServerCounters counters() const noexcept;

 private:
  std::unique_ptr<detail::ServerState> impl_;
};

}  // namespace exo::live
