#include "closed_loop/closed_loop.h"

namespace exo {

ObserverNode::ObserverNode(const Scenario& scenario)
    : selection_(scenario.observers),
      cascade_(scenario.nominal, scenario.cascade, scenario.sample_period_s()),
      ekf_(scenario.nominal, scenario.ekf, scenario.sample_period_s()) {}

ObserverNode::State ObserverNode::initial_state() const noexcept {
  return {cascade_.initial_state(), ekf_.initial_state()};
}

ObserverNode::Output ObserverNode::step(const ObserverInput& input, State& state) const noexcept {
  Output out;
  if (selection_.run_cascade) out.cascade = cascade_.step(input, state.cascade);
  if (selection_.run_ekf) out.ekf = ekf_.step(input, state.ekf);
  out.feedback = selection_.feedback == ObserverKind::ekf ? out.ekf : out.cascade;
  return out;
}

SlidingModeController make_controller(const Scenario& scenario) {
  return SlidingModeController(scenario.nominal, scenario.controller, scenario.reference);
}

PlantSimulation make_plant(const Scenario& scenario) {
  return PlantSimulation(scenario.plant, scenario.sample_period_s());
}

ClosedLoop::ClosedLoop(const Scenario& scenario)
    : plant_(make_plant(scenario)),
      observer_(scenario),
      controller_(make_controller(scenario)),
      plant_state_(plant_.initial_state()),
      observer_state_(observer_.initial_state()),
      sample_count_(scenario.sample_count()) {}

SampleRecord ClosedLoop::step() noexcept {
  SampleRecord record;
  record.plant = plant_.sample(plant_state_);
  record.k = record.plant.k;
  record.t_s = record.plant.t_s;
  record.observer =
      observer_.step({record.plant.measured_angles_rad, record.plant.applied_torque_Nm}, observer_state_);
  record.control = controller_.step(record.t_s, record.plant.measured_angles_rad, record.observer.feedback);
  plant_.advance(plant_state_, record.control.torque_Nm);
  return record;
}

}  // namespace exo
