// The controller of a robot config, designed at the config's equilibrium theta_0:
// K_x from the requested link-side stiffness by (27) with J(theta_0), set point x_s = f(theta_0),
// null-space reference theta_0, limits and gravity settings from the config.
#pragma once

#include "flex/control/impedance_controller.hpp"
#include "flex/robot/robot.hpp"

namespace flex::robot {

// Requested link-side Cartesian stiffness K_ex = diag(translational, rotational).
model::Matrix6 requested_link_stiffness(const io::ControllerConfig& c);

// Throws design::DesignError if the design is impossible (the message names the condition).
control::ImpedanceParams impedance_params(const Robot& robot);

// The same with another requested stiffness and damping (scenarios).
control::ImpedanceParams impedance_params(const Robot& robot, const model::Matrix6& link_stiffness,
                                          const model::Vector6& damping_ratio, design::DampingDesign design);

// The same designs without condition (18): for a caller that checks it once its damping is final
// (robot::node_params, after the loop's delay correction). Everything else is checked.
control::ImpedanceParams design_impedance(const Robot& robot);
control::ImpedanceParams design_impedance(const Robot& robot, const model::Matrix6& link_stiffness,
                                          const model::Vector6& damping_ratio, design::DampingDesign design);

// Condition (18) at the equilibrium for the params' damping (with its loop correction), with the
// null-space damping: the margin (Nms/rad, > 0 holds). check_condition18 throws
// design::DesignError naming the condition and the margin when it does not hold; impedance_params
// and the closed loop call it, so that a violating design is never applied.
double condition18_margin_at_equilibrium(const Robot& robot, const control::ImpedanceParams& params);

// The torque loops' D and K_s, one per joint (the joint side of condition (18)).
struct TorqueLoopGains {
  model::VectorJ damping_Nms_per_rad, torque_derivative_gain_Nms_per_rad;
};
TorqueLoopGains torque_loop_gains(const io::RobotConfig& config);
void check_condition18(const Robot& robot, const control::ImpedanceParams& params);

model::VectorJ equilibrium(const io::RobotConfig& config);
model::VectorJ desired_motor_inertia(const io::RobotConfig& config);

}  // namespace flex::robot
