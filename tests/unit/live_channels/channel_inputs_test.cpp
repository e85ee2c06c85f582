// What each channel's message holds: the per-sample ones against the series.csv row of the same
// record (RunCsvWriter, what a run folder keeps), with and without its command; the histogram
// against LatencyHistogram's own figures; the status and monitor counts field by field.
#include "live_channels/channel_inputs.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>
#include <unistd.h>

#include "closed_loop/closed_loop.h"
#include "run_output/run_output.h"
#include "scenario/scenario_loader.h"

namespace exo::live {
namespace {

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
// NaN of any payload equals NaN: series.csv writes "nan" and reads back the default NaN.
bool same_value(double a, double b) { return (std::isnan(a) && std::isnan(b)) || same_bits(a, b); }

/// series.csv's rows for `records`, by column name.
std::vector<std::map<std::string, double>> csv_rows(const Scenario& scenario, const std::vector<SampleRecord>& records) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("live-channels-series-" + std::to_string(getpid()) + ".csv");
  {
    RunCsvWriter csv(path, scenario);
    for (const SampleRecord& r : records) EXPECT_TRUE(csv.write(r));
    EXPECT_TRUE(csv.close());
  }
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  std::vector<std::map<std::string, double>> rows;
  while (std::getline(in, line)) {
    std::map<std::string, double> row;
    std::stringstream cells(line);
    std::size_t i = 0;
    for (std::string cell; std::getline(cells, cell, ','); ++i) row[names.at(i)] = std::strtod(cell.c_str(), nullptr);
    rows.push_back(row);
  }
  std::filesystem::remove(path);
  return rows;
}

std::vector<SampleRecord> run_records(const Scenario& scenario, std::size_t count) {
  ClosedLoop loop(scenario);
  std::vector<SampleRecord> records;
  for (std::size_t i = 0; i < count; ++i) records.push_back(loop.step());
  return records;
}

exo_msgs::SampleLog log_of(std::int64_t round_trip_ns, bool received, bool on_time, std::uint64_t misses,
                           std::uint64_t trips) {
  exo_msgs::SampleLog log;
  log.loop_round_trip_ns(round_trip_ns);
  log.command_received(received);
  log.command_on_time(on_time);
  log.deadline_misses(misses);
  log.watchdog_trips(trips);
  return log;
}

/// The per-sample messages against the series.csv row; `prefix` names the feedback observer's columns.
void expect_messages_match_row(const SampleMessages& m, const std::map<std::string, double>& row,
                               const std::string& prefix) {
  const auto col = [&row](const std::string& name) { return row.at(name); };
  EXPECT_EQ(m.tracking.k, static_cast<std::uint64_t>(col("k")));
  EXPECT_TRUE(same_bits(m.tracking.t_s, col("t_s")));
  EXPECT_TRUE(same_bits(m.tracking.x1_ref_rad, col("x1_ref_rad")));
  EXPECT_TRUE(same_bits(m.tracking.x1_rad, col("x1_rad")));
  EXPECT_TRUE(same_bits(m.tracking.x3_ref_rad, col("x3_ref_rad")));
  EXPECT_TRUE(same_bits(m.tracking.x3_rad, col("x3_rad")));
  EXPECT_TRUE(same_bits(m.tracking.e1_rad, col("x1_rad") - col("x1_ref_rad")));
  EXPECT_TRUE(same_bits(m.tracking.e3_rad, col("x3_rad") - col("x3_ref_rad")));
  for (const char* x : {"x1_rad", "x2_rad_s", "x3_rad", "x4_rad_s"}) {
    const double truth = std::string(x) == "x1_rad"     ? m.estimates.x1_rad
                         : std::string(x) == "x2_rad_s" ? m.estimates.x2_rad_s
                         : std::string(x) == "x3_rad"   ? m.estimates.x3_rad
                                                        : m.estimates.x4_rad_s;
    EXPECT_TRUE(same_bits(truth, col(x))) << x;
  }
  EXPECT_TRUE(same_value(m.estimates.x1_hat_rad, col(prefix + "x1_rad")));
  EXPECT_TRUE(same_value(m.estimates.x2_hat_rad_s, col(prefix + "x2_rad_s")));
  EXPECT_TRUE(same_value(m.estimates.x3_hat_rad, col(prefix + "x3_rad")));
  EXPECT_TRUE(same_value(m.estimates.x4_hat_rad_s, col(prefix + "x4_rad_s")));
  EXPECT_TRUE(same_bits(m.disturbances.d1_Nm, col("d1_Nm")));
  EXPECT_TRUE(same_bits(m.disturbances.d2_Nm, col("d2_Nm")));
  EXPECT_TRUE(same_value(m.disturbances.d1_hat_Nm, col(prefix + "d1_Nm")));
  EXPECT_TRUE(same_value(m.disturbances.d2_hat_Nm, col(prefix + "d2_Nm")));
  // The derived errors as the summary's metrics take them: x − x_ref, x̂ − x, d̂ − d.
  EXPECT_TRUE(same_value(m.errors.e1_rad, col("x1_rad") - col("x1_ref_rad")));
  EXPECT_TRUE(same_value(m.errors.e3_rad, col("x3_rad") - col("x3_ref_rad")));
  EXPECT_TRUE(same_value(m.errors.x1_error_rad, col(prefix + "x1_rad") - col("x1_rad")));
  EXPECT_TRUE(same_value(m.errors.x2_error_rad_s, col(prefix + "x2_rad_s") - col("x2_rad_s")));
  EXPECT_TRUE(same_value(m.errors.x3_error_rad, col(prefix + "x3_rad") - col("x3_rad")));
  EXPECT_TRUE(same_value(m.errors.x4_error_rad_s, col(prefix + "x4_rad_s") - col("x4_rad_s")));
  EXPECT_TRUE(same_value(m.errors.d1_error_Nm, col(prefix + "d1_Nm") - col("d1_Nm")));
  EXPECT_TRUE(same_value(m.errors.d2_error_Nm, col(prefix + "d2_Nm") - col("d2_Nm")));
  EXPECT_EQ(m.errors.k, m.tracking.k);
  EXPECT_TRUE(same_value(m.torques.u1_Nm, col("u1_Nm")));
  EXPECT_TRUE(same_value(m.torques.u2_Nm, col("u2_Nm")));
  EXPECT_TRUE(same_bits(m.torques.applied_u1_Nm, col("applied_u1_Nm")));
  EXPECT_TRUE(same_bits(m.torques.applied_u2_Nm, col("applied_u2_Nm")));
  const double saturated = col("torque_saturated");  // "nan" without a command: the channel says 0
  EXPECT_EQ(m.torques.torque_saturated, std::isnan(saturated) ? 0 : static_cast<int>(saturated));
  EXPECT_EQ(m.torques.safe_stage, static_cast<int>(col("safe_stage")));
  EXPECT_TRUE(same_value(m.surfaces.s1_rad_s, col("s1_rad_s")));
  EXPECT_TRUE(same_value(m.surfaces.s2_rad_s, col("s2_rad_s")));
  for (const std::uint64_t k : {m.estimates.k, m.disturbances.k, m.torques.k, m.surfaces.k, m.latency.k}) {
    EXPECT_EQ(k, m.tracking.k);
  }
  for (const double t : {m.estimates.t_s, m.disturbances.t_s, m.torques.t_s, m.surfaces.t_s, m.latency.t_s}) {
    EXPECT_TRUE(same_bits(t, m.tracking.t_s));
  }
}

TEST(LiveChannelInputs, SampleChannelsHoldWhatSeriesCsvWritesWithTheCascadeFeedingBack) {
  const Scenario scenario = load_scenario(EXO_SOURCE_DIR "/scenarios/ekf.yaml");
  ASSERT_EQ(scenario.observers.feedback, ObserverKind::cascade);
  const std::vector<SampleRecord> records = run_records(scenario, 300);
  const auto rows = csv_rows(scenario, records);
  ASSERT_EQ(rows.size(), records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    SCOPED_TRACE(i);
    const SampleMessages m = sample_messages(records[i], log_of(250'000, true, true, 0, 0));
    expect_messages_match_row(m, rows[i], "cascade_");
    // The estimate is the one fed back, not the EKF's beside it.
    if (i > 10) {
      EXPECT_NE(m.estimates.x2_hat_rad_s, rows[i].at("ekf_x2_rad_s"));
    }
  }
}

TEST(LiveChannelInputs, TheEstimateIsTheEkfsWhenItFeedsBack) {
  Scenario scenario = load_scenario(EXO_SOURCE_DIR "/scenarios/ekf.yaml");
  scenario.observers.feedback = ObserverKind::ekf;
  const std::vector<SampleRecord> records = run_records(scenario, 100);
  const auto rows = csv_rows(scenario, records);
  for (std::size_t i = 0; i < records.size(); ++i) {
    SCOPED_TRACE(i);
    expect_messages_match_row(sample_messages(records[i], log_of(1, true, true, 0, 0)), rows[i], "ekf_");
  }
}

TEST(LiveChannelInputs, ARecordWithoutItsCommandHasUnknownEstimateTorqueAndSurfaces) {
  const Scenario scenario = load_scenario(EXO_SOURCE_DIR "/scenarios/ekf.yaml");
  std::vector<SampleRecord> records = run_records(scenario, 50);
  for (std::size_t i = 20; i < 30; ++i) {
    // As a real-time monitor logs it, except that the estimate and u still hold numbers: the
    // channels, like series.csv, must not show them.
    records[i].command_received = false;
    records[i].control.saturated = true;
    records[i].applied.stage = SafeStage::hold;
  }
  const auto rows = csv_rows(scenario, records);
  for (std::size_t i = 0; i < records.size(); ++i) {
    SCOPED_TRACE(i);
    const bool missing = i >= 20 && i < 30;
    const SampleMessages m =
        sample_messages(records[i], log_of(missing ? -1 : 300'000, !missing, !missing, i >= 20 ? 10 : 0, 0));
    expect_messages_match_row(m, rows[i], "cascade_");
    EXPECT_EQ(std::isnan(m.estimates.x1_hat_rad), missing);
    EXPECT_EQ(std::isnan(m.disturbances.d2_hat_Nm), missing);
    EXPECT_EQ(std::isnan(m.torques.u1_Nm), missing);
    EXPECT_EQ(std::isnan(m.surfaces.s2_rad_s), missing);
    EXPECT_FALSE(std::isnan(m.tracking.e1_rad));
    EXPECT_FALSE(std::isnan(m.torques.applied_u1_Nm));
    EXPECT_EQ(std::isnan(m.latency.loop_round_trip_us), missing);
    if (missing) {
      EXPECT_EQ(m.torques.torque_saturated, 0);
      EXPECT_EQ(m.torques.safe_stage, static_cast<int>(SafeStage::hold));
    }
  }
}

TEST(LiveChannelInputs, LatencyFieldsAreTheLogsInMicroseconds) {
  const Scenario scenario = load_scenario(EXO_SOURCE_DIR "/scenarios/nominal.yaml");
  const SampleRecord r = run_records(scenario, 1).front();
  const SampleMessages m = sample_messages(r, log_of(123'456, true, false, 7, 3));
  EXPECT_EQ(m.latency.loop_round_trip_us, 123.456);
  EXPECT_EQ(m.latency.command_received, 1);
  EXPECT_EQ(m.latency.command_on_time, 0);
  EXPECT_EQ(m.latency.deadline_misses, 7u);
  EXPECT_EQ(m.latency.watchdog_trips, 3u);
  EXPECT_TRUE(std::isnan(sample_messages(r, log_of(-1, false, false, 0, 0)).latency.loop_round_trip_us));
}

std::uint64_t sum(const msg::LoopHistogram& m) {
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < m.counts.size; ++i) total += m.counts.values[i];
  return total;
}

TEST(LiveChannelInputs, HistogramListsTheNonEmptyBucketsWithTheHistogramsOwnPercentiles) {
  LatencyHistogram h;
  for (const std::int64_t ns : {250'100, 250'900, 251'000, 400'000, 399'999, 2'000'000}) h.add(ns);
  h.add(-1);  // unknown: not a sample
  const msg::LoopHistogram m = loop_histogram_message(h, 12.5);
  const LatencySummary s = h.summary();
  EXPECT_EQ(m.t_s, 12.5);
  EXPECT_EQ(m.samples, 6u);
  EXPECT_EQ(m.p50_us, s.p50_us);
  EXPECT_EQ(m.p99_us, s.p99_us);
  EXPECT_EQ(m.max_us, s.max_us);
  // 1 µs buckets below 1.024 ms: [250, 251) twice, [251, 252), [399, 400), [400, 401); 2 ms is in
  // [2000, 2008) µs (8 µs buckets from 1.024 to 2.048 ms).
  const std::vector<double> upper{251.0, 252.0, 400.0, 401.0, 2008.0};
  const std::vector<std::uint64_t> counts{2, 1, 1, 1, 1};
  ASSERT_EQ(m.bin_upper_us.size, upper.size());
  ASSERT_EQ(m.counts.size, counts.size());
  for (std::size_t i = 0; i < upper.size(); ++i) {
    EXPECT_EQ(m.bin_upper_us.values[i], upper[i]) << i;
    EXPECT_EQ(m.counts.values[i], counts[i]) << i;
  }
}

TEST(LiveChannelInputs, HistogramMergesAdjacentBucketsWhenTooManyAreNonEmpty) {
  LatencyHistogram h;
  std::mt19937_64 random(7);
  std::uniform_int_distribution<std::int64_t> spread(50'000, 5'000'000);
  for (int i = 0; i < 20'000; ++i) h.add(spread(random));
  h.add(LatencyHistogram::range_end_ns + 5'000);  // past the range: the overflow bin
  const msg::LoopHistogram m = loop_histogram_message(h, 1.0);
  EXPECT_LE(m.counts.size, msg::LoopHistogram::max_bins);
  EXPECT_GT(m.counts.size, msg::LoopHistogram::max_bins / 4);  // merged no more than needed
  EXPECT_EQ(m.counts.size, m.bin_upper_us.size);
  EXPECT_EQ(sum(m), h.count());
  for (std::size_t i = 1; i < m.bin_upper_us.size; ++i) EXPECT_LT(m.bin_upper_us.values[i - 1], m.bin_upper_us.values[i]);
  EXPECT_EQ(m.bin_upper_us.values[m.bin_upper_us.size - 1], static_cast<double>(h.max_ns()) / 1000.0);
  EXPECT_EQ(m.counts.values[m.counts.size - 1], 1u);
  // Every value lies at or below its bin's upper edge and above the previous one's.
  EXPECT_GE(m.bin_upper_us.values[0], static_cast<double>(h.min_ns()) / 1000.0);
}

TEST(LiveChannelInputs, AnEmptyHistogramHasNoBins) {
  const msg::LoopHistogram m = loop_histogram_message(LatencyHistogram{}, 0.0);
  EXPECT_EQ(m.samples, 0u);
  EXPECT_EQ(m.counts.size, 0u);
  EXPECT_EQ(m.bin_upper_us.size, 0u);
}

TEST(LiveChannelInputs, StatusCarriesTheProcessStatusFields) {
  exo_msgs::ProcessStatus s;
  std::array<char, 32> name{};
  std::copy_n("controller", 10, name.begin());
  s.process_name(name);
  std::array<char, 64> settings{};
  std::copy_n("fifo=80 cpus=0", 14, settings.begin());
  s.realtime_settings(settings);
  s.state(exo_msgs::PROCESS_FINISHED);
  s.pid(4242);
  s.samples_processed(20'000);
  s.deadline_misses(3);
  s.lost_samples(4);
  s.watchdog_trips(5);
  s.failed_writes(6);
  s.foreign_inputs(7);
  s.safe_stage(2);
  s.estop_engaged(true);
  const msg::Status m = status_message(s);
  EXPECT_EQ(m.role.view(), "controller");
  EXPECT_EQ(m.state.view(), "FINISHED");
  EXPECT_EQ(m.realtime_settings.view(), "fifo=80 cpus=0");
  EXPECT_EQ(m.pid, 4242);
  EXPECT_EQ(m.samples_processed, 20'000u);
  EXPECT_EQ(m.deadline_misses, 3u);
  EXPECT_EQ(m.lost_samples, 4u);
  EXPECT_EQ(m.watchdog_trips, 5u);
  EXPECT_EQ(m.failed_writes, 6u);
  EXPECT_EQ(m.foreign_inputs, 7u);
  EXPECT_EQ(m.safe_stage, 2);
  EXPECT_EQ(m.estop_engaged, 1);
  // A name filling its whole array (no NUL) is taken whole.
  name.fill('p');
  s.process_name(name);
  EXPECT_EQ(status_message(s).role.view(), std::string(32, 'p'));
}

TEST(LiveChannelInputs, ProcessStatesHaveTheirNames) {
  EXPECT_EQ(process_state_name(exo_msgs::PROCESS_STARTING), "STARTING");
  EXPECT_EQ(process_state_name(exo_msgs::PROCESS_RUNNING), "RUNNING");
  EXPECT_EQ(process_state_name(exo_msgs::PROCESS_FINISHED), "FINISHED");
  EXPECT_EQ(process_state_name(exo_msgs::PROCESS_FAILED), "FAILED");
}

TEST(LiveChannelInputs, MonitorCountsTakeTheLiveOnesFromTheServer) {
  LiveServerCounters server;
  server.clients_connected = 2;
  server.dropped_decimated = 30;
  server.dropped_backpressure = 4;
  server.stall_disconnects = 1;
  server.messages_sent = 900;
  MonitorLiveCounters c;
  c.rows = 1000;
  c.samples_lost = 5;
  c.expected_samples = 20'000;
  c.set_server_counters(server);
  const msg::Monitor m = monitor_message(c);
  EXPECT_EQ(m.rows, 1000u);
  EXPECT_EQ(m.samples_lost, 5u);
  EXPECT_EQ(m.expected_samples, 20'000u);
  EXPECT_EQ(m.live_clients, 2u);
  EXPECT_EQ(m.live_dropped_decimated, 30u);
  EXPECT_EQ(m.live_dropped_backpressure, 4u);
  EXPECT_EQ(m.live_stall_disconnects, 1u);
  EXPECT_EQ(m.live_messages_sent, 900u);
}

}  // namespace
}  // namespace exo::live
