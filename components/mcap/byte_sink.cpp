#include "mcap/byte_sink.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace exo::mcap {

FileByteSink::FileByteSink(std::string path) : path_(std::move(path)) {
  file_ = std::fopen(path_.c_str(), "wb");
  if (file_ == nullptr) {
    throw std::runtime_error("cannot create MCAP file " + path_ + ": " + std::strerror(errno));
  }
}

FileByteSink::~FileByteSink() {
  if (file_ != nullptr) std::fclose(file_);
}

bool FileByteSink::write(const std::byte* data, std::size_t size) {
  if (file_ == nullptr) {
    if (error_.empty()) error_ = path_ + ": write after the file was closed";
    return false;
  }
  if (std::fwrite(data, 1, size, file_) != size) {
    error_ = path_ + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

bool FileByteSink::close() {
  if (file_ == nullptr) return error_.empty();
  const bool flushed = std::fflush(file_) == 0;
  const int flush_errno = errno;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) {
    error_ = path_ + ": " + std::strerror(flushed ? errno : flush_errno) + " (closing)";
    return false;
  }
  return true;
}

bool MemoryByteSink::write(const std::byte* data, std::size_t size) {
  if (size > fail_after_bytes_ - bytes_.size()) {
    error_ = "memory sink refuses writes past " + std::to_string(fail_after_bytes_) + " bytes";
    return false;
  }
  bytes_.insert(bytes_.end(), data, data + size);
  return true;
}

}  // namespace exo::mcap
