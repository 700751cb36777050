// The stiffness and damping design of a robot at its equilibrium, as flexctl design reports it:
// the requested link-side stiffness K_ex, K_x realizing it by (27), the prediction (26) without
// the correction, Lambda(theta_0), D_x of both designs with their damping ratios (29) and the
// margin of condition (18), and what the simulated loop applies (the damping corrected for the
// loop's delays when the robot file asks for it). Every value as computed (JSON numbers).
#pragma once

#include <nlohmann/json.hpp>

#include "flex/robot/robot.hpp"

namespace flex::scenarios {

// Throws design::DesignError if the robot's design is impossible (the message names the condition).
nlohmann::json design_report(const robot::Robot& robot);

}  // namespace flex::scenarios
