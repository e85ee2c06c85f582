// MCAP write throughput for a SampleLog-sized record (1.2 kB: 150 doubles), uncompressed, zstd and
// lz4, next to a baseline in the same run: the same 150 values as a CSV text line with fmt (the
// shortest exact form, as the run folder's CSV files are written). Both go to a sink that
// discards the bytes, so the figures are the CPU cost of encoding, CRCs and compression.
// Run: build/release/bin/exo-mcap-benchmark  (records/s = items_per_second; MB/s = bytes_per_second
// of record payload; out_bytes_per_record = what reaches the file per record).
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "mcap/mcap_writer.h"

namespace {

constexpr std::size_t kValuesPerRecord = 150;  // 150 doubles = 1200 bytes
constexpr std::size_t kRecordBytes = kValuesPerRecord * sizeof(double);
constexpr std::size_t kDistinctRecords = 4096;

/// Smooth signals at 1 kHz (time, angles, rates, torques, estimates): what a sample log carries,
/// so the compression figures are not those of random bytes or of zeros.
std::vector<std::array<double, kValuesPerRecord>> sample_records() {
  std::vector<std::array<double, kValuesPerRecord>> records(kDistinctRecords);
  for (std::size_t k = 0; k < kDistinctRecords; ++k) {
    const double t_s = 1e-3 * static_cast<double>(k);
    records[k][0] = t_s;
    for (std::size_t i = 1; i < kValuesPerRecord; ++i) {
      const double frequency_hz = 0.3 + 0.05 * static_cast<double>(i);
      records[k][i] = (1.0 + 0.1 * static_cast<double>(i)) * std::sin(2.0 * M_PI * frequency_hz * t_s + static_cast<double>(i));
    }
  }
  return records;
}

class DiscardingSink final : public exo::mcap::ByteSink {
 public:
  bool write(const std::byte*, std::size_t size) override {
    bytes_ += size;
    return true;
  }
  [[nodiscard]] std::string error() const override { return {}; }
  [[nodiscard]] std::uint64_t bytes() const { return bytes_; }

 private:
  std::uint64_t bytes_ = 0;
};

void BM_McapWrite(benchmark::State& state) {
  const auto compression = static_cast<exo::mcap::Compression>(state.range(0));
  if (!exo::mcap::compression_available(compression)) {
    state.SkipWithError("compression not built in");
    return;
  }
  const auto records = sample_records();
  DiscardingSink sink;
  exo::mcap::WriterOptions options;
  options.compression = compression;
  exo::mcap::McapWriter writer(sink, options);
  const std::uint16_t channel = writer.add_channel(0, "/exo/sample_log", "exo-raw-doubles");
  std::uint64_t k = 0;
  for (auto _ : state) {
    const auto& record = records[k % kDistinctRecords];
    const std::uint64_t log_time_ns = 1'000'000 * k;
    const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(record.data()), kRecordBytes);
    if (!writer.write_message(channel, static_cast<std::uint32_t>(k), log_time_ns, log_time_ns, bytes)) {
      state.SkipWithError(writer.error().c_str());
      break;
    }
    ++k;
  }
  if (!writer.finish()) state.SkipWithError(writer.error().c_str());
  state.SetItemsProcessed(static_cast<std::int64_t>(k));
  state.SetBytesProcessed(static_cast<std::int64_t>(k * kRecordBytes));
  state.counters["out_bytes_per_record"] = k > 0 ? static_cast<double>(sink.bytes()) / static_cast<double>(k) : 0.0;
  state.SetLabel(compression == exo::mcap::Compression::none ? "mcap none"
                                                             : "mcap " + std::string(compression_name(compression)));
}
BENCHMARK(BM_McapWrite)
    ->Arg(static_cast<int>(exo::mcap::Compression::none))
    ->Arg(static_cast<int>(exo::mcap::Compression::zstd))
    ->Arg(static_cast<int>(exo::mcap::Compression::lz4));

// Baseline: the same values as one CSV line each, formatted with fmt into a 1 MiB buffer that is
// handed to the same kind of discarding sink when full.
void BM_CsvLineWrite(benchmark::State& state) {
  const auto records = sample_records();
  DiscardingSink sink;
  fmt::memory_buffer buffer;
  buffer.reserve(std::size_t{1} << 21);
  std::uint64_t k = 0;
  for (auto _ : state) {
    const auto& record = records[k % kDistinctRecords];
    fmt::format_to(std::back_inserter(buffer), "{}", k);
    for (const double value : record) fmt::format_to(std::back_inserter(buffer), ",{}", value);
    buffer.push_back('\n');
    if (buffer.size() >= (std::size_t{1} << 20)) {
      if (!sink.write(reinterpret_cast<const std::byte*>(buffer.data()), buffer.size())) state.SkipWithError("sink");
      buffer.clear();
    }
    ++k;
  }
  if (!sink.write(reinterpret_cast<const std::byte*>(buffer.data()), buffer.size())) state.SkipWithError("sink");
  state.SetItemsProcessed(static_cast<std::int64_t>(k));
  state.SetBytesProcessed(static_cast<std::int64_t>(k * kRecordBytes));
  state.counters["out_bytes_per_record"] = k > 0 ? static_cast<double>(sink.bytes()) / static_cast<double>(k) : 0.0;
  state.SetLabel("csv text (fmt)");
}
BENCHMARK(BM_CsvLineWrite);

}  // namespace

BENCHMARK_MAIN();
