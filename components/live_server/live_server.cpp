#include "live_server/live_server.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <deque>
#include <future>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

// Asio 1.74's scheduler trips GCC's -Wnull-dereference once inlined (a false positive inside
// Boost's own code); silenced for Boost's headers only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#pragma GCC diagnostic pop
#include <nlohmann/json.hpp>

#include "live_server/protocol.h"
#include "live_server/sample_intake.h"

namespace exo::live {

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

std::string_view to_std(beast::string_view s) noexcept { return {s.data(), s.size()}; }
beast::string_view to_beast(std::string_view s) noexcept { return {s.data(), s.size()}; }

// The io thread's period: drain the intake, send what is due, check for stalled clients.
constexpr std::chrono::milliseconds kTickPeriod{1};
constexpr std::chrono::seconds kHttpReadTimeout{30};
constexpr std::chrono::seconds kBackpressureStatusPeriod{5};
constexpr std::size_t kMaxClientMessageBytes = 1u << 20;
constexpr std::uint32_t kHttpBodyLimitBytes = 64u * 1024u;

struct Channel {
  // Set once by add_channel before channel_count publishes it; read-only afterwards.
  std::string topic;
  std::string encoding;
  std::string schema_name;
  std::string schema_encoding;
  std::string schema_text;
  std::atomic<bool> removed{false};  // set by remove_channel; never cleared (ids are not reused)
  // io thread only: the newest sample and how many have arrived.
  std::vector<std::byte> latest;
  std::size_t latest_size = 0;
  std::uint64_t latest_timestamp_ns = 0;
  std::uint64_t latest_sequence = 0;
};

json channel_json(ChannelId id, const Channel& channel) {
  json entry = {{"id", id},
                {"topic", channel.topic},
                {"encoding", channel.encoding},
                {"schemaName", channel.schema_name},
                {"schema", channel.schema_text}};
  if (!channel.schema_encoding.empty()) entry["schemaEncoding"] = channel.schema_encoding;
  return entry;
}

}  // namespace

class WebSocketSession;
class HttpSession;

namespace detail {
struct ServerState {
  explicit ServerState(LiveServerOptions opts);

  void on_tick(const boost::system::error_code& error);
  void do_accept();
  void shutdown();
  void drain_intake();

  // Declared first so that it is destroyed last: handlers it still holds own sessions that
  // refer back to this object.
  asio::io_context io;
  LiveServerOptions options;
  Clock::duration send_interval;
  SampleIntake intake;
  std::vector<Channel> channels;  // sized max_channels up front: never reallocates
  std::mutex add_channel_mutex;
  std::atomic<std::size_t> channel_count{0};
  std::atomic<std::uint64_t> removal_count{0};  // bumped by each remove_channel

  std::optional<tcp::acceptor> acceptor;
  asio::steady_timer tick_timer{io};
  Clock::time_point next_tick;
  std::vector<std::shared_ptr<WebSocketSession>> clients;  // io thread only
  std::vector<std::weak_ptr<HttpSession>> http_sessions;   // io thread only
  std::string session_id;
  bool stopping = false;  // io thread only

  std::thread thread;
  std::future<void> thread_done;
  std::atomic<std::uint16_t> bound_port{0};
  bool started = false;
  bool stopped = false;

  std::atomic<std::uint64_t> clients_connected{0};
  std::atomic<std::uint64_t> clients_accepted{0};
  std::atomic<std::uint64_t> handshakes_refused{0};
  std::atomic<std::uint64_t> messages_sent{0};
  std::atomic<std::uint64_t> dropped_decimated{0};
  std::atomic<std::uint64_t> dropped_backpressure{0};
  std::atomic<std::uint64_t> dropped_intake_full{0};
  std::atomic<std::uint64_t> publish_rejected{0};
  std::atomic<std::uint64_t> stall_disconnects{0};
  std::atomic<std::uint64_t> http_requests{0};
};
}  // namespace detail

// One Foxglove client after the upgrade. Lives on the io thread only.
class WebSocketSession : public std::enable_shared_from_this<WebSocketSession> {
 public:
  WebSocketSession(detail::ServerState& server, beast::tcp_stream stream, std::string subprotocol)
      : server_(server),
        ws_(std::move(stream)),
        subprotocol_(std::move(subprotocol)),
        withdrawn_(server.channels.size(), false) {}

