#include "dds_transport/shm_cleanup.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <string_view>
#include <system_error>

namespace exo::dds {

namespace {

constexpr std::string_view fastdds_prefixes[] = {"fastrtps_", "fast_datasharing_", "sem.fastrtps_"};
constexpr std::string_view lock_suffixes[] = {"_el", "_sl"};

bool is_fastdds_file(std::string_view name) {
  return std::any_of(std::begin(fastdds_prefixes), std::end(fastdds_prefixes),
                     [&](std::string_view prefix) { return name.starts_with(prefix); });
}

bool is_lock_file(std::string_view name) {
  return std::any_of(std::begin(lock_suffixes), std::end(lock_suffixes),
                     [&](std::string_view suffix) { return name.ends_with(suffix); });
}

// True if nobody holds the lock: we got it exclusively (and release it by closing).
bool owner_is_gone(const std::filesystem::path& lock_path) {
  const int fd = open(lock_path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    return false;  // vanished meanwhile, or not ours to judge
  }
  const bool got_it = flock(fd, LOCK_EX | LOCK_NB) == 0;
  close(fd);
  return got_it;
}

// Every file under `directory` that some process has open or mapped (full paths).
std::set<std::string> files_in_use(const std::filesystem::path& directory) {
  std::set<std::string> in_use;
  const std::string prefix = directory.string() + "/";
  std::error_code error;
  for (const auto& process : std::filesystem::directory_iterator("/proc", error)) {
    const std::string pid = process.path().filename().string();
    if (pid.empty() || !std::all_of(pid.begin(), pid.end(), [](unsigned char c) { return std::isdigit(c) != 0; })) {
      continue;
    }
    std::ifstream maps(process.path() / "maps");
    for (std::string line; std::getline(maps, line);) {
      if (const auto at = line.find(prefix); at != std::string::npos) {
        in_use.insert(line.substr(at));
      }
    }
    std::error_code fd_error;
    for (const auto& fd : std::filesystem::directory_iterator(process.path() / "fd", fd_error)) {
      std::error_code link_error;
      const std::string target = std::filesystem::read_symlink(fd.path(), link_error).string();
      if (!link_error && target.starts_with(prefix)) {
        in_use.insert(target);
      }
    }
  }
  return in_use;
}

void remove_file(const std::filesystem::path& path, ShmCleanupReport& report) {
  std::error_code error;
  if (std::filesystem::remove(path, error)) {
    report.removed.push_back(path.filename().string());
  }
}

}  // namespace

std::vector<std::string> list_fastdds_shm_files(const std::string& directory) {
  std::vector<std::string> names;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(directory, error)) {
    const std::string name = entry.path().filename().string();
    if (is_fastdds_file(name)) {
      names.push_back(name);
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

ShmCleanupReport clean_stale_fastdds_shm(const std::string& directory) noexcept {
  ShmCleanupReport report;
  try {
    const std::filesystem::path dir{directory};
    // Rule 1: lock files decide for the files they guard.
    std::set<std::string> judged;
    for (const std::string& name : list_fastdds_shm_files(directory)) {
      if (!is_lock_file(name) || name.starts_with("sem.")) {
        continue;
      }
      const std::string base = name.substr(0, name.size() - 3);
      const std::string semaphore = "sem." + base + "_mutex";
      judged.insert({name, base, semaphore});
      if (!owner_is_gone(dir / name)) {
        ++report.in_use;
        continue;
      }
      // <base>_el / <base>_sl guard <base>; a port <base> also has the semaphore sem.<base>_mutex.
      remove_file(dir / base, report);
      remove_file(dir / name, report);
      remove_file(dir / semaphore, report);
    }
    // Rule 2: the rest go when nobody has them open or mapped.
    const std::set<std::string> in_use = files_in_use(dir);
    for (const std::string& name : list_fastdds_shm_files(directory)) {
      if (judged.contains(name)) {
        continue;
      }
      if (in_use.contains((dir / name).string())) {
        ++report.in_use;
        continue;
      }
      remove_file(dir / name, report);
    }
  } catch (...) {
    // Best effort by contract: a listing or removal error leaves the rest in place.
  }
  return report;
}

}  // namespace exo::dds
