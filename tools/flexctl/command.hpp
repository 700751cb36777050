// Each flexctl subcommand registers itself on the CLI11 app and returns its exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace flex::cli {

// A subcommand's action: runs after parsing; returns the process exit code.
using Action = std::function<int()>;

// Registers `torque-loop`; the returned action is set for when that subcommand was chosen.
void add_torque_loop_command(CLI::App& app, Action& action);
void add_model_command(CLI::App& app, Action& action);
void add_design_command(CLI::App& app, Action& action);
void add_board_config_command(CLI::App& app, Action& action);  // board-config
void add_sim_command(CLI::App& app, Action& action);
void add_bus_commands(CLI::App& app, Action& action);  // dbc, bus-budget
void add_node_commands(CLI::App& app, Action& action);  // node, virtual-robot
void add_trace_commands(CLI::App& app, Action& action);  // record, decode, replay
void add_image_command(CLI::App& app, Action& action);   // image keygen, sign, check
void add_board_commands(CLI::App& app, Action& action);  // boards, params

// --set KEY=VALUE, repeatable: overrides of ROBOT.yaml (io::apply_overrides), checked like the
// file; a violation is an error and nothing runs.
// A protocol value's name (flex/protocol/value_names.hpp), or its number if it has none.
inline std::string name_or_number(const char* name, int value) { return name != nullptr ? name : std::to_string(value); }

inline void add_set_option(CLI::App* cmd, std::vector<std::string>& sets) {
  cmd->add_option("--set", sets,
                  "override a ROBOT.yaml value: KEY=VALUE, KEY a path the file has, map keys dotted "
                  "(controller.link_stiffness_N_per_m=[800,5000,5000]); a joint as joint3 (joint 3, counted from 1 "
                  "as messages count joints) or joints[2] (its YAML list index, from 0): joint3.stiffness_Nm_per_rad=12000; "
                  "a list entry as controller.damping_ratio[5]=0.7; a dotted number (joints.2) is refused as ambiguous; "
                  "repeatable; checked like the file, a violation runs nothing and its message names the --set")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

// Refuses, before anything is written, an output that is one of the inputs by any path (./x,
// a symlink, a hard link: the same file, not only the same canonical path), which the output's
// rename would replace. inputs: {option, path}; an empty or missing path is no input.
inline void refuse_output_over_input(const std::string& output_option, const std::string& output,
                                     const std::vector<std::pair<std::string, std::string>>& inputs) {
  for (const auto& [option, input] : inputs) {
    std::error_code missing;  // either absent: not the same file
    if (!input.empty() && std::filesystem::equivalent(output, input, missing)) {
      throw std::runtime_error(output_option + " " + output + " is the same file as " + option + " " + input +
                               ": refused, writing it would replace the input; choose another " + output_option);
    }
  }
}

}  // namespace flex::cli
