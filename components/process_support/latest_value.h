#pragma once
/// A single-writer "latest value" slot (a seqlock) with a futex to wait for the next store: the
/// writer never waits, a reader retries only while a write is in progress. Lock-free and
/// allocation-free, for handing the latest DDS sample from a listener thread to a loop thread.
/// T must be trivially copyable.

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <type_traits>

namespace exo {

template <typename T>
class LatestValue {
  static_assert(std::is_trivially_copyable_v<T>, "LatestValue<T> copies T byte-wise");

 public:
  /// Publishes a new value (one writer thread only).
  void store(const T& value) noexcept {
    const std::uint64_t s = sequence_.load(std::memory_order_relaxed);
    sequence_.store(s + 1, std::memory_order_relaxed);  // odd: write in progress
    std::atomic_thread_fence(std::memory_order_release);
    std::memcpy(&value_, &value, sizeof(T));
    sequence_.store(s + 2, std::memory_order_release);  // even: stable
    stores_.fetch_add(1, std::memory_order_acq_rel);
    if (waiters_.load(std::memory_order_acquire) != 0) {
      syscall(SYS_futex, futex_word(), FUTEX_WAKE_PRIVATE, INT32_MAX, nullptr, nullptr, 0);
    }
  }

  /// Copies the latest value into `out`; false if nothing was stored yet.
  bool load(T& out) const noexcept {
    for (;;) {
      const std::uint64_t before = sequence_.load(std::memory_order_acquire);
      if (before == 0) return false;
      if ((before & 1U) != 0) continue;
      std::memcpy(&out, &value_, sizeof(T));
      std::atomic_thread_fence(std::memory_order_acquire);
      if (sequence_.load(std::memory_order_relaxed) == before) return true;
    }
  }

  /// Count of completed stores (wraps), for wait_for_store().
  [[nodiscard]] std::uint32_t stores() const noexcept { return stores_.load(std::memory_order_acquire); }

  /// Waits (futex, no lock) until a store completes after `seen` = stores(), or `timeout_ns` passes.
  /// Returns true if there was a new store.
  bool wait_for_store(std::uint32_t seen, std::int64_t timeout_ns) const noexcept {
    const timespec timeout{static_cast<time_t>(timeout_ns / 1000000000), static_cast<long>(timeout_ns % 1000000000)};
    waiters_.fetch_add(1, std::memory_order_acq_rel);
    while (stores_.load(std::memory_order_acquire) == seen) {
      const long rc = syscall(SYS_futex, futex_word(), FUTEX_WAIT_PRIVATE, seen, &timeout, nullptr, 0);
      if (rc != 0 && errno == ETIMEDOUT) break;
    }
    waiters_.fetch_sub(1, std::memory_order_acq_rel);
    return stores_.load(std::memory_order_acquire) != seen;
  }

 private:
  std::uint32_t* futex_word() const noexcept {
    static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
    return reinterpret_cast<std::uint32_t*>(const_cast<std::atomic<std::uint32_t>*>(&stores_));
  }

  std::atomic<std::uint64_t> sequence_{0};
  std::atomic<std::uint32_t> stores_{0};
  mutable std::atomic<std::uint32_t> waiters_{0};
  T value_{};
};

}  // namespace exo