  void start(http::request<http::string_body> request) {
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator([protocol = subprotocol_](websocket::response_type& response) {
      response.set(http::field::sec_websocket_protocol, protocol);
      response.set(http::field::server, "exo-live-server");
    }));
    ws_.read_message_max(kMaxClientMessageBytes);
    ws_.async_accept(request, [self = shared_from_this()](const boost::system::error_code& error) {
      self->on_accept(error);
    });
  }

  // Called every tick: advertise channels added since, unadvertise those removed since, send
  // each subscription's due sample.
  void pump(Clock::time_point now) {
    if (closed_ || !accepted_) return;
    if (advertised_count_ < server_.channel_count.load(std::memory_order_acquire)) advertise_new(false);
    const std::uint64_t removals = server_.removal_count.load(std::memory_order_acquire);
    if (removals != seen_removals_) {
      seen_removals_ = removals;
      json ids = json::array();
      for (std::size_t id = 0; id < advertised_count_; ++id) {
        if (withdrawn_[id] || !server_.channels[id].removed.load(std::memory_order_acquire)) continue;
        withdrawn_[id] = true;
        ids.push_back(id);
        std::erase_if(subscriptions_, [id](const Subscription& s) { return s.channel == id; });
      }
      if (!ids.empty()) send_text(json{{"op", "unadvertise"}, {"channelIds", std::move(ids)}}.dump());
    }
    for (Subscription& subscription : subscriptions_) {
      const Channel& channel = server_.channels[subscription.channel];
      if (channel.latest_sequence == subscription.last_sequence || now < subscription.next_send) continue;
      // Everything that arrived since the last send except the newest was decimated away.
      server_.dropped_decimated.fetch_add(channel.latest_sequence - subscription.last_sequence - 1,
                                          std::memory_order_relaxed);
      subscription.last_sequence = channel.latest_sequence;
      const Clock::time_point on_grid = subscription.next_send + server_.send_interval;
      subscription.next_send = on_grid > now ? on_grid : now + server_.send_interval;
      if (!send_sample(subscription.id, channel)) {
        server_.dropped_backpressure.fetch_add(1, std::memory_order_relaxed);
        ++backpressure_drops_;
      }
    }
    // A slow (not stalled) client hears that it is losing samples, at most every few seconds;
    // the status reuses one id so a client shows only the latest.
    if (backpressure_drops_ > 0 && now - last_backpressure_status_ >= kBackpressureStatusPeriod) {
      last_backpressure_status_ = now;
      send_text(json{{"op", "status"},
                     {"level", 1},
                     {"id", "exo.live.backpressure"},
                     {"message", std::to_string(backpressure_drops_) +
                                     " samples dropped: this connection does not keep up with the stream"}}
                    .dump());
      backpressure_drops_ = 0;
    }
  }

  [[nodiscard]] bool stalled(Clock::time_point now) const noexcept {
    return !closed_ && writing_ && now - last_progress_ > server_.options.stall_timeout;
  }
  [[nodiscard]] bool closed() const noexcept { return closed_; }

  void close() {
    if (closed_) return;
    closed_ = true;
    if (accepted_) server_.clients_connected.fetch_sub(1, std::memory_order_relaxed);
    beast::get_lowest_layer(ws_).close();
  }

 private:
  struct Subscription {
    std::uint32_t id = 0;
    ChannelId channel = 0;
    std::uint64_t last_sequence = 0;
    Clock::time_point next_send{};
  };
  struct Frame {
    std::string bytes;
    bool binary = false;
  };

  void on_accept(const boost::system::error_code& error) {
    if (error || server_.stopping) {
      closed_ = true;
      beast::get_lowest_layer(ws_).close();
      return;
    }
    accepted_ = true;
    server_.clients_connected.fetch_add(1, std::memory_order_relaxed);
    server_.clients_accepted.fetch_add(1, std::memory_order_relaxed);
    server_.clients.push_back(shared_from_this());
    send_text(json{{"op", "serverInfo"},
                   {"name", server_.options.server_name},
                   {"capabilities", json::array()},
                   {"metadata", json::object({{"subprotocol", subprotocol_}})},
                   {"sessionId", server_.session_id}}
                  .dump());
    // The first advertise goes out even with no channel yet: the protocol promises one.
    seen_removals_ = server_.removal_count.load(std::memory_order_acquire);
    advertise_new(true);
    do_read();
  }

  // Advertises the channels added since the last call; a channel already removed is skipped and
  // marked withdrawn.
  void advertise_new(bool even_if_empty) {
    const std::size_t count = server_.channel_count.load(std::memory_order_acquire);
    json channels = json::array();
    for (std::size_t id = advertised_count_; id < count; ++id) {
      if (server_.channels[id].removed.load(std::memory_order_acquire)) {
        withdrawn_[id] = true;
        continue;
      }
      channels.push_back(channel_json(static_cast<ChannelId>(id), server_.channels[id]));
    }
    advertised_count_ = count;
    if (even_if_empty || !channels.empty()) send_text(json{{"op", "advertise"}, {"channels", std::move(channels)}}.dump());
  }

  void do_read() {
    ws_.async_read(read_buffer_, [self = shared_from_this()](const boost::system::error_code& error, std::size_t) {
      self->on_read(error);
    });
  }

  void on_read(const boost::system::error_code& error) {
    if (error) {
      close();
      return;
    }
    if (ws_.got_text()) {
      handle_text(beast::buffers_to_string(read_buffer_.data()));
    } else {
      send_status(1, "binary client messages are not supported: this server has no clientPublish");
    }
    read_buffer_.consume(read_buffer_.size());
    if (!closed_) do_read();
  }

  void handle_text(const std::string& text) {
    const json message = json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (!message.is_object() || !message.contains("op") || !message["op"].is_string()) {
      send_status(2, "client message is not a JSON object with a string \"op\"");
      return;
    }
    const std::string op = message["op"].get<std::string>();
    if (op == "subscribe") {
      handle_subscribe(message);
    } else if (op == "unsubscribe") {
      handle_unsubscribe(message);
    } else {
      send_status(1, "unsupported op \"" + op + "\" (capabilities: none)");
    }
  }

  void handle_subscribe(const json& message) {
    const auto subscriptions = message.find("subscriptions");
    if (subscriptions == message.end() || !subscriptions->is_array()) {
      send_status(2, "subscribe: \"subscriptions\" must be an array");
      return;
    }
    for (const json& entry : *subscriptions) {
      if (!entry.is_object() || !entry.contains("id") || !entry.contains("channelId") ||
          !entry["id"].is_number_unsigned() || !entry["channelId"].is_number_unsigned()) {
        send_status(2, "subscribe: each subscription needs unsigned \"id\" and \"channelId\"");
        continue;
      }
      const std::uint64_t id = entry["id"].get<std::uint64_t>();
      const std::uint64_t channel = entry["channelId"].get<std::uint64_t>();
      if (id > UINT32_MAX) {
        send_status(2, "subscribe: subscription id " + std::to_string(id) + " does not fit 32 bits");
        continue;
      }
      if (channel >= advertised_count_ || withdrawn_[channel]) {
        send_status(2, "subscribe: channel " + std::to_string(channel) + " was not advertised");
        continue;
      }
      const bool taken = std::any_of(subscriptions_.begin(), subscriptions_.end(), [&](const Subscription& s) {
        return s.id == id || s.channel == channel;
      });
      if (taken) {
        send_status(2, "subscribe: subscription id " + std::to_string(id) + " or channel " + std::to_string(channel) +
                           " is already subscribed");
        continue;
      }
      // Only samples that arrive after the subscription are sent.
      subscriptions_.push_back(Subscription{static_cast<std::uint32_t>(id), static_cast<ChannelId>(channel),
                                            server_.channels[channel].latest_sequence, Clock::time_point{}});
    }
  }

  void handle_unsubscribe(const json& message) {
    const auto ids = message.find("subscriptionIds");
    if (ids == message.end() || !ids->is_array()) {
      send_status(2, "unsubscribe: \"subscriptionIds\" must be an array");
      return;
    }
    for (const json& id : *ids) {
      if (!id.is_number_unsigned()) continue;
      const std::uint64_t value = id.get<std::uint64_t>();
      std::erase_if(subscriptions_, [&](const Subscription& s) { return s.id == value; });
    }
  }

  void send_status(int level, std::string text) {
    send_text(json{{"op", "status"}, {"level", level}, {"message", std::move(text)}}.dump());
  }

  // Control messages are few and bounded by the channel count: they bypass the byte budget so a
  // client never misses an advertise.
  void send_text(std::string text) {
    queued_bytes_ += text.size();
    queue_.push_back(Frame{std::move(text), false});
    if (!writing_) write_next();
  }

  bool send_sample(std::uint32_t subscription_id, const Channel& channel) {
    const std::size_t frame_bytes = kMessageDataHeaderBytes + channel.latest_size;
    if (queued_bytes_ + frame_bytes > server_.options.max_queue_bytes) return false;
    std::string bytes;
    if (!spare_frames_.empty()) {
      bytes = std::move(spare_frames_.back());
      spare_frames_.pop_back();
    }
    bytes.resize(frame_bytes);
    auto* out = reinterpret_cast<std::byte*>(bytes.data());
    write_message_data_header(out, subscription_id, channel.latest_timestamp_ns);
    if (channel.latest_size > 0) std::memcpy(out + kMessageDataHeaderBytes, channel.latest.data(), channel.latest_size);
    queued_bytes_ += frame_bytes;
    queue_.push_back(Frame{std::move(bytes), true});
    if (!writing_) write_next();
    return true;
  }

  void write_next() {
    if (closed_ || queue_.empty()) return;
    if (!writing_) last_progress_ = Clock::now();
    writing_ = true;
    ws_.binary(queue_.front().binary);
    ws_.async_write(asio::buffer(queue_.front().bytes),
                    [self = shared_from_this()](const boost::system::error_code& error, std::size_t) {
                      self->on_write(error);
                    });
  }

  void on_write(const boost::system::error_code& error) {
    writing_ = false;
    if (error) {
      close();
      return;
    }
    last_progress_ = Clock::now();
    Frame& done = queue_.front();
    queued_bytes_ -= done.bytes.size();
    if (done.binary) {
      server_.messages_sent.fetch_add(1, std::memory_order_relaxed);
      // Bounded by the frames that fit max_queue_bytes at once.
      spare_frames_.push_back(std::move(done.bytes));
    }
    queue_.pop_front();
    write_next();
  }

  detail::ServerState& server_;
  websocket::stream<beast::tcp_stream> ws_;
  std::string subprotocol_;
  beast::flat_buffer read_buffer_;
  std::vector<Subscription> subscriptions_;
  std::deque<Frame> queue_;
  std::vector<std::string> spare_frames_;
  std::size_t queued_bytes_ = 0;
  std::size_t advertised_count_ = 0;
  std::vector<bool> withdrawn_;  // per channel id: removed and unadvertised to this client
  std::uint64_t seen_removals_ = 0;
  Clock::time_point last_progress_{};
  Clock::time_point last_backpressure_status_{};
  std::uint64_t backpressure_drops_ = 0;  // since the last backpressure status
  bool writing_ = false;
  bool accepted_ = false;
  bool closed_ = false;
};

