#include "shm_cleanup/shm_cleanup.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "dds_transport/endpoint.h"
#include "dds_transport/exo_types.h"
#include "dds_transport/participant.h"
#include "test_domain.h"

namespace exo::dds {
namespace {

namespace fs = std::filesystem;

/// Files under /dev/shm this process still has open or mapped and that still exist (Fast DDS
/// may keep a mapping of an already unlinked segment for a while; that leaves nothing behind).
std::set<std::string> own_shm_references() {
  std::set<std::string> paths;
  std::ifstream maps("/proc/self/maps");
  for (std::string line; std::getline(maps, line);) {
    if (const auto at = line.find("/dev/shm/"); at != std::string::npos && !line.ends_with(" (deleted)")) {
      paths.insert(line.substr(at));
    }
  }
  std::error_code error;
  for (const auto& fd : fs::directory_iterator("/proc/self/fd", error)) {
    const auto target = fs::read_symlink(fd.path(), error).string();
    if (target.starts_with("/dev/shm/") && !target.ends_with(" (deleted)")) {
      paths.insert(target);
    }
  }
  return paths;
}

TEST(ShmCleanup, NormalTeardownLeavesNoSharedMemoryFilesBehind) {
  const auto before = exo::shm::list_fastdds_files();
  {
    DdsParticipant writer_side(ParticipantOptions::named("", testing::private_domain_id()));
    DdsParticipant reader_side(ParticipantOptions::named("", testing::private_domain_id()));
    Reader<exo_msgs::JointMeasurement> reader(reader_side, profile::control_reader,
                                              [](const exo_msgs::JointMeasurement&) {});
    Writer<exo_msgs::JointMeasurement> writer(writer_side, profile::control_writer);
    ASSERT_TRUE(writer.wait_for_matched(1, std::chrono::seconds(10)));
    ASSERT_TRUE(writer.write(exo_msgs::JointMeasurement{}));
    EXPECT_FALSE(own_shm_references().empty()) << "expected SHM transport / data-sharing files while running";
  }
  // Nothing of ours still exists and is open or mapped ...
  for (const auto& path : own_shm_references()) ADD_FAILURE() << "still referenced: " << path;
  // ... and every file that appeared meanwhile belongs to a live process (another engineer's run
  // may share this machine): a leftover of ours would have an unlocked lock file.
  const auto after = exo::shm::list_fastdds_files();
  std::vector<std::string> appeared;
  std::set_difference(after.begin(), after.end(), before.begin(), before.end(), std::back_inserter(appeared));
  for (const auto& name : appeared) {
    if (!name.ends_with("_el") && !name.ends_with("_sl")) {
      continue;
    }
    const int fd = open(("/dev/shm/" + name).c_str(), O_RDWR);
    if (fd < 0) {
      continue;  // removed meanwhile
    }
    EXPECT_NE(flock(fd, LOCK_EX | LOCK_NB), 0) << name << " was left behind unlocked";
    close(fd);
  }
}

}  // namespace
}  // namespace exo::dds
