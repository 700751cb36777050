#include "flex/control/stiffness_transition.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flex::control {

StiffnessTransition::StiffnessTransition(const model::Matrix6& current, StiffnessTransitionOptions options)
    : options_(options), from_(current), to_(current), applied_(current) {
  if (!(options.max_rate_per_s > 0.0) || !(options.tank_capacity_J >= 0.0) || !std::isfinite(options.tank_capacity_J)) {
    throw std::invalid_argument("stiffness transition: max_rate_per_s > 0 and a finite tank_capacity_J >= 0");
  }
}

void StiffnessTransition::request(const model::Matrix6& target) {
  from_ = applied_;
  to_ = target;
  s_ = 0.0;
}

void StiffnessTransition::update(const ControllerData& data, const model::VectorJ& theta_dot, ImpedanceParams& params) {
  const double dt = params.period_s;
  // What the damping took out of V this cycle.
  const double dissipated = std::max(0.0, theta_dot.dot(data.joint_damping * theta_dot)) * dt;
  income_J_ += dissipated;
  tank_J_ = std::min(options_.tank_capacity_J, tank_J_ + dissipated);
  if (s_ >= 1.0) return;
  const model::Vector6& e = data.pose_error;
  const double cost_per_s = 0.5 * e.dot((to_ - from_) * e);  // dV per unit of s
  double ds = std::min(options_.max_rate_per_s * dt, 1.0 - s_);
  if (cost_per_s > 0.0) ds = std::min(ds, tank_J_ / cost_per_s);
  const double dv = cost_per_s * ds;
  if (dv > 0.0) {
    tank_J_ -= dv;
    injected_J_ += dv;
  } else {
    income_J_ -= dv;
    tank_J_ = std::min(options_.tank_capacity_J, tank_J_ - dv);
  }
  s_ = ds >= 1.0 - s_ ? 1.0 : s_ + ds;
  applied_ = s_ >= 1.0 ? to_ : model::Matrix6(from_ + s_ * (to_ - from_));
  params.cartesian_stiffness = applied_;
}

}  // namespace flex::control
