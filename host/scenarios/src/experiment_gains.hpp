// The gains of a paper experiment (human-interaction: Table I, impact: Table II): the paper's by
// default, the robot config's controller: section when the user gave one (a --config or
// --set controller.*; ScenarioContext). The summary says which and where they came from.
#pragma once

#include <string>

#include "common.hpp"

namespace flex::scenarios {

struct ExperimentGains {
  control::ImpedanceParams params;
  model::Matrix6 link_stiffness;  // the requested link-side K_ex
  nlohmann::json summary;         // "gains": source, stiffness, damping
};

inline ExperimentGains experiment_gains(const robot::Robot& robot, const ScenarioContext& context, const std::string& table,
                                        const model::Matrix6& paper_stiffness, double paper_damping_ratio) {
  ExperimentGains g;
  const auto& c = robot.config.controller;
  if (context.user_gains.empty()) {
    g.link_stiffness = paper_stiffness;
    g.params = robot::impedance_params(robot, paper_stiffness, model::Vector6::Constant(paper_damping_ratio),
                                       design::DampingDesign::kDoubleDiagonalization);
    g.summary = {{"source", "the paper's " + table + " (this scenario's default; --config or --set controller.* replace it)"},
                 {"damping_ratio", std::vector<double>(6, paper_damping_ratio)},
                 {"damping_design", "double_diagonalization"}};
  } else {
    g.link_stiffness = robot::requested_link_stiffness(c);
    g.params = robot::impedance_params(robot);
    g.summary = {{"source", context.user_gains}, {"damping_ratio", c.damping_ratio}, {"damping_design", c.damping_design},
                 {"mode", c.mode}};
  }
  const model::Vector6 d = g.link_stiffness.diagonal();
  g.summary["link_stiffness_N_per_m"] = {d[0], d[1], d[2]};
  g.summary["link_stiffness_Nm_per_rad"] = {d[3], d[4], d[5]};
  return g;
}

}  // namespace flex::scenarios
