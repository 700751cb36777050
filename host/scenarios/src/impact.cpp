// impact (paper V-B): Table II stiffness (5000, 5000, 700 N/m; 300 Nm/rad), xi = 0.7; the set
// point moves down in z, 6 cm in 1 s, through a stiff wooden board (1e6 N/m) 2 cm below the
// link-side tip, and holds. Figures: peak contact force (at every plant step: the ~3 ms impulse
// sampled only at the node's 1 kHz would give a peak that depends on where the samples fall) and
// steady contact force against K_z times the steady position error, whether contact was lost after the first touch (bouncing), and the Cartesian
// mass in z with and without torque feedback (Lambda_zz with B_theta, and with B). A robot config
// or --set controller.* given by the user replaces Table II (experiment_gains.hpp).
//
// Positions are link-side. The controller acts on the motor-side pose x(theta), which sits above
// the link-side tip by the gravity deflection J K^-1 g (about 2 mm here), so the set point moves by
// the wanted link-side distance and the position error is measured from where the unloaded link
// tip rests for the final set point (its start plus that distance; the deflection's change over
// 6 cm of posture is some micrometres).
//
// The board: 1e6 N/m makes the force peak last ~3 ms, as the paper's "shorter than 6 ms"; its
// damping 3500 Ns/m makes the impact nearly plastic (restitution ~0 for the ~2.5 kg link-side
// mass that meets the board first: the joint springs decouple the motors for those milliseconds),
// as a low-speed blow on wood is. With an elastic board (500 Ns/m, restitution ~0.6) the links
// bounce for ~60 ms on their joint springs, whatever the controller does.
#include "experiment_gains.hpp"
#include "flex/design/damping.hpp"
#include "flex/sim/contacts.hpp"

namespace flex::scenarios {

namespace {

// The board's force in z at every evaluation (once per plant step), its largest kept.
class PeakForce final : public sim::TipForce {
 public:
  explicit PeakForce(sim::TipForce& contact) : contact_(contact) {}
  model::Vector6 wrench(double t_s, const Eigen::Isometry3d& tip, const model::Vector6& twist) override {
    const model::Vector6 w = contact_.wrench(t_s, tip, twist);
    peak_N_ = std::max(peak_N_, w[2]);
    return w;
  }
  double peak_N() const { return peak_N_; }

 private:
  sim::TipForce& contact_;
  double peak_N_ = 0.0;
};

}  // namespace

ScenarioResult impact(const robot::Robot& robot, const closedloop::ClosedLoopOptions& given, const ScenarioContext& context) {
  closedloop::ClosedLoopOptions options = given;
  // The contact is explicit in the plant's kicks: 4 steps per tick keep h sqrt(k / m) ~ 0.1.
  options.plant_steps_per_tick = std::max(options.plant_steps_per_tick, 4);
  const ExperimentGains gains = experiment_gains(robot, context, "Table II", diagonal6(5000, 5000, 700, 300), 0.7);
  const control::ImpedanceParams& params = gains.params;
  const model::Matrix6& stiffness = gains.link_stiffness;
  ScenarioResult r(robot);
  Run& run = r.start_run("", options);
  r.summary["gains"] = gains.summary;
  Arm arm(robot, params, run.options, robot::equilibrium(robot.config));
  closedloop::ClosedLoop& loop = arm.loop();
  const Eigen::Vector3d start = params.desired_position_m;
  const double link_start_z = link_tip(loop).translation().z();
  const double surface_z = link_start_z - 0.02;
  const double target_z = surface_z - 0.04;  // where the unloaded link tip would come to rest
  const double move_down_m = target_z - link_start_z;
  const double board_stiffness_N_per_m = 1e6, board_damping_Ns_per_m = 3500.0;
  sim::StiffSurface board(Eigen::Vector3d(0, 0, surface_z), Eigen::Vector3d::UnitZ(), board_stiffness_N_per_m,
                          board_damping_Ns_per_m);
  PeakForce contact(board);
  loop.set_tip_force(&contact);
  const double move_s = 1.0, hold_s = 2.0;
  run.trace.record(loop, loop.energy().total());
  double t0 = loop.time_s();
  bool touched = false, lost = false;
  Eigen::VectorXd contact_theta;
  run_for(arm, move_s + hold_s, run.trace, "impact", [&](closedloop::ClosedLoop& l) {
    const double s = std::min(1.0, (l.time_s() - t0) / move_s);
    const double smooth = s * s * (3.0 - 2.0 * s);  // zero velocity at both ends
    l.params().desired_position_m = Eigen::Vector3d(start.x(), start.y(), start.z() + smooth * move_down_m);
    const double fz = l.plant().tip_wrench()[2];
    if (fz > 0.0 && !touched) {
      touched = true;
      contact_theta = l.plant().state().theta;
    }
    if (touched && fz <= 0.0) lost = true;
  });
  const double steady_force = loop.plant().tip_wrench()[2];
  const double steady_error = link_tip(loop).translation().z() - target_z;
  model::Data data(robot.model);
  const model::VectorJ theta_c = touched ? model::VectorJ(contact_theta) : robot::equilibrium(robot.config);
  const model::Jacobian J = model::jacobian(robot.model, data, theta_c);
  const model::MatrixJ M = model::crba(robot.model, data, theta_c);
  model::VectorJ b(robot.model.n);
  for (int i = 0; i < robot.model.n; ++i) b[i] = robot.config.joints[static_cast<std::size_t>(i)].torque_loop.motor_inertia_kgm2;
  r.summary["peak_force_N"] = contact.peak_N();
  r.summary["steady_force_N"] = steady_force;
  r.summary["expected_steady_force_N"] = stiffness(2, 2) * steady_error;
  r.summary["steady_position_error_m"] = steady_error;
  r.summary["contact_lost_after_first_touch"] = lost;
  r.summary["touched"] = touched;
  r.summary["cartesian_mass_z_kg"] = design::cartesian_mass(M, params.desired_motor_inertia, J)(2, 2);
  r.summary["cartesian_mass_z_without_torque_feedback_kg"] = design::cartesian_mass(M, b, J)(2, 2);
  r.summary["surface"] = {{"z_m", surface_z}, {"stiffness_N_per_m", board_stiffness_N_per_m}, {"damping_Ns_per_m", board_damping_Ns_per_m}};
  r.summary["set_point_z_m"] = {{"start", start.z()}, {"end", start.z() + move_down_m}, {"move_s", move_s}};
  r.summary["unloaded_rest_z_m"] = target_z;
  // The set point as the link side sees it (fig. 9's dashed line): smoothstep from start to end.
  r.summary["desired_link_z_m"] = {{"start", link_start_z}, {"end", target_z}, {"move_s", move_s}};
  r.summary["options"] = options_json(options);
  return r;
}

}  // namespace flex::scenarios
