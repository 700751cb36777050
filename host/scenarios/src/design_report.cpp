#include "flex/scenarios/design_report.hpp"

#include "flex/closedloop/closed_loop.hpp"
#include "flex/control/impedance_controller.hpp"
#include "flex/design/condition18.hpp"
#include "flex/design/damping.hpp"
#include "flex/design/stiffness.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/robot/controller_setup.hpp"
#include "flex/scenarios/json_matrix.hpp"

namespace flex::scenarios {

nlohmann::json design_report(const robot::Robot& robot) {
  const model::Model& m = robot.model;
  model::Data data(m);
  const model::VectorJ theta0 = robot::equilibrium(robot.config);
  const model::Matrix6 requested = robot::requested_link_stiffness(robot.config.controller);
  const control::ImpedanceParams params = robot::impedance_params(robot);
  const model::Jacobian J = model::jacobian(m, data, theta0);
  const model::Matrix6 lambda = design::cartesian_mass(model::crba(m, data, theta0), params.desired_motor_inertia, J);
  const model::MatrixJ N = control::nullspace_projector(J);
  const robot::TorqueLoopGains gains = robot::torque_loop_gains(robot.config);
  const model::VectorJ& D = gains.damping_Nms_per_rad;
  const model::VectorJ& Ks = gains.torque_derivative_gain_Nms_per_rad;
  nlohmann::json out;
  out["robot"] = robot.config.name;
  out["equilibrium_rad"] = json_vector(theta0);
  out["requested_link_stiffness"] = json_rows(requested);
  out["cartesian_stiffness_Kx"] = json_rows(params.cartesian_stiffness);
  out["predicted_link_stiffness_without_correction"] = json_rows(design::link_stiffness_of(requested, J, params.spring_stiffness_Nm_per_rad));
  out["cartesian_mass_Lambda"] = json_rows(lambda);
  out["damping_ratio_commanded"] = json_vector(params.damping_ratio);
  out["selected_design"] = robot.config.controller.damping_design;
  for (const auto& [name, which] : {std::pair{"factorization", design::DampingDesign::kFactorization},
                                    std::pair{"double_diagonalization", design::DampingDesign::kDoubleDiagonalization}}) {
    const model::Matrix6 Dx = design::damping(which, lambda, params.cartesian_stiffness, params.damping_ratio);
    const model::MatrixJ joint_damping = control::joint_damping(J, Dx, params.nullspace_damping_Nms_per_rad, N);
    nlohmann::json d;
    d["damping_Dx"] = json_rows(Dx);
    d["damping_ratios"] = json_vector(design::damping_ratios(lambda, Dx, params.cartesian_stiffness));
    d["condition18_margin_Nms_per_rad"] = design::condition18_margin(D, Ks, joint_damping);
    out["designs"][name] = d;
  }
  // What the loop applies (the default delays, as over CAN): (35), corrected for the loop's delays
  // if the config asks for it (damping_loop_correction: delay). The delays are the loop's either
  // way; with "none" the design does not use them (loop_correction_for gives zeros then).
  const robot::LoopDelays delays{};
  control::ImpedanceParams delayed = params;
  delayed.loop_correction_mode = design::LoopCorrectionMode::kDelay;
  const design::LoopCorrection loop_delays = robot::loop_correction_for(robot, delayed, delays);
  const design::LoopCorrection correction = robot::loop_correction_for(robot, params, delays);
  design::DampingWorkspace workspace;
  const model::Matrix6 applied = design::damping_from_inverse_mass(
      params.damping_design, design::inverse_cartesian_mass(model::crba(m, data, theta0), params.desired_motor_inertia, J),
      params.cartesian_stiffness, params.damping_ratio, &workspace, correction);
  out["applied_in_loop"] = {{"damping_loop_correction", robot.config.controller.damping_loop_correction},
                            {"corrected_for_delays", params.loop_correction_mode == design::LoopCorrectionMode::kDelay},
                            {"transport_delay_cycles", delays.transport_delay_cycles},
                            {"position_delay_s", loop_delays.position_delay_s},
                            {"velocity_delay_s", loop_delays.velocity_delay_s},
                            {"damping_Dx", json_rows(applied)},
                            {"condition18_margin_Nms_per_rad",
                             design::condition18_margin(D, Ks, control::joint_damping(J, applied, params.nullspace_damping_Nms_per_rad, N))}};
  return out;
}

}  // namespace flex::scenarios
