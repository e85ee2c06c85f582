// LivePublisher on a real LiveServer: every channel registered, records published without
// allocating, refusals counted; and which records the decimation publishes.
#include "live_channels/live_publisher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <vector>
#include <stdexcept>

#include "allocation_guard.h"
#include "closed_loop/closed_loop.h"
#include "scenario/scenario_loader.h"

namespace exo::live {
namespace {

TEST(SampleDecimation, PublishesEveryRecordUpToOneKilohertzAndEveryNthAbove) {
  EXPECT_EQ(SampleDecimation(0.001).every(), 1u);
  EXPECT_EQ(SampleDecimation(0.01).every(), 1u);
  EXPECT_EQ(SampleDecimation(1.0 / 1000.0).every(), 1u);
  EXPECT_EQ(SampleDecimation(0.0005).every(), 2u);
  EXPECT_EQ(SampleDecimation(1.0 / 3000.0).every(), 3u);
  EXPECT_EQ(SampleDecimation(1.0 / 2500.0).every(), 3u);  // 833 Hz: never above 1 kHz
  EXPECT_EQ(SampleDecimation(0.0001).every(), 10u);
  const SampleDecimation tenth(0.0001);
  EXPECT_TRUE(tenth.publishes(0));
  EXPECT_FALSE(tenth.publishes(9));
  EXPECT_TRUE(tenth.publishes(10));
}

TEST(SampleDecimation, RefusesAPeriodThatIsNotPositive) {
  for (const double bad : {0.0, -0.001, std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity()}) {
    try {
      SampleDecimation d(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("sample_period_s"), std::string::npos) << e.what();
    }
  }
}

TEST(LivePublisher, TimestampIsTheRunTimeInNanoseconds) {
  EXPECT_EQ(timestamp_ns(0.0), 0u);
  EXPECT_EQ(timestamp_ns(0.001), 1'000'000u);
  EXPECT_EQ(timestamp_ns(1e-3 * 12345), 12'345'000'000u);
  EXPECT_EQ(timestamp_ns(-1.0), 0u);
  EXPECT_EQ(timestamp_ns(std::numeric_limits<double>::quiet_NaN()), 0u);
}

std::vector<SampleRecord> records(std::size_t count) {
  ClosedLoop loop(load_scenario(EXO_SOURCE_DIR "/scenarios/nominal.yaml"));
  std::vector<SampleRecord> out;
  for (std::size_t i = 0; i < count; ++i) out.push_back(loop.step());
  return out;
}

TEST(LivePublisher, PublishesEveryChannelWithoutAllocating) {
  LiveServer server(LiveServerOptions{});
  LivePublisher publisher(server, 0.001);
  server.start();
  // Two channels (cdr, json) per message, all distinct.
  std::set<ChannelId> ids;
  for (std::size_t i = 0; i < channel_count; ++i) {
    ids.insert(publisher.cdr_channel(i));
    ids.insert(publisher.json_channel(i));
  }
  EXPECT_EQ(ids.size(), 2 * channel_count);

  const std::vector<SampleRecord> rs = records(40);
  exo_msgs::SampleLog log;
  log.loop_round_trip_ns(300'000);
  log.command_received(true);
  LatencyHistogram loop;
  for (int i = 0; i < 1000; ++i) loop.add(200'000 + 1'000 * (i % 300));
  exo_msgs::ProcessStatus status;
  MonitorLiveCounters counters;
  bool all_published = true;
  {
    exo::testing::AllocationGuard guard;
    for (const SampleRecord& r : rs) all_published = publisher.publish_sample(r, log) && all_published;
    all_published = publisher.publish_histogram(loop, rs.back().t_s) && all_published;
    all_published = publisher.publish_status(status, rs.back().t_s) && all_published;
    counters.set_server_counters(server.counters());
    all_published = publisher.publish_monitor(counters, rs.back().t_s) && all_published;
    EXPECT_EQ(guard.allocations(), 0u);
  }
  EXPECT_TRUE(all_published);
  EXPECT_EQ(publisher.counters().records_published, rs.size());
  EXPECT_EQ(publisher.counters().records_decimated, 0u);
  EXPECT_EQ(publisher.counters().encode_failures, 0u);
  EXPECT_EQ(publisher.counters().publish_refused, 0u);
  EXPECT_EQ(server.counters().publish_rejected, 0u);
  server.stop();
}

TEST(LivePublisher, LeavesOutTheRecordsTheDecimationSkips) {
  LiveServer server(LiveServerOptions{});
  LivePublisher publisher(server, 0.0001);  // 10 kHz: every 10th
  const std::vector<SampleRecord> rs = records(35);
  const exo_msgs::SampleLog log;
  for (const SampleRecord& r : rs) EXPECT_TRUE(publisher.publish_sample(r, log));
  EXPECT_EQ(publisher.counters().records_published, 4u);  // k = 0, 10, 20, 30
  EXPECT_EQ(publisher.counters().records_decimated, 31u);
}

TEST(LivePublisher, CountsWhatTheServerRefuses) {
  const std::vector<SampleRecord> rs = records(1);
  const exo_msgs::SampleLog log;
  {
    LiveServerOptions options;
    options.intake_capacity_samples = 8;  // not started: nothing drains the ring
    LiveServer server(options);
    LivePublisher publisher(server, 0.001);
    EXPECT_FALSE(publisher.publish_sample(rs[0], log));  // 14 messages (7 channels, 2 encodings), 8 fit
    EXPECT_EQ(publisher.counters().publish_refused, 6u);
    EXPECT_FALSE(publisher.publish_status(exo_msgs::ProcessStatus{}, 0.0));
    EXPECT_EQ(publisher.counters().publish_refused, 8u);
    EXPECT_EQ(publisher.counters().encode_failures, 0u);
  }
  {
    LiveServerOptions options;
    options.max_payload_bytes = 256;  // shorter than this histogram's JSON (and CDR)
    LiveServer server(options);
    LivePublisher publisher(server, 0.001);
    LatencyHistogram loop;
    for (int i = 0; i < 100; ++i) loop.add(1'000 * i);
    EXPECT_FALSE(publisher.publish_histogram(loop, 1.0));
    EXPECT_EQ(publisher.counters().publish_refused, 2u);
    EXPECT_EQ(server.counters().publish_rejected, 2u);
  }
}

}  // namespace
}  // namespace exo::live
