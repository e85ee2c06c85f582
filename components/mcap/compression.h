#pragma once
/// Chunk compression for MCAP: zstd and lz4 frames through libzstd and liblz4 when exo_mcap was
/// built with them (compression_available() says which). Compression::none is always available.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mcap/mcap_format.h"

namespace exo::mcap {

/// True if this build can compress and decompress `compression` (always true for none).
bool compression_available(Compression compression) noexcept;

/// Compresses chunks with one algorithm, keeping its context between chunks so steady-state
/// compression does not allocate (the zstd context is created once; lz4's frame compressor works
/// on the stack).
class ChunkCompressor {
 public:
  /// Throws std::invalid_argument if `compression` is not available in this build.
  explicit ChunkCompressor(Compression compression);
  ~ChunkCompressor();
  ChunkCompressor(const ChunkCompressor&) = delete;
  ChunkCompressor& operator=(const ChunkCompressor&) = delete;

  /// Upper bound of the compressed size of `input_size` bytes.
  [[nodiscard]] std::size_t bound(std::size_t input_size) const noexcept;
  /// Compresses `input` into `output` (resized to the compressed size, so it allocates only when
  /// its capacity is below bound(input.size())). False with `error` set on a library failure.
  bool compress(std::span<const std::byte> input, std::vector<std::byte>& output, std::string& error);

 private:
  struct Contexts;
  Compression compression_;
  std::unique_ptr<Contexts> contexts_;
};

/// Before allocating for a chunk: false with `error` set if `input` cannot decompress to
/// `expected_size` bytes (a zstd or lz4 frame that states another content size, or an lz4 frame too
/// small for that size at lz4's largest ratio).
bool decompressed_size_plausible(Compression compression, std::span<const std::byte> input,
                                 std::uint64_t expected_size, std::string& error);

/// Decompresses `input` into `output`, which must come out exactly `output.size()` bytes long.
/// False with `error` set if the data is corrupt, of another size, or the algorithm is unavailable.
bool decompress(Compression compression, std::span<const std::byte> input, std::span<std::byte> output,
                std::string& error);

}  // namespace exo::mcap
