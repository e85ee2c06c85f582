#pragma once
/// A single-writer "latest value" slot (a seqlock): the writer never waits, a reader retries only
/// while a write is in progress. Lock-free and allocation-free, for handing the latest DDS sample
/// from a listener thread to a loop thread, which polls it (at its own tick; nobody sleeps on it).
/// T must be trivially copyable.

#include <atomic>
#include <cstdint>
#include <cstring>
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

 private:
  std::atomic<std::uint64_t> sequence_{0};
  T value_{};
};

}  // namespace exo
