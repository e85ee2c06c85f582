#include "run_recorder.h"

#include <algorithm>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "cdr_codec.h"
#include "dds_transport/topics.h"
#include "exo_msgs/exo_idl_text.h"

namespace exo {

namespace {

std::span<const std::byte> bytes_of(std::string_view text) {
  return {reinterpret_cast<const std::byte*>(text.data()), text.size()};
}

nlohmann::json offset_json(const std::optional<ClockOffset>& o) {
  if (!o) return nullptr;
  return {{"offset_ns", o->offset_ns},
          {"uncertainty_ns", o->uncertainty_ns},
          {"exchanges", o->exchanges},
          {"same_clock", o->same_clock}};
}

// A JSON message is described by this one permissive schema: its fields are documented in
// docs/recording.md, and Foxglove shows a JSON message whatever its schema says.
constexpr std::string_view json_object_schema = R"({"type":"object"})";

}  // namespace

std::optional<SampleSource> parse_sample_source(const std::string& text) {
  SampleSource s;
  std::size_t pos = 0;
  for (std::size_t i = 0; i < s.writer_guid.size(); ++i) {
    if (i != 0) {
      const char sep = i == SampleSource::prefix_size ? '|' : '.';
      if (pos >= text.size() || text[pos] != sep) return std::nullopt;
      ++pos;
    }
    if (pos + 2 > text.size()) return std::nullopt;
    const auto nibble = [](char c) -> int {
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'a' && c <= 'f') return c - 'a' + 10;
      return -1;
    };
    const int hi = nibble(text[pos]);
    const int lo = nibble(text[pos + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    s.writer_guid[i] = static_cast<std::uint8_t>(hi * 16 + lo);
    pos += 2;
  }
  if (pos != text.size()) return std::nullopt;
  return s;
}

RunRecorder::RunRecorder(const RecordingOptions& options, const RecordedRun& run)
    : path_(options.path), plant_(run.plant_log_writer) {
  sink_ = std::make_unique<mcap::FileByteSink>(options.path.string());
  mcap::WriterOptions writer_options;
  writer_options.library = "exo-monitor";
  writer_options.chunk_size_bytes = options.chunk_size_bytes;
  writer_options.compression = options.compression;
  writer_ = std::make_unique<mcap::McapWriter>(*sink_, writer_options);
  steady_start_ = std::chrono::steady_clock::now();
  wall_start_ns_ = std::chrono::duration_cast<std::chrono::nanoseconds>(
                       std::chrono::system_clock::now().time_since_epoch())
                       .count();

  batch_schema_ = writer_->add_schema("exo_msgs::SampleLogBatch", "omgidl", bytes_of(exo_msgs::exo_idl_text));
  status_schema_ = writer_->add_schema("exo_msgs::ProcessStatus", "omgidl", bytes_of(exo_msgs::exo_idl_text));
  json_schema_ = writer_->add_schema("exo.monitor.record", "jsonschema", bytes_of(json_object_schema));
  run_channel_ = writer_->add_channel(json_schema_, recording_topic::run, "json");
  clocks_channel_ = writer_->add_channel(json_schema_, recording_topic::clocks, "json");
  peer_view_channel_ = writer_->add_channel(status_schema_, recording_topic::peer_view, "cdr");
  run_end_channel_ = writer_->add_channel(json_schema_, recording_topic::run_end, "json");

  const nlohmann::json description = {{"scenario_yaml", run.scenario_yaml},
                                      {"scenario_file", run.scenario_file},
                                      {"mode", run.mode},
                                      {"domain_id", run.domain_id},
                                      {"device", run.device},
                                      {"plant_log_writer", to_string(run.plant_log_writer)},
                                      {"realtime_settings", run.realtime_settings}};
  const std::string text = description.dump();
  write(run_channel_, 0, bytes_of(text));
}

RunRecorder::~RunRecorder() = default;

std::uint64_t RunRecorder::log_time_ns() {
  // The wall clock at start plus the monotonic time since: never decreasing, whatever the wall
  // clock does meanwhile (file order is then log-time order, which replay relies on).
  const auto since = std::chrono::steady_clock::now() - steady_start_;
  const auto now = static_cast<std::uint64_t>(
      wall_start_ns_ + std::chrono::duration_cast<std::chrono::nanoseconds>(since).count());
  last_log_time_ns_ = std::max(last_log_time_ns_, now);
  return last_log_time_ns_;
}

void RunRecorder::write(std::uint16_t channel, std::int64_t publish_ns, std::span<const std::byte> data) {
  if (!error_.empty() || finished_) return;
  const std::uint64_t log_time = log_time_ns();
  std::uint32_t& sequence = sequences_[channel];
  const bool written = writer_->write_message(channel, ++sequence, log_time,
                                              publish_ns > 0 ? static_cast<std::uint64_t>(publish_ns) : log_time, data);
  if (!written) error_ = writer_->error().empty() ? path_.string() + ": a message could not be written" : writer_->error();
}

std::uint16_t RunRecorder::writer_channel(ChannelsByWriter& channels, std::uint16_t schema, const char* topic,
                                          const SampleSource& writer, std::optional<bool> accepted) {
  if (const auto it = channels.find(writer.writer_guid); it != channels.end()) return it->second;
  std::map<std::string, std::string> metadata{{"writer_guid", to_string(writer)}};
  if (accepted) metadata["accepted"] = *accepted ? "true" : "false";
  const std::uint16_t id = writer_->add_channel(schema, topic, "cdr", std::move(metadata));
  channels.emplace(writer.writer_guid, id);
  return id;
}

void RunRecorder::record_batch(std::span<const std::byte> wire, const SampleSource& writer, std::int64_t publish_ns,
                               bool accepted) {
  if (!error_.empty() || finished_) return;
  if (wire.empty()) {
    ++not_kept_;
    return;
  }
  try {
    write(writer_channel(batch_channels_, batch_schema_, dds::topic::sample_log, writer, accepted), publish_ns, wire);
  } catch (const std::exception& e) {
    error_ = path_.string() + ": " + e.what();
  }
}

void RunRecorder::record_status(std::span<const std::byte> wire, const SampleSource& writer, std::int64_t publish_ns) {
  if (!error_.empty() || finished_) return;
  if (wire.empty()) {
    ++not_kept_;
    return;
  }
  try {
    write(writer_channel(status_channels_, status_schema_, dds::topic::process_status, writer, std::nullopt),
          publish_ns, wire);
  } catch (const std::exception& e) {
    error_ = path_.string() + ": " + e.what();
  }
}

void RunRecorder::record_clocks(const HopClocks& clocks) {
  const nlohmann::json j = {{"observer", offset_json(clocks.observer)},
                            {"controller", offset_json(clocks.controller)},
                            {"observer_exchanged", offset_json(clocks.observer_exchanged)},
                            {"controller_exchanged", offset_json(clocks.controller_exchanged)}};
  write(clocks_channel_, 0, bytes_of(j.dump()));
}

std::uint16_t RunRecorder::add_derived_channel(const std::string& topic, const std::string& message_encoding,
                                               const std::string& schema_name, const std::string& schema_encoding,
                                               const std::string& schema_text) {
  const std::uint16_t schema = writer_->add_schema(schema_name, schema_encoding, bytes_of(schema_text));
  return writer_->add_channel(schema, topic, message_encoding);
}

void RunRecorder::record_derived(std::uint16_t channel, std::int64_t timestamp_ns,
                                 std::span<const std::byte> data) noexcept {
  try {
    write(channel, timestamp_ns, data);
  } catch (const std::exception& e) {  // an unknown channel, no memory for a new sequence entry
    if (error_.empty()) error_ = path_.string() + ": " + e.what();
  }
}

bool RunRecorder::finish(const PeerSnapshot& peers, const RecordedEnd& end) {
  if (finished_) return error_.empty();
  try {
    for (const std::string_view role : PeerSnapshot::roles) {
      if (const auto status = peers.latest(role)) {
        const auto bytes = cdr_encode(*status);
        write(peer_view_channel_, status->timestamp_ns(), bytes);
      }
    }
    nlohmann::json j = {{"run_end", end.run_end},
                        {"interrupted", end.interrupted},
                        {"tail_counted_to", end.tail_counted_to ? nlohmann::json(*end.tail_counted_to) : nullptr},
                        {"plant_silence_ns", end.plant_silence_ns},
                        {"spoofed_statuses", peers.spoofed_statuses()},
                        {"samples_not_kept", not_kept_}};
    write(run_end_channel_, 0, bytes_of(j.dump()));
  } catch (const std::exception& e) {
    if (error_.empty()) error_ = path_.string() + ": " + e.what();
  }
  finished_ = true;
  const bool finished = writer_->finish();
  const bool closed = sink_->close();
  if (error_.empty() && !finished) error_ = writer_->error();
  if (error_.empty() && !closed) error_ = sink_->error();
  return error_.empty();
}

}  // namespace exo
