#include "realtime/stop_signal.h"

#include <poll.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>

namespace exo::rt {

namespace {

std::atomic<bool> stop_flag{false};
std::atomic<int> stop_signal{0};
std::atomic<int> event_fd{-1};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "the signal handler needs lock-free atomics");

void notify_waiters() noexcept {
  const int fd = event_fd.load();
  if (fd >= 0) {
    const int saved_errno = errno;  // handlers must not clobber errno
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto written = write(fd, &one, sizeof one);
    errno = saved_errno;
  }
}

extern "C" void on_stop_signal(int signal_number) {
  stop_signal.store(signal_number);
  stop_flag.store(true);
  notify_waiters();
}

}  // namespace

void install_stop_signal_handlers() {
  static std::mutex install_mutex;
  const std::lock_guard lock(install_mutex);
  if (event_fd.load() < 0) {
    const int fd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    if (fd < 0) {
      throw std::runtime_error(std::string{"stop signal: eventfd failed: "} + std::strerror(errno));
    }
    event_fd.store(fd);
  }
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  for (const int signal_number : {SIGINT, SIGTERM}) {
    if (sigaction(signal_number, &action, nullptr) != 0) {
      throw std::runtime_error(std::string{"stop signal: sigaction failed: "} + std::strerror(errno));
    }
  }
}

bool stop_requested() noexcept { return stop_flag.load(std::memory_order_relaxed); }

void request_stop() noexcept {
  stop_flag.store(true);
  notify_waiters();
}

int stop_signal_number() noexcept { return stop_signal.load(); }

int stop_event_fd() noexcept { return event_fd.load(); }

bool wait_for_stop(std::chrono::nanoseconds timeout) noexcept {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (!stop_requested()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(give_up - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      return false;
    }
    const int fd = event_fd.load();
    if (fd < 0) {
      // Not installed: only request_stop() can end the wait; poll the flag every millisecond.
      usleep(1000);
      continue;
    }
    pollfd waiter{fd, POLLIN, 0};
    // Cap each wait so a request made between the flag check and poll() is seen promptly.
    poll(&waiter, 1, static_cast<int>(std::min<std::int64_t>(left.count() + 1, 100)));
  }
  return true;
}

void clear_stop_request() noexcept {
  stop_flag.store(false);
  stop_signal.store(0);
  const int fd = event_fd.load();
  if (fd >= 0) {
    std::uint64_t count = 0;
    [[maybe_unused]] const auto drained = read(fd, &count, sizeof count);
  }
}

}  // namespace exo::rt