// A plain HTTP connection: answers GETs from static_root until it sees a WebSocket upgrade, which
// it hands to a WebSocketSession.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(detail::ServerState& server, tcp::socket socket) : server_(server), stream_(std::move(socket)) {}

  void start() { do_read(); }
  void close() { stream_.close(); }

 private:
  void do_read() {
    parser_.emplace();
    parser_->body_limit(kHttpBodyLimitBytes);
    stream_.expires_after(kHttpReadTimeout);
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](const boost::system::error_code& error, std::size_t) {
                       self->on_read(error);
                     });
  }

  void on_read(const boost::system::error_code& error) {
    if (error || server_.stopping) {
      stream_.close();
      return;
    }
    http::request<http::string_body> request = parser_->release();
    if (websocket::is_upgrade(request)) {
      const std::optional<std::string_view> protocol =
          choose_subprotocol(to_std(request[http::field::sec_websocket_protocol]));
      if (!protocol) {
        server_.handshakes_refused.fetch_add(1, std::memory_order_relaxed);
        send_text(request, http::status::bad_request,
                  "offer subprotocol " + std::string(kSubprotocolWebsocketV1) + " or " + std::string(kSubprotocolSdkV1) +
                      "\n",
                  /*close_after=*/true);
        return;
      }
      std::make_shared<WebSocketSession>(server_, std::move(stream_), std::string(*protocol))->start(std::move(request));
      return;
    }
    server_.http_requests.fetch_add(1, std::memory_order_relaxed);
    if (request.method() != http::verb::get && request.method() != http::verb::head) {
      send_text(request, http::status::method_not_allowed, "only GET and HEAD\n", false);
      return;
    }
    const StaticFileLookup lookup =
        resolve_static_file(server_.options.static_root, to_std(request.target()));
    if (lookup.result == StaticFileLookup::Result::kBadRequest) {
      send_text(request, http::status::bad_request, "bad path\n", false);
      return;
    }
    if (lookup.result == StaticFileLookup::Result::kNotFound) {
      send_text(request, http::status::not_found, "not found\n", false);
      return;
    }
    http::file_body::value_type body;
    boost::system::error_code open_error;
    body.open(lookup.file.c_str(), beast::file_mode::scan, open_error);
    if (open_error) {
      send_text(request, http::status::not_found, "not found\n", false);
      return;
    }
    const std::uint64_t size = body.size();
    if (request.method() == http::verb::head) {
      http::response<http::empty_body> response{http::status::ok, request.version()};
      response.set(http::field::content_type, to_beast(content_type_for(lookup.file)));
      response.content_length(size);
      response.keep_alive(request.keep_alive());
      send(std::move(response));
      return;
    }
    http::response<http::file_body> response{std::piecewise_construct, std::make_tuple(std::move(body)),
                                             std::make_tuple(http::status::ok, request.version())};
    response.set(http::field::content_type, to_beast(content_type_for(lookup.file)));
    response.set(http::field::cache_control, "no-cache");
    response.content_length(size);
    response.keep_alive(request.keep_alive());
    send(std::move(response));
  }

  void send_text(const http::request<http::string_body>& request, http::status status, std::string text,
                 bool close_after) {
    http::response<http::string_body> response{status, request.version()};
    response.set(http::field::content_type, "text/plain; charset=utf-8");
    response.body() = std::move(text);
    response.prepare_payload();
    response.keep_alive(!close_after && request.keep_alive());
    send(std::move(response));
  }

  template <class Body>
  void send(http::response<Body>&& response) {
    auto owned = std::make_shared<http::response<Body>>(std::move(response));
    http::async_write(stream_, *owned,
                      [self = shared_from_this(), owned](const boost::system::error_code& error, std::size_t) {
                        if (error || owned->need_eof() || self->server_.stopping) {
                          boost::system::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                          self->stream_.close();
                          return;
                        }
                        self->do_read();
                      });
  }

  detail::ServerState& server_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

