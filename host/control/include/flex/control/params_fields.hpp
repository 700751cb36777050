// Every field of ImpedanceParams, listed once: what records the node's parameters beside a CAN log
// (flex/trace/node_inputs.hpp) writes, reads and compares. A field added to ImpedanceParams must
// be added here: node_inputs.cpp checks sizeof(ImpedanceParams) to catch a forgotten one.
#pragma once

#include "flex/control/impedance_controller.hpp"

namespace flex::control {

// Calls visit(name, field of p...) for each field, of one or several params side by side (P:
// ImpedanceParams or const ImpedanceParams).
template <typename Visit, typename... P>
void for_each_param(Visit&& visit, P&... p) {
  visit("mode", p.mode...);
  visit("period_s", p.period_s...);
  visit("desired_position_m", p.desired_position_m...);
  visit("desired_orientation_wxyz", p.desired_orientation...);
  visit("stiffness", p.cartesian_stiffness...);
  visit("damping_design", p.damping_design...);
  visit("damping_ratio", p.damping_ratio...);
  visit("desired_motor_inertia_kgm2", p.desired_motor_inertia...);
  visit("loop_correction_mode", p.loop_correction_mode...);
  visit("loop_correction_position_delay_s", p.loop_correction.position_delay_s...);
  visit("loop_correction_velocity_delay_s", p.loop_correction.velocity_delay_s...);
  visit("reference_rad", p.reference_rad...);
  visit("nullspace_stiffness_Nm_per_rad", p.nullspace_stiffness_Nm_per_rad...);
  visit("nullspace_damping_Nms_per_rad", p.nullspace_damping_Nms_per_rad...);
  visit("reference_projector", p.reference_projector...);
  visit("joint_target_rad", p.joint_target_rad...);
  visit("joint_stiffness_Nm_per_rad", p.joint_stiffness_Nm_per_rad...);
  visit("joint_damping_Nms_per_rad", p.joint_damping_Nms_per_rad...);
  visit("spring_stiffness_Nm_per_rad", p.spring_stiffness_Nm_per_rad...);
  visit("gravity_tolerance_rad", p.gravity_tolerance_rad...);
  visit("gravity_max_iterations", p.gravity_max_iterations...);
  visit("torque_limit_Nm", p.torque_limit_Nm...);
  visit("torque_rate_limit_Nm_per_s", p.torque_rate_limit_Nm_per_s...);
}

}  // namespace flex::control
