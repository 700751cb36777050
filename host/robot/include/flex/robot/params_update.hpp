// A new parameter set for a running node from a candidate ROBOT.yaml (a reload of the file, with
// the command line's --set overrides): applied whole or not at all. The candidate must describe
// the same robot (URDF chain, joints, rates: the boards and the model stay); its controller is
// designed and checked exactly as at start (node_params: K_x and K - K_e positive definite by
// (25)/(27), condition (18) with the applied damping, limits > 0, every number finite). On any
// violation `active` is untouched and the message names what failed.
#pragma once

#include <string>
#include <vector>

#include "flex/control/impedance_controller.hpp"
#include "flex/robot/robot.hpp"

namespace flex::robot {

struct ParamsUpdate {
  bool applied = false;
  std::string error;  // empty when applied
};

ParamsUpdate update_params(const Robot& running, const std::string& candidate_path,
                           const std::vector<std::string>& overrides, control::ImpedanceParams& active);

}  // namespace flex::robot
