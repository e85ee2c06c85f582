// run.mcap without DDS: what RunRecorder writes (channels, schemas, the wire bytes, order, times,
// statistics), that exo-monitor --replay of it gives the live MonitorCore's series.csv and
// summary.json, the recordings replay refuses, the recorder on a full disk, and the GUID text.
#include "cdr_codec.h"
#include "monitor_core.h"
#include "monitor_replay.h"
#include "peer_snapshot.h"
#include "run_recorder.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "exo_msgs/exo_idl_text.h"
#include "mcap/byte_sink.h"
#include "mcap/mcap_reader.h"
#include "mcap/mcap_writer.h"
#include "process_support/exit_codes.h"
#include "process_support/in_memory_transport.h"
#include "scenario/scenario_loader.h"

namespace exo {
namespace {

using Clock = MonitorCore::Clock;
using namespace std::chrono_literals;

// 0.2 s at 1 kHz (the default rate): 200 samples.
constexpr char scenario_text[] =
    "name: recording-test\n"
    "duration_s: 0.2\n"
    "metrics:\n"
    "  chattering: {start_s: 0.05, end_s: 0.15}\n";

SampleSource source(std::uint8_t participant, std::uint8_t entity) {
  SampleSource s;
  s.writer_guid.fill(participant);
  s.writer_guid[15] = entity;
  return s;
}

exo_msgs::SampleLog record(std::uint64_t seq) {
  exo_msgs::SampleLog r;
  exo_msgs::PlantTruth t;
  t.seq(seq);
  t.t_s(static_cast<double>(seq) * 1e-3);
  t.x({0.01 * static_cast<double>(seq % 7), 0.001 * static_cast<double>(seq % 3), -0.02, 0.0});
  r.truth(t);
  exo_msgs::TorqueCommand c;
  c.torque_Nm({std::sin(1.3 * static_cast<double>(seq)), std::cos(0.7 * static_cast<double>(seq))});
  exo_msgs::StateEstimate e;
  // Per-sample varying latencies, so a histogram or a clock offset applied at another point shows.
  const std::int64_t t0 = 1'000'000 + static_cast<std::int64_t>(seq) * 1'000'000;
  const std::int64_t jitter = static_cast<std::int64_t>(seq % 5) * 1'000;
  e.observer_receive_ns(t0 + 10'000 + jitter);
  e.observer_publish_ns(t0 + 30'000 + jitter);
  c.estimate(e);
  c.controller_receive_ns(t0 + 40'000 + 2 * jitter);
  c.controller_publish_ns(t0 + 50'000 + 2 * jitter);
  r.command(c);
  r.plant_publish_ns(t0);
  r.command_receive_ns(t0 + 60'000 + 3 * jitter);
  r.loop_round_trip_ns(60'000 + 3 * jitter);
  r.deadline_misses(seq / 50);
  r.command_received(true);
  r.command_on_time(true);
  r.applied_command_seq(seq);
  return r;
}

exo_msgs::SampleLogBatch batch(std::uint64_t index, std::uint64_t first, std::uint64_t count) {
  exo_msgs::SampleLogBatch b;
  b.batch_index(index);
  std::vector<exo_msgs::SampleLog> records;
  for (std::uint64_t k = first; k < first + count; ++k) records.push_back(record(k));
  b.samples(std::move(records));
  return b;
}

exo_msgs::ProcessStatus status(exo_msgs::ProcessState state, std::uint64_t samples, std::uint8_t boot,
                               const char* settings) {
  exo_msgs::ProcessStatus s;
  s.state(state);
  s.samples_processed(samples);
  s.last_seq(samples == 0 ? 0 : samples - 1);
  s.timestamp_ns(1'700'000'000'000'000'000 + static_cast<std::int64_t>(samples));
  std::array<std::uint8_t, 16> id{};
  id[0] = boot;
  s.boot_id(id);
  std::array<char, 64> raw{};
  std::memcpy(raw.data(), settings, std::strlen(settings));
  s.realtime_settings(raw);
  return s;
}

std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::byte> file_bytes(const std::filesystem::path& path) {
  const std::string text = file_text(path);
  const auto* data = reinterpret_cast<const std::byte*>(text.data());
  return {data, data + text.size()};
}

std::span<const std::byte> bytes_of(std::string_view text) {
  return {reinterpret_cast<const std::byte*>(text.data()), text.size()};
}

nlohmann::json json_of(std::span<const std::byte> data) {
  return nlohmann::json::parse(reinterpret_cast<const char*>(data.data()),
                               reinterpret_cast<const char*>(data.data()) + data.size());
}

struct ReadMessage {
  std::string topic;
  std::uint16_t channel = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::vector<std::byte> data;
};

std::vector<ReadMessage> messages_of(const mcap::McapReader& reader) {
  std::vector<ReadMessage> messages;
  reader.for_each_message([&](const mcap::MessageView& m) {
    messages.push_back({reader.channels().at(m.channel_id).topic, m.channel_id, m.sequence, m.log_time_ns,
                        m.publish_time_ns, {m.data.begin(), m.data.end()}});
  });
  return messages;
}

class RecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              ("exo-recording-test-" + std::to_string(getpid()) + "-" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
    scenario_ = parse_scenario(scenario_text, "recording-test.yaml");
    scenario_.source_path = "scenarios/recording-test.yaml";
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }

  RecordedRun recorded_run() const {
    return {scenario_to_yaml(scenario_), scenario_.source_path, "realtime", 17, "lo", plant_, "fifo=70 cpus=1"};
  }

  std::filesystem::path folder_;
  Scenario scenario_;
  SampleSource plant_ = source(1, 3);
  SampleSource foreign_ = source(9, 3);
};

// ---------------------------------------------------------------------------------------------
// 1. What RunRecorder writes.

TEST_F(RecordingTest, TheFileHoldsEveryChannelTheWireBytesInCallOrderAndCountsEveryMessage) {
  const std::filesystem::path file = folder_ / "run.mcap";
  std::optional<RunRecorder> recorder;
  // Small chunks, so the order and the times are checked across chunk boundaries.
  recorder.emplace(RecordingOptions{file, mcap::Compression::none, 4096}, recorded_run());
  ASSERT_TRUE(recorder->ok()) << recorder->error();

  struct Expected {
    std::string topic;
    std::vector<std::byte> data;  ///< empty: a JSON message, checked apart
    std::uint64_t publish_ns = 0;  ///< 0: the log time
  };
  std::vector<Expected> expected{{"/exo/monitor/run", {}, 0}};
  const auto record_batch = [&](const exo_msgs::SampleLogBatch& b, const SampleSource& writer, std::int64_t publish_ns,
                                bool accepted) {
    const std::vector<std::byte> wire = cdr_encode(b);
    recorder->record_batch(wire, writer, publish_ns, accepted);
    expected.push_back({"exo/sample_log", wire, static_cast<std::uint64_t>(publish_ns)});
  };
  const auto record_status = [&](const exo_msgs::ProcessStatus& s, const SampleSource& writer) {
    const std::vector<std::byte> wire = cdr_encode(s);
    recorder->record_status(wire, writer, s.timestamp_ns());
    expected.push_back({"exo/process_status", wire, static_cast<std::uint64_t>(s.timestamp_ns())});
  };
  const HopClocks first_clocks{ClockOffset{0, 0, 0, true}, std::nullopt, std::nullopt, std::nullopt};
  const HopClocks second_clocks{ClockOffset{-3'000'000, 40'000, 5, false}, ClockOffset{7'000'000, 25'000, 4, false},
                                ClockOffset{-2'900'000, 60'000, 2, false}, std::nullopt};
  recorder->record_clocks(first_clocks);
  expected.push_back({"/exo/monitor/clocks", {}, 0});
  record_batch(batch(0, 0, 40), plant_, 1'700'000'000'100'000'000, true);
  record_status(status(exo_msgs::PROCESS_RUNNING, 40, 1, "fifo=80"), source(1, 7));
  record_batch(batch(0, 0, 40), foreign_, 1'700'000'000'150'000'000, false);
  record_batch(batch(1, 40, 40), plant_, 1'700'000'000'200'000'000, true);
  recorder->record_batch({}, plant_, 1'700'000'000'250'000'000, true);  // its bytes were not captured: not kept
  record_status(status(exo_msgs::PROCESS_RUNNING, 80, 2, "fifo=60"), source(2, 7));
  recorder->record_clocks(second_clocks);
  expected.push_back({"/exo/monitor/clocks", {}, 0});
  record_batch(batch(2, 80, 40), plant_, 0, true);  // no source timestamp: the log time
  record_batch(batch(3, 120, 40), foreign_, 1'700'000'000'300'000'000, false);
  EXPECT_EQ(recorder->samples_not_kept(), 1u);

  InMemoryPeers peers;
  peers.set("plant", status(exo_msgs::PROCESS_FINISHED, 200, 1, "fifo=80"), source(1, 7));
  peers.set("controller", status(exo_msgs::PROCESS_FINISHED, 199, 2, "fifo=60"), source(3, 7));
  PeerSnapshot snapshot = PeerSnapshot::of(peers);
  snapshot.set_spoofed(3);
  for (const char* role : {"plant", "controller"}) {  // in PeerSnapshot::roles order; no observer status
    const auto s = snapshot.latest(role);
    ASSERT_TRUE(s);
    expected.push_back({"/exo/monitor/peer_view", cdr_encode(*s), static_cast<std::uint64_t>(s->timestamp_ns())});
  }
  expected.push_back({"/exo/monitor/run_end", {}, 0});
  EXPECT_TRUE(recorder->finish(snapshot, RecordedEnd{"drain_timeout", true, 190, 0})) << recorder->error();
  EXPECT_TRUE(recorder->ok());
  const std::uint64_t recorder_count = recorder->statistics().message_count;
  recorder.reset();

  const mcap::McapReader reader = mcap::McapReader::open_file(file.string());
  EXPECT_EQ(reader.library(), "exo-monitor");

  // Channels and their schemas.
  std::vector<const mcap::ChannelRecord*> batch_channels, status_channels;
  for (const auto& [id, channel] : reader.channels()) {
    const std::string& t = channel.topic;
    if (t == "exo/sample_log") batch_channels.push_back(&channel);
    if (t == "exo/process_status") status_channels.push_back(&channel);
    if (t == "/exo/monitor/run" || t == "/exo/monitor/clocks" || t == "/exo/monitor/run_end") {
      EXPECT_EQ(channel.message_encoding, "json") << t;
    } else {
      EXPECT_EQ(channel.message_encoding, "cdr") << t;
      const mcap::SchemaRecord& schema = reader.schemas().at(channel.schema_id);
      EXPECT_EQ(schema.name, t == "exo/sample_log" ? "exo_msgs::SampleLogBatch" : "exo_msgs::ProcessStatus") << t;
      EXPECT_EQ(schema.encoding, "omgidl") << t;
      const std::string text(reinterpret_cast<const char*>(schema.data.data()), schema.data.size());
      EXPECT_EQ(text, exo_msgs::exo_idl_text) << t;
    }
  }
  for (const char* topic : {"/exo/monitor/run", "/exo/monitor/clocks", "/exo/monitor/peer_view", "/exo/monitor/run_end"}) {
    EXPECT_EQ(std::count_if(reader.channels().begin(), reader.channels().end(),
                            [&](const auto& c) { return c.second.topic == topic; }),
              1)
        << topic;
  }
  ASSERT_EQ(batch_channels.size(), 2u);  // one per writer, the plant's and the foreign one
  for (const mcap::ChannelRecord* c : batch_channels) {
    ASSERT_TRUE(c->metadata.contains("writer_guid"));
    ASSERT_TRUE(c->metadata.contains("accepted"));
    const bool is_plant = c->metadata.at("writer_guid") == to_string(plant_);
    EXPECT_TRUE(is_plant || c->metadata.at("writer_guid") == to_string(foreign_)) << c->metadata.at("writer_guid");
    EXPECT_EQ(c->metadata.at("accepted"), is_plant ? "true" : "false");
  }
  ASSERT_EQ(status_channels.size(), 2u);
  for (const mcap::ChannelRecord* c : status_channels) {
    ASSERT_TRUE(c->metadata.contains("writer_guid"));
    EXPECT_TRUE(c->metadata.at("writer_guid") == to_string(source(1, 7)) ||
                c->metadata.at("writer_guid") == to_string(source(2, 7)));
    EXPECT_FALSE(c->metadata.contains("accepted"));
  }

  // The messages: the calls' order, the bytes given, never-decreasing log times.
  const std::vector<ReadMessage> messages = messages_of(reader);
  ASSERT_EQ(messages.size(), expected.size());
  std::map<std::uint16_t, std::uint32_t> sequences;
  for (std::size_t i = 0; i < messages.size(); ++i) {
    const ReadMessage& m = messages[i];
    EXPECT_EQ(m.topic, expected[i].topic) << i;
    if (!expected[i].data.empty()) {
      EXPECT_EQ(m.data, expected[i].data) << i << " " << m.topic;
    }
    EXPECT_EQ(m.publish_time_ns, expected[i].publish_ns == 0 ? m.log_time_ns : expected[i].publish_ns) << i;
    if (i > 0) {
      EXPECT_GE(m.log_time_ns, messages[i - 1].log_time_ns) << i;
    }
    EXPECT_EQ(m.sequence, ++sequences[m.channel]) << i << " " << m.topic;  // 1, 2, ... per channel
  }
  // A batch's channel is its writer's.
  const auto writer_of = [&](const ReadMessage& m) { return reader.channels().at(m.channel).metadata.at("writer_guid"); };
  EXPECT_EQ(writer_of(messages[2]), to_string(plant_));
  EXPECT_EQ(writer_of(messages[4]), to_string(foreign_));
  EXPECT_EQ(writer_of(messages[5]), to_string(plant_));
  EXPECT_EQ(writer_of(messages[9]), to_string(foreign_));

  const nlohmann::json run = json_of(messages.front().data);
  EXPECT_EQ(run.at("scenario_yaml"), scenario_to_yaml(scenario_));
  EXPECT_EQ(run.at("scenario_file"), "scenarios/recording-test.yaml");
  EXPECT_EQ(run.at("mode"), "realtime");
  EXPECT_EQ(run.at("domain_id"), 17);
  EXPECT_EQ(run.at("device"), "lo");
  EXPECT_EQ(run.at("plant_log_writer"), to_string(plant_));
  EXPECT_EQ(run.at("realtime_settings"), "fifo=70 cpus=1");

  const nlohmann::json clocks_1 = json_of(messages[1].data);
  EXPECT_EQ(clocks_1.at("observer").at("same_clock"), true);
  EXPECT_TRUE(clocks_1.at("controller").is_null());
  const nlohmann::json clocks_2 = json_of(messages[7].data);
  EXPECT_EQ(clocks_2.at("observer").at("offset_ns"), -3'000'000);
  EXPECT_EQ(clocks_2.at("observer").at("uncertainty_ns"), 40'000);
  EXPECT_EQ(clocks_2.at("observer").at("exchanges"), 5);
  EXPECT_EQ(clocks_2.at("controller").at("offset_ns"), 7'000'000);
  EXPECT_EQ(clocks_2.at("observer_exchanged").at("offset_ns"), -2'900'000);
  EXPECT_TRUE(clocks_2.at("controller_exchanged").is_null());

  const nlohmann::json end = json_of(messages.back().data);
  EXPECT_EQ(end.at("run_end"), "drain_timeout");
  EXPECT_EQ(end.at("interrupted"), true);
  EXPECT_EQ(end.at("tail_counted_to"), 190);
  EXPECT_EQ(end.at("plant_silence_ns"), 0);
  EXPECT_EQ(end.at("spoofed_statuses"), 3);
  EXPECT_EQ(end.at("samples_not_kept"), 1);

  // Statistics: every message, per channel too.
  ASSERT_TRUE(reader.has_statistics());
  EXPECT_EQ(reader.statistics().message_count, messages.size());
  EXPECT_EQ(recorder_count, messages.size());
  EXPECT_EQ(reader.statistics().channel_count, reader.channels().size());
  std::map<std::uint16_t, std::uint64_t> per_channel;
  for (const ReadMessage& m : messages) ++per_channel[m.channel];
  EXPECT_EQ(reader.statistics().channel_message_counts, per_channel);
  EXPECT_EQ(reader.statistics().message_start_time_ns, messages.front().log_time_ns);
  EXPECT_EQ(reader.statistics().message_end_time_ns, messages.back().log_time_ns);
  EXPECT_GT(reader.chunk_indexes().size(), 1u);  // the batches alone fill more than one 4 KiB chunk
}

TEST_F(RecordingTest, EveryCompressionOfTheBuildGivesTheSameMessages) {
  std::vector<std::vector<ReadMessage>> read;
  for (const mcap::Compression c : {mcap::Compression::none, mcap::Compression::zstd, mcap::Compression::lz4}) {
    if (!mcap::compression_available(c)) continue;
    const std::filesystem::path file = folder_ / ("run-" + std::string(mcap::compression_name(c)) + ".mcap");
    {
      RunRecorder recorder(RecordingOptions{file, c, 2048}, recorded_run());
      for (std::uint64_t b = 0; b < 5; ++b) recorder.record_batch(cdr_encode(batch(b, 40 * b, 40)), plant_, 1, true);
      ASSERT_TRUE(recorder.finish(PeerSnapshot{}, RecordedEnd{"all_samples", false, 200, 0})) << recorder.error();
    }
    const mcap::McapReader reader = mcap::McapReader::open_file(file.string());
    for (const auto& index : reader.chunk_indexes()) EXPECT_EQ(index.compression, c == mcap::Compression::none ? "" : mcap::compression_name(c));
    read.push_back(messages_of(reader));
  }
  if (read.size() < 2) GTEST_SKIP() << "this build has no compression to compare with none";
  for (std::size_t i = 1; i < read.size(); ++i) {
    ASSERT_EQ(read[i].size(), read[0].size());
    for (std::size_t m = 0; m < read[0].size(); ++m) {
      EXPECT_EQ(read[i][m].topic, read[0][m].topic) << i << " " << m;
      EXPECT_EQ(read[i][m].data, read[0][m].data) << i << " " << m;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 2. Replay equals live: MonitorCore driven as monitor_run.cpp drives it, every batch recorded.

enum class LiveEnd { drain_timeout, plant_lost, stopped };

class RecordingReplayTest : public RecordingTest {
 protected:
  /// Runs the live side into folder_/live (series.csv, summary.json, run.mcap) and returns its summary.
  nlohmann::json run_live(LiveEnd how) {
    live_ = folder_ / "live";
    std::filesystem::create_directories(live_);
    MonitorSettings settings;
    settings.mode = "realtime";
    settings.drain = 100ms;
    NodeCounters counters;
    MonitorCore core(scenario_, settings, live_, counters);
    core.accept_from(plant_);
    RunRecorder recorder(RecordingOptions{live_ / "run.mcap"}, recorded_run());
    InMemoryPeers peers;
    const SampleSource plant_status = source(1, 7);
    peers.statuses().trust("plant", plant_status);
    peers.set("plant", status(exo_msgs::PROCESS_RUNNING, 0, 1, "fifo=80 cpus=0"), plant_status);
    peers.set("observer", status(exo_msgs::PROCESS_RUNNING, 0, 2, "fifo=79"), source(2, 7));
    peers.set("controller", status(exo_msgs::PROCESS_RUNNING, 0, 2, "fifo=78"), source(3, 7));
    core.update_clocks(peers);  // the observer and the controller on another host: no offsets yet
    recorder.record_clocks(core.state().clocks);
    const Clock::time_point t0 = Clock::now();
    core.start(t0);

    std::int64_t publish_ns = 1'700'000'000'000'000'000;
    const auto feed = [&](const exo_msgs::SampleLogBatch& b, const SampleSource& writer) {
      const std::vector<std::byte> wire = cdr_encode(b);
      const MonitorStatus s = core.on_batch(b, writer);
      recorder.record_batch(wire, writer, publish_ns += 50'000'000, s != MonitorStatus::foreign);
      return s;
    };
    const auto record_statuses = [&] {  // as received: replay without a live view passes them by
      std::uint8_t participant = 1;
      for (const char* role : {"plant", "observer", "controller"}) {
        const auto s = peers.latest(role);
        recorder.record_status(cdr_encode(*s), source(participant++, 7), s->timestamp_ns());
      }
    };

    exo_msgs::SampleLogBatch b0 = batch(0, 0, 40);
    for (std::uint64_t k = 10; k < 16; ++k) {  // records without their command, the plant holding
      b0.samples()[k].command_received(false);
      b0.samples()[k].command_on_time(false);
      b0.samples()[k].applied_command_seq(9);
      b0.samples()[k].safe_stage(1);
    }
    EXPECT_EQ(feed(b0, plant_), MonitorStatus::ok);
    record_statuses();
    // Batch 1 (seq 40..79) never comes: a gap. Batch 2 comes with its first records late.
    exo_msgs::SampleLogBatch b2 = batch(2, 80, 40);
    for (std::uint64_t k = 0; k < 3; ++k) b2.samples()[k].command_on_time(false);
    EXPECT_EQ(feed(b2, plant_), MonitorStatus::ok);
    // The clocks once the status exchanges gave offsets: the hops across hosts become known.
    peers.set_clock_offset("plant", ClockOffset{-1'000'000, 20'000, 3, false});
    peers.set_clock_offset("observer", ClockOffset{-1'000'000 + 2'000, 30'000, 3, false});
    peers.set_clock_offset("controller", ClockOffset{-1'000'000 + 3'000, 30'000, 3, false});
    core.update_clocks(peers);
    recorder.record_clocks(core.state().clocks);
    EXPECT_EQ(feed(b2, plant_), MonitorStatus::ok);  // a duplicate
    EXPECT_EQ(feed(batch(3, 120, 40), foreign_), MonitorStatus::foreign);
    EXPECT_EQ(feed(batch(3, 120, 40), plant_), MonitorStatus::ok);
    // The offsets as a replay would have them set (set_clocks), once more before the last batch.
    HopClocks later = core.state().clocks;
    later.observer->offset_ns += 500;
    later.observer->exchanges += 1;
    core.set_clocks(later);
    recorder.record_clocks(core.state().clocks);
    EXPECT_EQ(feed(batch(4, 160, 30), plant_), MonitorStatus::ok);  // seq 190..199 never come
    EXPECT_EQ(core.end_of_run(t0 + 10ms, peers, false), RunEnd::running);

    switch (how) {
      case LiveEnd::drain_timeout: {
        exo_msgs::ProcessStatus finished = status(exo_msgs::PROCESS_FINISHED, 200, 1, "fifo=80 cpus=0");
        finished.deadline_misses(4);
        finished.run_start_ns(1'000'000);
        finished.run_end_ns(201'000'000);
        peers.set("plant", finished, plant_status);
        peers.set("plant", status(exo_msgs::PROCESS_FAILED, 3, 9, "spoof"), source(9, 7));  // spoofed, ignored
        peers.set("observer", status(exo_msgs::PROCESS_FINISHED, 195, 2, "fifo=79"), source(2, 7));
        peers.set("controller", status(exo_msgs::PROCESS_FINISHED, 195, 2, "fifo=78"), source(3, 7));
        record_statuses();
        EXPECT_EQ(core.end_of_run(t0 + 20ms, peers, false), RunEnd::running);  // draining
        EXPECT_EQ(core.end_of_run(t0 + 20ms + settings.drain + 1ms, peers, false), RunEnd::drain_timeout);
        EXPECT_EQ(peers.spoofed_statuses(), 1u);
        break;
      }
      case LiveEnd::plant_lost: {
        // The plant's statuses stop: lost at the silence limit (no reconnect wait), the tail to
        // the scenario's end counted lost.
        // Polled every 10 ms as the loop does (a longer pause would be the monitor's own stall).
        const Clock::time_point heard = Clock::now();
        RunEnd end = RunEnd::running;
        for (Clock::time_point t = t0 + 20ms; end == RunEnd::running && t < heard + plant_status_silence_limit + 1s;
             t += 10ms) {
          end = core.end_of_run(t, peers, false);
        }
        EXPECT_EQ(end, RunEnd::plant_lost);
        EXPECT_EQ(core.state().tail_counted_to, std::optional<std::uint64_t>(200));
        EXPECT_GT(core.state().plant_silence_ns, 0);
        break;
      }
      case LiveEnd::stopped:
        EXPECT_EQ(core.end_of_run(t0 + 20ms, peers, true), RunEnd::stopped);
        EXPECT_FALSE(core.state().tail_counted_to);
        break;
    }
    const PeerSnapshot snapshot = PeerSnapshot::of(peers);
    const MonitorState& s = core.state();
    EXPECT_TRUE(recorder.finish(snapshot, RecordedEnd{std::string(to_string(s.end)), s.interrupted, s.tail_counted_to,
                                                      s.plant_silence_ns}))
        << recorder.error();
    const RunResults results = core.finish(snapshot, 17, "fifo=70 cpus=1");
    EXPECT_TRUE(results.summary_written);
    EXPECT_TRUE(results.errors.empty());
    return results.summary;
  }

  /// Replays folder_/live/run.mcap into folder_/replay; returns the exit code.
  int replay() {
    replay_ = folder_ / "replay";
    out_.str("");
    err_.str("");
    return replay_recording(ReplayOptions{live_ / "run.mcap", replay_}, out_, err_);
  }

  void expect_replay_equals_live() {
    ASSERT_EQ(replay(), exit_codes::finished) << err_.str();
    EXPECT_TRUE(err_.str().empty()) << err_.str();
    const std::string live_csv = file_text(live_ / "series.csv");
    EXPECT_FALSE(live_csv.empty());
    EXPECT_TRUE(live_csv == file_text(replay_ / "series.csv")) << "series.csv differs";
    const nlohmann::json live = nlohmann::json::parse(file_text(live_ / "summary.json"));
    const nlohmann::json replayed = nlohmann::json::parse(file_text(replay_ / "summary.json"));
    EXPECT_EQ(replayed, live) << nlohmann::json::diff(live, replayed).dump(1);
    for (const char* f : {"chattering_spectrum.csv", "chattering_hf.csv"}) {
      EXPECT_TRUE(file_text(live_ / f) == file_text(replay_ / f)) << f << " differs";
    }
  }

  std::filesystem::path live_, replay_;
  std::ostringstream out_, err_;
};

TEST_F(RecordingReplayTest, ADrainedRunWithAGapADuplicateAForeignWriterAndMissingCommandsReplaysAsLive) {
  const nlohmann::json live = run_live(LiveEnd::drain_timeout);
  // What the run met, so the equality below compares more than empty figures.
  const auto& mon = live.at("monitor");
  EXPECT_EQ(mon.at("run_end"), "drain_timeout");
  EXPECT_EQ(mon.at("duplicates"), 40);  // the repeated batch's records
  EXPECT_EQ(mon.at("foreign_batches"), 1);
  EXPECT_EQ(mon.at("batches_lost"), 1);
  EXPECT_EQ(mon.at("no_command"), 6);
  EXPECT_EQ(mon.at("not_received"), 50);  // seq 40..79 and the tail 190..199
  EXPECT_EQ(mon.at("spoofed_statuses"), 1);
  EXPECT_EQ(live.at("samples"), 150);
  EXPECT_EQ(live.at("plant").at("final_status"), true);
  EXPECT_EQ(live.at("clocks").at("observer").at("same_clock_as_plant"), false);
  // The hops across hosts are known only for the batches logged after the offsets came (3 and
  // 4: 70 records), the others for every record with its command (144): the replay must apply
  // each recorded set of clocks where the live run took it.
  EXPECT_EQ(live.at("latency").at("plant_to_observer").at("samples"), 70);
  EXPECT_EQ(live.at("latency").at("observer_compute").at("samples"), 144);
  EXPECT_EQ(live.at("realtime_settings").at("observer"), "fifo=79");
  expect_replay_equals_live();
}

TEST_F(RecordingReplayTest, ALostPlantsTailCountedToTheScenariosEndReplaysAsLive) {
  const nlohmann::json live = run_live(LiveEnd::plant_lost);
  EXPECT_EQ(live.at("monitor").at("run_end"), "plant_lost");
  EXPECT_EQ(live.at("monitor").at("not_received"), 50);
  EXPECT_EQ(live.at("interrupted"), true);
  expect_replay_equals_live();
}

TEST_F(RecordingReplayTest, AStoppedRunWithoutATailReplaysAsLive) {
  const nlohmann::json live = run_live(LiveEnd::stopped);
  EXPECT_EQ(live.at("monitor").at("run_end"), "stopped");
  EXPECT_EQ(live.at("monitor").at("not_received"), 40);  // the gap only: no tail counted
  expect_replay_equals_live();
}

TEST_F(RecordingReplayTest, ABatchRecordedWithOtherBytesChangesTheReplay) {
  // The comparison above can fail: a recording whose bytes differ from what the core logged
  // replays to another series.csv.
  live_ = folder_ / "live";
  std::filesystem::create_directories(live_);
  MonitorSettings settings;
  settings.mode = "realtime";
  NodeCounters counters;
  MonitorCore core(scenario_, settings, live_, counters);
  core.accept_from(plant_);
  {
    RunRecorder recorder(RecordingOptions{live_ / "run.mcap"}, recorded_run());
    for (std::uint64_t i = 0; i < 4; ++i) {
      const exo_msgs::SampleLogBatch b = batch(i, 50 * i, 50);
      exo_msgs::SampleLogBatch recorded = b;
      if (i == 2) recorded.samples()[27].truth().x()[0] += 1e-9;
      EXPECT_EQ(core.on_batch(b, plant_), MonitorStatus::ok);
      recorder.record_batch(cdr_encode(recorded), plant_, 1, true);
    }
    EXPECT_EQ(core.end_of_run(Clock::now(), InMemoryPeers{}, false), RunEnd::all_samples);
    const MonitorState& s = core.state();
    ASSERT_TRUE(recorder.finish(PeerSnapshot{}, RecordedEnd{std::string(to_string(s.end)), s.interrupted,
                                                            s.tail_counted_to, s.plant_silence_ns}));
  }
  (void)core.finish(PeerSnapshot{}, 17, "fifo=70 cpus=1");
  ASSERT_EQ(replay(), exit_codes::finished) << err_.str();
  EXPECT_NE(file_text(live_ / "series.csv"), file_text(replay_ / "series.csv"));
}

// ---------------------------------------------------------------------------------------------
// 3. What replay refuses: exit 2, and the error names the file.

class ReplayRefusalTest : public RecordingTest {
 protected:
  /// A complete recording of a short run in folder_/live.
  std::filesystem::path good_recording() {
    const std::filesystem::path dir = folder_ / "live";
    std::filesystem::create_directories(dir);
    const std::filesystem::path file = dir / "run.mcap";
    RunRecorder recorder(RecordingOptions{file}, recorded_run());
    for (std::uint64_t b = 0; b < 4; ++b) recorder.record_batch(cdr_encode(batch(b, 50 * b, 50)), plant_, 1, true);
    EXPECT_TRUE(recorder.finish(PeerSnapshot{}, RecordedEnd{"all_samples", false, 200, 0})) << recorder.error();
    return file;
  }

  nlohmann::json run_description() const {
    const RecordedRun run = recorded_run();
    return {{"scenario_yaml", run.scenario_yaml}, {"scenario_file", run.scenario_file},
            {"mode", run.mode},                   {"domain_id", run.domain_id},
            {"device", run.device},               {"plant_log_writer", to_string(run.plant_log_writer)},
            {"realtime_settings", run.realtime_settings}};
  }

  /// An MCAP file written directly: `messages` in this order, each (topic, JSON text), one json channel per topic.
  std::filesystem::path handmade(const std::string& name,
                                 const std::vector<std::pair<std::string, std::string>>& messages) {
    const std::filesystem::path file = folder_ / name;
    mcap::FileByteSink sink(file.string());
    mcap::McapWriter writer(sink, mcap::WriterOptions{});
    const std::uint16_t schema = writer.add_schema("exo.monitor.record", "jsonschema", bytes_of(R"({"type":"object"})"));
    std::map<std::string, std::uint16_t> channels;
    std::uint64_t log_time = 1'000;
    for (const auto& [topic, text] : messages) {
      if (!channels.contains(topic)) channels[topic] = writer.add_channel(schema, topic, "json");
      EXPECT_TRUE(writer.write_message(channels[topic], 1, log_time, log_time, bytes_of(text)));
      log_time += 1'000;
    }
    EXPECT_TRUE(writer.finish()) << writer.error();
    EXPECT_TRUE(sink.close()) << sink.error();
    return file;
  }

  int replay(const std::filesystem::path& file, const std::filesystem::path& output) {
    out_.str("");
    err_.str("");
    return replay_recording(ReplayOptions{file, output}, out_, err_);
  }

  void expect_refused(const std::filesystem::path& file, const std::string& why) {
    EXPECT_EQ(replay(file, folder_ / "replay"), exit_codes::bad_input) << err_.str();
    EXPECT_NE(err_.str().find(file.string()), std::string::npos) << err_.str();
    EXPECT_NE(err_.str().find(why), std::string::npos) << err_.str();
  }

  std::ostringstream out_, err_;
};

TEST_F(ReplayRefusalTest, ACompleteRecordingIsReplayed) {
  // The other tests' files differ from this one in the one way each names.
  const std::filesystem::path file = good_recording();
  EXPECT_EQ(replay(file, folder_ / "replay"), exit_codes::finished) << err_.str();
  const nlohmann::json j = nlohmann::json::parse(file_text(folder_ / "replay" / "summary.json"));
  EXPECT_EQ(j.at("samples"), 200);
}

TEST_F(ReplayRefusalTest, ACutFileIsRefused) {
  const std::vector<std::byte> bytes = file_bytes(good_recording());
  for (const std::size_t kept : {bytes.size() - 1, bytes.size() - 100, bytes.size() / 2, std::size_t{8}}) {
    SCOPED_TRACE(kept);
    const std::filesystem::path cut = folder_ / ("cut-" + std::to_string(kept) + ".mcap");
    {
      std::ofstream out(cut, std::ios::binary);
      out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(kept));
    }
    expect_refused(cut, "not a complete MCAP file");
    EXPECT_FALSE(std::filesystem::exists(folder_ / "replay"));
  }
}

TEST_F(ReplayRefusalTest, ARecordingItsRecorderNeverFinishedIsRefused) {
  // A monitor that died before finish(): the file has its data but no summary.
  const std::filesystem::path file = folder_ / "unfinished.mcap";
  {
    RunRecorder recorder(RecordingOptions{file, mcap::Compression::none, 4096}, recorded_run());
    for (std::uint64_t b = 0; b < 4; ++b) recorder.record_batch(cdr_encode(batch(b, 50 * b, 50)), plant_, 1, true);
    ASSERT_TRUE(recorder.ok()) << recorder.error();
  }
  ASSERT_GT(std::filesystem::file_size(file), 4 * 50 * 500u);  // the chunks reached the file
  expect_refused(file, "not a complete MCAP file");
}

TEST_F(ReplayRefusalTest, AFileThatIsNotMcapIsRefused) {
  const std::filesystem::path text = folder_ / "notes.mcap";
  std::ofstream(text) << "k,t_s\n0,0.0\n";
  expect_refused(text, "not a complete MCAP file");
  const std::filesystem::path empty = folder_ / "empty.mcap";
  std::ofstream{empty};
  expect_refused(empty, "not a complete MCAP file");
  expect_refused(folder_ / "absent.mcap", "cannot read");
}

TEST_F(ReplayRefusalTest, AnMcapFileWithoutTheRunsDescriptionIsRefused) {
  const auto file = handmade("other.mcap", {{"/tf", R"({"x":1})"}, {"/exo/monitor/run_end", R"({"run_end":"stopped"})"}});
  expect_refused(file, "no /exo/monitor/run channel");
  EXPECT_FALSE(std::filesystem::exists(folder_ / "replay"));
}

TEST_F(ReplayRefusalTest, ARecordingWithoutItsEndIsRefused) {
  const auto file = handmade("no-end.mcap", {{"/exo/monitor/run", run_description().dump()}});
  expect_refused(file, "no /exo/monitor/run_end message");
}

TEST_F(ReplayRefusalTest, AMessageBeforeTheRunsDescriptionIsRefused) {
  const std::string clocks = R"({"observer":null,"controller":null,"observer_exchanged":null,"controller_exchanged":null})";
  const auto file = handmade("clocks-first.mcap", {{"/exo/monitor/clocks", clocks},
                                                   {"/exo/monitor/run", run_description().dump()},
                                                   {"/exo/monitor/run_end", R"({"run_end":"stopped"})"}});
  expect_refused(file, "comes before the run's description");
}

TEST_F(ReplayRefusalTest, OtherMalformedMonitorRecordsAreRefused) {
  const std::string run = run_description().dump();
  const std::string end = R"({"run_end":"all_samples","interrupted":false,"tail_counted_to":200,)"
                          R"("plant_silence_ns":0,"spoofed_statuses":0,"samples_not_kept":0})";
  ASSERT_EQ(replay(handmade("minimal.mcap", {{"/exo/monitor/run", run}, {"/exo/monitor/run_end", end}}),
                   folder_ / "minimal-replay"),
            exit_codes::finished)
      << err_.str();  // the smallest accepted recording; each case below changes one thing of it
  nlohmann::json not_a_guid = run_description();
  not_a_guid["plant_log_writer"] = "01.02.03";
  nlohmann::json no_mode = run_description();
  no_mode.erase("mode");
  const std::vector<std::tuple<std::string, std::vector<std::pair<std::string, std::string>>, std::string>> cases{
      {"after-end", {{"/exo/monitor/run", run}, {"/exo/monitor/run_end", end}, {"/exo/monitor/clocks", "{}"}},
       "comes after the run's end"},
      {"two-runs", {{"/exo/monitor/run", run}, {"/exo/monitor/run", run}, {"/exo/monitor/run_end", end}},
       "a second /exo/monitor/run message"},
      {"not-json", {{"/exo/monitor/run", "scenario: nominal"}, {"/exo/monitor/run_end", end}}, "not JSON"},
      {"not-a-guid", {{"/exo/monitor/run", not_a_guid.dump()}, {"/exo/monitor/run_end", end}},
       "plant_log_writer is not a GUID"},
      {"no-mode", {{"/exo/monitor/run", no_mode.dump()}, {"/exo/monitor/run_end", end}}, "lacks a field"},
      {"unknown-end", {{"/exo/monitor/run", run}, {"/exo/monitor/run_end", R"({"run_end":"finished"})"}},
       "unknown run_end 'finished'"},
      {"end-without-fields", {{"/exo/monitor/run", run}, {"/exo/monitor/run_end", R"({"run_end":"stopped"})"}},
       "lacks a field"},
      {"batches-without-writer", {{"/exo/monitor/run", run}, {"exo/sample_log", "{}"}, {"/exo/monitor/run_end", end}},
       "has no writer_guid"},
  };
  for (const auto& [name, messages, why] : cases) {
    SCOPED_TRACE(name);
    expect_refused(handmade(name + ".mcap", messages), why);
  }
}

TEST_F(ReplayRefusalTest, AReplayIntoTheRecordingsOwnFolderIsRefusedAndWritesNothingThere) {
  const std::filesystem::path file = good_recording();
  const auto before = file_bytes(file);
  EXPECT_EQ(replay(file, file.parent_path()), exit_codes::bad_input) << err_.str();
  // The line names the recording's folder (the file's own), where the live files are.
  EXPECT_NE(err_.str().find(file.parent_path().string()), std::string::npos) << err_.str();
  EXPECT_NE(err_.str().find("the recording's own run folder"), std::string::npos) << err_.str();
  EXPECT_EQ(file_bytes(file), before);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(file.parent_path()), std::filesystem::directory_iterator{}),
            1);  // run.mcap alone: no series.csv, scenario.yaml or summary.json written beside it
}

// ---------------------------------------------------------------------------------------------
// 4. A full disk.

TEST_F(RecordingTest, OnAFullDiskTheFirstFailureIsKeptWithTheSystemsReasonAndLaterCallsDoNothing) {
  // Chunks small enough to reach the file during the run, and a run that never does before finish.
  for (const std::size_t chunk_bytes : {std::size_t{1024}, std::size_t{1} << 20}) {
    SCOPED_TRACE(chunk_bytes);
    RunRecorder recorder(RecordingOptions{"/dev/full", mcap::Compression::none, chunk_bytes}, recorded_run());
    std::uint64_t b = 0;
    const bool fills_chunks = chunk_bytes < 4096;
    for (; b < 20 && recorder.ok(); ++b) recorder.record_batch(cdr_encode(batch(b, 10 * b, 10)), plant_, 1, true);
    if (fills_chunks) {
      EXPECT_FALSE(recorder.ok()) << "20 batches of 5 KB into 1 KiB chunks never reached /dev/full";
    } else {
      EXPECT_TRUE(recorder.ok()) << recorder.error();
    }
    const std::uint64_t count = recorder.statistics().message_count;
    // Later calls: nothing written, nothing thrown.
    EXPECT_NO_THROW({
      recorder.record_batch(cdr_encode(batch(b, 10 * b, 10)), plant_, 1, true);
      recorder.record_batch(cdr_encode(batch(b, 10 * b, 10)), foreign_, 1, false);
      recorder.record_status(cdr_encode(status(exo_msgs::PROCESS_RUNNING, 1, 1, "")), source(1, 7), 1);
      recorder.record_clocks(HopClocks{});
      const std::uint16_t derived = recorder.add_derived_channel("/exo/tracking", "json", "t", "jsonschema", "{}");
      recorder.record_derived(derived, 1, bytes_of("{}"));
    });
    if (fills_chunks) {
      EXPECT_EQ(recorder.statistics().message_count, count);
    }
    bool finished = true;
    EXPECT_NO_THROW(finished = recorder.finish(PeerSnapshot{}, RecordedEnd{"stopped", true, std::nullopt, 0}));
    EXPECT_FALSE(finished);
    EXPECT_FALSE(recorder.ok());
    EXPECT_TRUE(recorder.error().starts_with("/dev/full: ")) << recorder.error();
    EXPECT_NE(recorder.error().find("No space left on device"), std::string::npos) << recorder.error();
    const std::string first = recorder.error();
    EXPECT_NO_THROW({
      EXPECT_FALSE(recorder.finish(PeerSnapshot{}, RecordedEnd{"stopped", true, std::nullopt, 0}));
      recorder.record_batch(cdr_encode(batch(0, 0, 10)), plant_, 1, true);
      recorder.record_clocks(HopClocks{});
    });
    EXPECT_EQ(recorder.error(), first);
  }
}

TEST_F(RecordingTest, AFileThatCannotBeCreatedThrowsNamingIt) {
  const std::filesystem::path file = folder_ / "no-such-folder" / "run.mcap";
  try {
    RunRecorder recorder(RecordingOptions{file}, recorded_run());
    ADD_FAILURE() << "created " << file;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// 5. The GUID text of the channels' metadata and the run's plant_log_writer.

TEST(RecordingSampleSource, ToStringParsesBackToTheSameGuid) {
  std::vector<SampleSource> guids(4);
  guids[1].writer_guid.fill(0xff);
  for (std::uint8_t i = 0; i < 16; ++i) guids[2].writer_guid[i] = static_cast<std::uint8_t>(i * 17);
  guids[3].writer_guid = {0x01, 0x0f, 0x0a, 0x02, 0x92, 0x10, 0, 0, 1, 0, 0, 0, 0, 0, 1, 3};
  for (const SampleSource& g : guids) {
    const std::string text = to_string(g);
    const auto parsed = parse_sample_source(text);
    ASSERT_TRUE(parsed) << text;
    EXPECT_EQ(*parsed, g) << text;
  }
  EXPECT_EQ(to_string(guids[3]), "01.0f.0a.02.92.10.00.00.01.00.00.00|00.00.01.03");
}

TEST(RecordingSampleSource, MalformedTextsAreNotGuids) {
  SampleSource g;
  for (std::uint8_t i = 0; i < 16; ++i) g.writer_guid[i] = static_cast<std::uint8_t>(0xa0 + i);
  const std::string good = to_string(g);
  ASSERT_TRUE(parse_sample_source(good));
  std::string all_dots = good;
  all_dots[3 * SampleSource::prefix_size - 1] = '.';
  std::string bar_early = good;
  bar_early[2] = '|';
  std::string colons = good;
  for (char& c : colons) {
    if (c == '.') c = ':';
  }
  std::string non_hex = good;
  non_hex[4] = 'g';
  std::string sign = good;
  sign[0] = '-';
  for (const std::string& bad : {std::string(), all_dots, bar_early, colons, non_hex, sign,
                                 good.substr(0, good.size() - 1),  // the last byte cut to one digit
                                 good.substr(0, good.size() - 3),  // 15 bytes
                                 good + ".00",                     // 17 bytes
                                 good + " ", " " + good, good + "\n",
                                 std::string("a0.a1.a2.a3.a4.a5.a6.a7.a8.a9.aa.ab|ac.ad.ae.a")}) {
    EXPECT_FALSE(parse_sample_source(bad)) << "'" << bad << "'";
  }
}

}  // namespace
}  // namespace exo