detail::ServerState::ServerState(LiveServerOptions opts)
    : options(std::move(opts)),
      send_interval(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / options.max_rate_hz))),
      intake(options.intake_capacity_samples, options.max_payload_bytes),
      channels(options.max_channels) {
  for (Channel& channel : channels) channel.latest.resize(options.max_payload_bytes);
}

void detail::ServerState::drain_intake() {
  SampleIntake::Sample sample;
  while (intake.pop(sample)) {
    Channel& channel = channels[sample.channel];
    if (!sample.payload.empty()) std::memcpy(channel.latest.data(), sample.payload.data(), sample.payload.size());
    channel.latest_size = sample.payload.size();
    channel.latest_timestamp_ns = sample.timestamp_ns;
    ++channel.latest_sequence;
  }
}

void detail::ServerState::on_tick(const boost::system::error_code& error) {
  if (error || stopping) return;
  drain_intake();
  const Clock::time_point now = Clock::now();
  for (const std::shared_ptr<WebSocketSession>& client : clients) {
    if (client->stalled(now)) {
      stall_disconnects.fetch_add(1, std::memory_order_relaxed);
      client->close();
      continue;
    }
    client->pump(now);
  }
  std::erase_if(clients, [](const std::shared_ptr<WebSocketSession>& client) { return client->closed(); });
  std::erase_if(http_sessions, [](const std::weak_ptr<HttpSession>& session) { return session.expired(); });
  next_tick += kTickPeriod;
  if (next_tick < now) next_tick = now + kTickPeriod;  // after a host stall: no burst of catch-up ticks
  tick_timer.expires_at(next_tick);
  tick_timer.async_wait([this](const boost::system::error_code& e) { on_tick(e); });
}

