#pragma once
/// CDR encoding of exo's wire types without Fast DDS (Fast CDR only), exactly as their generated
/// TopicDataTypes put them on the wire: the 4-byte encapsulation header (CDR, this host's byte
/// order) and the body. For what the monitor records itself (the peers' statuses it used) and for
/// decoding a recording.

#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

namespace exo {

template <class T>
std::vector<std::byte> cdr_encode(const T& sample) {
  std::vector<std::byte> bytes(T::getMaxCdrSerializedSize() + 4);
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(bytes.data()), bytes.size());
  eprosima::fastcdr::Cdr ser(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  ser.serialize_encapsulation();
  sample.serialize(ser);
  bytes.resize(ser.getSerializedDataLength());
  return bytes;
}

/// Decodes one sample; throws std::runtime_error naming `what` if the bytes are not a whole one.
template <class T>
T cdr_decode(std::span<const std::byte> bytes, const std::string& what) {
  T sample;
  // Fast CDR reads from a non-const buffer but does not write to it.
  eprosima::fastcdr::FastBuffer buffer(const_cast<char*>(reinterpret_cast<const char*>(bytes.data())), bytes.size());
  eprosima::fastcdr::Cdr deser(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  try {
    deser.read_encapsulation();
    sample.deserialize(deser);
  } catch (const eprosima::fastcdr::exception::Exception& e) {
    throw std::runtime_error(what + ": not a whole CDR sample of its type (" + std::string(e.what()) + ")");
  }
  return sample;
}

}  // namespace exo
