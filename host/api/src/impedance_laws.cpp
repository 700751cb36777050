#include "flex/api/impedance_laws.hpp"

#include <stdexcept>
#include <string>

#include "flex/design/stiffness.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/robot/controller_setup.hpp"

namespace flex::api {

namespace {

template <typename V>
void require_finite(const V& v, Eigen::Index size, const char* what) {
  if (v.size() != size) {
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(v.size()) + " values for " + std::to_string(size));
  }
  if (!v.allFinite()) throw std::invalid_argument(std::string(what) + " must be finite");
}

void require_positive(const model::VectorJ& v, Eigen::Index size, const char* what) {
  require_finite(v, size, what);
  if (!(v.minCoeff() > 0.0)) throw std::invalid_argument(std::string(what) + " must be > 0 for every joint");
}

control::ImpedanceParams in_mode(control::ImpedanceParams p, control::Mode mode) {
  p.mode = mode;
  return p;
}

}  // namespace

TunableImpedance::TunableImpedance(const robot::Robot& robot, const control::ImpedanceParams& params, control::Mode mode,
                                   control::StiffnessTransitionOptions options)
    : robot_(robot), params_(in_mode(params, mode)), data_(robot.model), transition_(params.cartesian_stiffness, options), staged_(params_) {}

control::ImpedanceParams TunableImpedance::staged() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return staged_;
}

void TunableImpedance::stage(const control::ImpedanceParams& next) {
  const std::lock_guard<std::mutex> lock(mutex_);
  staged_ = next;
  staged_.mode = params_.mode;  // a law keeps its kind
  pending_ = true;
}

void TunableImpedance::set_params(const control::ImpedanceParams& params) {
  edit([&](control::ImpedanceParams& next) { next = params; });
}

node::LawStatus TunableImpedance::compute(const node::RobotState& state, model::VectorJ& u) {
  {
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (lock.owns_lock() && pending_) {
      const model::Matrix6 applied = params_.cartesian_stiffness;
      const model::Matrix6 target = staged_.cartesian_stiffness;
      params_ = staged_;  // fixed-size members only: a copy without allocation
      params_.cartesian_stiffness = applied;
      pending_ = false;
      lock.unlock();
      if (target != transition_.target()) transition_.request(target);
      taken_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  if (control::compute(robot_.model, params_, data_, state.theta, state.theta_dot) != control::Status::kOk) return node::LawStatus::kFailed;
  transition_.update(data_, state.theta_dot, params_);  // K_x of the next cycle
  if (params_.mode == control::Mode::kCartesian) {
    tip_error_m_ = data_.pose_error.head<3>().norm();
    max_tip_error_m_ = std::max(max_tip_error_m_, tip_error_m_);
  }
  u = data_.u;
  return node::LawStatus::kOk;
}

CartesianImpedance::CartesianImpedance(const robot::Robot& robot, const control::ImpedanceParams& params,
                                       control::StiffnessTransitionOptions options)
    : TunableImpedance(robot, params, control::Mode::kCartesian, options) {
  robot::check_condition18(robot, in_mode(params, control::Mode::kCartesian));
}

void CartesianImpedance::set_target(const Eigen::Vector3d& position_m, const Eigen::Quaterniond& orientation) {
  if (!position_m.allFinite() || !orientation.coeffs().allFinite() || !(orientation.norm() > 1e-9)) {
    throw std::invalid_argument("Cartesian target: a finite position and a finite, non-zero quaternion");
  }
  edit([&](control::ImpedanceParams& next) {
    next.desired_position_m = position_m;
    next.desired_orientation = orientation.normalized();
  });
}

void CartesianImpedance::set_link_stiffness(const model::Matrix6& link_stiffness) {
  require_finite(link_stiffness.reshaped(), 36, "link stiffness K_ex");
  if (!link_stiffness.isApprox(link_stiffness.transpose(), 1e-12)) throw design::DesignError("link stiffness K_ex must be symmetric");
  edit([&](control::ImpedanceParams& next) {
    model::Data data(robot_.model);
    const model::Jacobian J = model::jacobian(robot_.model, data, robot::equilibrium(robot_.config));
    next.cartesian_stiffness = design::cartesian_stiffness_for_link_stiffness(link_stiffness, J, next.spring_stiffness_Nm_per_rad);  // (27), throws
    robot::check_condition18(robot_, next);
  });
}

void CartesianImpedance::set_damping_ratio(const model::Vector6& damping_ratio) {
  require_finite(damping_ratio, 6, "damping ratio");
  if (!(damping_ratio.minCoeff() > 0.0)) throw std::invalid_argument("damping ratio must be > 0 in every direction");
  edit([&](control::ImpedanceParams& next) {
    next.damping_ratio = damping_ratio;
    robot::check_condition18(robot_, next);
  });
}

JointImpedance::JointImpedance(const robot::Robot& robot, const control::ImpedanceParams& params,
                               const model::VectorJ& link_stiffness_Nm_per_rad, const model::VectorJ& damping_Nms_per_rad)
    : TunableImpedance(robot, params, control::Mode::kJoint, {}) {
  const Eigen::Index n = robot.model.n;
  require_positive(link_stiffness_Nm_per_rad, n, "joint link stiffness");
  require_finite(damping_Nms_per_rad, n, "joint damping");
  edit([&](control::ImpedanceParams& p) {
    p.joint_target_rad = robot::equilibrium(robot.config);
    p.joint_stiffness_Nm_per_rad = design::joint_stiffness_for_link_stiffness(link_stiffness_Nm_per_rad, p.spring_stiffness_Nm_per_rad);
    p.joint_damping_Nms_per_rad = damping_Nms_per_rad;
    robot::check_condition18(robot, p);
  });
}

void JointImpedance::set_target(const model::VectorJ& theta_rad) {
  require_finite(theta_rad, robot_.model.n, "joint target");
  edit([&](control::ImpedanceParams& next) {
    next.joint_target_rad = theta_rad;
  });
}

void JointImpedance::set_link_stiffness(const model::VectorJ& link_stiffness_Nm_per_rad) {
  require_positive(link_stiffness_Nm_per_rad, robot_.model.n, "joint link stiffness");
  edit([&](control::ImpedanceParams& next) {
    next.joint_stiffness_Nm_per_rad = design::joint_stiffness_for_link_stiffness(link_stiffness_Nm_per_rad, next.spring_stiffness_Nm_per_rad);
    robot::check_condition18(robot_, next);
  });
}

void JointImpedance::set_damping(const model::VectorJ& damping_Nms_per_rad) {
  require_finite(damping_Nms_per_rad, robot_.model.n, "joint damping");
  if (!(damping_Nms_per_rad.minCoeff() >= 0.0)) throw std::invalid_argument("joint damping must be >= 0 for every joint");
  edit([&](control::ImpedanceParams& next) {
    next.joint_damping_Nms_per_rad = damping_Nms_per_rad;
    robot::check_condition18(robot_, next);
  });
}

}  // namespace flex::api
