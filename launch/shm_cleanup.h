#pragma once
/// Removes Fast DDS shared-memory files a run left behind (docs/launch.md "Shared memory").
/// A file in `directory` is stale, and removed, if
///   - its name starts with fastrtps_, fast_datasharing_, sem.fastrtps_ or sem.fast_datasharing_;
///   - it is a regular file owned by this user;
///   - it was created at or after `created_after` (the launcher's start), when that is given;
///   - no process has it open or mapped (/proc/*/fd and /proc/*/maps), checked twice 50 ms apart
///     so a file caught between creation and mmap() by a concurrent run is left alone.
/// The Fast DDS tool for this, `fastdds shm clean`, is in the fastdds-tools package, which this
/// machine does not have; it would also remove other users' older stale files, which we leave alone.

#include <ctime>
#include <optional>
#include <string>
#include <vector>

namespace exo::launch {

struct ShmCleanupOptions {
  std::string directory = "/dev/shm";
  std::optional<timespec> created_after;  ///< nullopt: any age (exo-launch --clean-shm)
};

struct ShmCleanupResult {
  std::vector<std::string> removed;  ///< file names
  std::vector<std::string> in_use;   ///< matching, new enough, but open in a live process
  std::vector<std::string> failed;   ///< "name: reason"
};

[[nodiscard]] ShmCleanupResult remove_stale_fastdds_files(const ShmCleanupOptions& options);

/// The clock file timestamps use (coarse real time), for `created_after`.
[[nodiscard]] timespec file_clock_now() noexcept;

}  // namespace exo::launch
