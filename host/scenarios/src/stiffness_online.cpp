// stiffness-online (an entry of the `faults` table): the stiffness changed while the arm presses
// on a surface. The default robot (Table I stiffness, over the simulated CAN bus) is moved 3 cm
// down onto a stiff board 1 cm below its tip and holds there; at 2 s the operator doubles every
// translational stiffness, at 3.5 s asks for the original back. The change goes through
// control::StiffnessTransition (rate limit 1/s, energy tank of 1 J).
// Measured from the first request on (t_c), independently of the transition's own accounting:
//   W_ext(t)   the external force's work, the integral of F . v at the link tip (trapezoid per
//              node cycle);
//   E_K(t)     the energy the stiffness changes put into V of (15): at every cycle whose K_x
//              differs from the last, V at the same state with the new K_x minus V with the old
//              (1/2 x~^T dK x~ on the true pose), summed: positive for the stiffening, negative
//              for the softening;
//   the excess V(t) - V(t_c) - W_ext(t) - E_K(t): what is left is the closed loop's own energy
//              balance at constant stiffness, which passivity keeps at or below 0 (the damping
//              dissipates), within the discretization (kTolerance_J);
//   and V(t) - V(t_c) - W_ext(t) against the stiffening's injection (the positive part of E_K).
// The transition's injected_J (what the tank paid out, from the node's x~ on measured theta) is
// reported beside E_K as a cross-check. The rate limit from the applied K_x: the largest change
// in one cycle as a fraction of K1 - K0, the time the softening took to reach K0 exactly.
#include "fault_table.hpp"
#include "flex/control/stiffness_transition.hpp"
#include "flex/sim/contacts.hpp"

