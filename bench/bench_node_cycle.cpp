// Node-cycle benchmark: the central node's control cycle (FK, Jacobian, gbar with its
// iterations, M, Lambda, double diagonalization, u; control::compute) against the same law's
// body (control::compute_with) on KDL's solvers (FK, Jacobian, gravity for the gbar iteration,
// mass matrix, the links' potential), in the same run. Per-call times (each call timed), median and 99th
// percentile; one JSON document on stdout.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include "bench_harness.hpp"
#include "flex/closedloop/closed_loop.hpp"
#include "flex/control/impedance_law.hpp"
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

// KDL's kinematics and dynamics as the law's Dynamics (control/impedance_law.hpp): the node
// cycle on KDL runs the law's own body, so only the model code differs. Conversions to the law's
// Eigen types go into buffers allocated once (7-element copies, counted in KDL's time).
class KdlDynamics {
 public:
  explicit KdlDynamics(const flex::robot::Robot& robot)
      : kdl_(robot.config.urdf_path, robot.config.base_link, robot.config.tip_link), n_(robot.model.n),
        q_(static_cast<unsigned>(n_)), g_(n_), J_(6, n_), M_(n_, n_) {}

  const VectorJ& gravity(const VectorJ& q) {
    const KDL::JntArray& g = kdl_.kdl_gravity(load(q));
    for (int i = 0; i < n_; ++i) g_[i] = g(static_cast<unsigned>(i));
    return g_;
  }
  // The links' potential energy at q: every segment's centre of mass, one pass down the chain.
  double potential(const VectorJ& q) {
    load(q);
    KDL::Frame T = KDL::Frame::Identity();
    double v = 0.0;
    unsigned j = 0;
    for (const KDL::Segment& s : kdl_.chain().segments) {
      T = T * s.pose(s.getJoint().getType() == KDL::Joint::None ? 0.0 : q_(j++));
      const KDL::RigidBodyInertia& I = s.getInertia();
      v += I.getMass() * 9.81 * (T * I.getCOG()).z();  // gravity -9.81 m/s^2 along z (the model's)
    }
    return v;
  }
  const flex::model::Jacobian& jacobian(const VectorJ& q) {
    const KDL::Frame& f = kdl_.kdl_fk(load(q));
    for (int r = 0; r < 3; ++r) {
      tip_.translation()[r] = f.p(r);
      for (int c = 0; c < 3; ++c) tip_.linear()(r, c) = f.M(r, c);
    }
    const KDL::Jacobian& jk = kdl_.kdl_jacobian(q_);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < n_; ++c) J_(r, c) = jk(static_cast<unsigned>(r), static_cast<unsigned>(c));
    return J_;
  }
  const Eigen::Isometry3d& tip() const { return tip_; }
  const flex::model::MatrixJ& mass(const VectorJ& q) {
    const KDL::JntSpaceInertiaMatrix& mk = kdl_.kdl_mass(load(q));
    for (int r = 0; r < n_; ++r)
      for (int c = 0; c < n_; ++c) M_(r, c) = mk(static_cast<unsigned>(r), static_cast<unsigned>(c));
    return M_;
  }

 private:
  const KDL::JntArray& load(const VectorJ& q) {
    for (int i = 0; i < n_; ++i) q_(static_cast<unsigned>(i)) = q[i];
    return q_;
  }
  flex::test::KdlReference kdl_;
  int n_;
  KDL::JntArray q_;
  VectorJ g_;
  flex::model::Jacobian J_;
  flex::model::MatrixJ M_;
  Eigen::Isometry3d tip_ = Eigen::Isometry3d::Identity();
};

}  // namespace

int main() {
  const auto robot = flex::robot::load_robot();
  auto params = flex::robot::impedance_params(robot);
  // As the simulated loop runs it: (35) with the delay correction of the default loop.
  params.loop_correction = flex::robot::loop_correction_for(robot, params, flex::robot::LoopDelays{});
  flex::control::ControllerData data(robot.model), kdl_data(robot.model);
  KdlDynamics kdl(robot);
  const auto kdl_compute = [&](const VectorJ& theta, const VectorJ& theta_dot) -> const VectorJ& {
    flex::control::compute_with(kdl, params, kdl_data, theta, theta_dot);
    return kdl_data.u;
  };
  const VectorJ theta0 = flex::robot::equilibrium(robot.config);
  // A slow motion through the workspace: the warm-started gbar sees realistic changes per cycle.
  auto theta_at = [&](int k) {
    VectorJ t = theta0;
    for (int i = 0; i < robot.model.n; ++i) t[i] += 0.2 * std::sin(1e-3 * k * (1.0 + 0.3 * i));
    return t;
  };
  const VectorJ theta_dot = VectorJ::Constant(robot.model.n, 0.2);
  const VectorJ u_check_ours = (flex::control::compute(robot.model, params, data, theta0, theta_dot), data.u);
  const VectorJ u_check_kdl = kdl_compute(theta0, theta_dot);
  const double v0_ours = data.potential_J, v0_kdl = kdl_data.potential_J;
  double iterations_sum = 0.0;
  int cycles = 0;
  const int calls = 20000;
  const Stats ours = per_call([&](int k) {
    flex::control::compute(robot.model, params, data, theta_at(k), theta_dot);
    iterations_sum += data.gravity_iterations;
    ++cycles;
    flex::bench::do_not_optimize(data.u[0]);
  }, calls);
  const Stats theirs = per_call([&](int k) { flex::bench::do_not_optimize(kdl_compute(theta_at(k), theta_dot)[0]); }, calls);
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
  out["potential_change_difference_J"] = (data.potential_J - v0_ours) - (kdl_data.potential_J - v0_kdl);
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
