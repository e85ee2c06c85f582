#include "monitor_replay.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cdr_codec.h"
#include "dds_transport/topics.h"
#include "mcap/mcap_reader.h"
#include "live_view.h"
#include "monitor_core.h"
#include "peer_snapshot.h"
#include "process_support/exit_codes.h"
#include "process_support/node_counters.h"
#include "realtime/stop_signal.h"
#include "run_output/run_output.h"
#include "run_recorder.h"
#include "scenario/scenario_loader.h"

namespace exo {

namespace {

/// A recording larger than this is refused before it is read (replay holds the file in memory).
constexpr std::uintmax_t max_recording_bytes = std::uintmax_t{4} << 30;

class BadRecording : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::optional<ClockOffset> offset_from(const nlohmann::json& j) {
  if (j.is_null()) return std::nullopt;
  return ClockOffset{j.at("offset_ns").get<std::int64_t>(), j.at("uncertainty_ns").get<std::int64_t>(),
                     j.at("exchanges").get<std::uint64_t>(), j.at("same_clock").get<bool>()};
}

nlohmann::json json_of(std::span<const std::byte> data, const std::string& what) {
  try {
    return nlohmann::json::parse(reinterpret_cast<const char*>(data.data()),
                                 reinterpret_cast<const char*>(data.data()) + data.size());
  } catch (const nlohmann::json::exception& e) {
    throw BadRecording(what + ": not JSON (" + e.what() + ")");
  }
}

enum class Kind { other, run, batch, status, clocks, peer_view, run_end };

/// Stopped by SIGINT/SIGTERM during the playback.
struct Interrupted {};

/// The replay as it reads the recording's messages in order.
struct Replay {
  Replay(const ReplayOptions& o) : options(o), file(o.recording.string()) {}
  const ReplayOptions& options;
  std::string file;
  std::map<std::uint16_t, Kind> kinds;
  std::map<std::uint16_t, SampleSource> writers;  ///< of each sample-log channel
  std::optional<Scenario> scenario;
  NodeCounters counters;
  std::optional<MonitorCore> core;
  std::filesystem::path folder;
  bool created_folder = false;  ///< by this replay: removed again if the recording is refused
  int domain_id = 0;
  std::string realtime_settings;
  PeerSnapshot peers;
  std::optional<nlohmann::json> end;
  std::uint64_t batches = 0;
  // --serve: the live view, the statuses as they were received, the playback clock.
  std::optional<LiveView> live;
  PeerSnapshot live_peers;
  std::optional<std::chrono::steady_clock::time_point> playback_start;

  /// A refused recording leaves no half-written folder behind (one it did not create stays).
  void discard() {
    core.reset();
    if (!created_folder) return;
    std::error_code ignored;
    std::filesystem::remove_all(folder, ignored);
  }

  /// Waits until the batch starting at run time t_s is due at options.speed.
  void pace(double t_s) {
    const auto now = std::chrono::steady_clock::now();
    if (!playback_start) playback_start = now - std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                    std::chrono::duration<double>(t_s / options.speed));
    const auto due = *playback_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                           std::chrono::duration<double>(t_s / options.speed));
    if (due > now && rt::wait_for_stop(std::chrono::duration_cast<std::chrono::nanoseconds>(due - now))) {
      throw Interrupted{};
    }
    if (rt::stop_requested()) throw Interrupted{};
  }