void detail::ServerState::do_accept() {
  acceptor->async_accept([this](const boost::system::error_code& error, tcp::socket socket) {
    if (stopping) return;
    if (!error) {
      boost::system::error_code ignored;
      socket.set_option(tcp::no_delay(true), ignored);
      if (options.socket_send_buffer_bytes > 0) {
        socket.set_option(asio::socket_base::send_buffer_size(options.socket_send_buffer_bytes), ignored);
      }
      auto session = std::make_shared<HttpSession>(*this, std::move(socket));
      http_sessions.push_back(session);
      session->start();
    }
    do_accept();
  });
}

void detail::ServerState::shutdown() {
  stopping = true;
  boost::system::error_code ignored;
  if (acceptor) acceptor->close(ignored);
  tick_timer.cancel();
  for (const std::shared_ptr<WebSocketSession>& client : clients) client->close();
  clients.clear();
  for (const std::weak_ptr<HttpSession>& weak : http_sessions) {
    if (const std::shared_ptr<HttpSession> session = weak.lock()) session->close();
  }
  http_sessions.clear();
}

LiveServer::LiveServer(LiveServerOptions options) {
  if (!(options.max_rate_hz > 0.0) || options.max_rate_hz > 1e6) {
    throw std::invalid_argument("LiveServer: max_rate_hz must be in (0, 1e6], got " + std::to_string(options.max_rate_hz));
  }
  if (options.max_queue_bytes < kMessageDataHeaderBytes + options.max_payload_bytes) {
    throw std::invalid_argument("LiveServer: max_queue_bytes must hold at least one frame of max_payload_bytes (" +
                                std::to_string(kMessageDataHeaderBytes + options.max_payload_bytes) + " bytes)");
  }
  if (options.max_channels == 0) throw std::invalid_argument("LiveServer: max_channels must be > 0");
  if (options.intake_capacity_samples == 0) throw std::invalid_argument("LiveServer: intake_capacity_samples must be > 0");
  if (options.max_payload_bytes == 0) throw std::invalid_argument("LiveServer: max_payload_bytes must be > 0");
  if (options.stall_timeout.count() <= 0) throw std::invalid_argument("LiveServer: stall_timeout must be > 0");
  impl_ = std::make_unique<detail::ServerState>(std::move(options));
}

