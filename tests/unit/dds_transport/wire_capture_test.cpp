#include "dds_transport/wire_capture.h"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "dds_transport/endpoint.h"
#include "dds_transport/exo_types.h"
#include "dds_transport/topics.h"
#include "test_domain.h"

namespace exo::dds {
namespace {

using namespace std::chrono_literals;

/// A batch whose every record differs (k, doubles, flags), `n` records long.
exo_msgs::SampleLogBatch batch(std::uint64_t index, std::size_t n) {
  exo_msgs::SampleLogBatch b;
  b.batch_index(index);
  b.records_dropped(index * 3);
  for (std::size_t i = 0; i < n; ++i) {
    exo_msgs::SampleLog r;
    const auto k = index * 64 + i;
    r.truth().seq(k);
    r.truth().t_s(static_cast<double>(k) * 1e-3);
    r.truth().x({0.1 * static_cast<double>(k), -1.0 / 3.0, 2.5e-7, -static_cast<double>(k)});
    r.command().torque_Nm({1.0 + static_cast<double>(i), -2.0});
    r.loop_round_trip_ns(static_cast<std::int64_t>(1000 + k));
    r.command_received(i % 3 != 0);
    r.guard_flags({static_cast<std::uint8_t>(i & 0xff), 4});
    b.samples().push_back(r);
  }
  return b;
}

/// The payload the generated TopicDataType writes for `sample`: what the writer puts on the wire.
template <class T, class PubSubType>
std::vector<std::byte> serialized(const T& sample) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  EXPECT_TRUE(type.serialize(const_cast<T*>(&sample), &payload));
  const auto* first = reinterpret_cast<const std::byte*>(payload.data);
  return {first, first + payload.length};
}

struct Captured {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<std::vector<std::byte>> payloads;
  std::vector<std::int64_t> source_timestamps_ns;
  std::vector<std::uint64_t> batch_indexes;
};

struct Profiles {
  const char* writer;
  const char* reader;
};

class WireCapture : public ::testing::TestWithParam<Profiles> {};

TEST_P(WireCapture, TheCallbackSeesEachBatchsPayloadAsTheWriterSerializedIt) {
  DdsParticipant writer_side(ParticipantOptions::named("wire_writer", testing::private_domain_id()));
  DdsParticipant reader_side(ParticipantOptions::named("wire_reader", testing::private_domain_id()));
  Captured captured;
  Reader<exo_msgs::SampleLogBatch, WireCapturing<exo_msgs::SampleLogBatchPubSubType>> reader(
      reader_side, GetParam().reader, [&](const exo_msgs::SampleLogBatch& b) {
        const auto wire = captured_wire_bytes();
        const std::lock_guard lock(captured.mutex);
        captured.payloads.emplace_back(wire.begin(), wire.end());
        captured.source_timestamps_ns.push_back(dispatched_source_timestamp_ns());
        captured.batch_indexes.push_back(b.batch_index());
        captured.changed.notify_all();
      });
  Writer<exo_msgs::SampleLogBatch> writer(writer_side, GetParam().writer);
  ASSERT_TRUE(writer.wait_for_matched(1, 10s));
  ASSERT_TRUE(reader.wait_for_matched(1, 10s));

  constexpr std::uint64_t batches = 12;
  const auto wall_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  const std::int64_t before_ns = wall_ns();
  std::vector<exo_msgs::SampleLogBatch> sent;
  for (std::uint64_t i = 0; i < batches; ++i) {
    sent.push_back(batch(i, 1 + (i * 7) % 64));  // lengths 1..64: payloads of very different sizes
    ASSERT_TRUE(writer.write(sent.back()));
    std::this_thread::sleep_for(2ms);  // best effort: no burst for the reader to lose
  }
  {
    std::unique_lock lock(captured.mutex);
    ASSERT_TRUE(captured.changed.wait_for(lock, 10s, [&] { return captured.payloads.size() >= batches; }));
  }
  const std::int64_t after_ns = wall_ns();
  for (std::size_t i = 0; i < captured.payloads.size(); ++i) {
    const auto index = captured.batch_indexes[i];
    const auto expected = serialized<exo_msgs::SampleLogBatch, exo_msgs::SampleLogBatchPubSubType>(sent[index]);
    EXPECT_EQ(captured.payloads[i], expected) << "batch " << index << ": the captured payload differs";
    EXPECT_GE(captured.source_timestamps_ns[i], before_ns - 1'000'000) << "batch " << index;
    EXPECT_LE(captured.source_timestamps_ns[i], after_ns + 1'000'000) << "batch " << index;
  }
}

INSTANTIATE_TEST_SUITE_P(SampleLogProfiles, WireCapture,
                         ::testing::Values(Profiles{profile::sample_log_writer, profile::sample_log_reader},
                                           Profiles{profile::lockstep_sample_log_writer,
                                                    profile::lockstep_sample_log_reader}),
                         [](const auto& param) { return param.index == 0 ? "realtime" : "lockstep"; });

TEST(WireCapture, NothingIsCapturedOutsideADecodeAndForgettingClearsIt) {
  const unsigned char bytes[] = {0, 1, 0, 0, 42};
  detail::capture_wire_bytes(bytes, sizeof bytes);
  ASSERT_EQ(captured_wire_bytes().size(), sizeof bytes);
  EXPECT_EQ(std::memcmp(captured_wire_bytes().data(), bytes, sizeof bytes), 0);
  detail::forget_captured_wire_bytes();
  EXPECT_TRUE(captured_wire_bytes().empty());
}

}  // namespace
}  // namespace exo::dds
