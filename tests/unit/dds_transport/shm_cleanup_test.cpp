#include "dds_transport/shm_cleanup.h"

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

class ScratchDirectory {
 public:
  ScratchDirectory() : path_(fs::temp_directory_path() / ("exo_shm_test_" + std::to_string(getpid()))) {
    fs::create_directories(path_);
  }
  ~ScratchDirectory() { fs::remove_all(path_); }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }
  void touch(const std::string& name) const { std::ofstream(path_ / name) << "x"; }
  [[nodiscard]] bool has(const std::string& name) const { return fs::exists(path_ / name); }

 private:
  fs::path path_;
};

TEST(ShmCleanup, RemovesSegmentsAndPortsWhoseOwnerIsGoneAndKeepsLiveOnes) {
  ScratchDirectory dir;
  // A dead participant's segment and port: lock files nobody holds.
  dir.touch("fastrtps_0123456789abcdef");
  dir.touch("fastrtps_0123456789abcdef_el");
  dir.touch("fastrtps_port7413");
  dir.touch("fastrtps_port7413_el");
  dir.touch("sem.fastrtps_port7413_mutex");
  // A live one: we hold its lock as its owner would.
  dir.touch("fastrtps_fedcba9876543210");
  dir.touch("fastrtps_fedcba9876543210_el");
  const int held = open((dir.path() / "fastrtps_fedcba9876543210_el").c_str(), O_RDWR);
  ASSERT_GE(held, 0);
  ASSERT_EQ(flock(held, LOCK_SH | LOCK_NB), 0);
  dir.touch("unrelated_file");

  const ShmCleanupReport report = clean_stale_fastdds_shm(dir.path().string());
  close(held);

  EXPECT_FALSE(dir.has("fastrtps_0123456789abcdef"));
  EXPECT_FALSE(dir.has("fastrtps_0123456789abcdef_el"));
  EXPECT_FALSE(dir.has("fastrtps_port7413"));
  EXPECT_FALSE(dir.has("fastrtps_port7413_el"));
  EXPECT_FALSE(dir.has("sem.fastrtps_port7413_mutex"));
  EXPECT_TRUE(dir.has("fastrtps_fedcba9876543210"));
  EXPECT_TRUE(dir.has("fastrtps_fedcba9876543210_el"));
  EXPECT_TRUE(dir.has("unrelated_file"));
  EXPECT_EQ(report.removed.size(), 5u);
  EXPECT_EQ(report.in_use, 1u);
}

TEST(ShmCleanup, RemovesLockLessFilesNobodyUsesAndKeepsOpenOnes) {
  ScratchDirectory dir;
  // A data-sharing pool of a killed writer, and a port re-created by a late sender: no lock files.
  dir.touch("fast_datasharing_01.0f.78.fd.c3.3c.9f.9f.00.00.00.00_0.0.3.3");
  dir.touch("fastrtps_port26660");
  dir.touch("sem.fastrtps_port26661_mutex");
  // A pool a live process (this one) still has open.
  dir.touch("fast_datasharing_01.0f.78.fd.c4.3c.52.7a.00.00.00.00_0.0.2.3");
  const int held = open((dir.path() / "fast_datasharing_01.0f.78.fd.c4.3c.52.7a.00.00.00.00_0.0.2.3").c_str(), O_RDONLY);
  ASSERT_GE(held, 0);

  const ShmCleanupReport report = clean_stale_fastdds_shm(dir.path().string());
  close(held);

  EXPECT_FALSE(dir.has("fast_datasharing_01.0f.78.fd.c3.3c.9f.9f.00.00.00.00_0.0.3.3"));
  EXPECT_FALSE(dir.has("fastrtps_port26660"));
  EXPECT_FALSE(dir.has("sem.fastrtps_port26661_mutex"));
  EXPECT_TRUE(dir.has("fast_datasharing_01.0f.78.fd.c4.3c.52.7a.00.00.00.00_0.0.2.3"));
  EXPECT_EQ(report.removed.size(), 3u);
  EXPECT_EQ(report.in_use, 1u);
}

TEST(ShmCleanup, MissingDirectoryIsNotAnError) {
  const ShmCleanupReport report = clean_stale_fastdds_shm("/nonexistent/exo_shm");
  EXPECT_TRUE(report.removed.empty());
}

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
  const auto before = list_fastdds_shm_files();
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
  const auto after = list_fastdds_shm_files();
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
