#pragma once
/// The bytes of a sample as they came off the wire, for a recorder (exo-monitor's run.mcap).
///
/// WireCapturing<PubSubType> is the generated TopicDataType with one addition: before it decodes a
/// sample, it keeps the serialized payload (the 4-byte CDR encapsulation header and the body,
/// untouched) in a buffer of the calling thread. A Reader<T, WireCapturing<...>> callback runs on
/// that thread right after the decode, so there captured_wire_bytes() is exactly that sample's
/// payload. The type keeps its name, so it matches every writer of the plain type.
/// dispatched_source_timestamp_ns() is the writer's source timestamp (its wall clock at write, in
/// ns since the epoch) of the sample being dispatched, for every Reader callback.

#include <cstddef>
#include <cstdint>
#include <span>

#include <fastdds/rtps/common/SerializedPayload.h>

namespace exo::dds {

/// The payload of the sample being dispatched on this thread, as its WireCapturing decode kept it;
/// empty if it was not decoded (a plain type over data-sharing is copied as it is) or could not be
/// kept (no memory).
[[nodiscard]] std::span<const std::byte> captured_wire_bytes() noexcept;
/// The source timestamp of the sample whose Reader callback runs on this thread; 0 outside one.
[[nodiscard]] std::int64_t dispatched_source_timestamp_ns() noexcept;

namespace detail {
void capture_wire_bytes(const unsigned char* data, std::size_t size) noexcept;
void forget_captured_wire_bytes() noexcept;
void set_dispatched_source_timestamp_ns(std::int64_t ns) noexcept;
}  // namespace detail

template <class PubSubType>
class WireCapturing final : public PubSubType {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    detail::capture_wire_bytes(payload->data, payload->length);
    return PubSubType::deserialize(payload, data);
  }
};

}  // namespace exo::dds
