// exo-controller: turns every state estimate into the SMC torque command u_k (controller_core.h)
// and publishes it from the reader's listener (dds_node/reactive_node.h).
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "controller_core.h"
#include "dds_node/reactive_node.h"
#include "dds_transport/participant.h"
#include "dds_transport/process_names.h"
#include "process_support/exit_codes.h"
#include "scenario/scenario_loader.h"

int main(int argc, char** argv) {
  CLI::App app{"exo-controller: the sliding-mode tracking controller as a DDS process.\n"
               "Turns state estimates into torque commands for exo-plant."};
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
    const exo::ReactiveNodeIdentity identity{exo::process::controller, exo::process::controller_program,
                                             "exo-observer and exo-plant", /*every_sample=*/false,
                                             exo::process::observer, /*plant_is_upstream=*/false};
    const auto& gains = scenario.controller;
    return exo::run_reactive_node(identity, options, scenario, exo::ControllerStepper(scenario),
                                  [&](const exo::ControllerStepper&) {
                                    return fmt::format("SMC β=({}, {}) K=({}, {}) μ={}", gains.beta(0),
                                                       gains.beta(1), gains.k(0), gains.k(1), gains.mu);
                                  });
  } catch (const exo::dds::DdsSetupError& e) {
    std::cerr << "exo-controller: error: " << e.what() << "\n";
    return exo::exit_codes::io_error;
  } catch (const std::exception& e) {
    std::cerr << "exo-controller: error: " << e.what() << "\n";
    return exo::exit_codes::bad_input;
  }
}