  void on_run(const nlohmann::json& run) {
    if (core) throw BadRecording(file + ": a second " + recording_topic::run + " message");
    scenario = parse_scenario(run.at("scenario_yaml").get<std::string>(), file + " (" + recording_topic::run + ")");
    scenario->source_path = run.at("scenario_file").get<std::string>();
    const auto plant = parse_sample_source(run.at("plant_log_writer").get<std::string>());
    if (!plant) throw BadRecording(file + ": " + recording_topic::run + ": plant_log_writer is not a GUID");
    MonitorSettings settings;
    settings.mode = run.at("mode").get<std::string>();
    domain_id = run.at("domain_id").get<int>();
    realtime_settings = run.at("realtime_settings").get<std::string>();
    const std::filesystem::path requested =
        options.output.empty() ? options.recording.parent_path() / "replay" : options.output;
    std::error_code exists_error;
    created_folder = !std::filesystem::exists(requested, exists_error);
    folder = make_run_folder(requested, scenario->name, "replay");
    std::error_code ec;
    if (std::filesystem::equivalent(folder, options.recording.parent_path(), ec)) {
      throw BadRecording(folder.string() + ": the recording's own run folder: replaying there would overwrite the "
                         "live run's files (choose another with -o)");
    }
    core.emplace(*scenario, settings, folder, counters);
    core->accept_from(*plant);
    if (options.serve != nullptr) {
      live.emplace(options.serve, nullptr, scenario->sample_period_s(), scenario->sample_count());
      core->set_record_listener(&*live);
    }
  }

  void on_message(const mcap::MessageView& m) {
    const auto kind = kinds.find(m.channel_id);
    if (kind == kinds.end() || kind->second == Kind::other) return;
    const std::string what = fmt::format("{}: message {} of channel {}", file, m.sequence, m.channel_id);
    if (kind->second == Kind::run) {
      on_run(json_of(m.data, what));
      return;
    }
    if (!core) throw BadRecording(what + ": comes before the run's description (" + recording_topic::run + ")");
    if (end) throw BadRecording(what + ": comes after the run's end (" + recording_topic::run_end + ")");
    switch (kind->second) {
      case Kind::batch: {
        const auto batch = cdr_decode<exo_msgs::SampleLogBatch>(m.data, what);
        if (live && options.speed > 0.0 && !batch.samples().empty()) pace(batch.samples().front().truth().t_s());
        (void)core->on_batch(batch, writers.at(m.channel_id));
        if (live) live->poll(std::chrono::steady_clock::now(), live_peers, core->state());
        ++batches;
        break;
      }
      case Kind::status: {
        if (!live) break;
        const auto status = cdr_decode<exo_msgs::ProcessStatus>(m.data, what);
        const auto& name = status.process_name();
        (void)live_peers.set(std::string(name.data(), strnlen(name.data(), name.size())), status);
        break;
      }
      case Kind::clocks: {
        const auto j = json_of(m.data, what);
        core->set_clocks({offset_from(j.at("observer")), offset_from(j.at("controller")),
                          offset_from(j.at("observer_exchanged")), offset_from(j.at("controller_exchanged"))});
        break;
      }
      case Kind::peer_view: {
        const auto status = cdr_decode<exo_msgs::ProcessStatus>(m.data, what);
        const auto& name = status.process_name();
        if (!peers.set(std::string(name.data(), strnlen(name.data(), name.size())), status)) {
          throw BadRecording(what + ": a peer view of an unknown role");
        }
        break;
      }
      case Kind::run_end: end = json_of(m.data, what); break;
      default: break;
    }
  }
};

}  // namespace

