// The paper's impedance laws as control laws (node/control_law.hpp) a program can retune while
// they run: CartesianImpedance (5) and JointImpedance (9), on control::compute.
//
// Every setter may be called from any thread while the law runs; it checks the change whole in
// the caller's thread (the design by (27) or (25), condition (18) at the robot's equilibrium) and
// throws, changing nothing, if it does not pass: design::DesignError naming the condition, or
// std::invalid_argument for a value that is not finite or of the wrong size. A change that passes
// is taken by the control cycle at its next start (a try-lock: the cycle never waits for a
// setter; a setter holding the lock delays the change by one cycle, not the cycle). The cycle
// copies fixed-size data only: nothing allocates.
//
// A stiffness change of the Cartesian law goes through control::StiffnessTransition: its rate
// limit and its energy tank keep the loop passive while the stiffness moves. A joint law's
// stiffness or damping is taken at once (the library's torque-rate limit bounds the step in u).
#pragma once

#include <atomic>
#include <mutex>

#include "flex/control/stiffness_transition.hpp"
#include "flex/node/control_law.hpp"
#include "flex/robot/robot.hpp"

namespace flex::api {

// The mechanism both laws share: a running set and a staged one, the cycle's try-lock.
class TunableImpedance : public node::ControlLaw {
 public:
  // The robot file's law in its own mode (params: robot::node_params), retunable by set_params.
  explicit TunableImpedance(const robot::Robot& robot, const control::ImpedanceParams& params,
                            control::StiffnessTransitionOptions options = {})
      : TunableImpedance(robot, params, params.mode, options) {}
  node::LawStatus compute(const node::RobotState& state, model::VectorJ& u) override;

  // A whole parameter set, checked by the caller (robot::update_params: a config reload).
  void set_params(const control::ImpedanceParams& params);

  // Read by the control thread's owner after a run (or from the cycle's thread).
  const control::ControllerData& data() const { return data_; }
  const control::ImpedanceParams& running() const { return params_; }
  std::uint64_t changes_taken() const { return taken_.load(std::memory_order_relaxed); }
  double tip_error_m() const { return tip_error_m_; }          // |f(theta) - x_d| of the last cycle (Cartesian)
  double max_tip_error_m() const { return max_tip_error_m_; }  // its largest over the cycles run

 protected:
  TunableImpedance(const robot::Robot& robot, const control::ImpedanceParams& params, control::Mode mode,
                   control::StiffnessTransitionOptions options);
  // One change of the staged set: change(next) edits a copy and checks it (throwing changes
  // nothing); setters run one at a time, so two concurrent changes both land.
  template <typename Change>
  void edit(Change&& change) {
    const std::lock_guard<std::mutex> one_setter(edit_mutex_);
    control::ImpedanceParams next = staged();
    change(next);
    stage(next);
  }
  const robot::Robot& robot_;

 private:
  control::ImpedanceParams params_;  // the cycle's (its stiffness: the transition's applied K_x)
  control::ControllerData data_;
  control::StiffnessTransition transition_;
  control::ImpedanceParams staged() const;
  void stage(const control::ImpedanceParams& next);
  std::mutex edit_mutex_;  // setters' read-check-stage, one at a time (the cycle never takes it)
  mutable std::mutex mutex_;
  control::ImpedanceParams staged_;  // under mutex_; its stiffness: the target K_x
  bool pending_ = false;             // under mutex_
  std::atomic<std::uint64_t> taken_{0};
  double tip_error_m_ = 0.0, max_tip_error_m_ = 0.0;
};

class CartesianImpedance final : public TunableImpedance {
 public:
  // params: the robot's law (robot::node_params), Cartesian whatever its mode.
  CartesianImpedance(const robot::Robot& robot, const control::ImpedanceParams& params,
                     control::StiffnessTransitionOptions options = {});
  // The set point x_s: position in the base frame, orientation (normalized here).
  void set_target(const Eigen::Vector3d& position_m, const Eigen::Quaterniond& orientation);
  void set_target(const Eigen::Isometry3d& pose) { set_target(pose.translation(), Eigen::Quaterniond(pose.linear())); }
  // The stiffness wanted at the link side, K_ex (symmetric positive definite, N/m and Nm/rad):
  // K_x by (27) at the robot's equilibrium, reached through the rate limit and the tank.
  void set_link_stiffness(const model::Matrix6& link_stiffness);
  // The damping ratios of the design, one per Cartesian direction (> 0).
  void set_damping_ratio(const model::Vector6& damping_ratio);
};

class JointImpedance final : public TunableImpedance {
 public:
  // The joint law (9) at the robot's equilibrium, with link-side stiffness K_e (Nm/rad, one per
  // joint, realized by (25)) and joint damping (Nms/rad).
  JointImpedance(const robot::Robot& robot, const control::ImpedanceParams& params, const model::VectorJ& link_stiffness_Nm_per_rad,
                 const model::VectorJ& damping_Nms_per_rad);
  void set_target(const model::VectorJ& theta_rad);  // theta_s, motor positions
  void set_link_stiffness(const model::VectorJ& link_stiffness_Nm_per_rad);
  void set_damping(const model::VectorJ& damping_Nms_per_rad);
};

}  // namespace flex::api
