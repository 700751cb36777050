// Changing the Cartesian stiffness K_x online without giving up passivity. Between two stiffnesses
// K0 -> K1 the applied one is K(s) = K0 + s (K1 - K0), s from 0 to 1 (a convex combination of two
// symmetric positive definite matrices stays so), and
//   - s moves at most max_rate_per_s: the change takes at least 1 / max_rate_per_s;
//   - a step changes V of (15) at once by dV = 1/2 x~^T (K(s') - K(s)) x~. A stiffening (dV > 0)
//     is paid from an energy tank and the step shrinks to what the tank holds; a softening gives
//     its energy back to the tank. The tank fills with what the controller's damping dissipates,
//     theta'^T (J^T D_x J + d_n N) theta' per second, up to its capacity.
// So V + T cannot grow by more than the work of the external force; V itself by at most what the
// tank paid out: what it held when the change began (<= tank_capacity_J) plus what it took in
// since, the bound `flexctl sim --scenario faults` reports (stiffness-online). The tank starts
// empty: a stiffening in static contact (nothing dissipates) gets only as far as the energy the
// approach left in it. Energy tanks for variable impedance: Ferraguti, Secchi, Fantuzzi,
// "A tank-based approach to impedance control with variable stiffness", ICRA 2013.
#pragma once

#include "flex/control/impedance_controller.hpp"

namespace flex::control {

struct StiffnessTransitionOptions {
  double max_rate_per_s = 1.0;   // of s: K0 -> K1 takes at least 1 s
  double tank_capacity_J = 1.0;  // estimate: about the potential of 2 cm at 5000 N/m (1 J)
};

class StiffnessTransition {
 public:
  // Throws std::invalid_argument for a non-positive rate or a negative capacity.
  StiffnessTransition(const model::Matrix6& current, StiffnessTransitionOptions options = {});

  // Starts a change from the stiffness applied now to `target` (the caller has checked it:
  // robot::check_condition18 and friends).
  void request(const model::Matrix6& target);

  // After control::compute of this cycle (its x~ and damping, at the period params.period_s):
  // fills the tank, advances s and writes the new K_x to params.cartesian_stiffness for the next cycle.
  void update(const ControllerData& data, const model::VectorJ& theta_dot, ImpedanceParams& params);

  const model::Matrix6& applied() const { return applied_; }
  const model::Matrix6& target() const { return to_; }
  double progress() const { return s_; }  // 1: at the target
  bool done() const { return s_ >= 1.0; }
  double tank_J() const { return tank_J_; }
  double injected_J() const { return injected_J_; }  // drawn from the tank by stiffening, in total
  double income_J() const { return income_J_; }      // taken into the tank (dissipation, softening), in total

 private:
  StiffnessTransitionOptions options_;
  model::Matrix6 from_, to_, applied_;
  double s_ = 1.0, tank_J_ = 0.0, injected_J_ = 0.0, income_J_ = 0.0;
};

}  // namespace flex::control
