#include "simulator/simulator.h"

#include <chrono>
#include <optional>

#include "closed_loop/closed_loop.h"
#include "closed_loop/run_metrics.h"
#include "run_output/run_output.h"
#include "scenario/scenario_loader.h"

namespace exo {

SimulationResult run_simulation(const Scenario& scenario, const SimulationOptions& options) {
  ClosedLoop loop(scenario);
  RunMetrics metrics(scenario);
  std::optional<RunCsvWriter> csv;
  if (options.write_series) csv.emplace(options.run_folder / "series.csv", scenario);
  write_file_atomically(options.run_folder / "scenario.yaml", scenario_to_yaml(scenario));

  SimulationResult result;
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t n = loop.sample_count();
  while (!loop.finished()) {
    if (options.stop != nullptr && options.stop->load(std::memory_order_relaxed)) {
      result.interrupted = true;
      break;
    }
    const SampleRecord record = loop.step();
    metrics.add(record);
    if (csv) csv->write(record);
    ++result.samples;
    if (options.progress && result.samples % options.progress_every == 0) options.progress(result.samples, n);
  }
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (csv) csv->close();

  result.summary["tool"] = "exo-sim";
  result.summary["mode"] = "in-process";
  result.summary["scenario"] = scenario_json(scenario);
  result.summary["metrics"] = metrics_json(metrics);
  result.summary["interrupted"] = result.interrupted;
  result.summary["samples"] = result.samples;
  result.summary["wall_time_s"] = result.wall_time_s;
  result.summary["simulated_seconds_per_wall_second"] =
      result.wall_time_s > 0.0 ? static_cast<double>(result.samples) * scenario.sample_period_s() / result.wall_time_s : 0.0;
  write_file_atomically(options.run_folder / "summary.json", result.summary.dump(2) + "\n");
  return result;
}

}  // namespace exo
