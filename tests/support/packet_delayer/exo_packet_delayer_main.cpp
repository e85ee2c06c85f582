// exo-packet-delayer: a test tool (this kernel has no sch_netem). Takes packets from an NFQUEUE
// (e.g. `iptables -A OUTPUT -p udp -d 10.0.0.2 -j NFQUEUE --queue-num 0`, in the network
// namespace whose traffic it delays) and lets each go a fixed delay after it arrived, in arrival
// order, or drops it with a given probability (seeded: packet_schedule.h). Prints one line once
// bound to the queue, and its counters (packets delayed and dropped, achieved delay p50 and max)
// at SIGINT/SIGTERM, after letting every packet still held go.
#include <arpa/inet.h>
#include <linux/netfilter.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <time.h>

#include <libnetfilter_queue/libnetfilter_queue.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "packet_schedule.h"

namespace {

volatile std::sig_atomic_t stop_requested = 0;
void on_stop_signal(int) { stop_requested = 1; }

std::int64_t monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

struct HeldPacket {
  std::uint32_t id;
  std::int64_t arrival_ns;
  std::int64_t release_ns;
};

struct Delayer {
  explicit Delayer(const exo::netfault::ScheduleSettings& settings) : schedule(settings) {}
  exo::netfault::PacketSchedule schedule;
  nfq_q_handle* queue = nullptr;
  std::deque<HeldPacket> held;
  exo::netfault::DelayStats stats;
  std::uint64_t packets = 0, dropped = 0, verdict_errors = 0;

  void verdict(std::uint32_t id, std::uint32_t what) {
    if (nfq_set_verdict(queue, id, what, 0, nullptr) < 0) ++verdict_errors;
  }
  void release_due(std::int64_t now_ns, bool all) {
    while (!held.empty() && (all || held.front().release_ns <= now_ns)) {
      const HeldPacket p = held.front();
      held.pop_front();
      verdict(p.id, NF_ACCEPT);
      stats.add(monotonic_ns() - p.arrival_ns);
    }
  }
};

int on_packet(nfq_q_handle*, nfgenmsg*, nfq_data* data, void* context) {
  auto& d = *static_cast<Delayer*>(context);
  const nfqnl_msg_packet_hdr* header = nfq_get_msg_packet_hdr(data);
  if (header == nullptr) return 0;
  const std::uint32_t id = ntohl(header->packet_id);
  const std::int64_t now = monotonic_ns();
  ++d.packets;
  const exo::netfault::PacketDecision decision = d.schedule.on_packet(now);
  if (decision.drop) {
    ++d.dropped;
    d.verdict(id, NF_DROP);
  } else {
    d.held.push_back({id, now, decision.release_ns});
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"exo-packet-delayer: delays (and drops) the packets of an NFQUEUE, in order"};
  unsigned queue_number = 0;
  double delay_ms = 2.0;
  double drop_probability = 0.0;
  std::uint64_t seed = 1;
  app.add_option("--queue", queue_number, "NFQUEUE number (iptables ... -j NFQUEUE --queue-num N)")->required();
  app.add_option("--delay-ms", delay_ms, "delay of every packet kept, ms")->check(CLI::NonNegativeNumber);
  app.add_option("--drop-probability", drop_probability, "probability that a packet is dropped")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", seed, "seed of the drop sequence");
  CLI11_PARSE(app, argc, argv);

  struct sigaction action{};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);  // no SA_RESTART: the wait below returns on a signal
  sigaction(SIGTERM, &action, nullptr);

  Delayer d({std::llround(delay_ms * 1e6), drop_probability, seed});
  nfq_handle* handle = nfq_open();
  if (handle == nullptr) {
    std::cerr << "exo-packet-delayer: error: nfq_open failed: " << std::strerror(errno) << " (needs CAP_NET_ADMIN)\n";
    return 1;
  }
  d.queue = nfq_create_queue(handle, static_cast<std::uint16_t>(queue_number), &on_packet, &d);
  if (d.queue == nullptr) {
    std::cerr << "exo-packet-delayer: error: cannot bind NFQUEUE " << queue_number << ": " << std::strerror(errno)
              << " (another program on it?)\n";
    nfq_close(handle);
    return 1;
  }
  if (nfq_set_mode(d.queue, NFQNL_COPY_META, 0) < 0 || nfq_set_queue_maxlen(d.queue, 65536) < 0) {
    std::cerr << "exo-packet-delayer: error: cannot configure NFQUEUE " << queue_number << ": " << std::strerror(errno)
              << "\n";
    nfq_destroy_queue(d.queue);
    nfq_close(handle);
    return 1;
  }
  nfnl_rcvbufsiz(nfq_nfnlh(handle), 8 << 20);
  const int fd = nfq_fd(handle);
  std::cout << "exo-packet-delayer: queue " << queue_number << ": delay " << delay_ms << " ms, drop probability "
            << drop_probability << ", seed " << seed << "\n"
            << std::flush;

  alignas(8) char buffer[65536];
  std::uint64_t receive_errors = 0;
  while (stop_requested == 0) {
    const std::int64_t now = monotonic_ns();
    d.release_due(now, false);
    // Wait for a packet or the next release, whichever is first (1 s at most: signals end it too).
    const std::int64_t wait_ns = d.held.empty() ? 1'000'000'000 : std::max<std::int64_t>(0, d.held.front().release_ns - now);
    const timespec timeout{static_cast<time_t>(wait_ns / 1'000'000'000), static_cast<long>(wait_ns % 1'000'000'000)};
    pollfd p{fd, POLLIN, 0};
    const int ready = ppoll(&p, 1, &timeout, nullptr);
    if (ready < 0 && errno != EINTR) {
      std::cerr << "exo-packet-delayer: error: ppoll: " << std::strerror(errno) << "\n";
      break;
    }
    if (ready <= 0) continue;
    const ssize_t n = recv(fd, buffer, sizeof buffer, MSG_DONTWAIT);
    if (n < 0) {
      if (errno != EAGAIN && errno != EINTR) ++receive_errors;  // ENOBUFS: the kernel dropped queue messages
      continue;
    }
    nfq_handle_packet(handle, buffer, static_cast<int>(n));
  }
  d.release_due(0, true);  // nothing stays held: every packet kept is let go
  nfq_destroy_queue(d.queue);
  nfq_close(handle);
  std::printf("exo-packet-delayer: %llu packets: %llu delayed, %llu dropped; delay p50 %.3f ms, max %.3f ms; "
              "verdict errors %llu, receive errors %llu\n",
              static_cast<unsigned long long>(d.packets), static_cast<unsigned long long>(d.stats.count()),
              static_cast<unsigned long long>(d.dropped), static_cast<double>(d.stats.quantile(0.5)) * 1e-6,
              static_cast<double>(d.stats.max()) * 1e-6, static_cast<unsigned long long>(d.verdict_errors),
              static_cast<unsigned long long>(receive_errors));
  return d.verdict_errors == 0 && receive_errors == 0 ? 0 : 1;
}