namespace flex::scenarios {

nlohmann::json stiffness_online(const robot::Robot& robot, Run& run) {
  closedloop::ClosedLoopOptions o = run.options;
  Recorder& trace = run.trace;
  o.can_bus = true;
  o.plant_steps_per_tick = std::max(o.plant_steps_per_tick, 4);  // the stiff contact (as impact)
  Arm arm(robot, robot::node_params(robot), o);
  closedloop::ClosedLoop& loop = arm.loop();
  const Eigen::Vector3d start = loop.params().desired_position_m;
  const double surface_z = link_tip(loop).translation().z() - 0.01;
  sim::StiffSurface board(Eigen::Vector3d(0, 0, surface_z), Eigen::Vector3d::UnitZ(), 1e6, 3500.0);
  loop.set_tip_force(&board);
  const control::StiffnessTransitionOptions options{};
  control::StiffnessTransition transition(loop.params().cartesian_stiffness, options);
  const model::Matrix6 original = loop.params().cartesian_stiffness;
  model::Matrix6 stiffer = original;
  stiffer.topLeftCorner<3, 3>() *= 2.0;
  const double span = (stiffer - original).norm();  // |K1 - K0|: s of the applied K_x is |K - K0| / span
  constexpr double kMove_s = 1.0, kStiffenAt_s = 2.0, kSoftenAt_s = 3.5, kEnd_s = 5.0;
  const double t0 = loop.time_s(), dt = loop.params().period_s;
  double v_start = 0.0, work_J = 0.0, injected_J = 0.0, stiffening_J = 0.0, softening_J = 0.0;
  double max_excess_J = -1e300, max_balance_J = -1e300, max_step = 0.0, reached = 0.0, softened_after_s = -1.0;
  double tank_at_start_J = 0.0, income_at_start_J = 0.0;
  bool started = false, softened = false;
  Eigen::Vector3d last_tip = link_tip(loop).translation();
  Eigen::Vector3d last_force = loop.plant().tip_wrench().head<3>();
  run_for(arm, kEnd_s, trace, "faults", [&](closedloop::ClosedLoop& l) {
    const double t = l.time_s() - t0;
    const double s = std::min(1.0, t / kMove_s);
    l.params().desired_position_m = start - Eigen::Vector3d(0, 0, 0.03 * s * s * (3.0 - 2.0 * s));
    if (!started && t >= kStiffenAt_s - 1e-9) {
      started = true;
      transition.request(stiffer);
      v_start = l.energy().total();
      tank_at_start_J = transition.tank_J();
      income_at_start_J = transition.income_J();
    }
    if (started && !softened && t >= kSoftenAt_s - 1e-9) {
      softened = true;
      reached = (l.params().cartesian_stiffness - original).norm() / span;
      transition.request(original);
    }
    const model::Matrix6 before = l.params().cartesian_stiffness;
    const double v_before = started ? l.energy().total() : 0.0;
    transition.update(l.controller(), l.plant().state().theta_d, l.params());
    const model::Matrix6& after = l.params().cartesian_stiffness;
    max_step = std::max(max_step, (after - before).norm() / span);
    if (softened && softened_after_s < 0.0 && after == original) softened_after_s = t - kSoftenAt_s;
    if (!started) {
      last_tip = link_tip(l).translation();
      last_force = l.plant().tip_wrench().head<3>();
      return;
    }
    const double v = l.energy().total();
    // The stiffness change's energy: V at this state, with the new K_x against the old.
    if (after != before) {
      const double step_J = v - v_before;
      injected_J += step_J;
      (step_J > 0.0 ? stiffening_J : softening_J) += step_J;
    }
    // The external force's work since the request.
    const Eigen::Vector3d tip = link_tip(l).translation(), force = l.plant().tip_wrench().head<3>();
    work_J += 0.5 * (force + last_force).dot(tip - last_tip);
    last_tip = tip;
    last_force = force;
    max_excess_J = std::max(max_excess_J, v - v_start - work_J);
    max_balance_J = std::max(max_balance_J, v - v_start - work_J - injected_J);
  });
  // Discretization of V and of the work integral at 1 kHz on a 1e6 N/m contact: 1 mJ.
  constexpr double kTolerance_J = 1e-3;
  const double tank_paid_J = transition.injected_J(), income_J = transition.income_J() - income_at_start_J;
  const bool in_contact = loop.plant().tip_wrench()[2] > 0.0;
  const double rate_limit = options.max_rate_per_s * dt;  // of s per cycle
  const bool rate_ok = max_step <= rate_limit * (1.0 + 1e-9);
  const bool softening_ok = softened_after_s >= 1.0 / options.max_rate_per_s - 2.0 * dt;
  // The operator's request is not on the bus the node replays from (the node's own input).
  const nlohmann::json figures = {{"fault_injected_at_s", kStiffenAt_s},
                                  {"max_excess_J", max_excess_J},
                                  {"stiffening_injected_J", stiffening_J},
                                  {"softening_returned_J", -softening_J},
                                  {"max_balance_J", max_balance_J},
                                  {"tolerance_J", kTolerance_J},
                                  {"tank_paid_out_J", tank_paid_J},
                                  {"tank_at_request_J", tank_at_start_J},
                                  {"tank_income_since_J", income_J},
                                  {"stiffening_reached", reached},
                                  {"max_step_per_cycle", max_step},
                                  {"rate_limit_per_cycle", rate_limit},
                                  {"softening_took_s", softened_after_s},
                                  {"in_contact", in_contact}};
  const std::string measured =
      "V - V(t_c) - W_ext at most " + fixed(max_excess_J * 1e3, 3) + " mJ against the stiffening's injection " +
      fixed(stiffening_J * 1e3, 3) + " mJ (measured: V's jumps at the changes of K_x; the softening returned " +
      fixed(-softening_J * 1e3, 3) + " mJ); V - V(t_c) - W_ext - E_K at most " + fixed(max_balance_J * 1e3, 3) +
      " mJ; the tank paid out " + fixed(tank_paid_J * 1e3, 3) + " mJ (it held " + fixed(tank_at_start_J * 1e3, 3) +
      " mJ at t_c and took in " + fixed(income_J * 1e3, 3) + " mJ since); the stiffening reached s = " + fixed(reached, 3) +
      " in 1.5 s, the softening took " + fixed(softened_after_s, 3) + " s; largest step " + fixed(max_step * 1e3, 3) +
      " x 1e-3 of K1 - K0 per cycle; " + (in_contact ? "in contact" : "NOT in contact") + " at the end";
  return entry("stiffness-online",
               "rate limited (K_x moves at most 1/s of K1 - K0: the softening takes 1 s); V grows by no more than the "
               "external force's work plus the energy the stiffening put into V (both measured), within 1 mJ, and that "
               "at every instant: V - V(t_c) - W_ext - E_K <= 1 mJ; the tank paid out at least what the stiffening put in",
               measured,
               started && softened && in_contact && rate_ok && softening_ok && max_excess_J <= stiffening_J + kTolerance_J &&
                   max_balance_J <= kTolerance_J && stiffening_J <= tank_paid_J + kTolerance_J,
               figures);
}

}  // namespace flex::scenarios
