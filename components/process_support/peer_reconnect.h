#pragma once
/// What a process does when a pinned peer goes away (docs/dds.md, "Reconnection"): a peer on this
/// host whose process is gone is dead, and ends this process at once (exit 4); any other peer
/// (another host, or a live process behind a network that went away) is waited for up to
/// --reconnect-timeout, and the run carries on once the SAME peer (its pinned GUID) is matched
/// again and its statuses resume. No Fast DDS, no clock of its own: the caller polls it with the
/// peer's view at `now_ns` (steady clock), so a test drives it with a fake clock.

#include <cerrno>
#include <cstddef>
#include <cstdint>

#include <signal.h>

#include "process_support/transport.h"

namespace exo {

/// Fast DDS 2.9's GUID prefix: bytes 2-3 the host id (derived from the host's network
/// addresses), bytes 4-5 the low 16 bits of the creating process's pid, little-endian.
inline constexpr std::size_t guid_host_id_offset = 2;
inline constexpr std::size_t guid_pid_offset = 4;

/// True if `peer`'s participant was created on the host of `own` (the same Fast DDS host id).
[[nodiscard]] inline bool on_this_host(const SampleSource& peer, const SampleSource& own) noexcept {
  return peer.known() && own.known() && peer.writer_guid[guid_host_id_offset] == own.writer_guid[guid_host_id_offset] &&
         peer.writer_guid[guid_host_id_offset + 1] == own.writer_guid[guid_host_id_offset + 1];
}

/// True if `pid` (from the peer's status) is the process that created `peer`'s participant: its
/// low 16 bits are the prefix's pid bytes. Guards the pid check against a status from elsewhere.
[[nodiscard]] inline bool pid_matches_guid(const SampleSource& peer, std::int64_t pid) noexcept {
  const auto low = static_cast<std::uint16_t>(pid & 0xffff);
  return pid > 0 && peer.writer_guid[guid_pid_offset] == (low & 0xff) && peer.writer_guid[guid_pid_offset + 1] == (low >> 8);
}

/// The peer is dead: its participant is on this host, `pid` is its process (pid_matches_guid) and
/// `pid_exists(pid)` says no such process runs. A peer on another host, or of unknown pid, is
/// never dead by this rule: it may be behind a network that comes back.
template <class PidExists>
[[nodiscard]] bool dead_on_this_host(const SampleSource& peer, const SampleSource& own, std::int64_t pid,
                                     PidExists pid_exists) {
  return on_this_host(peer, own) && pid_matches_guid(peer, pid) && !pid_exists(pid);
}

/// True if a process with `pid` exists on this host (kill(pid, 0); one of another user counts).
[[nodiscard]] inline bool process_exists(std::int64_t pid) noexcept {
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

/// What one poll of PeerReconnect decided.
enum class ReconnectEvent {
  none,       ///< nothing new: present, or still waiting
  lost,       ///< the loss rule tripped and the peer is not known dead: waiting for it from now
  back,       ///< the peer that was waited for is present again (outage_ns() says how long it was away)
  dead,       ///< the peer is dead (dead_on_this_host): end now
  timed_out,  ///< waited the whole reconnect timeout: end now
};

/// The decision for one pinned peer, polled (every 20 ms in a process).
class PeerReconnect {
 public:
  /// `reconnect_timeout_ns` 0: a lost peer ends the process at once (no wait).
  explicit PeerReconnect(std::int64_t reconnect_timeout_ns) noexcept : timeout_ns_(reconnect_timeout_ns) {}

  /// One poll at `now_ns`:
  ///   `lost`      the caller's loss rule holds now (writer unmatched for the confirmation time,
  ///               statuses away longer than their limit);
  ///   `present`   the pinned peer is matched again and its statuses are fresh;
  ///   `dead`      dead_on_this_host() for the peer now;
  ///   `gone_since_ns` when the peer went away (its last status, or when its writer unmatched):
  ///               the outage counts from there.
  ReconnectEvent update(bool lost, bool present, bool dead, std::int64_t gone_since_ns, std::int64_t now_ns) noexcept {
    if (ended_) return ReconnectEvent::none;
    if (!waiting_) {
      if (!lost) return ReconnectEvent::none;
      if (dead) return end(ReconnectEvent::dead, now_ns);
      waiting_ = true;
      lost_at_ns_ = now_ns;
      gone_since_ns_ = gone_since_ns;
      if (timeout_ns_ <= 0) return end(ReconnectEvent::timed_out, now_ns);
      return ReconnectEvent::lost;
    }
    if (dead) return end(ReconnectEvent::dead, now_ns);
    if (present) {
      waiting_ = false;
      outage_ns_ = now_ns - gone_since_ns_;
      ++reconnections_;
      return ReconnectEvent::back;
    }
    if (now_ns - lost_at_ns_ >= timeout_ns_) return end(ReconnectEvent::timed_out, now_ns);
    return ReconnectEvent::none;
  }

  [[nodiscard]] bool waiting() const noexcept { return waiting_; }
  [[nodiscard]] bool ended() const noexcept { return ended_; }
  /// How long this process had waited when it ended (dead, timed_out), or waits now.
  [[nodiscard]] std::int64_t waited_ns(std::int64_t now_ns) const noexcept {
    return ended_ ? ended_waited_ns_ : (waiting_ ? now_ns - lost_at_ns_ : 0);
  }
  /// The last outage that ended: from gone_since to back.
  [[nodiscard]] std::int64_t outage_ns() const noexcept { return outage_ns_; }
  [[nodiscard]] std::uint64_t reconnections() const noexcept { return reconnections_; }
  [[nodiscard]] std::int64_t timeout_ns() const noexcept { return timeout_ns_; }

 private:
  ReconnectEvent end(ReconnectEvent why, std::int64_t now_ns) noexcept {
    ended_waited_ns_ = waiting_ ? now_ns - lost_at_ns_ : 0;
    waiting_ = false;
    ended_ = true;
    return why;
  }

  std::int64_t timeout_ns_;
  bool waiting_ = false;
  bool ended_ = false;
  std::int64_t lost_at_ns_ = 0;
  std::int64_t gone_since_ns_ = 0;
  std::int64_t outage_ns_ = 0;
  std::int64_t ended_waited_ns_ = 0;
  std::uint64_t reconnections_ = 0;
};

}  // namespace exo
