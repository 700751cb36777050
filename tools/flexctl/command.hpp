// Each flexctl subcommand registers itself on the CLI11 app and returns its exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace flex::cli {

// A subcommand's action: runs after parsing; returns the process exit code.
using Action = std::function<int()>;

// Registers `torque-loop`; the returned action is set for when that subcommand was chosen.
void add_torque_loop_command(CLI::App& app, Action& action);
void add_model_command(CLI::App& app, Action& action);
void add_design_command(CLI::App& app, Action& action);
void add_sim_command(CLI::App& app, Action& action);
void add_bus_commands(CLI::App& app, Action& action);  // dbc, bus-budget
void add_node_commands(CLI::App& app, Action& action);  // node, virtual-robot
void add_trace_commands(CLI::App& app, Action& action);  // record, decode, replay

}  // namespace flex::cli
