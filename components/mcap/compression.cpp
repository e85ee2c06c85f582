#include "mcap/compression.h"

#include <stdexcept>

#ifdef EXO_MCAP_HAVE_ZSTD
#include <zstd.h>
#endif
#ifdef EXO_MCAP_HAVE_LZ4
#include <lz4frame.h>
#endif

namespace exo::mcap {
namespace {
#ifdef EXO_MCAP_HAVE_ZSTD
// zstd level 3 (its default): on a real run here 310 000 records/s (170 MB/s of samples in) on one
// core, half the size of series.csv (scripts/benchmark.sh --live).
constexpr int kZstdLevel = 3;
#endif
#ifdef EXO_MCAP_HAVE_LZ4
// Independent blocks: LZ4F_compressFrame then needs no heap buffer for the window of linked
// blocks (it works on the stack), at the cost of a slightly lower ratio. The frame states its
// content size.
LZ4F_preferences_t lz4_preferences() {
  LZ4F_preferences_t preferences{};
  preferences.frameInfo.blockMode = LZ4F_blockIndependent;
  preferences.frameInfo.contentSize = 1;  // any non-zero value: LZ4F_compressFrame fills in the size
  return preferences;
}
#endif
}  // namespace

struct ChunkCompressor::Contexts {
#ifdef EXO_MCAP_HAVE_ZSTD
  ZSTD_CCtx* zstd = nullptr;
#endif
};

bool compression_available(Compression compression) noexcept {
  switch (compression) {
    case Compression::none: return true;
    case Compression::zstd:
#ifdef EXO_MCAP_HAVE_ZSTD
      return true;
#else
      return false;
#endif
    case Compression::lz4:
#ifdef EXO_MCAP_HAVE_LZ4
      return true;
#else
      return false;
#endif
  }
  return false;
}

ChunkCompressor::ChunkCompressor(Compression compression)
    : compression_(compression), contexts_(std::make_unique<Contexts>()) {
  if (!compression_available(compression)) {
    throw std::invalid_argument("MCAP compression \"" + std::string(compression_name(compression)) +
                                "\" is not available: exo was built without lib" +
                                std::string(compression_name(compression)) +
                                " (install its -dev package and reconfigure)");
  }
#ifdef EXO_MCAP_HAVE_ZSTD
  if (compression == Compression::zstd) {
    contexts_->zstd = ZSTD_createCCtx();
    if (contexts_->zstd == nullptr) throw std::runtime_error("cannot create a zstd compression context");
    ZSTD_CCtx_setParameter(contexts_->zstd, ZSTD_c_compressionLevel, kZstdLevel);
    // The frame states its content size; readers may preallocate from it.
    ZSTD_CCtx_setParameter(contexts_->zstd, ZSTD_c_contentSizeFlag, 1);
  }
#endif
}

ChunkCompressor::~ChunkCompressor() {
#ifdef EXO_MCAP_HAVE_ZSTD
  if (contexts_->zstd != nullptr) ZSTD_freeCCtx(contexts_->zstd);
#endif
}

std::size_t ChunkCompressor::bound(std::size_t input_size) const noexcept {
  switch (compression_) {
    case Compression::none: return input_size;
    case Compression::zstd:
#ifdef EXO_MCAP_HAVE_ZSTD
      return ZSTD_compressBound(input_size);
#else
      break;
#endif
    case Compression::lz4:
#ifdef EXO_MCAP_HAVE_LZ4
      {
        const LZ4F_preferences_t preferences = lz4_preferences();
        return LZ4F_compressFrameBound(input_size, &preferences);
      }
#else
      break;
#endif
  }
  return input_size;
}

bool ChunkCompressor::compress(std::span<const std::byte> input, std::vector<std::byte>& output,
                               std::string& error) {
  output.resize(bound(input.size()));
  switch (compression_) {
    case Compression::none:
      output.assign(input.begin(), input.end());
      return true;
    case Compression::zstd: {
#ifdef EXO_MCAP_HAVE_ZSTD
      const std::size_t written =
          ZSTD_compress2(contexts_->zstd, output.data(), output.size(), input.data(), input.size());
      if (ZSTD_isError(written) != 0) {
        error = std::string("zstd compression failed: ") + ZSTD_getErrorName(written);
        return false;
      }
      output.resize(written);
      return true;
#else
      break;
#endif
    }
    case Compression::lz4: {
#ifdef EXO_MCAP_HAVE_LZ4
      const LZ4F_preferences_t preferences = lz4_preferences();
      const std::size_t written =
          LZ4F_compressFrame(output.data(), output.size(), input.data(), input.size(), &preferences);
      if (LZ4F_isError(written) != 0) {
        error = std::string("lz4 compression failed: ") + LZ4F_getErrorName(written);
        return false;
      }
      output.resize(written);
      return true;
#else
      break;
#endif
    }
  }
  error = "MCAP compression \"" + std::string(compression_name(compression_)) + "\" is not available";
  return false;
}

bool decompressed_size_plausible(Compression compression, std::span<const std::byte> input,
                                 std::uint64_t expected_size, std::string& error) {
  switch (compression) {
    case Compression::none:
      if (input.size() == expected_size) return true;
      error = "uncompressed chunk holds " + std::to_string(input.size()) + " bytes, its header says " +
              std::to_string(expected_size);
      return false;
    case Compression::zstd: {
#ifdef EXO_MCAP_HAVE_ZSTD
      const unsigned long long stated = ZSTD_getFrameContentSize(input.data(), input.size());
      if (stated == ZSTD_CONTENTSIZE_ERROR) {
        error = "the chunk's records are not a zstd frame";
        return false;
      }
      if (stated != ZSTD_CONTENTSIZE_UNKNOWN && stated != expected_size) {
        error = "the zstd frame holds " + std::to_string(stated) + " bytes, the chunk header says " +
                std::to_string(expected_size);
        return false;
      }
#endif
      return true;
    }
    case Compression::lz4: {
#ifdef EXO_MCAP_HAVE_LZ4
      // lz4 cannot compress better than about 255:1 (a match length byte per 255 bytes).
      if (expected_size / 255 > input.size() + 64) {
        error = "an lz4 frame of " + std::to_string(input.size()) + " bytes cannot hold the " +
                std::to_string(expected_size) + " bytes the chunk header says";
        return false;
      }
#endif
      return true;
    }
  }
  return true;
}

bool decompress(Compression compression, std::span<const std::byte> input, std::span<std::byte> output,
                std::string& error) {
  switch (compression) {
    case Compression::none:
      if (input.size() != output.size()) {
        error = "uncompressed chunk holds " + std::to_string(input.size()) + " bytes, its header says " +
                std::to_string(output.size());
        return false;
      }
      std::copy(input.begin(), input.end(), output.begin());
      return true;
    case Compression::zstd: {
#ifdef EXO_MCAP_HAVE_ZSTD
      const std::size_t written = ZSTD_decompress(output.data(), output.size(), input.data(), input.size());
      if (ZSTD_isError(written) != 0) {
        error = std::string("zstd decompression failed: ") + ZSTD_getErrorName(written);
        return false;
      }
      if (written != output.size()) {
        error = "zstd chunk decompressed to " + std::to_string(written) + " bytes, its header says " +
                std::to_string(output.size());
        return false;
      }
      return true;
#else
      break;
#endif
    }
    case Compression::lz4: {
#ifdef EXO_MCAP_HAVE_LZ4
      LZ4F_dctx* context = nullptr;
      if (LZ4F_isError(LZ4F_createDecompressionContext(&context, LZ4F_VERSION)) != 0) {
        error = "cannot create an lz4 decompression context";
        return false;
      }
      std::size_t in_offset = 0;
      std::size_t out_offset = 0;
      std::size_t hint = 1;
      // A frame ends when LZ4F_decompress returns 0; running out of input or output first is corrupt.
      while (hint != 0) {
        std::size_t in_size = input.size() - in_offset;
        std::size_t out_size = output.size() - out_offset;
        hint = LZ4F_decompress(context, output.data() + out_offset, &out_size, input.data() + in_offset,
                               &in_size, nullptr);
        if (LZ4F_isError(hint) != 0) {
          error = std::string("lz4 decompression failed: ") + LZ4F_getErrorName(hint);
          LZ4F_freeDecompressionContext(context);
          return false;
        }
        in_offset += in_size;
        out_offset += out_size;
        if (hint != 0 && in_size == 0 && out_size == 0) {
          error = "lz4 chunk ends before its frame does (or decompresses past " +
                  std::to_string(output.size()) + " bytes)";
          LZ4F_freeDecompressionContext(context);
          return false;
        }
      }
      LZ4F_freeDecompressionContext(context);
      if (out_offset != output.size()) {
        error = "lz4 chunk decompressed to " + std::to_string(out_offset) + " bytes, its header says " +
                std::to_string(output.size());
        return false;
      }
      return true;
#else
      break;
#endif
    }
  }
  error = "MCAP compression \"" + std::string(compression_name(compression)) +
          "\" is not available: exo was built without its library";
  return false;
}

}  // namespace exo::mcap
