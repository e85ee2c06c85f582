// exo-observer: turns every joint measurement y_k into the estimate for t_k (observer_core.h)
// and publishes it from the reader's listener (dds_node/reactive_node.h).
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "dds_node/reactive_node.h"
#include "dds_transport/participant.h"
#include "dds_transport/process_names.h"
#include "observer_core.h"
#include "process_support/exit_codes.h"
#include "scenario/scenario_loader.h"

int main(int argc, char** argv) {
  CLI::App app{"exo-observer: the cascade STD + ASTSMO (and/or the EKF) as a DDS process.\n"
               "Turns joint measurements into state and disturbance estimates."};
  exo::NodeOptions options;
  exo::add_node_options(app, options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints the message (or the help)
    return rc == 0 ? exo::exit_codes::finished : exo::exit_codes::bad_input;
  }

  try {
    const exo::Scenario scenario = exo::load_node_scenario(options);
    const exo::ReactiveNodeIdentity identity{exo::process::observer, exo::process::observer_program,
                                             "exo-plant and exo-controller", /*every_sample=*/true,
                                             exo::process::plant, /*plant_is_upstream=*/true};
    return exo::run_reactive_node(identity, options, scenario, exo::ObserverStepper(scenario),
                                  [](const exo::ObserverStepper& s) {
                                    return fmt::format("runs {}, {} feeds the controller", s.runs(),
                                                       exo::to_string(s.node().feedback_kind()));
                                  });
  } catch (const exo::dds::DdsSetupError& e) {
    std::cerr << "exo-observer: error: " << e.what() << "\n";
    return exo::exit_codes::io_error;
  } catch (const std::exception& e) {
    std::cerr << "exo-observer: error: " << e.what() << "\n";
    return exo::exit_codes::bad_input;
  }
}
