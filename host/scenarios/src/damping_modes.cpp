// damping-modes: released at rest along each decoupled direction of (37), w = Q^T x~, for
// xi = 0.7 and 1.0 (double diagonalization); the damping ratio of each mode is measured by
// fitting a second-order free response to w(t) of the plant's motor positions (mode_fit.hpp).
#include <Eigen/QR>

#include "common.hpp"
#include "flex/design/damping.hpp"
#include "flex/scenarios/mode_fit.hpp"

namespace flex::scenarios {

namespace {

constexpr double kAmplitude = 0.005;  // |x~(0)| (m and rad mixed): the linear range
constexpr double kDuration_s = 2.0;   // the slowest mode (~8 rad/s) has decayed
// The fit starts after the release's own transient: the impedance force arrives as a step 1.5
// node cycles after the release and rings the torque loops and the joint springs (motor-on-
// spring modes above 200 rad/s, gone within a few ms). The fitted xi moves by < 0.03 between a
// start of 3 and 10 cycles.
constexpr int kSettleCycles = 5;

}  // namespace

ScenarioResult damping_modes(const robot::Robot& robot, const closedloop::ClosedLoopOptions& given, const ScenarioContext&) {
  closedloop::ClosedLoopOptions options = given;
  options.ideal_sensors = true;
  // Motor friction damps too (at low speed the smoothed Coulomb term is a steep viscous one), and
  // the design model (29) has none: measured without it, the ratios are the controller's.
  options.motor_friction = false;
  ScenarioResult r(robot);
  const model::VectorJ theta0 = robot::equilibrium(robot.config);
  const model::Matrix6 requested = robot::requested_link_stiffness(robot.config.controller);
  nlohmann::json modes = nlohmann::json::array();
  for (const double xi : {0.7, 1.0}) {
    const control::ImpedanceParams params =
        robot::impedance_params(robot, requested, model::Vector6::Constant(xi), design::DampingDesign::kDoubleDiagonalization);
    model::Data data(robot.model);
    const model::Jacobian J = model::jacobian(robot.model, data, theta0);
    const model::Matrix6 lambda = design::cartesian_mass(model::crba(robot.model, data, theta0), params.desired_motor_inertia, J);
    const design::ModalBasis basis = design::modal_basis(lambda, params.cartesian_stiffness);
    const model::Matrix6 to_x = basis.Q.transpose().inverse();  // x~ = Q^-T w
    for (int mode = 0; mode < 6; ++mode) {
      const model::Vector6 x0 = kAmplitude * to_x.col(mode) / to_x.col(mode).norm();
      // Motor positions with f(theta) - x_s = x0, to first order (minimum-norm joint offset).
      const model::VectorJ theta = theta0 + J.completeOrthogonalDecomposition().solve(x0);
      // Modes counted from 1, as in the README's tables: runs/xi0.7-mode1 ... xi1.0-mode6.
      Run& run = r.start_run("xi" + fixed(xi, 1) + "-mode" + std::to_string(mode + 1), options);
      Arm arm(robot, params, run.options, theta);
      closedloop::ClosedLoop& loop = arm.loop();
      std::vector<double> w;
      control::ControllerData probe(robot.model);
      const double end = loop.time_s() + kDuration_s;
      while (loop.time_s() < end - 1e-9) {
        arm.cycle();
        // x~ at the plant's motor positions (the node's view is one cycle older and quantized).
        control::compute(robot.model, loop.params(), probe, loop.plant().state().theta, loop.plant().state().theta_d);
        w.push_back((basis.Q.transpose() * probe.pose_error)[mode]);
        run.trace.record(loop, loop.energy().total());
        run.trace.progress("damping-modes", loop.time_s(), end);
      }
      // Fit over the mode's own decay (6 / omega): afterwards what is left of w is the small motion
      // of the other modes that the release also excites (flexible joints, nonlinearity).
      const double omega = std::sqrt(basis.stiffness[mode]);
      const auto window = static_cast<std::ptrdiff_t>(std::ceil(6.0 / omega / params.period_s)) + 2;
      const std::vector<double> decay(w.begin() + kSettleCycles,
                                      w.begin() + std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(w.size()), kSettleCycles + window));
      const double rest = w.back();  // kDuration_s: every mode has decayed
      const ModeFit fit = fit_free_response(decay, rest, params.period_s, omega, xi);
      run.figures = {{"commanded_xi", xi},
                     {"measured_xi", fit.damping_ratio},
                     {"mode", mode + 1},
                     {"natural_frequency_rad_per_s", std::sqrt(basis.stiffness[mode])},
                     {"measured_natural_frequency_rad_per_s", fit.natural_frequency_rad_per_s},
                     {"fit_rms_residual", fit.rms_residual},
                     {"fit_converged", fit.converged},
                     {"run", "runs/" + run.name}};
      modes.push_back(run.figures);
    }
  }
  r.summary["modes"] = modes;
  r.summary["method"] =
      "w = Q^T x~(theta) of the plant's motor positions per node cycle; from 5 cycles after the release, over 6 / omega, "
      "least-squares fit of a second-order free response (omega, xi, initial w and w', offset); motor friction off, ideal sensors";
  r.summary["options"] = options_json(options);
  return r;
}

}  // namespace flex::scenarios
