#include "launch/shm_cleanup.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <set>
#include <string_view>
#include <thread>

namespace exo::launch {
namespace {

constexpr std::array<std::string_view, 4> kPrefixes{"fastrtps_", "fast_datasharing_", "sem.fastrtps_",
                                                    "sem.fast_datasharing_"};

bool has_fastdds_prefix(std::string_view name) {
  for (const auto prefix : kPrefixes) {
    if (name.starts_with(prefix)) {
      return true;
    }
  }
  return false;
}

bool not_before(const timespec& time, const timespec& reference) {
  return time.tv_sec > reference.tv_sec || (time.tv_sec == reference.tv_sec && time.tv_nsec >= reference.tv_nsec);
}

/// Birth time where the file system records it (tmpfs does on recent kernels), else change time.
std::optional<timespec> creation_time(int dir_fd, const char* name) {
  struct statx info {};
  if (::statx(dir_fd, name, AT_SYMLINK_NOFOLLOW, STATX_BTIME | STATX_CTIME, &info) != 0) {
    return std::nullopt;
  }
  const struct statx_timestamp& stamp = (info.stx_mask & STATX_BTIME) != 0 ? info.stx_btime : info.stx_ctime;
  return timespec{stamp.tv_sec, static_cast<long>(stamp.tv_nsec)};
}

/// Candidate files: matching prefix, regular, ours, new enough.
std::vector<std::string> list_candidates(const ShmCleanupOptions& options, std::vector<std::string>& failed) {
  std::vector<std::string> names;
  DIR* dir = ::opendir(options.directory.c_str());
  if (dir == nullptr) {
    failed.push_back(fmt::format("{}: {}", options.directory, std::strerror(errno)));
    return names;
  }
  const uid_t me = ::geteuid();
  while (const dirent* entry = ::readdir(dir)) {
    const std::string_view name = entry->d_name;
    if (!has_fastdds_prefix(name)) {
      continue;
    }
    struct stat info {};
    if (::fstatat(::dirfd(dir), entry->d_name, &info, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(info.st_mode) ||
        info.st_uid != me) {
      continue;
    }
    if (options.created_after) {
      const auto created = creation_time(::dirfd(dir), entry->d_name);
      if (!created || !not_before(*created, *options.created_after)) {
        continue;
      }
    }
    names.emplace_back(name);
  }
  ::closedir(dir);
  return names;
}

/// Paths under `directory` that some live process has open (fd) or mapped (maps). Processes we
/// may not inspect belong to other users, whose files we do not touch anyway.
std::set<std::string> paths_in_use(const std::string& directory) {
  std::set<std::string> in_use;
  const std::string prefix = directory + "/";
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr) {
    return in_use;
  }
  const auto strip_deleted = [](std::string path) {
    constexpr std::string_view deleted = " (deleted)";
    if (path.ends_with(deleted)) {
      path.resize(path.size() - deleted.size());
    }
    return path;
  };
  std::array<char, 4096> target{};
  while (const dirent* entry = ::readdir(proc)) {
    const std::string_view pid = entry->d_name;
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string_view::npos) {
      continue;
    }
    const std::string fd_dir = fmt::format("/proc/{}/fd", pid);
    if (DIR* fds = ::opendir(fd_dir.c_str())) {
      while (const dirent* fd = ::readdir(fds)) {
        const ssize_t length = ::readlinkat(::dirfd(fds), fd->d_name, target.data(), target.size() - 1);
        if (length > 0) {
          std::string path(target.data(), static_cast<std::size_t>(length));
          if (path.starts_with(prefix)) {
            in_use.insert(strip_deleted(std::move(path)));
          }
        }
      }
      ::closedir(fds);
    }
    std::ifstream maps(fmt::format("/proc/{}/maps", pid));
    std::string line;
    while (std::getline(maps, line)) {
      const std::size_t at = line.find(prefix);
      if (at != std::string::npos) {
        in_use.insert(strip_deleted(line.substr(at)));
      }
    }
  }
  ::closedir(proc);
  return in_use;
}

}  // namespace

timespec file_clock_now() noexcept {
  timespec now{};
  ::clock_gettime(CLOCK_REALTIME_COARSE, &now);
  return now;
}

ShmCleanupResult remove_stale_fastdds_files(const ShmCleanupOptions& options) {
  ShmCleanupResult result;
  std::vector<std::string> candidates = list_candidates(options, result.failed);
  if (candidates.empty()) {
    return result;
  }
  const std::string prefix = options.directory + "/";
  // Twice, 50 ms apart: Fast DDS maps a segment microseconds after creating it, so a file still
  // unmapped 50 ms later has no owner.
  for (int pass = 0; pass < 2 && !candidates.empty(); ++pass) {
    if (pass == 1) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    const std::set<std::string> busy = paths_in_use(options.directory);
    std::erase_if(candidates, [&](const std::string& name) {
      if (busy.contains(prefix + name)) {
        result.in_use.push_back(name);
        return true;
      }
      return false;
    });
  }
  for (const auto& name : candidates) {
    if (::unlink((prefix + name).c_str()) == 0 || errno == ENOENT) {
      result.removed.push_back(name);
    } else {
      result.failed.push_back(fmt::format("{}: {}", name, std::strerror(errno)));
    }
  }
  return result;
}

}  // namespace exo::launch
