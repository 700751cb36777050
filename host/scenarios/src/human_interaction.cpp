// human-interaction (paper V-A): Table I stiffness (800, 5000, 5000 N/m; 300 Nm/rad), xi = 1,
// double diagonalization; a hand pushes the tip, mainly in x and y (pushes of 10-30 N over 2-3 s,
// smooth rise and release), a little in z. Figures: the slope of a straight-line fit of force
// against link-side position in x and y, against the commanded 800 and 5000 N/m, and a 3-D fit of
// K, D, M that separates the pushes' own dynamics and the coupling between axes. A robot config
// or --set controller.* given by the user replaces Table I (experiment_gains.hpp).
#include "experiment_gains.hpp"
#include "flex/design/damping.hpp"
#include "flex/sim/contacts.hpp"

namespace flex::scenarios {

namespace {

struct Push {
  double start_s, length_s;
  Eigen::Vector3d peak_N;
};

// Raised-cosine pushes sampled every 10 ms into a piecewise-linear hand force profile.
sim::HandForceProfile pushes(const std::vector<Push>& list, double end_s) {
  std::vector<sim::HandForceProfile::Point> points;
  for (double t = 0.0; t <= end_s + 1e-9; t += 0.01) {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (const auto& p : list) {
      const double phase = (t - p.start_s) / p.length_s;
      if (phase > 0.0 && phase < 1.0) f += p.peak_N * 0.5 * (1.0 - std::cos(2.0 * M_PI * phase));
    }
    points.push_back({t, f});
  }
  return sim::HandForceProfile(points);
}

// Straight-line fit of force against position (the slope of the paper's figs. 6, 7).
double slope(const Recorder& trace, const char* force, const char* position) {
  const std::size_t fc = trace.column(force), pc = trace.column(position);
  const double n = static_cast<double>(trace.rows());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < trace.rows(); ++k) {
    const double x = trace.at(k, pc), y = trace.at(k, fc);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// The translational stiffness matrix of a fit F = K x + D x' + M x'' + c over the whole push
// (link-side tip; velocity and acceleration by central differences): the straight-line slope of
// one axis also carries that axis' inertia (-m w^2), damping and the cross-coupling of the other
// axes' pushes; this separates them. Returns K (3 x 3).
Eigen::Matrix3d impedance_fit_stiffness(const Recorder& trace) {
  using Vector10 = Eigen::Matrix<double, 10, 1>;
  using Matrix10 = Eigen::Matrix<double, 10, 10>;
  const std::size_t tc = trace.column("t_s");
  const std::size_t pc[3] = {trace.column("x"), trace.column("y"), trace.column("z")};
  const std::size_t fc[3] = {trace.column("fx"), trace.column("fy"), trace.column("fz")};
  Matrix10 normal = Matrix10::Zero();
  Eigen::Matrix<double, 10, 3> rhs = Eigen::Matrix<double, 10, 3>::Zero();
  for (std::size_t k = 1; k + 1 < trace.rows(); ++k) {
    const double dt = 0.5 * (trace.at(k + 1, tc) - trace.at(k - 1, tc));
    Vector10 row;
    for (int i = 0; i < 3; ++i) {
      const double before = trace.at(k - 1, pc[i]), x = trace.at(k, pc[i]), after = trace.at(k + 1, pc[i]);
      row[i] = x;
      row[3 + i] = (after - before) / (2 * dt);
      row[6 + i] = (after - 2 * x + before) / (dt * dt);
    }
    row[9] = 1.0;
    normal += row * row.transpose();
    for (int i = 0; i < 3; ++i) rhs.col(i) += row * trace.at(k, fc[i]);
  }
  const Eigen::Matrix<double, 10, 3> coefficients = normal.ldlt().solve(rhs);
  return coefficients.topRows<3>().transpose();  // F_i = sum_j K_ij x_j + ...
}

}  // namespace

ScenarioResult human_interaction(const robot::Robot& robot, const closedloop::ClosedLoopOptions& options,
                                 const ScenarioContext& context) {
  const ExperimentGains gains = experiment_gains(robot, context, "Table I", diagonal6(800, 5000, 5000, 300), 1.0);
  const control::ImpedanceParams& params = gains.params;
  const model::Matrix6& stiffness = gains.link_stiffness;
  ScenarioResult r(robot);
  Run& run = r.start_run("", options);
  Arm arm(robot, params, run.options, robot::equilibrium(robot.config));
  closedloop::ClosedLoop& loop = arm.loop();
  const double duration = 16.0;
  sim::HandForceProfile hand = pushes({{0.5, 3.0, {20, 0, 1.5}},
                                       {4.0, 2.5, {-15, 2, 0}},
                                       {7.0, 3.0, {2, 30, -1.5}},
                                       {10.5, 2.5, {0, -20, 0}},
                                       {13.5, 2.3, {12, 12, 1}}},
                                      duration);
  loop.set_tip_force(&hand);
  r.summary["gains"] = gains.summary;
  run.trace.record(loop, loop.energy().total());
  run_for(arm, duration, run.trace, "human-interaction", [](closedloop::ClosedLoop&) {});
  model::Data data(robot.model);
  const model::VectorJ theta0 = robot::equilibrium(robot.config);
  const model::Jacobian J = model::jacobian(robot.model, data, theta0);
  const model::Matrix6 lambda = design::cartesian_mass(model::crba(robot.model, data, theta0), params.desired_motor_inertia, J);
  const Eigen::Matrix3d fitted = impedance_fit_stiffness(run.trace);
  r.summary["slope_x_N_per_m"] = slope(run.trace, "fx", "x");
  r.summary["slope_y_N_per_m"] = slope(run.trace, "fy", "y");
  r.summary["impedance_fit_translational_stiffness"] = {{fitted(0, 0), fitted(0, 1), fitted(0, 2)},
                                                 {fitted(1, 0), fitted(1, 1), fitted(1, 2)},
                                                 {fitted(2, 0), fitted(2, 1), fitted(2, 2)}};
  r.summary["slope_method"] =
      "slope: straight-line fit of force against link-side position per axis (paper figs. 6, 7); "
      "impedance_fit: least squares F = K x + D x' + M x'' + c in 3-D";
  r.summary["commanded_x_N_per_m"] = stiffness(0, 0);
  r.summary["commanded_y_N_per_m"] = stiffness(1, 1);
  // For the plots: the ideal impedance Lambda x'' + D_x x' + K_ex x = F driven by the same force.
  r.summary["ideal_impedance"] = {{"lambda", matrix_json(lambda)},
                                  {"damping", matrix_json(design::damping(params.damping_design, lambda, params.cartesian_stiffness,
                                                                          params.damping_ratio))},
                                  {"stiffness", matrix_json(stiffness)}};
  r.summary["start_position_m"] = {run.trace.at(0, run.trace.column("x")), run.trace.at(0, run.trace.column("y")),
                                   run.trace.at(0, run.trace.column("z"))};
  r.summary["options"] = options_json(options);
  return r;
}

}  // namespace flex::scenarios
