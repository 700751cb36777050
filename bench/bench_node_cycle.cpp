// Node-cycle benchmark: the central node's control cycle (FK, Jacobian, gbar with its
// iterations, M, Lambda, double diagonalization, u; control::compute) against the same cycle
// built on KDL's solvers (FK, Jacobian, gravity for the gbar iteration, mass matrix) with the
// same design code, in the same run. Per-call times (each call timed), median and 99th
// percentile; one JSON document on stdout.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include "bench_harness.hpp"
#include "flex/closedloop/closed_loop.hpp"
#include "flex/control/orientation.hpp"
#include "flex/design/damping.hpp"
#include "flex/robot/controller_setup.hpp"
#include "kdl_reference.hpp"

namespace {

using flex::model::VectorJ;

struct Stats {
  double median_ns, p99_ns;
};

template <typename F>
Stats per_call(F&& f, int calls) {
  std::vector<double> t(static_cast<std::size_t>(calls));
  for (int k = 0; k < calls / 10; ++k) f(k);  // warm up
  for (int k = 0; k < calls; ++k) {
    const auto a = std::chrono::steady_clock::now();
    f(k);
    const auto b = std::chrono::steady_clock::now();
    t[static_cast<std::size_t>(k)] = std::chrono::duration<double, std::nano>(b - a).count();
  }
  std::sort(t.begin(), t.end());
  return {t[t.size() / 2], t[static_cast<std::size_t>(0.99 * static_cast<double>(t.size()))]};
}

// The node cycle on KDL: the same law and design code, KDL's kinematics and dynamics, and the
// same outputs as control::compute: u limited in torque and rate, V's controller part (the
// links' potential at qbar over one pass of KDL's segment frames), J^T D_x J + d_n N.
class KdlCycle {
 public:
  KdlCycle(const flex::robot::Robot& robot, const flex::control::ImpedanceParams& p)
      : p_(p), kdl_(robot.config.urdf_path, robot.config.base_link, robot.config.tip_link), n_(robot.model.n),
        q_(static_cast<unsigned>(n_)), qbar_(static_cast<unsigned>(n_)) {}

  const VectorJ& compute(const VectorJ& theta, const VectorJ& theta_dot) {
    for (int i = 0; i < n_; ++i) q_(static_cast<unsigned>(i)) = theta[i];
    if (!started_) qbar_ = q_;
    started_ = true;
    int iterations = 0;
    for (; iterations < p_.gravity_max_iterations; ++iterations) {
      const KDL::JntArray& g = kdl_.kdl_gravity(qbar_);
      double step = 0.0;
      for (int i = 0; i < n_; ++i) {
        const double next = theta[i] - g(static_cast<unsigned>(i)) / p_.spring_stiffness_Nm_per_rad[i];
        step = std::max(step, std::abs(next - qbar_(static_cast<unsigned>(i))));
        qbar_(static_cast<unsigned>(i)) = next;
      }
      if (step <= p_.gravity_tolerance_rad) break;
    }
    for (int i = 0; i < n_; ++i) gbar_[i] = p_.spring_stiffness_Nm_per_rad[i] * (theta[i] - qbar_(static_cast<unsigned>(i)));
    const KDL::Frame& f = kdl_.kdl_fk(q_);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      pose.translation()[r] = f.p(r);
      for (int c = 0; c < 3; ++c) pose.linear()(r, c) = f.M(r, c);
    }
    const KDL::Jacobian& jk = kdl_.kdl_jacobian(q_);
    flex::model::Jacobian J(6, n_);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < n_; ++c) J(r, c) = jk(static_cast<unsigned>(r), static_cast<unsigned>(c));
    const KDL::JntSpaceInertiaMatrix& mk = kdl_.kdl_mass(q_);
    flex::model::MatrixJ M(n_, n_);
    for (int r = 0; r < n_; ++r)
      for (int c = 0; c < n_; ++c) M(r, c) = mk(static_cast<unsigned>(r), static_cast<unsigned>(c));
    const flex::model::Matrix6 inverse_lambda = flex::design::inverse_cartesian_mass(M, p_.desired_motor_inertia, J);
    const flex::model::Matrix6 damping = flex::design::damping_from_inverse_mass(p_.damping_design, inverse_lambda,
                                                                                 p_.stiffness, p_.damping_ratio, &workspace_,
                                                                                 p_.loop_correction);
    const auto e = flex::control::pose_error(pose, p_.desired_position_m, p_.desired_orientation);
    const flex::model::Vector6 wrench = e.gradient.transpose() * (p_.stiffness * e.error) + damping * (J * theta_dot);
    const flex::model::MatrixJ N = flex::control::nullspace_projector(J);
    const VectorJ offset = theta - p_.reference_rad;
    const VectorJ u_unlimited = -J.transpose() * wrench - p_.nullspace_stiffness_Nm_per_rad * (p_.reference_projector * offset) -
                                p_.nullspace_damping_Nms_per_rad * (N * theta_dot) + gbar_;
    potential_ = 0.5 * e.error.dot(p_.stiffness * e.error) + 0.5 * p_.nullspace_stiffness_Nm_per_rad * offset.dot(p_.reference_projector * offset) -
                 (link_potential(qbar_) + 0.5 * gbar_.dot(gbar_.cwiseQuotient(p_.spring_stiffness_Nm_per_rad)));
    const flex::model::Jacobian DJ = damping * J;
    joint_damping_ = J.transpose().lazyProduct(DJ) + p_.nullspace_damping_Nms_per_rad * N;
    for (int i = 0; i < n_; ++i) {
      double u = std::clamp(u_unlimited[i], -p_.torque_limit_Nm[i], p_.torque_limit_Nm[i]);
      if (has_previous_) {
        const double step = p_.torque_rate_limit_Nm_per_s * p_.period_s;
        u = std::clamp(u, u_[i] - step, u_[i] + step);
      }
      u_[i] = u;
    }
    has_previous_ = true;
    iterations_ = iterations + 1;
    return u_;
  }
  int iterations() const { return iterations_; }
  double potential_J() const { return potential_; }
  // The links' potential energy at q: every segment's centre of mass, one pass down the chain.
  double link_potential(const KDL::JntArray& q) const {
    KDL::Frame T = KDL::Frame::Identity();
    double v = 0.0;
    unsigned j = 0;
    for (const KDL::Segment& s : kdl_.chain().segments) {
      T = T * s.pose(s.getJoint().getType() == KDL::Joint::None ? 0.0 : q(j++));
      const KDL::RigidBodyInertia& I = s.getInertia();
      v += I.getMass() * 9.81 * (T * I.getCOG()).z();  // gravity -9.81 m/s^2 along z (the model's)
    }
    return v;
  }

 private:
  flex::control::ImpedanceParams p_;
  flex::test::KdlReference kdl_;
  int n_;
  KDL::JntArray q_, qbar_;
  VectorJ gbar_ = VectorJ::Zero(7), u_ = VectorJ::Zero(7);
  flex::model::MatrixJ joint_damping_;
  double potential_ = 0.0;
  bool started_ = false, has_previous_ = false;
  int iterations_ = 0;
  flex::design::DampingWorkspace workspace_;  // warm starts, as the flex cycle has
};

}  // namespace

