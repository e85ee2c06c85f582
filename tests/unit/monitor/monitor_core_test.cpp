// The monitor's core without DDS: batches in, series.csv rows and metrics out; the distributed
// figures of its summary (gaps, holds, plant and peer counters); the end-of-run rules (every
// sample, plant FINISHED, drain timeout, stop) with InMemoryPeers; no allocation per sample.
#include "monitor_core.h"
#include "monitor_run.h"
#include "tracking_estop_trigger.h"
#include "process_support/exit_codes.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "allocation_guard.h"
#include "process_support/in_memory_transport.h"

namespace exo {
namespace {

using Clock = MonitorCore::Clock;
using namespace std::chrono_literals;

Scenario short_scenario() {
  Scenario s;  // built-in defaults: 1 kHz
  s.name = "monitor-core-test";
  s.duration_s = 0.2;  // 200 samples
  s.metrics.chattering.start_s = 0.05;
  s.metrics.chattering.end_s = 0.15;
  return s;
}

exo_msgs::SampleLog record(std::uint64_t seq, bool with_command = true, bool on_time = true) {
  exo_msgs::SampleLog r;
  exo_msgs::PlantTruth t;
  t.seq(seq);
  t.t_s(static_cast<double>(seq) * 1e-3);
  t.x({0.01 * static_cast<double>(seq % 7), 0.0, -0.02, 0.0});
  r.truth(t);
  exo_msgs::TorqueCommand c;
  c.torque_Nm({std::sin(1.3 * static_cast<double>(seq)), std::cos(0.7 * static_cast<double>(seq))});
  exo_msgs::StateEstimate e;
  const std::int64_t t0 = 1'000'000 + static_cast<std::int64_t>(seq) * 1'000'000;
  e.observer_receive_ns(t0 + 10'000);
  e.observer_publish_ns(t0 + 30'000);
  c.estimate(e);
  c.controller_receive_ns(t0 + 40'000);
  c.controller_publish_ns(t0 + 50'000);
  r.command(c);
  r.plant_publish_ns(t0);
  r.command_receive_ns(t0 + 60'000);
  r.loop_round_trip_ns(60'000);
  r.deadline_misses(seq / 50);
  r.command_received(with_command);
  r.command_on_time(with_command && on_time);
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

exo_msgs::ProcessStatus status(exo_msgs::ProcessState state, std::uint64_t samples) {
  exo_msgs::ProcessStatus s;
  s.state(state);
  s.samples_processed(samples);
  return s;
}

class MonitorCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              ("exo-monitor-core-test-" + std::to_string(getpid()) + "-" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(folder_);
    settings_.drain = 100ms;
    settings_.live_period = 1s;
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }

  std::size_t csv_rows() const {
    std::ifstream in(folder_ / "series.csv");
    std::size_t lines = 0;
    for (std::string l; std::getline(in, l);) ++lines;
    return lines - 1;
  }

  Scenario scenario_ = short_scenario();
  MonitorSettings settings_;
  std::filesystem::path folder_;
  NodeCounters counters_;
  InMemoryPeers peers_;
  Clock::time_point t0_ = Clock::now();
};

TEST_F(MonitorCoreTest, AFullDiskIsReportedWithTheSystemsReasonAndTheSummaryStillWritten) {
  // series.csv as a link to /dev/full: every write(2) fails with ENOSPC, as on a full disk.
  std::filesystem::create_symlink("/dev/full", folder_ / "series.csv");
  MonitorCore core(scenario_, settings_, folder_, counters_);
  core.start(t0_);
  EXPECT_TRUE(core.write_error().empty());
  MonitorStatus status = MonitorStatus::ok;
  std::uint64_t batches = 0;
  while (status == MonitorStatus::ok && batches < 4) {
    status = core.on_batch(batch(batches, 50 * batches, 50));
    ++batches;
  }
  // The stream buffers rows: the first failure may come at a later batch or only at close.
  const RunResults results = core.finish(peers_, 1, "");
  const std::string expected = (folder_ / "series.csv").string() + ": No space left on device";
  EXPECT_EQ(core.write_error(), expected);
  EXPECT_TRUE(results.summary_written);
  EXPECT_TRUE(results.errors.empty());
  EXPECT_EQ(results.summary["output_error"], expected);
  EXPECT_EQ(results.summary["interrupted"], true);
  std::ifstream in(folder_ / "summary.json");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(nlohmann::json::parse(text.str()), results.summary);
  if (status == MonitorStatus::write_failed) {
    EXPECT_GT(counters_.failed_writes.load(), 0u);
    EXPECT_LT(core.state().rows, 200u) << "logged on after the failure";
  }
}

/// A status from host `boot` (ProcessStatus.boot_id: one byte is enough to tell them apart).
exo_msgs::ProcessStatus on_host(std::uint8_t boot) {
  exo_msgs::ProcessStatus s = status(exo_msgs::PROCESS_RUNNING, 0);
  std::array<std::uint8_t, 16> id{};
  id[0] = boot;
  s.boot_id(id);
  return s;
}

TEST_F(MonitorCoreTest, LogsEveryRecordInSeqOrderAndEndsWithAllSamples) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  for (const char* name : {"plant", "observer", "controller"}) peers_.set(name, on_host(1));  // one host, one clock
  core.update_clocks(peers_);
  core.start(t0_);
  for (std::uint64_t b = 0; b < 4; ++b) {
    EXPECT_EQ(core.on_batch(batch(b, 50 * b, 50)), MonitorStatus::ok);
    EXPECT_EQ(core.end_of_run(t0_, peers_, false), b < 3 ? RunEnd::running : RunEnd::all_samples) << b;
  }
  EXPECT_EQ(core.state().rows, 200u);
  EXPECT_EQ(counters_.samples_processed.load(), 200u);
  EXPECT_EQ(counters_.last_seq.load(), 199u);
  EXPECT_FALSE(core.state().interrupted);
  EXPECT_EQ(core.metrics().samples(), 200u);
  const nlohmann::json j = core.finish(peers_, 7, "monitor settings").summary;
  EXPECT_EQ(csv_rows(), 200u);
  EXPECT_EQ(j["samples"], 200u);
  EXPECT_EQ(j["expected_samples"], 200u);
  EXPECT_EQ(j["monitor"]["lost_samples"], 0u);
  EXPECT_EQ(j["domain_id"], 7);
  EXPECT_EQ(j["latency"]["loop_round_trip"]["samples"], 200u);
  EXPECT_DOUBLE_EQ(j["latency"]["plant_to_observer"]["p50_us"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(j["latency"]["observer_compute"]["max_us"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(j["latency"]["controller_to_plant"]["mean_us"].get<double>(), 10.0);
  EXPECT_EQ(j["realtime_settings"]["monitor"], "monitor settings");
  EXPECT_EQ(j["clocks"]["observer"]["same_clock_as_plant"], true);
  for (const char* f : {"summary.json", "chattering_spectrum.csv", "chattering_hf.csv", "scenario.yaml"})
    EXPECT_TRUE(std::filesystem::exists(folder_ / f)) << f;
}

TEST_F(MonitorCoreTest, HopsAcrossHostsAreCorrectedByEachClocksOffsetAndUnknownWithoutOne) {
  // The observer and the controller on host 2, whose clock runs 5 s ahead of the plant's (host 1):
  // their stamps in the records are 5 s later than record() gives.
  constexpr std::int64_t ahead_ns = 5'000'000'000;
  const auto shifted = [&](std::uint64_t index, std::uint64_t first) {
    exo_msgs::SampleLogBatch b = batch(index, first, 50);
    for (auto& r : b.samples()) {
      auto& e = r.command().estimate();
      e.observer_receive_ns(e.observer_receive_ns() + ahead_ns);
      e.observer_publish_ns(e.observer_publish_ns() + ahead_ns);
      r.command().controller_receive_ns(r.command().controller_receive_ns() + ahead_ns);
      r.command().controller_publish_ns(r.command().controller_publish_ns() + ahead_ns);
    }
    return b;
  };
  MonitorCore core(scenario_, settings_, folder_, counters_);
  peers_.set("plant", on_host(1));
  peers_.set("observer", on_host(2));
  peers_.set("controller", on_host(2));
  core.update_clocks(peers_);  // no exchange yet: unknown
  core.start(t0_);
  ASSERT_EQ(core.on_batch(shifted(0, 0)), MonitorStatus::ok);
  // As the monitor (host 3) estimated them: the plant 1 s behind it, host 2 4 s ahead of it.
  peers_.set_clock_offset("plant", ClockOffset{-1'000'000'000, 20'000, 3, false});
  peers_.set_clock_offset("observer", ClockOffset{4'000'000'000, 30'000, 3, false});
  peers_.set_clock_offset("controller", ClockOffset{4'000'000'000, 30'000, 3, false});
  core.update_clocks(peers_);
  for (std::uint64_t b = 1; b < 4; ++b) ASSERT_EQ(core.on_batch(shifted(b, 50 * b)), MonitorStatus::ok);
  const nlohmann::json j = core.finish(peers_, 7, "").summary;
  // The first batch's cross-host hops are unknown; the other 150 corrected to record()'s.
  EXPECT_EQ(j["latency"]["plant_to_observer"]["samples"], 150u);
  EXPECT_DOUBLE_EQ(j["latency"]["plant_to_observer"]["p50_us"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(j["latency"]["observer_to_controller"]["p50_us"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(j["latency"]["controller_to_plant"]["p50_us"].get<double>(), 10.0);
  EXPECT_EQ(j["latency"]["observer_compute"]["samples"], 200u);  // one clock: always known
  EXPECT_EQ(j["latency"]["loop_round_trip"]["samples"], 200u);
  const auto& clock = j["clocks"]["observer"];
  EXPECT_EQ(clock["same_clock_as_plant"], false);
  EXPECT_EQ(clock["offset_to_plant_ns"], ahead_ns);
  EXPECT_EQ(clock["uncertainty_ns"], 50'000);  // the two estimates' uncertainties added
}

TEST_F(MonitorCoreTest, SummaryCarriesTheSequencersGapsAndHolds) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  exo_msgs::SampleLogBatch b0 = batch(0, 0, 20);
  for (std::uint64_t k = 10; k < 16; ++k) b0.samples()[k].command_on_time(false);  // a 6-sample hold
  b0.samples()[18].command_received(false);                                          // logged without a command
  b0.samples()[18].command_on_time(false);
  ASSERT_EQ(core.on_batch(b0), MonitorStatus::ok);
  ASSERT_EQ(core.on_batch(batch(3, 50, 10)), MonitorStatus::ok);  // batches 1, 2 (seq 20..49) lost
  EXPECT_EQ(counters_.lost_samples.load(), 30u);
  const nlohmann::json j = run_summary_json(core.summary(peers_, 1, ""), scenario_, core.metrics());
  const auto& mon = j["monitor"];
  EXPECT_EQ(mon["lost_samples"], 30u);
  EXPECT_EQ(mon["no_command"], 1u);
  EXPECT_EQ(mon["not_received"], 30u);
  EXPECT_EQ(mon["batches_lost"], 2u);
  ASSERT_EQ(mon["gaps"].size(), 1u);  // the sample without a command is logged: no gap
  EXPECT_EQ(mon["gaps"][0]["reason"], "not_received");
  EXPECT_EQ(mon["gaps"][0]["first_seq"], 20u);
  EXPECT_EQ(mon["gaps"][0]["last_seq"], 49u);
  EXPECT_DOUBLE_EQ(mon["gaps"][0]["duration_s"].get<double>(), 0.03);
  const auto& holds = j["plant"]["holds"];
  ASSERT_EQ(holds.size(), 1u);
  EXPECT_EQ(holds[0]["first_seq"], 10u);
  EXPECT_EQ(holds[0]["last_seq"], 15u);
  EXPECT_DOUBLE_EQ(j["plant"]["longest_hold_s"].get<double>(), 0.006);
  EXPECT_EQ(j["samples"], 30u);  // 20 + 10 received, one of them without a command
  EXPECT_EQ(core.state().rows, 30u);
  EXPECT_EQ(j["samples"].get<std::uint64_t>() + mon["not_received"].get<std::uint64_t>(), 60u);  // seq 0..59
}

TEST_F(MonitorCoreTest, PlantCountersComeFromItsFinalStatusElseFromTheLastRecord) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  ASSERT_EQ(core.on_batch(batch(0, 0, 120)), MonitorStatus::ok);  // last record: deadline_misses 119/50 = 2
  exo_msgs::ProcessStatus running = status(exo_msgs::PROCESS_RUNNING, 120);
  running.deadline_misses(1);
  peers_.set("plant", running);
  nlohmann::json j = run_summary_json(core.summary(peers_, 1, ""), scenario_, core.metrics());
  EXPECT_EQ(j["plant"]["final_status"], false);
  EXPECT_EQ(j["plant"]["deadline_misses"], 2u);

  exo_msgs::ProcessStatus finished = status(exo_msgs::PROCESS_FINISHED, 200);
  finished.deadline_misses(5);
  finished.watchdog_trips(1);
  finished.run_start_ns(1'000'000'000);
  finished.run_end_ns(1'400'000'000);
  std::array<char, 64> raw{};
  std::memcpy(raw.data(), "SCHED_FIFO 80", 13);
  finished.realtime_settings(raw);
  peers_.set("plant", finished);
  exo_msgs::ProcessStatus observer = status(exo_msgs::PROCESS_FINISHED, 198);
  observer.lost_samples(2);
  observer.stale_inputs(3);
  peers_.set("observer", observer);
  j = run_summary_json(core.summary(peers_, 1, "mine"), scenario_, core.metrics());
  EXPECT_EQ(j["plant"]["final_status"], true);
  EXPECT_EQ(j["plant"]["deadline_misses"], 5u);
  EXPECT_EQ(j["plant"]["watchdog_trips"], 1u);
  EXPECT_EQ(j["plant"]["samples"], 200u);
  EXPECT_DOUBLE_EQ(j["plant"]["run_wall_s"].get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(j["plant"]["samples_per_s"].get<double>(), 500.0);
  EXPECT_DOUBLE_EQ(j["plant"]["deadline_miss_percent"].get<double>(), 2.5);
  EXPECT_EQ(j["observer"]["samples"], 198u);
  EXPECT_EQ(j["observer"]["lost_samples"], 2u);
  EXPECT_EQ(j["observer"]["stale_inputs"], 3u);
  EXPECT_FALSE(j.contains("controller"));  // it never reported
  EXPECT_EQ(j["realtime_settings"]["plant"], "SCHED_FIFO 80");
  EXPECT_EQ(j["realtime_settings"]["monitor"], "mine");
  EXPECT_FALSE(j["realtime_settings"].contains("controller"));
}

TEST_F(MonitorCoreTest, PlantFinishedEndsTheRunOnceItsLastSampleIsLogged) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  ASSERT_EQ(core.on_batch(batch(0, 0, 100)), MonitorStatus::ok);
  peers_.set("plant", status(exo_msgs::PROCESS_RUNNING, 100));
  EXPECT_EQ(core.end_of_run(t0_, peers_, false), RunEnd::running);
  // A plant stopped at 150 samples (its SIGINT came first): wait for those, then end, interrupted.
  peers_.set("plant", status(exo_msgs::PROCESS_FINISHED, 150));
  EXPECT_EQ(core.end_of_run(t0_, peers_, false), RunEnd::running);
  ASSERT_EQ(core.on_batch(batch(1, 100, 50)), MonitorStatus::ok);
  EXPECT_EQ(core.end_of_run(t0_ + 10ms, peers_, false), RunEnd::plant_ended);
  EXPECT_TRUE(core.state().interrupted);
  EXPECT_EQ(core.state().sequencer.lost(), 0u);
  // Over is over: later batches or a stop do not change the decision.
  EXPECT_EQ(core.end_of_run(t0_ + 20ms, peers_, true), RunEnd::plant_ended);
}

TEST_F(MonitorCoreTest, PlantFailedEndsTheRunAtWhatItRanInterrupted) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  ASSERT_EQ(core.on_batch(batch(0, 0, 60)), MonitorStatus::ok);
  peers_.set("plant", status(exo_msgs::PROCESS_FAILED, 60));
  EXPECT_EQ(core.end_of_run(t0_, peers_, false), RunEnd::plant_ended);
  EXPECT_TRUE(core.state().interrupted);  // 60 of 200
}

TEST_F(MonitorCoreTest, DrainTimeoutGivesUpTheMissingTailAsAGap) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  ASSERT_EQ(core.on_batch(batch(0, 0, 150)), MonitorStatus::ok);
  peers_.set("plant", status(exo_msgs::PROCESS_FINISHED, 200));
  EXPECT_EQ(core.end_of_run(t0_, peers_, false), RunEnd::running);         // the plant's end is seen here
  EXPECT_EQ(core.end_of_run(t0_ + 100ms, peers_, false), RunEnd::running);  // not past the drain yet
  EXPECT_EQ(core.end_of_run(t0_ + 101ms, peers_, false), RunEnd::drain_timeout);
  EXPECT_FALSE(core.state().interrupted);  // the plant ran every sample; the monitor lost 50
  const auto& gaps = core.state().sequencer.gaps();
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_EQ(gaps[0].first_seq, 150u);
  EXPECT_EQ(gaps[0].last_seq, 199u);
  EXPECT_EQ(counters_.lost_samples.load(), 50u);
  const nlohmann::json j = core.finish(peers_, 1, "").summary;
  EXPECT_EQ(j["monitor"]["lost_samples"], 50u);
  EXPECT_EQ(j["interrupted"], false);
}

TEST_F(MonitorCoreTest, StopSignalEndsTheRunInterrupted) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  ASSERT_EQ(core.on_batch(batch(0, 0, 30)), MonitorStatus::ok);
  EXPECT_EQ(core.end_of_run(t0_, peers_, true), RunEnd::stopped);
  EXPECT_TRUE(core.state().interrupted);
  const nlohmann::json j = core.finish(peers_, 1, "").summary;
  EXPECT_EQ(j["interrupted"], true);
  EXPECT_EQ(j["samples"], 30u);
  EXPECT_EQ(csv_rows(), 30u);
  // The chattering window [50, 150) was never reached: the files hold their header only.
  std::ifstream spectrum(folder_ / "chattering_spectrum.csv");
  std::string header, row;
  std::getline(spectrum, header);
  EXPECT_EQ(header, "frequency_hz,u1_amplitude_Nm,u2_amplitude_Nm");
  EXPECT_FALSE(std::getline(spectrum, row));
}

SampleSource source(std::uint8_t participant, std::uint8_t entity) {
  SampleSource src;
  src.writer_guid.fill(participant);
  src.writer_guid[15] = entity;
  return src;
}

TEST_F(MonitorCoreTest, OnlyThePlantsMatchedLogWriterIsLogged) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  const SampleSource plant = source(1, 3);
  const SampleSource intruder = source(9, 3);
  // Before the plant is pinned, every sourced batch is refused.
  EXPECT_EQ(core.on_batch(batch(0, 0, 50), plant), MonitorStatus::foreign);
  core.accept_from(plant);
  EXPECT_EQ(core.on_batch(batch(0, 0, 50), plant), MonitorStatus::ok);
  EXPECT_EQ(core.on_batch(batch(1, 50, 50), intruder), MonitorStatus::foreign);
  EXPECT_EQ(core.on_batch(batch(1, 1'000'000, 50), source(1, 4)), MonitorStatus::foreign);  // its other writer
  EXPECT_EQ(core.state().rows, 50u);  // the refused ones left no row and no gap
  EXPECT_EQ(core.state().sequencer.next_seq(), 50u);
  EXPECT_EQ(core.state().sequencer.lost(), 0u);
  EXPECT_EQ(counters_.foreign_inputs.load(), 3u);
  ASSERT_NE(core.first_foreign(), nullptr);
  EXPECT_EQ(*core.first_foreign(), intruder);
  EXPECT_EQ(core.on_batch(batch(1, 50, 150), plant), MonitorStatus::ok);
  EXPECT_EQ(core.end_of_run(t0_, peers_, false), RunEnd::all_samples);
  const nlohmann::json j = core.finish(peers_, 1, "").summary;
  EXPECT_EQ(j["monitor"]["foreign_batches"], 3u);
  EXPECT_EQ(j["monitor"]["run_end"], "all_samples");
  EXPECT_EQ(j["samples"], 200u);
  EXPECT_EQ(csv_rows(), 200u);
}

TEST_F(MonitorCoreTest, AStatusClaimingToBeThePlantFromElsewhereDoesNotEndTheRun) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  core.start(t0_);
  const SampleSource plant = source(1, 3);
  peers_.statuses().trust("plant", plant);
  ASSERT_EQ(core.on_batch(batch(0, 0, 100)), MonitorStatus::ok);
  peers_.set("plant", status(exo_msgs::PROCESS_RUNNING, 100), source(1, 7));  // its status writer
  peers_.set("plant", status(exo_msgs::PROCESS_FINISHED, 100), source(9, 7));
  peers_.set("plant", status(exo_msgs::PROCESS_FAILED, 100), source(9, 7));
  EXPECT_EQ(core.end_of_run(t0_ + 10ms, peers_, false), RunEnd::running);
  EXPECT_EQ(peers_.spoofed_statuses(), 2u);
  peers_.set("plant", status(exo_msgs::PROCESS_FINISHED, 100), source(1, 7));
  EXPECT_EQ(core.end_of_run(t0_ + 20ms, peers_, false), RunEnd::plant_ended);
  const nlohmann::json j = run_summary_json(core.summary(peers_, 1, ""), scenario_, core.metrics());
  EXPECT_EQ(j["monitor"]["spoofed_statuses"], 2u);
  EXPECT_EQ(j["monitor"]["run_end"], "plant_ended");
}

/// The monitor's loop polling end_of_run() every 10 ms of (fake) time from `from` up to `to`.
RunEnd poll_until(MonitorCore& core, const PeerDirectory& peers, Clock::time_point from, Clock::time_point to) {
  RunEnd end = RunEnd::running;
  for (Clock::time_point t = from; t < to && end == RunEnd::running; t += 10ms) end = core.end_of_run(t, peers, false);
  return end == RunEnd::running ? core.end_of_run(to, peers, false) : end;
}

TEST_F(MonitorCoreTest, APlantThatNeverReportsIsLostAfterTheSilenceLimitFromStart) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  core.start(t0_);
  ASSERT_EQ(core.on_batch(batch(0, 0, 40)), MonitorStatus::ok);
  EXPECT_EQ(poll_until(core, peers_, t0_, t0_ + plant_status_silence_limit), RunEnd::running);  // not beyond it
  EXPECT_EQ(core.end_of_run(t0_ + plant_status_silence_limit + 1ns, peers_, false), RunEnd::plant_lost);
  EXPECT_EQ(core.state().plant_silence_ns, std::chrono::nanoseconds(plant_status_silence_limit).count() + 1);
  EXPECT_TRUE(core.state().interrupted);
}

TEST_F(MonitorCoreTest, APlantWhoseStatusesStopIsLostAndTheSummaryKeepsWhatCame) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  const Clock::time_point started = t0_ - 2s;  // the monitor began to wait 2 s before the status came
  core.start(started);
  ASSERT_EQ(core.on_batch(batch(0, 0, 60)), MonitorStatus::ok);
  exo_msgs::ProcessStatus running = status(exo_msgs::PROCESS_RUNNING, 60);
  running.watchdog_trips(4);
  running.safe_state_episodes(1);
  running.time_to_safe_state_first_ns(20'000'000);
  running.time_to_safe_state_max_ns(20'000'000);
  running.safe_stage(2);
  peers_.set("plant", running);
  const Clock::time_point heard = Clock::now();  // no earlier than the status's arrival
  // Counted from its newest status, not from the start: still there beyond the limit after the start.
  EXPECT_EQ(poll_until(core, peers_, started, started + plant_status_silence_limit + 1ms), RunEnd::running);
  EXPECT_EQ(poll_until(core, peers_, started + plant_status_silence_limit + 1ms, heard + plant_status_silence_limit + 1ms),
            RunEnd::plant_lost);
  EXPECT_GT(core.state().plant_silence_ns, std::chrono::nanoseconds(plant_status_silence_limit).count());
  // Over is over.
  EXPECT_EQ(core.end_of_run(heard + 10s, peers_, false), RunEnd::plant_lost);
  // Every sample is accounted for: 60 logged, the rest of the scenario lost (never received).
  EXPECT_EQ(counters_.lost_samples.load(), 140u);
  const nlohmann::json j = core.finish(peers_, 1, "").summary;
  EXPECT_EQ(j["samples"], 60u);
  EXPECT_EQ(j["expected_samples"], 200u);
  EXPECT_EQ(j["monitor"]["lost_samples"], 140u);
  EXPECT_EQ(j["monitor"]["not_received"], 140u);
  EXPECT_EQ(j["monitor"]["run_end"], "plant_lost");
  EXPECT_EQ(j["interrupted"], true);
  EXPECT_EQ(j["plant"]["final_status"], false);
  EXPECT_EQ(j["plant"]["safety"]["safe_state_episodes"], 1u);  // the newest status's, said not final
  EXPECT_EQ(j["plant"]["safety"]["safe_stage"], 2u);
  EXPECT_EQ(csv_rows(), 60u);
  EXPECT_TRUE(std::filesystem::exists(folder_ / "summary.json"));
}

TEST_F(MonitorCoreTest, TheMonitorsOwnStallRestartsThePlantsSilenceCount) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  core.start(t0_);
  EXPECT_EQ(poll_until(core, peers_, t0_, t0_ + 1s), RunEnd::running);
  // Stopped 2.5 s (SIGSTOP): the plant's statuses of that time are still queued when it resumes.
  const Clock::time_point resumed = t0_ + 3500ms;
  EXPECT_EQ(core.end_of_run(resumed, peers_, false), RunEnd::running);
  EXPECT_EQ(poll_until(core, peers_, resumed, resumed + plant_status_silence_limit), RunEnd::running);
  EXPECT_EQ(core.end_of_run(resumed + plant_status_silence_limit + 10ms, peers_, false), RunEnd::plant_lost);
}

TEST_F(MonitorCoreTest, SummaryCarriesThePlantsSafetyCountersFromItsFinalStatus) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  ASSERT_EQ(core.on_batch(batch(0, 0, 200)), MonitorStatus::ok);
  exo_msgs::ProcessStatus s = status(exo_msgs::PROCESS_FINISHED, 200);
  s.non_finite_inputs(1);
  s.stale_inputs(2);
  s.future_inputs(3);
  s.ancient_inputs(4);
  s.foreign_inputs(5);
  s.guard_command_not_finite_ticks({6, 7});
  s.guard_state_not_finite_ticks({8, 9});
  s.guard_torque_clamped_ticks({10, 11});
  s.guard_rate_limited_ticks({12, 13});
  s.guard_range_protection_ticks({14, 15});
  s.guard_velocity_protection_ticks({16, 17});
  s.safe_state_episodes(2);
  s.time_to_safe_state_first_ns(20'000'000);
  s.time_to_safe_state_max_ns(21'000'000);
  s.safe_stage(3);
  s.estop_engagements(3);
  s.estop_engaged(true);
  s.estop_latency_max_ns(900'000);
  peers_.set("plant", s);
  const nlohmann::json j = run_summary_json(core.summary(peers_, 1, ""), scenario_, core.metrics());
  EXPECT_EQ(j["plant"]["final_status"], true);
  const auto& f = j["plant"]["safety"];
  EXPECT_EQ(f["non_finite_commands"], 1u);
  EXPECT_EQ(f["stale_commands"], 2u);
  EXPECT_EQ(f["future_commands"], 3u);
  EXPECT_EQ(f["ancient_commands"], 4u);
  EXPECT_EQ(f["foreign_commands"], 5u);
  EXPECT_EQ(f["guard_command_not_finite_ticks"], nlohmann::json::array({6, 7}));
  EXPECT_EQ(f["guard_state_not_finite_ticks"], nlohmann::json::array({8, 9}));
  EXPECT_EQ(f["guard_torque_clamped_ticks"], nlohmann::json::array({10, 11}));
  EXPECT_EQ(f["guard_rate_limited_ticks"], nlohmann::json::array({12, 13}));
  EXPECT_EQ(f["guard_range_protection_ticks"], nlohmann::json::array({14, 15}));
  EXPECT_EQ(f["guard_velocity_protection_ticks"], nlohmann::json::array({16, 17}));
  EXPECT_EQ(f["safe_state_episodes"], 2u);
  EXPECT_EQ(f["time_to_safe_state_first_ns"], 20'000'000);
  EXPECT_EQ(f["time_to_safe_state_longest_ns"], 21'000'000);
  EXPECT_EQ(f["safe_stage"], 3u);
  EXPECT_EQ(f["estop_engagements"], 3u);
  EXPECT_EQ(f["estop_resets"], 2u);  // three engagements, the last still latched
  EXPECT_EQ(f["estop_engaged"], true);
  EXPECT_EQ(f["estop_latency_max_ns"], 900'000);
  std::ostringstream out;
  MonitorCore::print_report(run_summary_json(core.summary(peers_, 1, ""), scenario_, core.metrics()), out);
  EXPECT_NE(out.str().find("plant (final status): safe state 2 episode(s), time to safe state first 20.0 ms, "
                           "longest 21.0 ms, stage 3; e-stop 3 engagement(s), 2 reset(s); commands refused: "
                           "non-finite 1, stale 2, future 3, ancient 4, foreign 5"),
            std::string::npos)
      << out.str();
}

TEST(SafeStateLog, EachEpisodeHasItsStagesFirstSamplesAndLargestTorque) {
  SafeStateLog log;
  const auto add = [&](std::uint64_t seq, std::uint8_t stage, double u1, double u2, std::uint8_t guard = 0) {
    exo_msgs::SampleLog r = record(seq, false);  // without a command: counted all the same
    r.safe_stage(stage);
    r.applied_torque_Nm({u1, u2});
    r.guard_flags({guard, 0});
    log.add(r);
  };
  add(0, 0, 5.0, 5.0);
  add(1, 1, 3.0, -4.0);
  add(2, 1, -3.5, 1.0);
  add(2, 3, 99.0, 99.0);  // a duplicate: ignored
  add(4, 2, 0.5, -2.0, 16);  // seq 3 never came
  add(5, 3, 0.0, 0.0);
  add(6, 0, 1.0, 1.0);
  add(7, 2, 7.0, 7.0);  // a second episode, straight to damping (an e-stop), not over at the end
  ASSERT_EQ(log.episodes().size(), 2u);
  const SafeStateEpisode& e = log.episodes()[0];
  EXPECT_EQ(e.first_seq, 1u);
  EXPECT_EQ(e.stage_first_seq, (std::array<std::int64_t, 3>{1, 4, 5}));
  EXPECT_EQ(e.normal_again_seq, 6);
  EXPECT_EQ(e.max_abs_torque_Nm[0], (std::array<double, 2>{3.5, 4.0}));
  EXPECT_EQ(e.max_abs_torque_Nm[1], (std::array<double, 2>{0.5, 2.0}));
  EXPECT_EQ(e.max_abs_torque_Nm[2], (std::array<double, 2>{0.0, 0.0}));
  EXPECT_EQ(e.guarded_samples, (std::array<std::uint64_t, 3>{0, 1, 0}));
  EXPECT_EQ(e.samples, 4u);
  const SafeStateEpisode& f = log.episodes()[1];
  EXPECT_EQ(f.stage_first_seq, (std::array<std::int64_t, 3>{-1, 7, -1}));
  EXPECT_EQ(f.normal_again_seq, -1);
}

TEST_F(MonitorCoreTest, SummaryListsTheSafeStateEpisodesOfEveryReceivedRecord) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  exo_msgs::SampleLogBatch b = batch(0, 0, 50);
  for (std::uint64_t k = 20; k < 30; ++k) {
    b.samples()[k].command_received(false);  // the controller went silent: rows without a command
    b.samples()[k].safe_stage(k < 25 ? 1 : 2);
    b.samples()[k].applied_torque_Nm({k < 25 ? 2.0 : -1.0, 0.5});
  }
  ASSERT_EQ(core.on_batch(b), MonitorStatus::ok);
  const nlohmann::json j = run_summary_json(core.summary(peers_, 1, ""), scenario_, core.metrics());
  const auto& log = j["plant"]["safe_state_log"];
  ASSERT_EQ(log.size(), 1u);
  EXPECT_EQ(log[0]["first_seq"], 20u);
  EXPECT_EQ(log[0]["normal_again_seq"], 30);
  EXPECT_EQ(log[0]["stages"]["hold"]["first_seq"], 20);
  EXPECT_EQ(log[0]["stages"]["hold"]["max_abs_torque_Nm"], nlohmann::json::array({2.0, 0.5}));
  EXPECT_EQ(log[0]["stages"]["damping"]["first_seq"], 25);
  EXPECT_DOUBLE_EQ(log[0]["stages"]["damping"]["start_s"].get<double>(), 0.025);
  EXPECT_FALSE(log[0]["stages"].contains("off"));
  EXPECT_EQ(log[0]["samples_received"], 10u);
  EXPECT_EQ(j["monitor"]["no_command"], 10u);
}

TEST_F(MonitorCoreTest, ASampleWithoutItsCommandIsARowOfWhatThePlantApplied) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  exo_msgs::SampleLogBatch b = batch(0, 0, 50);
  for (std::uint64_t k = 0; k < 50; ++k) b.samples()[k].applied_command_seq(k);
  for (std::uint64_t k = 20; k < 30; ++k) {
    exo_msgs::SampleLog& r = b.samples()[k];
    r.command_received(false);  // the controller went silent
    r.command_on_time(false);
    r.safe_stage(k < 25 ? 1 : 2);
    r.applied_command_seq(k < 25 ? 19 : ~std::uint64_t{0});  // held, then the safe state's own torque
    r.applied_torque_Nm({k < 25 ? 2.0 : -1.0, 0.5});
    r.guard_flags({k == 27 ? std::uint8_t{1} : std::uint8_t{0}, 0});
  }
  ASSERT_EQ(core.on_batch(b), MonitorStatus::ok);
  const RunResults results = core.finish(peers_, 1, "");
  const nlohmann::json& j = results.summary;
  EXPECT_EQ(j["samples"], 50u);
  EXPECT_EQ(j["monitor"]["no_command"], 10u);
  EXPECT_EQ(j["monitor"]["lost_samples"], 0u);
  EXPECT_EQ(j["latency"]["loop_round_trip"]["samples"], 40u);  // the stamps travel with the command

  std::ifstream in(folder_ / "series.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) names.push_back(c);
  }
  const auto col = [&names](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    EXPECT_NE(it, names.end()) << name;
    return static_cast<std::size_t>(it - names.begin());
  };
  const ReferenceTrajectory reference(scenario_.reference);
  std::uint64_t k = 0;
  for (; std::getline(in, line); ++k) {
    std::vector<std::string> row;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) row.push_back(c);
    ASSERT_EQ(row.size(), names.size()) << k;
    EXPECT_EQ(row[col("k")], std::to_string(k));
    const bool commanded = k < 20 || k >= 30;
    EXPECT_EQ(row[col("u1_Nm")] == "nan", !commanded) << k;
    EXPECT_EQ(row[col("cascade_d1_Nm")] == "nan", !commanded) << k;
    EXPECT_EQ(row[col("torque_saturated")] == "nan", !commanded) << k;
    if (commanded) {
      EXPECT_EQ(row[col("applied_command_seq")], std::to_string(k));
      continue;
    }
    EXPECT_EQ(row[col("applied_command_seq")], k < 25 ? "19" : "-1") << k;
    EXPECT_EQ(row[col("safe_stage")], k < 25 ? "1" : "2") << k;
    EXPECT_EQ(std::stod(row[col("applied_u1_Nm")]), k < 25 ? 2.0 : -1.0) << k;
    EXPECT_EQ(std::stod(row[col("applied_u2_Nm")]), 0.5) << k;
    EXPECT_EQ(row[col("guard_flags_hip")], k == 27 ? "1" : "0") << k;
    // The reference is the controller's trajectory at t_k, bit for bit.
    const Reference ref = reference.at(static_cast<double>(k) * 1e-3);
    EXPECT_EQ(std::stod(row[col("x1_ref_rad")]), ref.position_rad(0)) << k;
    EXPECT_EQ(std::stod(row[col("x3_ref_rad")]), ref.position_rad(1)) << k;
    EXPECT_EQ(std::stod(row[col("x1_rad")]), 0.01 * static_cast<double>(k % 7)) << k;
  }
  EXPECT_EQ(k, 50u);

  // Tracking counts every row, the estimate's and u's channels only the rows with a command.
  int windows_checked = 0;
  for (const auto& [name, window] : j["metrics"]["windows"].items()) {
    if (window["start_s"].get<double>() > 0.02 || window["end_s"].get<double>() < 0.03) continue;
    ++windows_checked;
    const auto& ch = window["channels"];
    const std::uint64_t tracked = ch["tracking_x1_rad"]["samples"];
    EXPECT_EQ(ch["cascade_d1_Nm"]["samples"].get<std::uint64_t>() + 10u, tracked) << name;
    EXPECT_EQ(ch["torque_u1_Nm"]["samples"].get<std::uint64_t>() + 10u, tracked) << name;
    EXPECT_EQ(ch["cascade_d1_Nm"]["non_finite"], 0u) << name;
  }
  EXPECT_GT(windows_checked, 0);
  EXPECT_EQ(j["metrics"]["non_finite_samples"], 0u);
}

TEST(LoggedRecord, ASampleWithoutItsCommandTracksAgainstTheScenariosReference) {
  // The plant on the reference while the controller is silent: no tracking error, so the
  // automatic e-stop, which judges the same records, does not fire on the missing command.
  const Scenario scenario = short_scenario();
  const ReferenceTrajectory reference(scenario.reference);
  TrackingEStopTrigger trigger(0.01);
  int fired = 0;
  for (std::uint64_t k = 0; k < 20; ++k) {
    exo_msgs::SampleLog log = record(k, k < 5);
    const Reference ref = reference.at(log.truth().t_s());
    exo_msgs::PlantTruth t = log.truth();
    t.x({ref.position_rad(0), 0.0, ref.position_rad(1), 0.0});
    log.truth(t);
    exo_msgs::TorqueCommand c = log.command();
    c.reference_position_rad({ref.position_rad(0), ref.position_rad(1)});  // the controller's, while it ran
    log.command(c);
    const SampleRecord r = logged_record(log, reference);
    EXPECT_EQ(r.command_received, k < 5) << k;
    if (!r.command_received) {
      EXPECT_EQ(r.control.reference.position_rad, ref.position_rad) << k;
      EXPECT_TRUE(std::isnan(r.control.torque_Nm(0)) && std::isnan(r.observer.cascade.d_hat(1))) << k;
    }
    fired += trigger.step(r) ? 1 : 0;  // armed by the first samples, within the threshold
  }
  EXPECT_EQ(fired, 0);
}

TEST_F(MonitorCoreTest, PeersFinalNeedsAllThreeEnded) {
  peers_.set("plant", status(exo_msgs::PROCESS_FINISHED, 200));
  peers_.set("observer", status(exo_msgs::PROCESS_FINISHED, 200));
  EXPECT_FALSE(MonitorCore::peers_final(peers_));
  peers_.set("controller", status(exo_msgs::PROCESS_RUNNING, 200));
  EXPECT_FALSE(MonitorCore::peers_final(peers_));
  peers_.set_state("controller", exo_msgs::PROCESS_FAILED);
  EXPECT_TRUE(MonitorCore::peers_final(peers_));
}

TEST_F(MonitorCoreTest, LiveLineComesOncePerPeriodWithTheFiguresSinceTheLastOne) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  core.start(t0_);
  ASSERT_EQ(core.on_batch(batch(0, 0, 100)), MonitorStatus::ok);
  std::ostringstream out;
  EXPECT_FALSE(core.live_line(t0_ + 999ms, out));
  EXPECT_TRUE(out.str().empty());
  EXPECT_TRUE(core.live_line(t0_ + 1s, out));
  EXPECT_NE(out.str().find("exo-monitor: t   0.10 s |"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("loop p50 60 p99 60 max 60 µs | misses 1 | lost 0"), std::string::npos) << out.str();
  EXPECT_EQ(core.state().live_count, 0u);
  EXPECT_FALSE(core.live_line(t0_ + 1500ms, out));
  // A late step (the loop stalled for 3 periods) gives one line, then the next a period later.
  out.str("");
  EXPECT_TRUE(core.live_line(t0_ + 5s, out));
  EXPECT_NE(out.str().find("loop p50 0 p99 0 max 0"), std::string::npos) << out.str();  // nothing since
  EXPECT_FALSE(core.live_line(t0_ + 5s + 999ms, out));
  EXPECT_TRUE(core.live_line(t0_ + 6s, out));
}

TEST_F(MonitorCoreTest, LoggingARecordAllocatesNothingAfterTheFirstBatch) {
  Scenario s = scenario_;
  s.duration_s = 2.0;  // 2000 samples
  MonitorCore core(s, settings_, folder_, counters_);
  core.start(t0_);
  std::vector<exo_msgs::SampleLogBatch> batches;
  for (std::uint64_t b = 0; b < 30; ++b) {
    batches.push_back(batch(b, 64 * b, 64));
    // Rows without their own command take the same path (NaN estimate, the scenario's reference).
    for (std::size_t i = 0; i < 64; i += 5) batches.back().samples()[i].command_received(false);
  }
  ASSERT_EQ(core.on_batch(batches[0]), MonitorStatus::ok);  // the CSV stream's buffer and first rows
  std::size_t allocations = 0;
  {
    testing::AllocationGuard guard;
    for (std::size_t b = 1; b < batches.size(); ++b) (void)core.on_batch(batches[b]);
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(core.state().rows, 30u * 64u);
}

}  // namespace
}  // namespace exo

namespace exo {
namespace {

// run_monitor: the loop exo-monitor runs once RUNNING, with the in-memory peers and a queue the
// test fills as the DDS listener would.
class MonitorRunTest : public MonitorCoreTest {
 protected:
  int run(MonitorCore& core, std::ostringstream& out, std::ostringstream& err) {
    return run_monitor({core, peers_, box_, stopped_, nullptr, plant_, folder_, 1, ""}, out, err);
  }
  SampleSource plant_ = source(1, 7);
  Mailbox<SourcedBatch> box_;
  std::atomic<bool> stopped_{false};
};

TEST_F(MonitorRunTest, AWholeRunEndsOnThePlantsEndWithTheFolderWrittenAndExitZero) {
  MonitorCore core(scenario_, settings_, folder_, counters_);
  core.accept_from(plant_);
  box_.push({batch(0, 0, 120), plant_, {}, 0});
  box_.push({batch(1, 120, 80), plant_, {}, 0});
  box_.push({batch(2, 0, 5), source(9, 7), {}, 0});  // another writer's: refused, warned once
  box_.push({batch(3, 0, 5), source(9, 7), {}, 0});
  peers_.set("plant", status(exo_msgs::PROCESS_FINISHED, 200), plant_);
  std::ostringstream out, err;
  EXPECT_EQ(run(core, out, err), exit_codes::finished);
  EXPECT_EQ(csv_rows(), 200u);
  EXPECT_TRUE(std::filesystem::exists(folder_ / "summary.json"));
  EXPECT_NE(out.str().find("wrote " + (folder_ / "summary.json").string()), std::string::npos);
  std::size_t warnings = 0;
  for (auto at = err.str().find("refused as foreign"); at != std::string::npos;
       at = err.str().find("refused as foreign", at + 1)) {
    ++warnings;
  }
  EXPECT_EQ(warnings, 1u) << err.str();
  ASSERT_FALSE(peers_.reported.empty());
  EXPECT_EQ(peers_.reported.back(), exo_msgs::PROCESS_FINISHED);
}

TEST_F(MonitorRunTest, AFullDiskStopsLoggingReportsTheReasonAndExitsSeven) {
  std::filesystem::create_symlink("/dev/full", folder_ / "series.csv");
  MonitorCore core(scenario_, settings_, folder_, counters_);
  core.accept_from(plant_);
  // More rows than the writer buffers, so a write fails during the run.
  for (std::uint64_t i = 0; i < 4; ++i) box_.push({batch(i, 50 * i, 50), plant_, {}, 0});
  peers_.set("plant", status(exo_msgs::PROCESS_FINISHED, 200), plant_);
  std::ostringstream out, err;
  EXPECT_EQ(run(core, out, err), exit_codes::io_error);
  EXPECT_NE(err.str().find("No space left on device"), std::string::npos) << err.str();
  EXPECT_TRUE(std::filesystem::exists(folder_ / "summary.json"));
  ASSERT_FALSE(peers_.reported.empty());
  EXPECT_EQ(peers_.reported.back(), exo_msgs::PROCESS_FAILED);
}


/// A participant's GUID as Fast DDS 2.9 makes it: host id in bytes 2-3, the pid's low 16 bits in 4-5.
SampleSource participant_guid(std::uint16_t host_id, std::int64_t pid) {
  SampleSource g;
  g.writer_guid = {0x01, 0x0f, static_cast<std::uint8_t>(host_id >> 8), static_cast<std::uint8_t>(host_id & 0xff),
                   static_cast<std::uint8_t>(pid & 0xff), static_cast<std::uint8_t>((pid >> 8) & 0xff), 0, 0,
                   1, 0, 0, 0, 0, 0, 1, 3};
  return g;
}
bool no_process(std::int64_t) noexcept { return false; }

TEST_F(MonitorCoreTest, APlantOfAnotherHostIsWaitedForAndTheRunGoesOnOnceItIsBack) {
  settings_.reconnect_timeout = 60s;
  settings_.pid_exists = no_process;  // a pid of this host's numbering would say nothing of another host
  MonitorCore core(scenario_, settings_, folder_, counters_);
  const SampleSource plant = participant_guid(0x0a02, 4242);
  core.accept_from(plant);
  core.set_own_participant(participant_guid(0x0a01, 77));
  const Clock::time_point started = t0_ - 20s;  // no status heard since the start, 20 s ago
  core.start(started);
  ASSERT_EQ(core.on_batch(batch(0, 0, 40), plant), MonitorStatus::ok);
  EXPECT_EQ(poll_until(core, peers_, started, started + plant_status_silence_limit + 10ms), RunEnd::running);
  EXPECT_EQ(core.state().plant_event, ReconnectEvent::lost);
  EXPECT_TRUE(core.state().plant_reconnect.waiting());
  EXPECT_EQ(poll_until(core, peers_, started + plant_status_silence_limit + 20ms, t0_ - 10ms), RunEnd::running);
  // Its statuses resume (heard now, t0_ at the earliest): back, and the run goes on.
  exo_msgs::ProcessStatus running = status(exo_msgs::PROCESS_RUNNING, 60);
  running.pid(4242);
  peers_.set("plant", running, plant);
  EXPECT_EQ(core.end_of_run(t0_ + 500ms, peers_, false), RunEnd::running);
  EXPECT_EQ(core.state().plant_event, ReconnectEvent::back);
  EXPECT_GE(core.state().plant_reconnect.outage_ns(), std::chrono::nanoseconds(20s).count());
  ASSERT_EQ(core.on_batch(batch(1, 40, 160), plant), MonitorStatus::ok);
  EXPECT_EQ(core.end_of_run(t0_ + 510ms, peers_, false), RunEnd::all_samples);
  EXPECT_EQ(core.state().sequencer.lost(), 0u);
}

TEST_F(MonitorCoreTest, APlantThatDoesNotComeBackWithinTheReconnectTimeoutIsLost) {
  settings_.reconnect_timeout = 5s;
  MonitorCore core(scenario_, settings_, folder_, counters_);
  const SampleSource plant = participant_guid(0x0a02, 4242);
  core.accept_from(plant);
  core.set_own_participant(participant_guid(0x0a01, 77));
  const Clock::time_point started = t0_ - 30s;
  core.start(started);
  ASSERT_EQ(core.on_batch(batch(0, 0, 40), plant), MonitorStatus::ok);
  const Clock::time_point lost_at = started + plant_status_silence_limit + 10ms;
  EXPECT_EQ(poll_until(core, peers_, started, lost_at), RunEnd::running);
  EXPECT_EQ(poll_until(core, peers_, lost_at, lost_at + 5s - 20ms), RunEnd::running);
  EXPECT_EQ(poll_until(core, peers_, lost_at + 5s - 10ms, lost_at + 5s + 20ms), RunEnd::plant_lost);
  EXPECT_EQ(core.state().plant_event, ReconnectEvent::timed_out);
  EXPECT_GE(core.state().plant_reconnect.waited_ns(0), std::chrono::nanoseconds(5s).count());
  EXPECT_EQ(counters_.lost_samples.load(), 160u);  // the rest of the scenario, not received
}

TEST_F(MonitorCoreTest, ADeadPlantOfThisHostIsLostAtTheSilenceLimitWithoutWaiting) {
  settings_.reconnect_timeout = 60s;
  settings_.pid_exists = no_process;
  MonitorCore core(scenario_, settings_, folder_, counters_);
  const SampleSource plant = participant_guid(0x0a01, 4242);
  core.accept_from(plant);
  core.set_own_participant(participant_guid(0x0a01, 77));
  core.start(t0_);
  exo_msgs::ProcessStatus running = status(exo_msgs::PROCESS_RUNNING, 60);
  running.pid(4242);
  peers_.set("plant", running, plant);
  const Clock::time_point heard = Clock::now();
  EXPECT_EQ(poll_until(core, peers_, heard + plant_status_silence_limit - 20ms, heard + plant_status_silence_limit + 20ms),
            RunEnd::plant_lost);
  EXPECT_EQ(core.state().plant_event, ReconnectEvent::dead);
}


TEST_F(MonitorCoreTest, TheMonitorsOwnStallWhileWaitingIsNotThePlantComingBack) {
  settings_.reconnect_timeout = 60s;
  MonitorCore core(scenario_, settings_, folder_, counters_);
  const SampleSource plant = participant_guid(0x0a02, 4242);
  core.accept_from(plant);
  core.set_own_participant(participant_guid(0x0a01, 77));
  const Clock::time_point started = t0_ - 20s;
  core.start(started);
  ASSERT_EQ(core.on_batch(batch(0, 0, 40), plant), MonitorStatus::ok);
  const Clock::time_point lost_at = started + plant_status_silence_limit + 10ms;
  EXPECT_EQ(poll_until(core, peers_, started, lost_at), RunEnd::running);
  ASSERT_TRUE(core.state().plant_reconnect.waiting());
  // The monitor itself held up 500 ms: the silence count restarts, but no status came.
  EXPECT_EQ(core.end_of_run(lost_at + 500ms, peers_, false), RunEnd::running);
  EXPECT_EQ(core.state().plant_event, ReconnectEvent::none);
  EXPECT_TRUE(core.state().plant_reconnect.waiting());
  EXPECT_EQ(core.state().plant_reconnect.reconnections(), 0u);
}

}  // namespace
}  // namespace exo
