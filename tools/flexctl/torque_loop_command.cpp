#include <iostream>
#include <string>

#include "command.hpp"
#include "flex/io/joint_params_yaml.hpp"
#include "flex/offline/torque_loop_csv.hpp"

namespace flex::cli {

void add_torque_loop_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "torque-loop",
      "Run the joint board's torque loop (eq. 17, fixed point, the firmware source) over samples");
  struct Options {
    std::string params, input, output;
  };
  auto options = std::make_shared<Options>();
  cmd->add_option("--params", options->params, "JOINT.yaml with the joint's parameters")->required();
  cmd->add_option("--input", options->input, "IN.csv: t_s,tau_Nm,theta_rad,u_Nm")->required();
  cmd->add_option("--output", options->output, "OUT.csv: t_s,tau_dot_Nm_per_s,tau_m_Nm")->required();
  cmd->callback([options, &action] {
    action = [options] {
      refuse_output_over_input("--output", options->output, {{"--input", options->input}, {"--params", options->params}});
      const TorqueLoopParams params = io::load_joint_params(options->params);
      const auto summary = offline::run_torque_loop_csv(params, options->input, options->output);
      for (const auto& warning : summary.warnings) std::cerr << "flexctl: warning: " << warning << "\n";
      std::cerr << "flexctl torque-loop: " << summary.ticks << " ticks at " << params.rate_hz
                << " Hz, max |tau_dot| " << summary.max_abs_tau_dot_Nm_per_s << " Nm/s, max |tau_m| "
                << summary.max_abs_tau_m_Nm << " Nm, " << summary.limited_ticks
                << " ticks at the torque limit -> " << options->output << "\n";
      return 0;
    };
  });
}

}  // namespace flex::cli
