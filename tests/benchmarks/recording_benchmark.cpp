// What recording a run costs: exo-monitor's two writers on the samples of a real run, in one
// invocation. Reads a run.mcap (any exo-monitor recording), then writes its records again,
// several times each, timed: series.csv (RunCsvWriter) and run.mcap (RunRecorder: the wire bytes
// of each batch) with no compression, zstd and lz4. Prints records/s, MB/s of the file written,
// the file's size and the ratio of each to the CSV writer measured here.
//   exo-recording-benchmark RUN.mcap [--repeat N] [--dir DIR]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cdr_codec.h"
#include "dds_transport/topics.h"
#include "mcap/compression.h"
#include "mcap/mcap_reader.h"
#include "monitor_core.h"
#include "run_output/run_output.h"
#include "run_recorder.h"
#include "scenario/scenario_loader.h"
#include "sliding_mode_control/reference_trajectory.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Figures {
  double seconds = 0.0;  // the best of the repeats
  std::uintmax_t bytes = 0;
};

template <class F>
Figures best_of(int repeat, const std::filesystem::path& file, F&& write_all) {
  Figures f{1e300, 0};
  for (int i = 0; i < repeat; ++i) {
    std::filesystem::remove(file);
    const auto t0 = Clock::now();
    write_all();
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    f.seconds = std::min(f.seconds, s);
    f.bytes = std::filesystem::file_size(file);
  }
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: exo-recording-benchmark RUN.mcap [--repeat N] [--dir DIR]\n");
    return 2;
  }
  const std::string recording = argv[1];
  int repeat = 5;
  std::filesystem::path dir = std::filesystem::temp_directory_path() / "exo-recording-benchmark";
  for (int i = 2; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--repeat") == 0) repeat = std::max(1, std::atoi(argv[i + 1]));
    if (std::strcmp(argv[i], "--dir") == 0) dir = argv[i + 1];
  }
  std::filesystem::create_directories(dir);

  // The run's scenario and its batches as received.
  const auto reader = exo::mcap::McapReader::open_file(recording);
  std::vector<std::vector<std::byte>> wires;
  std::optional<exo::Scenario> scenario;
  std::uint16_t run_channel = 0xffff;
  for (const auto& [id, channel] : reader.channels()) {
    if (channel.topic == exo::recording_topic::run) run_channel = id;
  }
  reader.for_each_message([&](const exo::mcap::MessageView& m) {
    const auto& channel = reader.channels().at(m.channel_id);
    if (m.channel_id == run_channel) {
      const auto run = nlohmann::json::parse(reinterpret_cast<const char*>(m.data.data()),
                                             reinterpret_cast<const char*>(m.data.data()) + m.data.size());
      scenario = exo::parse_scenario(run.at("scenario_yaml").get<std::string>(), recording);
    } else if (channel.topic == exo::dds::topic::sample_log && channel.metadata.count("accepted") &&
               channel.metadata.at("accepted") == "true") {
      wires.emplace_back(m.data.begin(), m.data.end());
    }
  });
  if (!scenario || wires.empty()) {
    std::fprintf(stderr, "%s: no exo-monitor recording with samples\n", recording.c_str());
    return 2;
  }
  const exo::ReferenceTrajectory reference(scenario->reference);
  std::vector<exo::SampleRecord> records;
  std::size_t wire_bytes = 0;
  for (const auto& w : wires) {
    wire_bytes += w.size();
    const auto batch = exo::cdr_decode<exo_msgs::SampleLogBatch>(w, recording);
    for (const auto& log : batch.samples()) records.push_back(exo::logged_record(log, reference));
  }
  const double n = static_cast<double>(records.size());

  fmt::print("exo-recording-benchmark: {} records in {} batches of {} ({:.1f} MB of CDR), best of {}\n",
             records.size(), wires.size(), recording, static_cast<double>(wire_bytes) * 1e-6, repeat);
  fmt::print("{:<18} {:>12} {:>10} {:>12} {:>10} {:>14} {:>12}\n", "writer", "records/s", "MB/s", "file MB",
             "B/record", "speed vs CSV", "size vs CSV");

  const auto csv_path = dir / "series.csv";
  const Figures csv = best_of(repeat, csv_path, [&] {
    exo::RunCsvWriter writer(csv_path, *scenario);
    for (const auto& r : records) (void)writer.write(r);
    if (!writer.close()) throw std::runtime_error(writer.error());
  });
  const auto row = [&](const std::string& name, const Figures& f) {
    fmt::print("{:<18} {:>12.0f} {:>10.1f} {:>12.2f} {:>10.0f} {:>13.2f}x {:>11.2f}x\n", name, n / f.seconds,
               static_cast<double>(f.bytes) * 1e-6 / f.seconds, static_cast<double>(f.bytes) * 1e-6,
               static_cast<double>(f.bytes) / n, csv.seconds / f.seconds,
               static_cast<double>(f.bytes) / static_cast<double>(csv.bytes));
  };
  row("series.csv", csv);
  for (const auto compression : {exo::mcap::Compression::none, exo::mcap::Compression::zstd, exo::mcap::Compression::lz4}) {
    if (!exo::mcap::compression_available(compression)) continue;
    const std::string name = compression == exo::mcap::Compression::none ? "none" : std::string(exo::mcap::compression_name(compression));
    const auto path = dir / fmt::format("run-{}.mcap", name);
    const Figures f = best_of(repeat, path, [&] {
      exo::RunRecorder recorder({path, compression}, exo::RecordedRun{exo::scenario_to_yaml(*scenario), "", "lockstep", 0,
                                                                      "exo", {}, ""});
      for (const auto& w : wires) recorder.record_batch(w, {}, 0, true);
      if (!recorder.finish({}, {"all_samples", false, std::nullopt, 0})) throw std::runtime_error(recorder.error());
    });
    row("run.mcap " + name, f);
  }
  std::filesystem::remove_all(dir);
  return 0;
}
