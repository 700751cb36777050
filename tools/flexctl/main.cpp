// flexctl: the command line of the flexible-joint control stack.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "command.hpp"
#include "flex/protocol/messages.hpp"
#include "flex_build_id.hpp"  // generated at build time (cmake/FlexBuildId.cmake)

int main(int argc, char** argv) {
  CLI::App app{"flexctl: control stack for torque-controlled flexible-joint arms"};
  app.set_version_flag("--version", std::string("flexctl ") + FLEX_VERSION + " (build " + FLEX_BUILD_ID + "), CAN protocol " +
                                        std::to_string(flex::protocol::kVersionMajor) + "." +
                                        std::to_string(flex::protocol::kVersionMinor));
  app.require_subcommand(1);
  flex::cli::Action action;
  flex::cli::add_torque_loop_command(app, action);
  flex::cli::add_model_command(app, action);
  flex::cli::add_design_command(app, action);
  flex::cli::add_board_config_command(app, action);
  flex::cli::add_sim_command(app, action);
  flex::cli::add_bus_commands(app, action);
  flex::cli::add_node_commands(app, action);
  flex::cli::add_trace_commands(app, action);
  flex::cli::add_image_command(app, action);
  flex::cli::add_board_commands(app, action);
  // An argument error is CLI11's, whether found while parsing or once the action knows more (a
  // joint number against the robot's joints): the same message form and exit code.
  try {
    app.parse(argc, argv);
    return action ? action() : 2;
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "flexctl: error: " << e.what() << "\n";
    return 1;
  }
}
