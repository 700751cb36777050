// The central node's control law, evaluated at the MOTOR position theta every cycle (that is what
// makes it passive; the paper, section II):
//
//   Cartesian (5), (6):  u = -J^T (T^T K_x x~ + D_x J theta') - k_n N0 (theta - theta_r)
//                            - d_n N(theta) theta' + gbar(theta)
//   joint (9):           u = -K_theta (theta - theta_s) - D_theta theta' + gbar(theta)
//
// with x~ and T from orientation.hpp, D_x from the damping design on Lambda(theta) every cycle,
// gbar(theta) = g(qbar(theta)) from the warm-started contraction (equilibrium.hpp).
//
// Null space (n > 6). The stiffness k_n acts through the constant projector N0 = N(theta_r), so
// 1/2 k_n (theta - theta_r)^T N0 (theta - theta_r) is a potential (it is in V) and at theta_r it
// acts only along the self-motion, leaving the Cartesian stiffness unchanged there. The damping
// uses the current N(theta) = I - J^T (J J^T)^-1 J: symmetric and positive semidefinite, so it only
// dissipates. With both, dV/dt <= 0 holds as in (16).
//
// Model/Data: ImpedanceParams are set between cycles; ControllerData holds every buffer, sized
// once, so compute() does not allocate.
#pragma once

#include "flex/design/damping.hpp"
#include "flex/model/data.hpp"
#include "flex/model/model.hpp"

namespace flex::control {

enum class Mode { kCartesian, kJoint };

struct ImpedanceParams {
  Mode mode = Mode::kCartesian;
  double period_s = 1e-3;  // node cycle

  // Cartesian impedance: set point, motor-side stiffness K_x (designed with (27)), damping.
  Eigen::Vector3d desired_position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond desired_orientation = Eigen::Quaterniond::Identity();
  model::Matrix6 cartesian_stiffness = model::Matrix6::Identity();  // K_x (motor side; not K of the joints, K_theta or k_n below)
  design::DampingDesign damping_design = design::DampingDesign::kDoubleDiagonalization;
  model::Vector6 damping_ratio = model::Vector6::Ones();
  model::VectorJ desired_motor_inertia;  // B_theta, for Lambda
  // Correction of (35) for the loop's delays (design::LoopCorrection): the mode from the config,
  // the delays from whoever runs the loop (ClosedLoop, the node).
  design::LoopCorrectionMode loop_correction_mode = design::LoopCorrectionMode::kNone;
  design::LoopCorrection loop_correction;

  // Null space.
  model::VectorJ reference_rad;  // theta_r
  double nullspace_stiffness_Nm_per_rad = 0.0;
  double nullspace_damping_Nms_per_rad = 0.0;
  model::MatrixJ reference_projector;  // N0, set by set_reference()

  // Joint impedance (9).
  model::VectorJ joint_target_rad, joint_stiffness_Nm_per_rad, joint_damping_Nms_per_rad;

  // Gravity compensation.
  model::VectorJ spring_stiffness_Nm_per_rad;  // K of the joints
  double gravity_tolerance_rad = 1e-12;
  int gravity_max_iterations = 20;

  // Output limits.
  model::VectorJ torque_limit_Nm;
  double torque_rate_limit_Nm_per_s = 1e5;
};

// Sets theta_r and N0 = N(theta_r).
void set_reference(const model::Model& model, model::Data& data, ImpedanceParams& params, const model::VectorJ& reference_rad);

// N(theta) = I - J^T (J J^T)^-1 J for a 6 x n Jacobian (zero for n <= 6).
model::MatrixJ nullspace_projector(const model::Jacobian& J);

// The damping the law puts on the joints, J^T D_x J + d_n N (condition (18) checks it).
model::MatrixJ joint_damping(const model::Jacobian& J, const model::Matrix6& Dx, double nullspace_damping_Nms_per_rad,
                             const model::MatrixJ& N);

enum class Status { kOk, kGravityNotConverged };

struct ControllerData {
  explicit ControllerData(const model::Model& model);
  model::Data model_data;
  model::VectorJ qbar;       // warm start of the gravity iteration
  model::VectorJ u;          // the command, limited
  model::VectorJ u_unlimited;
  model::VectorJ gbar;
  int gravity_iterations = 0;
  bool limited = false;
  bool has_previous = false;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // f(theta)
  model::Vector6 pose_error = model::Vector6::Zero();      // x~
  model::Matrix6 inverse_lambda = model::Matrix6::Identity();  // J (M + B_theta)^-1 J^T at theta
  model::Matrix6 damping = model::Matrix6::Zero();         // D_x of this cycle
  design::DampingWorkspace damping_workspace;              // warm starts of the design
  model::MatrixJ joint_damping;                            // J^T D_x J + d_n N (for condition 18)
  double potential_J = 0.0;  // controller part of V: 1/2 x~ K_x x~ + null-space spring - V_gbar
};

// One cycle at the measured motor position and velocity (impedance_law.hpp's body on flex::model). On kGravityNotConverged, u holds the
// last valid command and the caller must bring the joints to their safe state.
Status compute(const model::Model& model, const ImpedanceParams& params, ControllerData& data,
               const model::VectorJ& theta, const model::VectorJ& theta_dot);

}  // namespace flex::control
