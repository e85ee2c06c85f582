#pragma once
/// A bounded single-producer single-consumer queue: lock-free, and allocation-free after
/// construction (the slots are allocated once). Hands records from a control thread to a
/// low-priority thread (or from a DDS listener to a loop) without ever making the producer wait:
/// a full ring refuses the push and the producer decides (drop and count, or retry).
/// T must be default-constructible and copy-assignable without allocating (plain IDL structs are).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <stdexcept>

namespace exo {

template <typename T>
class SpscRing {
 public:
  /// `capacity` slots, a power of two (so the index wraps with a mask).
  explicit SpscRing(std::size_t capacity) : mask_(capacity - 1), slots_(std::make_unique<T[]>(capacity)) {
    if (capacity < 2 || (capacity & (capacity - 1)) != 0) {
      throw std::invalid_argument("SpscRing capacity must be a power of two >= 2");
    }
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  /// Producer thread only. False (nothing changed) if the ring is full.
  bool try_push(const T& value) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) > mask_) return false;
    slots_[head & mask_] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer thread only. False if the ring is empty.
  bool try_pop(T& out) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Either thread; exact only when the other one is quiet.
  [[nodiscard]] std::size_t size() const noexcept {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire));
  }
  [[nodiscard]] std::size_t capacity() const noexcept { return mask_ + 1; }

 private:
  // Producer and consumer indices on separate cache lines: no false sharing between the threads.
  alignas(64) std::atomic<std::uint64_t> head_{0};  ///< next slot to write (producer)
  alignas(64) std::atomic<std::uint64_t> tail_{0};  ///< next slot to read (consumer)
  alignas(64) const std::uint64_t mask_;            // read-only after construction: a line of its own
  std::unique_ptr<T[]> slots_;
};

}  // namespace exo
