#pragma once
/// The small transport interface every process core talks to: it reads samples handed to it
/// (the transport calls the core's on_<sample>() steppers), updates its state, and writes through
/// an Outbox. Two implementations: Fast DDS (components/dds_node/dds_transport_ports.h) and
/// in memory (in_memory_transport.h), so a core runs in a unit test exactly as in its process.
/// No Fast DDS here: only the IDL's plain sample classes.

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "exo_msgs/exo.h"
#include "metrics/clock_offset.h"

namespace exo {

/// Who sent a sample: the writer's 16-byte DDS GUID (12-byte participant prefix + 4-byte entity
/// id), as the transport saw it. All zero: unknown (an in-memory sample, or nothing matched).
struct SampleSource {
  static constexpr std::size_t prefix_size = 12;
  std::array<std::uint8_t, 16> writer_guid{};

  /// The GUID prefix of the writer's participant: equal for every endpoint of one process.
  [[nodiscard]] std::array<std::uint8_t, prefix_size> participant_prefix() const noexcept {
    std::array<std::uint8_t, prefix_size> prefix{};
    std::copy_n(writer_guid.begin(), prefix_size, prefix.begin());
    return prefix;
  }
  [[nodiscard]] bool same_participant(const SampleSource& other) const noexcept {
    return std::equal(writer_guid.begin(), writer_guid.begin() + prefix_size, other.writer_guid.begin());
  }
  [[nodiscard]] bool known() const noexcept {
    return std::any_of(writer_guid.begin(), writer_guid.end(), [](std::uint8_t b) { return b != 0; });
  }
  friend bool operator==(const SampleSource&, const SampleSource&) = default;
};

/// "01.0f.ab.…|00.00.01.03": a GUID as logs print it (prefix | entity id).
inline std::string to_string(const SampleSource& source) {
  static constexpr char hex[] = "0123456789abcdef";
  std::string text;
  for (std::size_t i = 0; i < source.writer_guid.size(); ++i) {
    if (i != 0) text += (i == SampleSource::prefix_size) ? '|' : '.';
    text += hex[source.writer_guid[i] >> 4];
    text += hex[source.writer_guid[i] & 0xf];
  }
  return text;
}

/// Where a core writes one kind of sample.
template <class T>
class Outbox {
 public:
  virtual ~Outbox() = default;
  /// Sends one sample. False if the transport refused it: the caller counts it, never ignores it.
  [[nodiscard]] virtual bool write(const T& sample) noexcept = 0;
};

/// What a core knows of the other processes (their newest status) and how it reports its own state.
class PeerDirectory {
 public:
  virtual ~PeerDirectory() = default;
  /// Reports this process's state to every peer (at once, not at the next heartbeat).
  virtual void report_state(exo_msgs::ProcessState state) = 0;
  /// The newest status of process `name` ("plant", "observer", ...: process_names.h), if any came.
  [[nodiscard]] virtual std::optional<exo_msgs::ProcessStatus> latest(std::string_view name) const = 0;

  /// steady_clock time (ns) the newest status of `name` arrived; nullopt if none did.
  [[nodiscard]] virtual std::optional<std::int64_t> last_heard_ns(std::string_view name) const = 0;
  /// Statuses ignored because they named a pinned peer from another participant.
  [[nodiscard]] virtual std::uint64_t spoofed_statuses() const = 0;
  /// `name`'s clock against this process's (peer − this; clock_offset.h), nullopt if not known yet.
  [[nodiscard]] virtual std::optional<ClockOffset> clock_offset(std::string_view name) const = 0;
  /// The two-way estimate alone, also on one host (PeerStatuses::exchanged_clock_offset).
  [[nodiscard]] virtual std::optional<ClockOffset> exchanged_clock_offset(std::string_view name) const = 0;

  [[nodiscard]] std::optional<exo_msgs::ProcessState> state(std::string_view name) const {
    if (const auto s = latest(name)) return s->state();
    return std::nullopt;
  }
  /// True once `name` reported FINISHED or FAILED.
  [[nodiscard]] bool ended(std::string_view name) const {
    const auto s = state(name);
    return s && (*s == exo_msgs::PROCESS_FINISHED || *s == exo_msgs::PROCESS_FAILED);
  }
};

}  // namespace exo
