// flexctl: the command line of the flexible-joint control stack.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"flexctl: control stack for torque-controlled flexible-joint arms"};
  app.require_subcommand(1);
  flex::cli::Action action;
  flex::cli::add_torque_loop_command(app, action);
  flex::cli::add_model_command(app, action);
  flex::cli::add_design_command(app, action);
  flex::cli::add_sim_command(app, action);
  flex::cli::add_bus_commands(app, action);
  flex::cli::add_node_commands(app, action);
  flex::cli::add_trace_commands(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return action ? action() : 2;
  } catch (const std::exception& e) {
    std::cerr << "flexctl: error: " << e.what() << "\n";
    return 1;
  }
}
