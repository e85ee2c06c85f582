#pragma once
/// The hand-off from the producer (exo-monitor's intake) to the live server's io thread: a bounded
/// ring of fixed-size slots, all allocated in the constructor. push() copies one sample into the
/// next free slot and never blocks on the consumer or allocates; when the ring is full it refuses
/// the sample (the caller counts it). Producers serialize among themselves on a spin flag held
/// only for one copy of at most max_payload_bytes; the single consumer (the io thread) never takes
/// it, so a slow consumer cannot hold a producer. Head and tail are the usual single-producer /
/// single-consumer indices (acquire/release).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <stdexcept>

namespace exo::live {

class SampleIntake {
 public:
  struct Sample {
    std::uint32_t channel = 0;
    std::uint64_t timestamp_ns = 0;
    std::span<const std::byte> payload;  ///< valid until the next pop()
  };

  /// Throws std::invalid_argument naming capacity_samples or max_payload_bytes if either is 0.
  SampleIntake(std::size_t capacity_samples, std::size_t max_payload_bytes)
      : capacity_(capacity_samples), max_payload_bytes_(max_payload_bytes) {
    if (capacity_samples == 0) throw std::invalid_argument("SampleIntake: capacity_samples must be > 0");
    if (max_payload_bytes == 0) throw std::invalid_argument("SampleIntake: max_payload_bytes must be > 0");
    slots_ = std::make_unique<Slot[]>(capacity_);
    bytes_ = std::make_unique<std::byte[]>(capacity_ * max_payload_bytes_);
  }

  /// Copies the sample in; false if the ring is full or the payload is longer than
  /// max_payload_bytes. Lock-free against the consumer; wait-free with one producer.
  bool push(std::uint32_t channel, std::uint64_t timestamp_ns, std::span<const std::byte> payload) noexcept {
    if (payload.size() > max_payload_bytes_) return false;
    while (producer_flag_.test_and_set(std::memory_order_acquire)) {
    }
    const std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    bool pushed = false;
    if (head - tail < capacity_) {
      const std::size_t index = head % capacity_;
      Slot& slot = slots_[index];
      slot.channel = channel;
      slot.timestamp_ns = timestamp_ns;
      slot.size = payload.size();
      if (!payload.empty()) std::memcpy(bytes_.get() + index * max_payload_bytes_, payload.data(), payload.size());
      head_.store(head + 1, std::memory_order_release);
      pushed = true;
    }
    producer_flag_.clear(std::memory_order_release);
    return pushed;
  }

  /// Consumer side: the oldest sample, if any; its payload stays valid until the next pop().
  bool pop(Sample& out) noexcept {
    if (pending_release_) {
      tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
      pending_release_ = false;
    }
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    const std::size_t index = tail % capacity_;
    const Slot& slot = slots_[index];
    out.channel = slot.channel;
    out.timestamp_ns = slot.timestamp_ns;
    out.payload = std::span<const std::byte>(bytes_.get() + index * max_payload_bytes_, slot.size);
    pending_release_ = true;  // the slot is handed back on the next pop(), once the caller is done with it
    return true;
  }

  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] std::size_t max_payload_bytes() const noexcept { return max_payload_bytes_; }

 private:
  struct Slot {
    std::uint32_t channel = 0;
    std::uint64_t timestamp_ns = 0;
    std::size_t size = 0;
  };

  std::size_t capacity_;
  std::size_t max_payload_bytes_;
  std::unique_ptr<Slot[]> slots_;
  std::unique_ptr<std::byte[]> bytes_;
  std::atomic_flag producer_flag_ = ATOMIC_FLAG_INIT;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
  bool pending_release_ = false;  // consumer-only
};

}  // namespace exo::live
