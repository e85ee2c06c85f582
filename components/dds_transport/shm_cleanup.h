#pragma once
/// Removes Fast DDS shared-memory files left in /dev/shm by processes that died without tearing
/// down (kill -9, crash), or by Fast DDS's own shutdown races. Done here rather than by calling
/// `fastdds shm clean` (fastdds-tools, a Python tool not installed by default) so nothing beyond
/// libfastrtps is needed. Two rules:
///  1. Files with a lock companion (`<name>_el` / `<name>_sl`: SHM segments and ports) follow
///     Fast DDS's rule, the same as `fastdds shm clean`: the live owner holds the lock with
///     flock(); if we can take it exclusively, the owner is gone and <name>, its lock file and a
///     port's `sem.<name>_mutex` are removed.
///  2. Files without one (data-sharing pools `fast_datasharing_*`, which `fastdds shm clean`
///     ignores, and port or semaphore files a peer re-created while its owner was closing) are
///     removed when no process has them open or mapped (/proc/<pid>/fd and /proc/<pid>/maps;
///     exact as root, which is how exo runs here).
/// A file a live process uses is never touched. Run it when no exo process is starting (the
/// launcher: before starting and after everything stopped). No Fast DDS headers.

#include <cstddef>
#include <string>
#include <vector>

namespace exo::dds {

struct ShmCleanupReport {
  std::vector<std::string> removed;  ///< file names (not paths) deleted
  std::size_t in_use = 0;            ///< lock files still held by a live process
};

/// Fast DDS's files in `directory` (default /dev/shm): names starting with "fastrtps_",
/// "fast_datasharing_" or "sem.fastrtps_".
[[nodiscard]] std::vector<std::string> list_fastdds_shm_files(const std::string& directory = "/dev/shm");

/// Deletes the stale ones (see above) and reports what it did. Never throws.
ShmCleanupReport clean_stale_fastdds_shm(const std::string& directory = "/dev/shm") noexcept;

}  // namespace exo::dds
