#include "flex/robot/controller_setup.hpp"

#include <string>

#include "flex/design/condition18.hpp"
#include "flex/design/damping.hpp"
#include "flex/design/stiffness.hpp"
#include "flex/model/algorithms.hpp"

namespace flex::robot {

namespace {

model::VectorJ from(const std::vector<double>& v) {
  model::VectorJ out(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) out[static_cast<Eigen::Index>(i)] = v[i];
  return out;
}

}  // namespace

model::Matrix6 requested_link_stiffness(const io::ControllerConfig& c) {
  model::Vector6 d;
  d << c.link_stiffness_N_per_m[0], c.link_stiffness_N_per_m[1], c.link_stiffness_N_per_m[2],
      c.link_stiffness_Nm_per_rad[0], c.link_stiffness_Nm_per_rad[1], c.link_stiffness_Nm_per_rad[2];
  return d.asDiagonal();
}

model::VectorJ equilibrium(const io::RobotConfig& config) { return from(config.controller.equilibrium_rad); }

model::VectorJ desired_motor_inertia(const io::RobotConfig& config) {
  model::VectorJ b(static_cast<Eigen::Index>(config.joints.size()));
  for (std::size_t i = 0; i < config.joints.size(); ++i) {
    b[static_cast<Eigen::Index>(i)] = config.joints[i].torque_loop.desired_motor_inertia_kgm2;
  }
  return b;
}

control::ImpedanceParams design_impedance(const Robot& robot, const model::Matrix6& link_stiffness, const model::Vector6& damping_ratio,
                                          design::DampingDesign damping_design) {
  const auto& c = robot.config.controller;
  const model::Model& m = robot.model;
  model::Data data(m);
  control::ImpedanceParams p;
  p.period_s = 1.0 / robot.config.node_rate_hz;
  const model::VectorJ theta0 = equilibrium(robot.config);
  const Eigen::Isometry3d pose = model::forward_kinematics(m, data, theta0);
  p.desired_position_m = pose.translation();
  p.desired_orientation = Eigen::Quaterniond(pose.linear());
  p.spring_stiffness_Nm_per_rad = stiffness(robot.config);
  p.cartesian_stiffness = design::cartesian_stiffness_for_link_stiffness(link_stiffness, model::jacobian(m, data, theta0),
                                                               p.spring_stiffness_Nm_per_rad);
  p.damping_design = damping_design;
  p.damping_ratio = damping_ratio;
  p.loop_correction_mode =
      c.damping_loop_correction == "none" ? design::LoopCorrectionMode::kNone : design::LoopCorrectionMode::kDelay;
  p.desired_motor_inertia = desired_motor_inertia(robot.config);
  p.nullspace_stiffness_Nm_per_rad = c.nullspace_stiffness_Nm_per_rad;
  p.nullspace_damping_Nms_per_rad = c.nullspace_damping_Nms_per_rad;
  control::set_reference(m, data, p, theta0);
  p.joint_target_rad = theta0;
  p.joint_stiffness_Nm_per_rad.setZero(m.n);
  p.joint_damping_Nms_per_rad.setZero(m.n);
  p.gravity_tolerance_rad = c.gravity_tolerance_rad;
  p.gravity_max_iterations = static_cast<int>(c.gravity_max_iterations);
  p.torque_limit_Nm.resize(m.n);
  for (int i = 0; i < m.n; ++i) p.torque_limit_Nm[i] = robot.config.joints[static_cast<std::size_t>(i)].joint_torque_limit_Nm;
  p.torque_rate_limit_Nm_per_s = c.torque_rate_limit_Nm_per_s;
  if (c.mode == "joint") {
    // Joint-space impedance (9): the link-side stiffness requested per joint, realized by (25).
    p.mode = control::Mode::kJoint;
    p.joint_stiffness_Nm_per_rad = design::joint_stiffness_for_link_stiffness(from(c.joint_link_stiffness_Nm_per_rad),
                                                                              p.spring_stiffness_Nm_per_rad);
    p.joint_damping_Nms_per_rad = from(c.joint_damping_Nms_per_rad);
  }
  return p;
}

control::ImpedanceParams impedance_params(const Robot& robot, const model::Matrix6& link_stiffness,
                                          const model::Vector6& damping_ratio, design::DampingDesign damping_design) {
  control::ImpedanceParams p = design_impedance(robot, link_stiffness, damping_ratio, damping_design);
  check_condition18(robot, p);
  return p;
}

TorqueLoopGains torque_loop_gains(const io::RobotConfig& config) {
  const auto n = static_cast<Eigen::Index>(config.joints.size());
  TorqueLoopGains g{model::VectorJ(n), model::VectorJ(n)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const TorqueLoopParams& loop = config.joints[static_cast<std::size_t>(i)].torque_loop;
    g.damping_Nms_per_rad[i] = loop.damping_Nms_per_rad;
    g.torque_derivative_gain_Nms_per_rad[i] = loop.torque_derivative_gain_Nms_per_rad;
  }
  return g;
}

double condition18_margin_at_equilibrium(const Robot& robot, const control::ImpedanceParams& p) {
  const model::Model& m = robot.model;
  model::Data data(m);
  const model::VectorJ theta0 = equilibrium(robot.config);
  const TorqueLoopGains gains = torque_loop_gains(robot.config);
  const model::VectorJ& D = gains.damping_Nms_per_rad;
  const model::VectorJ& Ks = gains.torque_derivative_gain_Nms_per_rad;
  if (p.mode == control::Mode::kJoint) {
    return design::condition18_margin(D, Ks, model::MatrixJ(p.joint_damping_Nms_per_rad.asDiagonal()));
  }
  const model::Jacobian J = model::jacobian(m, data, theta0);
  const model::Matrix6 inverse_lambda = design::inverse_cartesian_mass(model::crba(m, data, theta0), p.desired_motor_inertia, J);
  const model::Matrix6 Dx =
      design::damping_from_inverse_mass(p.damping_design, inverse_lambda, p.cartesian_stiffness, p.damping_ratio, nullptr, p.loop_correction);
  return design::condition18_margin(D, Ks, control::joint_damping(J, Dx, p.nullspace_damping_Nms_per_rad, control::nullspace_projector(J)));
}

void check_condition18(const Robot& robot, const control::ImpedanceParams& p) {
  const double margin = condition18_margin_at_equilibrium(robot, p);
  if (!(margin > 0.0)) {
    throw design::DesignError("condition (18) does not hold at the equilibrium: D - 1/4 (K_s - D) (J^T D_x J + D_n)^-1 "
                              "(K_s - D) has smallest eigenvalue " + std::to_string(margin) +
                              " Nms/rad (lower the torque-derivative gains K_s towards D, or raise the Cartesian or "
                              "null-space damping); nothing is applied");
  }
}

control::ImpedanceParams design_impedance(const Robot& robot) {
  const auto& c = robot.config.controller;
  model::Vector6 xi;
  for (int i = 0; i < 6; ++i) xi[i] = c.damping_ratio[static_cast<std::size_t>(i)];
  return design_impedance(robot, requested_link_stiffness(c), xi,
                          c.damping_design == "factorization" ? design::DampingDesign::kFactorization
                                                              : design::DampingDesign::kDoubleDiagonalization);
}

control::ImpedanceParams impedance_params(const Robot& robot) {
  control::ImpedanceParams p = design_impedance(robot);
  check_condition18(robot, p);
  return p;
}

}  // namespace flex::robot
