#include "realtime/realtime_options.h"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <ostream>
#include <stdexcept>

namespace exo::rt {

namespace {

// The CPUs the process was allowed before apply_realtime_options() pinned it (taskset, cpuset):
// where its background threads may go. Written once, before the process creates threads.
std::mutex inherited_affinity_mutex;
bool inherited_affinity_saved = false;
cpu_set_t inherited_affinity;

// The PM QoS request lives as long as this descriptor is open.
std::mutex dma_latency_mutex;
int dma_latency_fd = -1;

std::string errno_text(int error) { return std::strerror(error); }

void warn(RealtimeReport& report, std::ostream& log, const std::string& line) {
  log << "realtime: warning: " << line << '\n';
  report.warnings.push_back(line);
}

bool hold_dma_latency_zero(std::string& error) {
  const std::lock_guard lock(dma_latency_mutex);
  if (dma_latency_fd >= 0) {
    return true;
  }
  const int fd = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    error = errno_text(errno);
    return false;
  }
  const std::int32_t zero_us = 0;
  if (write(fd, &zero_us, sizeof zero_us) != static_cast<ssize_t>(sizeof zero_us)) {
    error = errno_text(errno);
    close(fd);
    return false;
  }
  dma_latency_fd = fd;
  return true;
}

}  // namespace

std::vector<int> parse_cpu_list(std::string_view text) {
  std::vector<int> cpus;
  auto bad = [&] { return std::invalid_argument("cpu_affinity: expected a list like '0,2-3', got '" + std::string{text} + "'"); };
  auto parse_int = [&](std::string_view part) {
    if (part.empty() || part.size() > 4 || !std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      throw bad();
    }
    return std::stoi(std::string{part});
  };
  std::size_t begin = 0;
  while (begin <= text.size() && !text.empty()) {
    const std::size_t comma = std::min(text.find(',', begin), text.size());
    const std::string_view item = text.substr(begin, comma - begin);
    if (const std::size_t dash = item.find('-'); dash != std::string_view::npos) {
      const int first = parse_int(item.substr(0, dash));
      const int last = parse_int(item.substr(dash + 1));
      if (last < first) {
        throw bad();
      }
      for (int cpu = first; cpu <= last; ++cpu) {
        cpus.push_back(cpu);
      }
    } else {
      cpus.push_back(parse_int(item));
    }
    begin = comma + 1;
  }
  std::sort(cpus.begin(), cpus.end());
  cpus.erase(std::unique(cpus.begin(), cpus.end()), cpus.end());
  return cpus;
}

RealtimeReport apply_realtime_options(const RealtimeOptions& options, std::ostream& log) {
  if (options.fifo_priority < 0 || options.fifo_priority > 99) {
    throw std::invalid_argument("fifo_priority: must be in 0..99 (0 = SCHED_OTHER), got " + std::to_string(options.fifo_priority));
  }
  for (const int cpu : options.cpu_affinity) {
    if (cpu < 0 || cpu >= CPU_SETSIZE) {
      throw std::invalid_argument("cpu_affinity: CPU index out of range: " + std::to_string(cpu));
    }
  }
  RealtimeReport report;
  {
    const std::lock_guard lock(inherited_affinity_mutex);
    if (!inherited_affinity_saved && sched_getaffinity(0, sizeof inherited_affinity, &inherited_affinity) == 0) {
      inherited_affinity_saved = true;
    }
  }

  if (!options.cpu_affinity.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (const int cpu : options.cpu_affinity) {
      CPU_SET(cpu, &set);
    }
    if (sched_setaffinity(0, sizeof set, &set) == 0) {
      report.cpu_affinity = options.cpu_affinity;
    } else {
      warn(report, log, "CPU affinity refused (" + errno_text(errno) + "); running on the inherited CPU set");
    }
  }

  if (options.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      report.memory_locked = true;
    } else {
      warn(report, log, "mlockall refused (" + errno_text(errno) + "); memory is not locked");
    }
  }

  if (options.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = options.fifo_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &param) == 0) {
      report.fifo_priority = options.fifo_priority;
    } else {
      warn(report, log, "SCHED_FIFO " + std::to_string(options.fifo_priority) + " refused (" + errno_text(errno) +
                            "); staying on SCHED_OTHER");
    }
  }

  if (options.hold_cpu_dma_latency_zero) {
    std::string error;
    if (hold_dma_latency_zero(error)) {
      report.cpu_dma_latency_zero = true;
    } else {
      warn(report, log, "/dev/cpu_dma_latency refused (" + error + "); CPU idle states unchanged");
    }
  }
  return report;
}

void release_cpu_dma_latency() noexcept {
  const std::lock_guard lock(dma_latency_mutex);
  if (dma_latency_fd >= 0) {
    close(dma_latency_fd);
    dma_latency_fd = -1;
  }
}

bool make_current_thread_background(const std::vector<int>& control_cpus) noexcept {
  const sched_param normal{};
  bool ok = pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal) == 0;
  if (control_cpus.empty()) return ok;  // not pinned: the thread keeps the process's CPUs
  // The CPUs the process was allowed before it pinned its control threads, minus those.
  cpu_set_t allowed;
  {
    const std::lock_guard lock(inherited_affinity_mutex);
    if (!inherited_affinity_saved) return ok;  // apply_realtime_options() never ran: nothing was pinned
    allowed = inherited_affinity;
  }
  for (int cpu : control_cpus) {
    if (cpu >= 0 && cpu < CPU_SETSIZE) CPU_CLR(cpu, &allowed);
  }
  if (CPU_COUNT(&allowed) == 0) return ok;  // nowhere else to go: share the control CPUs
  ok = pthread_setaffinity_np(pthread_self(), sizeof allowed, &allowed) == 0 && ok;
  return ok;
}

std::string describe(const RealtimeReport& report) {
  std::string line = "fifo=";
  line += report.fifo_priority > 0 ? std::to_string(report.fifo_priority) : std::string{"off"};
  line += " cpus=";
  if (report.cpu_affinity.empty()) {
    line += "all";
  }
  for (std::size_t i = 0; i < report.cpu_affinity.size(); ++i) {
    if (i > 0) {
      line += ',';
    }
    line += std::to_string(report.cpu_affinity[i]);
  }
  line += report.memory_locked ? " mlock=on" : " mlock=off";
  line += report.cpu_dma_latency_zero ? " dma_latency=0us" : " dma_latency=default";
  return line;
}

}  // namespace exo::rt
