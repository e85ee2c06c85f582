#pragma once
/// The one closed-loop core (docs/design.md, "Step order"). Every run mode steps the same three
/// nodes in the same order per sample k, so that the in-process simulator and the distributed
/// processes compute identical numbers:
///
///   1. plant:      y_k, truth and u_{k−1} = PlantSimulation::sample()          (t_k = k·Ts)
///   2. observer:   estimate_k = ObserverNode::step({y_k, u_{k−1}})            (cascade and/or EKF)
///   3. controller: u_k = SlidingModeController::step(t_k, y_k, feedback estimate_k)
///   4. plant:      PlantSimulation::advance(u_k) over [t_k, t_{k+1}] (zero-order hold)
///
/// The distributed processes run exactly nodes 1+4 (exo-plant), 2 (exo-observer) and 3
/// (exo-controller) and exchange their inputs and outputs over DDS.

#include <cstdint>

#include "ekf/extended_kalman_filter.h"
#include "load_observer/cascade_observer.h"
#include "model/signals.h"
#include "plant_simulation/plant_simulation.h"
#include "scenario/scenario.h"
#include "sliding_mode_control/sliding_mode_controller.h"

namespace exo {

/// The observers a scenario runs: the cascade and/or the EKF, one of them feeding the controller.
class ObserverNode {
 public:
  struct State {
    CascadeObserver::State cascade;
    ExtendedKalmanFilter::State ekf;
  };
  struct Output {
    StateEstimate feedback;   ///< the estimate the controller uses
    StateEstimate cascade;    ///< valid if runs_cascade()
    StateEstimate ekf;        ///< valid if runs_ekf()
  };

  explicit ObserverNode(const Scenario& scenario);
  [[nodiscard]] State initial_state() const noexcept;
  Output step(const ObserverInput& input, State& state) const noexcept;

  [[nodiscard]] bool runs_cascade() const noexcept { return selection_.run_cascade; }
  [[nodiscard]] bool runs_ekf() const noexcept { return selection_.run_ekf; }
  [[nodiscard]] ObserverKind feedback_kind() const noexcept { return selection_.feedback; }

 private:
  ObserverSelection selection_;
  CascadeObserver cascade_;
  ExtendedKalmanFilter ekf_;
};

/// Everything one sample of a run produced: what exo-sim logs and what the monitor rebuilds from DDS.
struct SampleRecord {
  std::uint64_t k = 0;
  double t_s = 0.0;
  PlantSample plant;          ///< truth, y_k, d(t_k), u_{k−1}
  ObserverNode::Output observer;
  ControlOutput control;      ///< u_k, s_k and the reference at t_k
};

/// Builds the controller of a scenario (nominal model, gains, references).
SlidingModeController make_controller(const Scenario& scenario);
/// Builds the plant of a scenario.
PlantSimulation make_plant(const Scenario& scenario);

/// The in-process loop: steps all nodes per sample in the order above. `step()` allocates nothing.
class ClosedLoop {
 public:
  explicit ClosedLoop(const Scenario& scenario);

  /// Runs sample k = next index and advances the plant to t_{k+1}.
  SampleRecord step() noexcept;
  [[nodiscard]] bool finished() const noexcept { return plant_state_.k >= sample_count_; }
  [[nodiscard]] std::uint64_t sample_count() const noexcept { return sample_count_; }
  [[nodiscard]] const ObserverNode& observers() const noexcept { return observer_; }

 private:
  PlantSimulation plant_;
  ObserverNode observer_;
  SlidingModeController controller_;
  PlantSimulation::State plant_state_;
  ObserverNode::State observer_state_;
  std::uint64_t sample_count_;
};

}  // namespace exo
