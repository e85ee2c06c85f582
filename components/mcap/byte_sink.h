#pragma once
/// Where an MCAP writer's bytes go: a file, or memory for tests. A sink reports a failed write by
/// returning false and says why in error(); the writer stops at the first failure.

#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

namespace exo::mcap {

class ByteSink {
 public:
  virtual ~ByteSink() = default;
  /// Appends `size` bytes; false if they could not all be written (error() then says why).
  virtual bool write(const std::byte* data, std::size_t size) = 0;
  /// Why the last write failed; empty while every write succeeded.
  [[nodiscard]] virtual std::string error() const = 0;
};

/// Writes to a file through stdio's buffer. Throws std::runtime_error naming the file if it cannot
/// be created; a failed write or close is an error() naming the file and errno's text.
class FileByteSink final : public ByteSink {
 public:
  explicit FileByteSink(std::string path);
  ~FileByteSink() override;
  FileByteSink(const FileByteSink&) = delete;
  FileByteSink& operator=(const FileByteSink&) = delete;

  bool write(const std::byte* data, std::size_t size) override;
  [[nodiscard]] std::string error() const override { return error_; }
  /// Flushes and closes the file; false (with error()) if the flush or close failed. Idempotent.
  bool close();
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string error_;
};

/// Collects the bytes in memory. `fail_after_bytes` makes every write that would go past that many
/// bytes fail (writing nothing), so tests can exercise the writer's error path.
class MemoryByteSink final : public ByteSink {
 public:
  explicit MemoryByteSink(std::size_t fail_after_bytes = static_cast<std::size_t>(-1))
      : fail_after_bytes_(fail_after_bytes) {}

  bool write(const std::byte* data, std::size_t size) override;
  [[nodiscard]] std::string error() const override { return error_; }
  [[nodiscard]] const std::vector<std::byte>& bytes() const { return bytes_; }

 private:
  std::vector<std::byte> bytes_;
  std::size_t fail_after_bytes_;
  std::string error_;
};

}  // namespace exo::mcap
