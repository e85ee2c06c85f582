#include "shm_cleanup/shm_cleanup.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <set>
#include <string_view>
#include <thread>

namespace exo::shm {
namespace {

constexpr std::array<std::string_view, 4> fastdds_prefixes{"fastrtps_", "fast_datasharing_", "sem.fastrtps_",
                                                           "sem.fast_datasharing_"};
constexpr std::array<std::string_view, 2> lock_suffixes{"_el", "_sl"};

bool is_fastdds_file(std::string_view name) noexcept {
  return std::any_of(fastdds_prefixes.begin(), fastdds_prefixes.end(),
                     [&](std::string_view prefix) { return name.starts_with(prefix); });
}

bool is_lock_file(std::string_view name) noexcept {
  return !name.starts_with("sem.") && std::any_of(lock_suffixes.begin(), lock_suffixes.end(), [&](std::string_view s) {
    return name.ends_with(s);
  });
}

bool not_before(const timespec& time, const timespec& reference) noexcept {
  return time.tv_sec > reference.tv_sec || (time.tv_sec == reference.tv_sec && time.tv_nsec >= reference.tv_nsec);
}

/// Birth time where the file system records it (tmpfs does on recent kernels), else change time.
std::optional<timespec> creation_time(int dir_fd, const char* name) noexcept {
  struct statx info {};
  if (::statx(dir_fd, name, AT_SYMLINK_NOFOLLOW, STATX_BTIME | STATX_CTIME, &info) != 0) return std::nullopt;
  const struct statx_timestamp& stamp = (info.stx_mask & STATX_BTIME) != 0 ? info.stx_btime : info.stx_ctime;
  return timespec{stamp.tv_sec, static_cast<long>(stamp.tv_nsec)};
}

std::string error_line(std::string_view what) { return std::string(what) + ": " + std::strerror(errno); }

/// Candidates: matching prefix, regular, ours, new enough.
std::vector<std::string> list_candidates(const CleanupOptions& options, std::vector<std::string>& failed) {
  std::vector<std::string> names;
  DIR* dir = ::opendir(options.directory.c_str());
  if (dir == nullptr) {
    if (errno != ENOENT) failed.push_back(error_line(options.directory));
    return names;
  }
  const uid_t me = ::geteuid();
  while (const dirent* entry = ::readdir(dir)) {
    const std::string_view name = entry->d_name;
    if (!is_fastdds_file(name)) continue;
    struct stat info {};
    if (::fstatat(::dirfd(dir), entry->d_name, &info, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(info.st_mode) ||
        info.st_uid != me) {
      continue;
    }
    if (options.created_after) {
      const auto created = creation_time(::dirfd(dir), entry->d_name);
      if (!created || !not_before(*created, *options.created_after)) continue;
    }
    names.emplace_back(name);
  }
  ::closedir(dir);
  return names;
}

/// Paths under `directory` that some live process has open (fd) or mapped (maps). Processes we
/// may not inspect belong to other users, whose files are no candidates anyway.
std::set<std::string> paths_in_use(const std::string& directory) {
  std::set<std::string> in_use;
  const std::string prefix = directory + "/";
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr) return in_use;
  const auto strip_deleted = [](std::string path) {
    constexpr std::string_view deleted = " (deleted)";
    if (path.ends_with(deleted)) path.resize(path.size() - deleted.size());
    return path;
  };
  std::array<char, 4096> target{};
  while (const dirent* entry = ::readdir(proc)) {
    const std::string_view pid = entry->d_name;
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string_view::npos) continue;
    const std::string fd_dir = "/proc/" + std::string(pid) + "/fd";
    if (DIR* fds = ::opendir(fd_dir.c_str())) {
      while (const dirent* fd = ::readdir(fds)) {
        const ssize_t length = ::readlinkat(::dirfd(fds), fd->d_name, target.data(), target.size() - 1);
        if (length <= 0) continue;
        std::string path(target.data(), static_cast<std::size_t>(length));
        if (path.starts_with(prefix)) in_use.insert(strip_deleted(std::move(path)));
      }
      ::closedir(fds);
    }
    std::ifstream maps("/proc/" + std::string(pid) + "/maps");
    for (std::string line; std::getline(maps, line);) {
      if (const std::size_t at = line.find(prefix); at != std::string::npos) in_use.insert(strip_deleted(line.substr(at)));
    }
  }
  ::closedir(proc);
  return in_use;
}

/// True if a live owner holds the lock (we could not take it exclusively).
bool lock_is_held(const std::string& path) noexcept {
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return false;  // vanished meanwhile
  const bool got_it = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);
  return !got_it;
}

/// The candidates a live process uses: open or mapped, or guarded by a held lock.
std::set<std::string> candidates_in_use(const std::string& directory, const std::vector<std::string>& candidates) {
  const std::string prefix = directory + "/";
  const std::set<std::string> busy_paths = paths_in_use(directory);
  std::set<std::string> busy;
  for (const auto& name : candidates) {
    if (busy_paths.contains(prefix + name)) busy.insert(name);
    if (is_lock_file(name) && lock_is_held(prefix + name)) {
      const std::string base = name.substr(0, name.size() - 3);
      busy.insert({name, base, "sem." + base + "_mutex"});
    }
  }
  return busy;
}

}  // namespace

std::vector<std::string> list_fastdds_files(const std::string& directory) {
  std::vector<std::string> names;
  DIR* dir = ::opendir(directory.c_str());
  if (dir == nullptr) return names;
  while (const dirent* entry = ::readdir(dir)) {
    if (is_fastdds_file(entry->d_name)) names.emplace_back(entry->d_name);
  }
  ::closedir(dir);
  std::sort(names.begin(), names.end());
  return names;
}

timespec file_clock_now() noexcept {
  timespec now{};
  ::clock_gettime(CLOCK_REALTIME_COARSE, &now);
  return now;
}

CleanupResult remove_stale_fastdds_files(const CleanupOptions& options) noexcept {
  CleanupResult result;
  try {
    std::vector<std::string> candidates = list_candidates(options, result.failed);
    const std::string prefix = options.directory + "/";
    // Fast DDS maps a segment microseconds after creating it: a file still unused 50 ms later
    // has no owner.
    for (int pass = 0; pass < (options.recheck ? 2 : 1) && !candidates.empty(); ++pass) {
      if (pass == 1) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const std::set<std::string> busy = candidates_in_use(options.directory, candidates);
      std::erase_if(candidates, [&](const std::string& name) {
        if (!busy.contains(name)) return false;
        result.in_use.push_back(name);
        return true;
      });
    }
    for (const auto& name : candidates) {
      if (::unlink((prefix + name).c_str()) == 0 || errno == ENOENT) {
        result.removed.push_back(name);
      } else {
        result.failed.push_back(error_line(name));
      }
    }
  } catch (...) {
    result.failed.emplace_back(options.directory + ": out of memory");  // best effort by contract
  }
  return result;
}

}  // namespace exo::shm
