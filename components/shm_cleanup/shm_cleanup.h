#pragma once
/// Removes Fast DDS shared-memory files left in /dev/shm by processes that died without tearing
/// down (kill -9, crash), or by Fast DDS 2.9's own shutdown races (a peer re-creates a port while
/// its owner is closing). One implementation for every caller: DdsParticipant's destructor, the
/// launcher (before and after a run, and `exo-launch --clean-shm`), the floor benchmark. Done here
/// rather than by `fastdds shm clean` (fastdds-tools, not installed by default; it also removes
/// other users' files). No Fast DDS headers, no DDS at all.
///
/// A file in `directory` is a candidate if its name starts with fastrtps_, fast_datasharing_,
/// sem.fastrtps_ or sem.fast_datasharing_, it is a regular file owned by this user and, when
/// `created_after` is given, it was created at or after that time. A candidate is in use, and
/// kept, if
///   - some process has it open or mapped (/proc/<pid>/fd and /proc/<pid>/maps), or
///   - it is guarded by a lock file `<base>_el` / `<base>_sl` that a live owner holds (flock):
///     then <base>, the lock file and a port's `sem.<base>_mutex` are in use (Fast DDS's rule,
///     the same as `fastdds shm clean`).
/// With `recheck`, the use is checked twice 50 ms apart, so a file caught between creation and
/// mmap() by a run starting concurrently is left alone. Everything else is removed.

#include <ctime>
#include <optional>
#include <string>
#include <vector>

namespace exo::shm {

struct CleanupOptions {
  std::string directory = "/dev/shm";
  std::optional<timespec> created_after;  ///< file_clock_now() at a run's start; nullopt: any age
  bool recheck = true;                    ///< a second look 50 ms later (see above)
};

struct CleanupResult {
  std::vector<std::string> removed;  ///< file names (not paths)
  std::vector<std::string> in_use;   ///< candidates kept because a live process uses them
  std::vector<std::string> failed;   ///< "name: reason" (or "directory: reason")
};

/// Fast DDS's files in `directory`, any owner, sorted.
[[nodiscard]] std::vector<std::string> list_fastdds_files(const std::string& directory = "/dev/shm");

/// Deletes the stale candidates (see above). Never throws: a failure is listed in the result.
CleanupResult remove_stale_fastdds_files(const CleanupOptions& options = {}) noexcept;

/// The clock file timestamps use (coarse real time), for `created_after`.
[[nodiscard]] timespec file_clock_now() noexcept;

}  // namespace exo::shm
