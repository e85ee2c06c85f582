#pragma once
/// run.mcap: everything the monitor received, as it came off the wire, and what it derived from
/// it, in one chunked and indexed MCAP file (components/mcap) that Foxglove Studio, Lichtblick and
/// the mcap tools open, and that `exo-monitor --replay` turns back into the run's summary.
///
/// Channels (docs/recording.md):
///   exo/sample_log        every SampleLogBatch, CDR as received; one channel per writer, metadata
///                         writer_guid and accepted ("true": the plant matched at start; others
///                         were refused as foreign); schema omgidl exo_msgs::SampleLogBatch
///   exo/process_status    every status received, one channel per writer; omgidl exo_msgs::ProcessStatus
///   /exo/monitor/run      one JSON message first: the scenario (YAML), mode, domain, device, the
///                         plant's log writer, the monitor's settings
///   /exo/monitor/clocks   JSON: the hop clock offsets each time the monitor took new ones
///   /exo/monitor/peer_view  the statuses the summary was built from (PeerSnapshot), CDR
///   /exo/monitor/run_end  one JSON message last: why the run ended and how its tail was counted
/// plus the derived channels of the live view (record_derived). Publish time: the sender's
/// source timestamp (its wall clock, ns since the epoch); log time: the monitor's wall clock when
/// it logged the message, never decreasing, so file order is log-time order.
/// Not the control path: called from the monitor's own loop; the first failed write is kept
/// (error()) and the recorder stops writing, the run goes on.

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "exo_msgs/exo.h"
#include "mcap/byte_sink.h"
#include "mcap/mcap_writer.h"
#include "peer_snapshot.h"
#include "process_support/transport.h"
#include "run_output/run_summary.h"

namespace exo {

struct RecordingOptions {
  std::filesystem::path path;  ///< the run folder's run.mcap
  mcap::Compression compression = mcap::Compression::zstd;
  std::size_t chunk_size_bytes = std::size_t{1} << 20;
};

/// What a replay needs to build the same monitor: written first.
struct RecordedRun {
  std::string scenario_yaml;
  std::string scenario_file;  ///< where the live monitor loaded it from (the summary names it)
  std::string mode;  ///< "lockstep" or "realtime"
  int domain_id = 0;
  std::string device;
  SampleSource plant_log_writer;
  std::string realtime_settings;  ///< the monitor's own, as its summary reports them
};

/// How the run ended, as MonitorState holds it: written last.
struct RecordedEnd {
  std::string run_end;                       ///< to_string(RunEnd)
  bool interrupted = false;
  std::optional<std::uint64_t> tail_counted_to;  ///< the seq up to which the missing tail was counted lost
  std::int64_t plant_silence_ns = 0;
};

/// The monitor's own channels (the received ones keep their DDS topic names, dds_transport/topics.h).
namespace recording_topic {
inline constexpr char run[] = "/exo/monitor/run";
inline constexpr char clocks[] = "/exo/monitor/clocks";
inline constexpr char peer_view[] = "/exo/monitor/peer_view";
inline constexpr char run_end[] = "/exo/monitor/run_end";
}  // namespace recording_topic

class RunRecorder {
 public:
  /// Creates the file and writes the run's description. Throws std::runtime_error naming the
  /// file if it cannot be created, std::invalid_argument for a compression this build lacks.
  RunRecorder(const RecordingOptions& options, const RecordedRun& run);
  ~RunRecorder();
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  /// One sample-log batch as received (its CDR payload), from `writer`, sent at `publish_ns`.
  void record_batch(std::span<const std::byte> wire, const SampleSource& writer, std::int64_t publish_ns,
                    bool accepted);
  /// One process status as received.
  void record_status(std::span<const std::byte> wire, const SampleSource& writer, std::int64_t publish_ns);
  /// The hop clock offsets the monitor uses from now on.
  void record_clocks(const HopClocks& clocks);
  /// A derived channel (the live view's encoders): registered on first use with its schema.
  std::uint16_t add_derived_channel(const std::string& topic, const std::string& message_encoding,
                                    const std::string& schema_name, const std::string& schema_encoding,
                                    const std::string& schema_text);
  /// Never throws: a failure is the recorder's error() (the live view calls it from noexcept code).
  void record_derived(std::uint16_t channel, std::int64_t timestamp_ns, std::span<const std::byte> data) noexcept;
  /// Writes the peer view and the end, closes the file. False if anything failed (error()).
  bool finish(const PeerSnapshot& peers, const RecordedEnd& end);

  [[nodiscard]] bool ok() const noexcept { return error_.empty(); }
  /// The first failure, naming the file; empty while none.
  [[nodiscard]] const std::string& error() const noexcept { return error_; }
  [[nodiscard]] const mcap::WriterStatistics& statistics() const noexcept { return writer_->statistics(); }
  [[nodiscard]] std::uint64_t samples_not_kept() const noexcept { return not_kept_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::uint64_t log_time_ns();
  void write(std::uint16_t channel, std::int64_t publish_ns, std::span<const std::byte> data);
  using ChannelsByWriter = std::map<std::array<std::uint8_t, 16>, std::uint16_t>;
  std::uint16_t writer_channel(ChannelsByWriter& channels, std::uint16_t schema, const char* topic,
                               const SampleSource& writer, std::optional<bool> accepted);

  std::filesystem::path path_;
  std::unique_ptr<mcap::FileByteSink> sink_;
  std::unique_ptr<mcap::McapWriter> writer_;
  std::string error_;
  bool finished_ = false;
  SampleSource plant_;
  std::uint16_t batch_schema_ = 0, status_schema_ = 0, json_schema_ = 0;
  std::uint16_t run_channel_ = 0, clocks_channel_ = 0, peer_view_channel_ = 0, run_end_channel_ = 0;
  ChannelsByWriter batch_channels_;
  ChannelsByWriter status_channels_;
  std::map<std::uint16_t, std::uint32_t> sequences_;
  std::chrono::steady_clock::time_point steady_start_;
  std::int64_t wall_start_ns_ = 0;
  std::uint64_t last_log_time_ns_ = 0;
  std::uint64_t not_kept_ = 0;  ///< samples whose wire bytes were not captured
};

/// A GUID from the text to_string(SampleSource) prints; nullopt if malformed.
std::optional<SampleSource> parse_sample_source(const std::string& text);

}  // namespace exo
