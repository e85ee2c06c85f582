// Costs of the control path's pieces, measured with Google Benchmark:
//  - one observer + controller step (what exo-observer and exo-controller do per sample),
//  - one plant sample period (sample + 10 RK4 substeps: exo-plant's work per tick),
//  - the whole in-process loop, reported as simulated seconds per wall second,
// and a baseline in the same run (one bare model evaluation) so figures can be read as ratios.
#include <benchmark/benchmark.h>

#include "closed_loop/closed_loop.h"
#include "model/model.h"
#include "scenario/scenario_loader.h"

namespace {

exo::Scenario nominal() { return exo::load_scenario(EXO_SOURCE_DIR "/scenarios/nominal.yaml"); }

// Baseline: one evaluation of the model's affine dynamics (M, C, G, M⁻¹).
void BM_ModelAffineDynamics(benchmark::State& state) {
  const exo::ModelParameters p;
  exo::Vec4 x(0.1, 0.2, 0.3, 0.4);
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(exo::affine_dynamics(p, x));
  }
}
BENCHMARK(BM_ModelAffineDynamics);

void BM_ObserverAndControllerStep(benchmark::State& state) {
  exo::Scenario s = nominal();
  s.observers.run_ekf = state.range(0) != 0;
  const exo::ObserverNode observer(s);
  const exo::SlidingModeController controller = exo::make_controller(s);
  auto obs_state = observer.initial_state();
  exo::ObserverInput in;
  in.measured_angles_rad = {0.1, 0.1};
  double t = 0.0;
  for (auto _ : state) {
    const auto out = observer.step(in, obs_state);
    const auto control = controller.step(t, in.measured_angles_rad, out.feedback);
    in.applied_torque_Nm = control.torque_Nm;
    in.measured_angles_rad(0) += 1e-6;
    t += 1e-3;
    benchmark::DoNotOptimize(control);
  }
  state.SetLabel(state.range(0) != 0 ? "cascade + EKF" : "cascade");
}
BENCHMARK(BM_ObserverAndControllerStep)->Arg(0)->Arg(1);

void BM_PlantSamplePeriod(benchmark::State& state) {
  const exo::Scenario s = nominal();
  const exo::PlantSimulation plant = exo::make_plant(s);
  auto plant_state = plant.initial_state();
  const exo::Vec2 torque(1.0, 0.5);
  for (auto _ : state) {
    benchmark::DoNotOptimize(plant.sample(plant_state));
    plant.advance(plant_state, torque);
    if (plant_state.k > 15000) plant_state = plant.initial_state();  // stay in the scenario's range
  }
  state.SetLabel("sample + 10 RK4 substeps");
}
BENCHMARK(BM_PlantSamplePeriod);

void BM_InProcessLoop(benchmark::State& state) {
  const exo::Scenario s = nominal();
  std::uint64_t samples = 0;
  for (auto _ : state) {
    exo::ClosedLoop loop(s);
    while (!loop.finished()) {
      benchmark::DoNotOptimize(loop.step());
      ++samples;
    }
  }
  // Simulated seconds per wall second = samples·Ts per second of iteration time.
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(static_cast<double>(samples) * s.sample_period_s(), benchmark::Counter::kIsRate);
  state.counters["samples_per_s"] = benchmark::Counter(static_cast<double>(samples), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_InProcessLoop)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
