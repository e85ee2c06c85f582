// Device scoping (docs/dds.md, "Devices"): every endpoint of a participant is in the partition of
// its device, so the endpoints of two devices on one domain never match, and those of one device do.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "dds_transport/endpoint.h"
#include "dds_transport/exo_types.h"
#include "dds_transport/participant_scan.h"
#include "dds_transport/topics.h"
#include "test_domain.h"

namespace exo::dds {
namespace {

using namespace std::chrono_literals;

constexpr auto match_timeout = 10s;

ParticipantOptions on_device(const std::string& name, const std::string& device) {
  ParticipantOptions options = ParticipantOptions::named(name, testing::private_domain_id());
  options.device = device;
  return options;
}

/// Every seq a reader's callback saw.
class Received {
 public:
  void add(std::uint64_t seq) {
    const std::lock_guard lock(mutex_);
    seqs_.push_back(seq);
  }
  std::vector<std::uint64_t> seqs() const {
    const std::lock_guard lock(mutex_);
    return seqs_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::uint64_t> seqs_;
};

exo_msgs::JointMeasurement measurement(std::uint64_t seq) {
  exo_msgs::JointMeasurement sample;
  sample.seq(seq);
  return sample;
}

/// One device's writer and reader, each in its own participant (as two processes of it are).
struct DeviceEnds {
  DeviceEnds(const std::string& device, const char* writer_profile, const char* reader_profile)
      : writing(on_device("writer", device)),
        reading(on_device("reader", device)),
        reader(reading, reader_profile, [this](const exo_msgs::JointMeasurement& y) { received.add(y.seq()); }),
        writer(writing, writer_profile) {}

  DdsParticipant writing;
  DdsParticipant reading;
  Received received;
  Reader<exo_msgs::JointMeasurement> reader;
  Writer<exo_msgs::JointMeasurement> writer;
};

struct ProfilePair {
  const char* writer;
  const char* reader;
};

class DeviceScope : public ::testing::TestWithParam<ProfilePair> {};

TEST_P(DeviceScope, TwoDevicesOnOneDomainMatchOnlyTheirOwnEndpoints) {
  DeviceEnds left("left", GetParam().writer, GetParam().reader);
  DeviceEnds right("right", GetParam().writer, GetParam().reader);
  ASSERT_EQ(left.writing.device(), "left");
  for (DeviceEnds* ends : {&left, &right}) {
    ASSERT_TRUE(ends->writer.wait_for_matched(1, match_timeout));
    ASSERT_TRUE(ends->reader.wait_for_matched(1, match_timeout));
  }
  // All four participants discovered each other long before this (they are in one process and
  // matched above); a match across devices would have been made by now.
  std::this_thread::sleep_for(1s);
  for (DeviceEnds* ends : {&left, &right}) {
    EXPECT_EQ(ends->writer.matched_count(), 1);
    EXPECT_EQ(ends->reader.matched_count(), 1);
    EXPECT_EQ(ends->reader.matched_writers().size(), 1U);
  }
  constexpr std::uint64_t kRightSeqBase = 1000;
  for (std::uint64_t k = 0; k < 20; ++k) {
    ASSERT_TRUE(left.writer.write(measurement(k)));
    ASSERT_TRUE(right.writer.write(measurement(kRightSeqBase + k)));
    std::this_thread::sleep_for(5ms);  // one sample in flight at a time, as in the loop
  }
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while ((left.received.seqs().size() < 20 || right.received.seqs().size() < 20) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  const auto left_seqs = left.received.seqs();
  const auto right_seqs = right.received.seqs();
  ASSERT_EQ(left_seqs.size(), 20U);
  ASSERT_EQ(right_seqs.size(), 20U);
  for (const std::uint64_t seq : left_seqs) EXPECT_LT(seq, kRightSeqBase) << "left received right's sample";
  for (const std::uint64_t seq : right_seqs) EXPECT_GE(seq, kRightSeqBase) << "right received left's sample";
}

INSTANTIATE_TEST_SUITE_P(Profiles, DeviceScope,
                         ::testing::Values(ProfilePair{profile::control_writer, profile::control_reader_in_order},
                                           ProfilePair{profile::lockstep_writer, profile::lockstep_reader}),
                         [](const auto& param_info) {
                           return param_info.index == 0 ? std::string{"DataSharingBestEffort"} : std::string{"Reliable"};
                         });

TEST(DeviceScope, AnEStopRequestReachesOnlyItsDevicesReader) {
  // The e-stop is reliable and transient-local: a reader of another device must not get the
  // request late either, so its reader exists before and after the write.
  DdsParticipant sender(on_device("estop", "left"));
  DdsParticipant left_plant(on_device("plant", "left"));
  DdsParticipant right_plant(on_device("plant", "right"));
  std::atomic<int> left_requests{0};
  std::atomic<int> right_requests{0};
  Reader<exo_msgs::EStopRequest> left_reader(left_plant, profile::estop_reader,
                                             [&](const exo_msgs::EStopRequest&) { ++left_requests; });
  Reader<exo_msgs::EStopRequest> right_reader(right_plant, profile::estop_reader,
                                              [&](const exo_msgs::EStopRequest&) { ++right_requests; });
  Writer<exo_msgs::EStopRequest> writer(sender, profile::estop_writer);
  ASSERT_TRUE(writer.wait_for_matched(1, match_timeout));
  exo_msgs::EStopRequest request;
  request.engage(true);
  ASSERT_TRUE(writer.write(request));
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (left_requests.load() == 0 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(left_requests.load(), 1);
  // A late reader of the other device: transient-local would hand it the stored request.
  DdsParticipant late_right(on_device("plant", "right"));
  std::atomic<int> late_requests{0};
  Reader<exo_msgs::EStopRequest> late_reader(late_right, profile::estop_reader,
                                             [&](const exo_msgs::EStopRequest&) { ++late_requests; });
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(writer.matched_count(), 1);
  EXPECT_EQ(right_requests.load(), 0);
  EXPECT_EQ(late_requests.load(), 0);
  EXPECT_EQ(right_reader.matched_count(), 0);
}

TEST(DeviceScope, ANameWithAPartitionWildcardIsRefused) {
  for (const char* device : {"*", "left?", "[lr]", ""}) {
    EXPECT_THROW(DdsParticipant participant(on_device("p", device)), std::invalid_argument) << device;
  }
}

TEST(DeviceScope, TheDeviceIsAnnouncedInDiscovery) {
  DdsParticipant left(on_device("plant", "left"));
  const ParticipantScan scan = scan_participants(on_device("scan", "other"), 1500ms);
  bool found = false;
  for (const DiscoveredParticipant& p : scan.others) found = found || (p.name == "plant" && p.device == "left");
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace exo::dds
