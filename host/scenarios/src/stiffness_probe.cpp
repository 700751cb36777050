// stiffness-probe: at the equilibrium, small constant forces and torques along each Cartesian
// axis (+ and -, central difference), the static link-side tip displacement measured after
// settling; stiffness = inverse of the measured compliance. Once with K_x from (27) and once
// uncorrected (K_x = K_ex), against the commanded stiffness and the prediction (26).
#include "common.hpp"
#include "flex/design/stiffness.hpp"

namespace flex::scenarios {

namespace {

constexpr double kForce_N = 10.0;        // small: the linear range, far below any limit
constexpr double kTorque_Nm = 1.0;
// Settled: the displacement changes by less than 0.05 % of itself in 0.5 s. The smoothed motor
// Coulomb friction (c / w_s per rad/s at rest) makes the last part a slow creep, not a jump.
constexpr double kSettleChunk_s = 0.5;
constexpr double kSettleTolerance = 5e-4;
constexpr double kSettleMax_s = 60.0;

// One run per load (runs/LABEL-fx+ ... LABEL-tz-): the load, the displacement, how long it settled.
model::Matrix6 measure(const robot::Robot& robot, const control::ImpedanceParams& params,
                       const closedloop::ClosedLoopOptions& options, ScenarioResult& r, const std::string& label) {
  static const char* const kAxis[6] = {"fx", "fy", "fz", "tx", "ty", "tz"};
  const model::VectorJ theta0 = robot::equilibrium(robot.config);
  model::Matrix6 compliance;
  for (int axis = 0; axis < 6; ++axis) {
    model::Vector6 displaced[2];
    for (int sign = 0; sign < 2; ++sign) {
      Run& run = r.start_run(label + "-" + kAxis[axis] + (sign == 0 ? "+" : "-"), options);
      Arm arm(robot, params, run.options, theta0);
      closedloop::ClosedLoop& loop = arm.loop();
      const Eigen::Isometry3d reference = link_tip(loop);
      model::Vector6 w = model::Vector6::Zero();
      w[axis] = (sign == 0 ? 1.0 : -1.0) * (axis < 3 ? kForce_N : kTorque_Nm);
      ConstantWrench load(w);
      loop.set_tip_force(&load);
      model::Vector6 previous = model::Vector6::Zero();
      for (double t = 0.0; t < kSettleMax_s; t += kSettleChunk_s) {
        run_for(arm, kSettleChunk_s, run.trace, "stiffness-probe", [](closedloop::ClosedLoop&) {});
        displaced[sign] = displacement(link_tip(loop), reference);
        const double change = (displaced[sign] - previous).norm();
        previous = displaced[sign];
        if (t > 0.0 && change < kSettleTolerance * displaced[sign].norm()) break;
      }
      const model::Vector6& d = displaced[sign];
      run.figures = {{"controller", label},
                     {"load", std::string(axis < 3 ? "force " : "torque ") + kAxis[axis] + (sign == 0 ? " +" : " -")},
                     {axis < 3 ? "force_N" : "torque_Nm", w[axis]},
                     {"displacement_m", {d[0], d[1], d[2]}},
                     {"rotation_rad", {d[3], d[4], d[5]}},
                     {"settled_after_s", loop.time_s()}};
    }
    compliance.col(axis) = (displaced[0] - displaced[1]) / (2.0 * (axis < 3 ? kForce_N : kTorque_Nm));
  }
  return compliance.inverse();
}

}  // namespace

ScenarioResult stiffness_probe(const robot::Robot& robot, const closedloop::ClosedLoopOptions& given, const ScenarioContext&) {
  closedloop::ClosedLoopOptions options = given;
  options.ideal_sensors = true;  // a static measurement: sensor noise only adds scatter
  ScenarioResult r(robot);
  const control::ImpedanceParams corrected = robot::impedance_params(robot);
  control::ImpedanceParams uncorrected = corrected;
  const model::Matrix6 commanded = robot::requested_link_stiffness(robot.config.controller);
  uncorrected.cartesian_stiffness = commanded;
  model::Data data(robot.model);
  const model::Jacobian J = model::jacobian(robot.model, data, robot::equilibrium(robot.config));
  const model::Matrix6 measured = measure(robot, corrected, options, r, "corrected");
  const model::Matrix6 measured_uncorrected = measure(robot, uncorrected, options, r, "uncorrected");
  const model::Matrix6 predicted = design::link_stiffness_of(commanded, J, corrected.spring_stiffness_Nm_per_rad);
  r.summary["commanded_stiffness"] = matrix_json(commanded);
  r.summary["measured_stiffness"] = matrix_json(measured);
  r.summary["measured_stiffness_uncorrected"] = matrix_json(measured_uncorrected);
  r.summary["predicted_stiffness_uncorrected"] = matrix_json(predicted);
  r.summary["cartesian_stiffness_Kx"] = matrix_json(corrected.cartesian_stiffness);
  model::Vector6 error, error_uncorrected;
  for (int i = 0; i < 6; ++i) {
    error[i] = measured(i, i) / commanded(i, i) - 1.0;
    error_uncorrected[i] = measured_uncorrected(i, i) / predicted(i, i) - 1.0;
  }
  r.summary["diagonal_relative_error"] = std::vector<double>(error.data(), error.data() + 6);
  r.summary["diagonal_relative_error_uncorrected_vs_prediction"] =
      std::vector<double>(error_uncorrected.data(), error_uncorrected.data() + 6);
  r.summary["probe"] = {{"force_N", kForce_N}, {"torque_Nm", kTorque_Nm},
                        {"settled_when", "displacement changes < 0.05 % in 0.5 s (at most 60 s)"},
                        {"method", "central difference of +/- loads, link-side displacement [p; rotation vector]"}};
  r.summary["options"] = options_json(options);
  return r;
}

}  // namespace flex::scenarios
