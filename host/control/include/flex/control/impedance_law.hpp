// The impedance law of impedance_controller.hpp on any kinematics and dynamics: one body of the
// law, whoever computes FK, J, M and g. control::compute is it on flex::model; the node-cycle
// benchmark runs the same body on KDL's solvers, so the comparison measures the model code only.
//
// A Dynamics provides, at a joint position q (each result valid until its next call):
//   gravity(q)    g(q)                          -> const model::VectorJ&
//   potential(q)  the links' potential energy   -> double (J)
//   jacobian(q)   the tip's 6 x n Jacobian      -> const model::Jacobian& (rows [linear; angular])
//   tip()         the tip's pose at the last jacobian(q)   -> const Eigen::Isometry3d&
//   mass(q)       M(q)                          -> const model::MatrixJ&
#pragma once

#include <algorithm>

#include "flex/control/impedance_controller.hpp"
#include "flex/control/orientation.hpp"
#include "flex/model/equilibrium.hpp"

namespace flex::control {

template <class Dynamics>
Status compute_with(Dynamics& dynamics, const ImpedanceParams& p, ControllerData& d, const model::VectorJ& theta,
                    const model::VectorJ& theta_dot) {
  const Eigen::Index n = theta.size();

  // gbar(theta): contraction from last cycle's qbar (theta itself on the first cycle).
  if (!d.has_previous) d.qbar = theta;
  const model::EquilibriumResult eq = model::contract_equilibrium(
      [&](const model::VectorJ& q) -> const model::VectorJ& { return dynamics.gravity(q); }, p.spring_stiffness_Nm_per_rad, theta,
      d.qbar, p.gravity_tolerance_rad, p.gravity_max_iterations);
  d.gravity_iterations = eq.iterations;
  if (!eq.converged) return Status::kGravityNotConverged;
  d.gbar = p.spring_stiffness_Nm_per_rad.cwiseProduct(theta - d.qbar);  // = g(qbar) at the fixed point
  const double v_gbar = dynamics.potential(d.qbar) + 0.5 * d.gbar.dot(d.gbar.cwiseQuotient(p.spring_stiffness_Nm_per_rad));

  if (p.mode == Mode::kJoint) {
    const model::VectorJ error = theta - p.joint_target_rad;
    d.u_unlimited = -p.joint_stiffness_Nm_per_rad.cwiseProduct(error) - p.joint_damping_Nms_per_rad.cwiseProduct(theta_dot) + d.gbar;
    d.potential_J = 0.5 * error.dot(p.joint_stiffness_Nm_per_rad.cwiseProduct(error)) - v_gbar;
    d.joint_damping = p.joint_damping_Nms_per_rad.asDiagonal();
  } else {
    const model::Jacobian& J = dynamics.jacobian(theta);
    d.pose = dynamics.tip();
    const PoseError e = pose_error(d.pose, p.desired_position_m, p.desired_orientation);
    d.pose_error = e.error;
    d.inverse_lambda = design::inverse_cartesian_mass(dynamics.mass(theta), p.desired_motor_inertia, J);
    d.damping = design::damping_from_inverse_mass(p.damping_design, d.inverse_lambda, p.cartesian_stiffness, p.damping_ratio,
                                                  &d.damping_workspace, p.loop_correction);
    const model::Vector6 velocity = J * theta_dot;
    const model::Vector6 wrench = e.gradient.transpose() * (p.cartesian_stiffness * e.error) + d.damping * velocity;
    const model::VectorJ offset = theta - p.reference_rad;
    const model::MatrixJ N = nullspace_projector(J);
    d.u_unlimited = -J.transpose() * wrench - p.nullspace_stiffness_Nm_per_rad * (p.reference_projector * offset) -
                    p.nullspace_damping_Nms_per_rad * (N * theta_dot) + d.gbar;
    d.potential_J = 0.5 * e.error.dot(p.cartesian_stiffness * e.error) +
                    0.5 * p.nullspace_stiffness_Nm_per_rad * offset.dot(p.reference_projector * offset) - v_gbar;
    d.joint_damping = joint_damping(J, d.damping, p.nullspace_damping_Nms_per_rad, N);
  }

  // Limits: torque, then torque rate against the last command.
  d.limited = false;
  for (Eigen::Index i = 0; i < n; ++i) {
    double u = std::clamp(d.u_unlimited[i], -p.torque_limit_Nm[i], p.torque_limit_Nm[i]);
    if (d.has_previous) {
      const double step = p.torque_rate_limit_Nm_per_s * p.period_s;
      u = std::clamp(u, d.u[i] - step, d.u[i] + step);
    }
    d.limited = d.limited || u != d.u_unlimited[i];
    d.u[i] = u;
  }
  d.has_previous = true;
  return Status::kOk;
}

}  // namespace flex::control