LiveServer::~LiveServer() { stop(); }

void LiveServer::start() {
  detail::ServerState& s = *impl_;
  if (s.started) throw std::logic_error("LiveServer::start: already started");
  boost::system::error_code error;
  const asio::ip::address address = asio::ip::make_address(s.options.bind_address, error);
  if (error) throw std::runtime_error("LiveServer: bind_address \"" + s.options.bind_address + "\" is not an IP address");
  const tcp::endpoint endpoint(address, s.options.port);
  const std::string where = s.options.bind_address + ":" + std::to_string(s.options.port);
  s.acceptor.emplace(s.io);
  if (s.acceptor->open(endpoint.protocol(), error)) throw std::runtime_error("LiveServer: cannot open a socket for " + where + ": " + error.message());
  s.acceptor->set_option(asio::socket_base::reuse_address(true), error);
  if (s.acceptor->bind(endpoint, error)) throw std::runtime_error("LiveServer: cannot bind " + where + ": " + error.message());
  if (s.acceptor->listen(asio::socket_base::max_listen_connections, error)) {
    throw std::runtime_error("LiveServer: cannot listen on " + where + ": " + error.message());
  }
  s.bound_port.store(s.acceptor->local_endpoint().port(), std::memory_order_release);
  s.session_id = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
  s.started = true;
  s.do_accept();
  s.next_tick = Clock::now() + kTickPeriod;
  s.tick_timer.expires_at(s.next_tick);
  s.tick_timer.async_wait([&s](const boost::system::error_code& e) { s.on_tick(e); });
  std::promise<void> done;
  s.thread_done = done.get_future();
  s.thread = std::thread([&s, done = std::move(done)]() mutable {
    s.io.run();
    done.set_value();
  });
}