int replay_recording(const ReplayOptions& options, std::ostream& out, std::ostream& err) {
  Replay replay(options);
  try {
    std::error_code ec;
    const auto size = std::filesystem::file_size(options.recording, ec);
    if (ec) throw BadRecording(replay.file + ": cannot read: " + ec.message());
    if (size > max_recording_bytes) {
      throw BadRecording(fmt::format("{}: {} bytes: larger than replay reads ({} GiB)", replay.file, size,
                                     max_recording_bytes >> 30));
    }
    const mcap::McapReader reader = [&] {
      try {
        return mcap::McapReader::open_file(replay.file);
      } catch (const mcap::McapFormatError& e) {
        std::string why = e.what();
        if (why.starts_with(replay.file + ": ")) why.erase(0, replay.file.size() + 2);
        throw BadRecording(replay.file + ": not a complete MCAP file (" + why +
                           "); a monitor stopped by SIGKILL or a full disk leaves one without its summary");
      }
    }();
    for (const auto& [id, channel] : reader.channels()) {
      Kind kind = Kind::other;
      if (channel.topic == recording_topic::run) kind = Kind::run;
      if (channel.topic == recording_topic::clocks) kind = Kind::clocks;
      if (channel.topic == recording_topic::peer_view) kind = Kind::peer_view;
      if (channel.topic == recording_topic::run_end) kind = Kind::run_end;
      if (channel.topic == dds::topic::process_status) kind = Kind::status;
      if (channel.topic == dds::topic::sample_log) {
        const auto guid = channel.metadata.find("writer_guid");
        const auto writer = guid == channel.metadata.end() ? std::nullopt : parse_sample_source(guid->second);
        if (!writer) throw BadRecording(fmt::format("{}: channel {} ({}) has no writer_guid", replay.file, id, channel.topic));
        replay.writers[id] = *writer;
        kind = Kind::batch;
      }
      replay.kinds[id] = kind;
    }
    if (std::none_of(replay.kinds.begin(), replay.kinds.end(), [](const auto& k) { return k.second == Kind::run; })) {
      throw BadRecording(replay.file + ": no " + std::string(recording_topic::run) +
                         " channel: not a recording of exo-monitor");
    }
    reader.for_each_message([&](const mcap::MessageView& m) { replay.on_message(m); });
    if (!replay.core) throw BadRecording(replay.file + ": the run's description never came");
    if (!replay.end) throw BadRecording(replay.file + ": no " + std::string(recording_topic::run_end) + " message");
    const nlohmann::json& end = *replay.end;
    const auto run_end = run_end_from_string(end.at("run_end").get<std::string>());
    if (!run_end) throw BadRecording(replay.file + ": unknown run_end '" + end.at("run_end").get<std::string>() + "'");
    replay.core->conclude(*run_end, end.at("interrupted").get<bool>(),
                          end.at("tail_counted_to").is_null()
                              ? std::nullopt
                              : std::optional<std::uint64_t>(end.at("tail_counted_to").get<std::uint64_t>()),
                          end.at("plant_silence_ns").get<std::int64_t>());
    replay.peers.set_spoofed(end.at("spoofed_statuses").get<std::uint64_t>());
  } catch (const Interrupted&) {
    err << "exo-monitor: replay stopped after " << replay.batches << " batches: no run folder written\n";
    replay.discard();
    return exit_codes::interrupted;
  } catch (const BadRecording& e) {
    err << "exo-monitor: error: " << e.what() << "\n";
    replay.discard();
    return exit_codes::bad_input;
  } catch (const nlohmann::json::exception& e) {
    err << "exo-monitor: error: " << replay.file << ": a monitor record lacks a field or has the wrong type ("
        << e.what() << ")\n";
    replay.discard();
    return exit_codes::bad_input;
  } catch (const std::runtime_error& e) {
    // A bad scenario (it names itself), an undecodable sample, an unwritable folder.
    err << "exo-monitor: error: " << e.what() << "\n";
    const int code = replay.core ? exit_codes::io_error : exit_codes::bad_input;
    replay.discard();
    return code;
  }
  const RunResults results = replay.core->finish(replay.peers, replay.domain_id, replay.realtime_settings);
  MonitorCore::print_report(results.summary, out);
  for (const auto& error : results.errors) err << "exo-monitor: error: " << error << "\n";
  if (!results.summary_written) {
    err << "exo-monitor: summary.json could not be written to " << replay.folder.string() << "\n";
    return exit_codes::io_error;
  }
  out << fmt::format("exo-monitor: replayed {} batches of {} -> {}\n", replay.batches, replay.file,
                     (replay.folder / "summary.json").string())
      << std::flush;
  if (replay.live) {
    // The end stays on the page: the final statuses and counts keep coming until the user stops.
    replay.live->flush(replay.core->state());
    out << "exo-monitor: the replay has ended; still serving it (Ctrl-C to stop)\n" << std::flush;
    while (!rt::wait_for_stop(std::chrono::milliseconds(50))) {
      replay.live->poll(std::chrono::steady_clock::now(), replay.live_peers, replay.core->state());
    }
    out << "exo-monitor: live view: " << replay.live->describe() << "\n";
  }
  return results.errors.empty() ? exit_codes::finished : exit_codes::io_error;
}

}  // namespace exo