int main() {
  const auto robot = flex::robot::load_robot();
  auto params = flex::robot::impedance_params(robot);
  // As the simulated loop runs it: (35) with the delay correction of the default loop.
  params.loop_correction = flex::closedloop::loop_correction_for(robot, params, flex::closedloop::ClosedLoopOptions{});
  flex::control::ControllerData data(robot.model);
  KdlCycle kdl(robot, params);
  const VectorJ theta0 = flex::robot::equilibrium(robot.config);
  // A slow motion through the workspace: the warm-started gbar sees realistic changes per cycle.
  auto theta_at = [&](int k) {
    VectorJ t = theta0;
    for (int i = 0; i < robot.model.n; ++i) t[i] += 0.2 * std::sin(1e-3 * k * (1.0 + 0.3 * i));
    return t;
  };
  const VectorJ theta_dot = VectorJ::Constant(robot.model.n, 0.2);
  const VectorJ u_check_ours = (flex::control::compute(robot.model, params, data, theta0, theta_dot), data.u);
  const VectorJ u_check_kdl = kdl.compute(theta0, theta_dot);
  const double v0_ours = data.potential_J, v0_kdl = kdl.potential_J();
  double iterations_sum = 0.0;
  int cycles = 0;
  const int calls = 20000;
  const Stats ours = per_call([&](int k) {
    flex::control::compute(robot.model, params, data, theta_at(k), theta_dot);
    iterations_sum += data.gravity_iterations;
    ++cycles;
    flex::bench::do_not_optimize(data.u[0]);
  }, calls);
  const Stats theirs = per_call([&](int k) { flex::bench::do_not_optimize(kdl.compute(theta_at(k), theta_dot)[0]); }, calls);
  nlohmann::json out;
  out["model"] = robot.config.name;
  out["cycle"] = "FK, J, gbar (warm-started contraction), M, Lambda, double diagonalization, u limited, V, J^T D_x J + d_n N";
  out["calls"] = calls;
  out["flex"] = {{"median_ns", ours.median_ns}, {"p99_ns", ours.p99_ns}, {"gbar_iterations_mean", iterations_sum / cycles}};
  out["kdl"] = {{"median_ns", theirs.median_ns}, {"p99_ns", theirs.p99_ns}};
  out["speedup_median"] = theirs.median_ns / ours.median_ns;
  out["speedup_p99"] = theirs.p99_ns / ours.p99_ns;
  out["u_difference_max_Nm"] = (u_check_ours - u_check_kdl).cwiseAbs().maxCoeff();
  // V's controller part from both, as a change from theta0 (KDL's chain counts the fixed base
  // segments too: a constant).
  out["potential_change_difference_J"] = (data.potential_J - v0_ours) - (kdl.potential_J() - v0_kdl);
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
