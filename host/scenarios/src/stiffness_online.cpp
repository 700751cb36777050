// stiffness-online (an entry of the `faults` table): the stiffness changed while the arm presses
// on a surface. The default robot (Table I stiffness, over the simulated CAN bus) is moved 3 cm
// down onto a stiff board 1 cm below its tip and holds there; at 2 s the operator doubles every
// translational stiffness, at 3.5 s asks for the original back. The change goes through
// control::StiffnessTransition (rate limit 1/s, energy tank of 1 J).
// Measured from the first request on: the excess of V of (15) over the work the external force
// did, max over t of V(t) - V(t_c) - W_ext(t_c, t) with W_ext the integral of F . v at the link
// tip (trapezoid per node cycle), against the bound: what the tank paid out, itself at most its
// content at t_c plus what it took in since (its income counts the damping power of the measured
// theta', encoder noise included);
// how far the stiffening got (the tank pays for it), the fastest step of s (the rate limit) and
// how long the softening took (free: only the rate limit holds it).
#include "fault_table.hpp"
#include "flex/control/stiffness_transition.hpp"
#include "flex/sim/contacts.hpp"

namespace flex::scenarios {

nlohmann::json stiffness_online(const robot::Robot& robot, closedloop::ClosedLoopOptions o, Recorder& trace) {
  o.can_bus = true;
  o.plant_steps_per_tick = std::max(o.plant_steps_per_tick, 4);  // the stiff contact (as impact)
  closedloop::ClosedLoop loop(robot, closedloop::node_params(robot), o);
  const Eigen::Vector3d start = loop.params().desired_position_m;
  const double surface_z = link_tip(loop).translation().z() - 0.01;
  sim::StiffSurface board(Eigen::Vector3d(0, 0, surface_z), Eigen::Vector3d::UnitZ(), 1e6, 3500.0);
  loop.set_tip_force(&board);
  const control::StiffnessTransitionOptions options{};
  control::StiffnessTransition transition(loop.params().stiffness, options);
  const model::Matrix6 original = loop.params().stiffness;
  model::Matrix6 stiffer = original;
  stiffer.topLeftCorner<3, 3>() *= 2.0;
  constexpr double kMove_s = 1.0, kStiffenAt_s = 2.0, kSoftenAt_s = 3.5, kEnd_s = 5.0;
  const double t0 = loop.time_s();
  double v_start = 0.0, work_J = 0.0, max_excess_J = -1e300, tank_at_start_J = 0.0, income_at_start_J = 0.0, max_step = 0.0,
         progress_at_soften = 0.0, softened_after_s = -1.0;
  bool started = false, softened = false;
  Eigen::Vector3d last_tip = link_tip(loop).translation();
  Eigen::Vector3d last_force = loop.plant().tip_wrench().head<3>();
  run_for(loop, kEnd_s, trace, "faults", [&](closedloop::ClosedLoop& l) {
    const double t = l.time_s() - t0;
    const double s = std::min(1.0, t / kMove_s);
    l.params().desired_position_m = start - Eigen::Vector3d(0, 0, 0.03 * s * s * (3.0 - 2.0 * s));
    if (!started && t >= kStiffenAt_s - 1e-9) {
      started = true;
      transition.request(stiffer);
      v_start = l.energy().total();
      tank_at_start_J = transition.tank_J();
      income_at_start_J = transition.income_J();
      work_J = 0.0;
    }
    if (started && !softened && t >= kSoftenAt_s - 1e-9) {
      softened = true;
      progress_at_soften = transition.progress();
      transition.request(original);
    }
    const double before = transition.progress();
    transition.update(l.controller(), l.plant().state().theta_d, l.params());
    max_step = std::max(max_step, std::abs(transition.progress() - before));
    if (softened && softened_after_s < 0.0 && transition.done()) softened_after_s = t - kSoftenAt_s;
    // The external force's work since the request and the excess of V over it.
    const Eigen::Vector3d tip = link_tip(l).translation(), force = l.plant().tip_wrench().head<3>();
    if (started) {
      work_J += 0.5 * (force + last_force).dot(tip - last_tip);
      max_excess_J = std::max(max_excess_J, l.energy().total() - v_start - work_J);
    }
    last_tip = tip;
    last_force = force;
  });
  // V can grow beyond W_ext by what the tank paid out, which it held (at t_c) or took in since.
  const double bound_J = transition.injected_J();
  const double income_J = transition.income_J() - income_at_start_J;
  // Discretization of V and of the work integral at 1 kHz on a 1e6 N/m contact: 1 mJ.
  constexpr double kTolerance_J = 1e-3;
  const bool in_contact = loop.plant().tip_wrench()[2] > 0.0;
  const bool rate_ok = max_step <= options.max_rate_per_s * loop.params().period_s + 1e-12;
  const std::string measured =
      "V - V(t_c) - W_ext at most " + fixed(max_excess_J * 1e3, 3) + " mJ against the bound " + fixed(bound_J * 1e3, 3) +
      " mJ, the energy the tank paid out for the stiffening (it held " + fixed(tank_at_start_J * 1e3, 3) + " mJ at t_c and took in " +
      fixed(income_J * 1e3, 3) + " mJ since, the softening's included); the stiffening reached s = " + fixed(progress_at_soften, 3) +
      " in 1.5 s, the softening took " + fixed(softened_after_s, 3) +
      " s; fastest step " + fixed(max_step * 1e3, 3) + " x 1e-3 per cycle; " + (in_contact ? "in contact" : "NOT in contact") +
      " at the end";
  return entry("stiffness-online",
               "rate limited (s at most 1 per s: the softening takes 1 s); V grows by no more than the external force's work "
               "plus what the energy tank paid out (the bound; at most its content at the first request and its income since), within 1 mJ",
               measured,
               started && softened && in_contact && rate_ok && softened_after_s >= 1.0 / options.max_rate_per_s - 2e-3 &&
                   max_excess_J <= bound_J + kTolerance_J);
}

}  // namespace flex::scenarios