void LiveServer::stop() {
  detail::ServerState& s = *impl_;
  if (!s.started || s.stopped) return;
  s.stopped = true;
  asio::post(s.io, [&s] { s.shutdown(); });
  // Every handler ends once its socket is closed; should one not, stop the loop regardless.
  if (s.thread_done.wait_for(std::chrono::seconds(2)) != std::future_status::ready) s.io.stop();
  s.thread.join();
  s.bound_port.store(0, std::memory_order_release);
}

std::uint16_t LiveServer::port() const noexcept { return impl_->bound_port.load(std::memory_order_acquire); }

ChannelId LiveServer::add_channel(std::string topic, std::string encoding, std::string schema_name,
                                  std::string schema_encoding, std::string schema_text) {
  detail::ServerState& s = *impl_;
  const std::lock_guard lock(s.add_channel_mutex);
  const std::size_t id = s.channel_count.load(std::memory_order_relaxed);
  if (id >= s.channels.size()) {
    throw std::length_error("LiveServer::add_channel: \"" + topic + "\" exceeds max_channels (" +
                            std::to_string(s.channels.size()) + ")");
  }
  Channel& channel = s.channels[id];
  channel.topic = std::move(topic);
  channel.encoding = std::move(encoding);
  channel.schema_name = std::move(schema_name);
  channel.schema_encoding = std::move(schema_encoding);
  channel.schema_text = std::move(schema_text);
  s.channel_count.store(id + 1, std::memory_order_release);
  return static_cast<ChannelId>(id);
}

void LiveServer::remove_channel(ChannelId id) {
  detail::ServerState& s = *impl_;
  const std::lock_guard lock(s.add_channel_mutex);
  if (id >= s.channel_count.load(std::memory_order_relaxed)) {
    throw std::out_of_range("LiveServer::remove_channel: no channel " + std::to_string(id));
  }
  if (s.channels[id].removed.exchange(true, std::memory_order_acq_rel)) return;
  s.removal_count.fetch_add(1, std::memory_order_release);
}

bool LiveServer::publish(ChannelId channel, std::uint64_t timestamp_ns, std::span<const std::byte> payload) noexcept {
  detail::ServerState& s = *impl_;
  if (channel >= s.channel_count.load(std::memory_order_acquire) ||
      s.channels[channel].removed.load(std::memory_order_acquire) || payload.size() > s.options.max_payload_bytes) {
    s.publish_rejected.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  if (!s.intake.push(channel, timestamp_ns, payload)) {
    s.dropped_intake_full.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  return true;
}

LiveServerCounters LiveServer::counters() const noexcept {
  const detail::ServerState& s = *impl_;
  LiveServerCounters c;
  c.clients_connected = s.clients_connected.load(std::memory_order_relaxed);
  c.clients_accepted = s.clients_accepted.load(std::memory_order_relaxed);
  c.handshakes_refused = s.handshakes_refused.load(std::memory_order_relaxed);
  c.messages_sent = s.messages_sent.load(std::memory_order_relaxed);
  c.dropped_decimated = s.dropped_decimated.load(std::memory_order_relaxed);
  c.dropped_backpressure = s.dropped_backpressure.load(std::memory_order_relaxed);
  c.dropped_intake_full = s.dropped_intake_full.load(std::memory_order_relaxed);
  c.publish_rejected = s.publish_rejected.load(std::memory_order_relaxed);
  c.stall_disconnects = s.stall_disconnects.load(std::memory_order_relaxed);
  c.http_requests = s.http_requests.load(std::memory_order_relaxed);
  return c;
}

}  // namespace exo::live
