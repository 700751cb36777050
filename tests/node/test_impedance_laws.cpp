// The paper's laws as retunable control laws (api/impedance_laws.hpp) on the simulated robot:
// a new set point, stiffness or damping taken while the law runs (from another thread too), the
// stiffness through the transition's rate limit, every bad value refused whole; the joint law;
// a callback that answers with a Cartesian target.
#include <catch2/catch.hpp>
#include <atomic>
#include <cmath>
#include <thread>

#include "flex/api/impedance_laws.hpp"
#include "flex/api/robot_session.hpp"
#include "flex/design/stiffness.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/robot/controller_setup.hpp"

using namespace flex;

namespace {

const robot::Robot& lwr7() {
  static const robot::Robot r = robot::load_robot();
  return r;
}

Eigen::Vector3d link_tip(const api::RobotSession& arm) {
  model::Data data(arm.model());
  return model::forward_kinematics(arm.model(), data, arm.simulation().plant().state().q).translation();
}

void run_cycles(api::ControlSession& s, int cycles) {
  for (int k = 0; k < cycles && s.step(); ++k) {
  }
}

api::ControlOptions seconds(double duration_s) {
  api::ControlOptions o;
  o.duration_s = duration_s;
  return o;
}

}  // namespace

TEST_CASE("impedance laws: a new Cartesian set point while running moves the tip there", "[impedance-laws]") {
  auto arm = api::RobotSession::simulated(lwr7());
  api::CartesianImpedance law(lwr7(), arm->impedance_params());
  const Eigen::Vector3d start = link_tip(*arm);
  const auto s = arm->start(law, seconds(3.0));
  run_cycles(*s, 500);
  const Eigen::Vector3d goal = start + Eigen::Vector3d(0.0, 0.02, -0.01);
  law.set_target(goal, arm->impedance_params().desired_orientation);
  run_cycles(*s, 2500);
  s->finish();
  CHECK(s->result().completed);
  CHECK(law.changes_taken() == 1);
  CHECK((law.running().desired_position_m - goal).norm() == 0.0);
  CHECK((link_tip(*arm) - goal).norm() < 3e-3);  // the link side under gravity, within the design's stiffness
}

TEST_CASE("impedance laws: a stiffness change goes through the rate limit, set from another thread", "[impedance-laws]") {
  auto arm = api::RobotSession::simulated(lwr7());
  control::StiffnessTransitionOptions slow;
  slow.max_rate_per_s = 2.0;  // K0 -> K1 in at least 0.5 s
  slow.tank_capacity_J = 1.0;
  api::CartesianImpedance law(lwr7(), arm->impedance_params(), slow);
  const model::Matrix6 k0 = arm->impedance_params().cartesian_stiffness;
  model::Matrix6 link = robot::requested_link_stiffness(lwr7().config.controller);
  link.topLeftCorner<3, 3>() *= 0.5;  // softer: the tank takes energy back, only the rate limits
  const auto s = arm->start(law, seconds(2.0));
  run_cycles(*s, 200);
  std::atomic<bool> set{false};
  std::thread tuner([&] {
    law.set_link_stiffness(link);
    set = true;
  });
  tuner.join();
  REQUIRE(set);
  run_cycles(*s, 1);  // taken at this cycle's start
  const model::Matrix6 k1 = law.running().cartesian_stiffness;
  CHECK(k1 != k0);
  model::Data data(lwr7().model);
  const model::Matrix6 target = design::cartesian_stiffness_for_link_stiffness(
      link, model::jacobian(lwr7().model, data, robot::equilibrium(lwr7().config)), arm->impedance_params().spring_stiffness_Nm_per_rad);
  // One cycle moved s by at most the rate x the period.
  CHECK((k1 - k0).norm() <= 2.0 * 1e-3 * (target - k0).norm() * (1.0 + 1e-9));
  run_cycles(*s, 1000);
  CHECK((law.running().cartesian_stiffness - target).norm() < 1e-9 * target.norm());
  s->finish();
  CHECK(s->result().completed);
}

TEST_CASE("impedance laws: a bad set point, stiffness or damping is refused whole and changes nothing", "[impedance-laws]") {
  auto arm = api::RobotSession::simulated(lwr7());
  api::CartesianImpedance law(lwr7(), arm->impedance_params());
  const double nan = std::nan("");
  CHECK_THROWS_WITH(law.set_target(Eigen::Vector3d(nan, 0, 0), Eigen::Quaterniond::Identity()), Catch::Contains("finite"));
  CHECK_THROWS_WITH(law.set_target(Eigen::Vector3d::Zero(), Eigen::Quaterniond(0, 0, 0, 0)), Catch::Contains("non-zero quaternion"));
  model::Matrix6 not_spd = model::Matrix6::Identity();
  not_spd(2, 2) = -100.0;
  CHECK_THROWS_AS(law.set_link_stiffness(not_spd), design::DesignError);
  model::Matrix6 asymmetric = model::Matrix6::Identity() * 1000.0;
  asymmetric(0, 1) = 5.0;
  CHECK_THROWS_WITH(law.set_link_stiffness(asymmetric), Catch::Contains("symmetric"));
  CHECK_THROWS_WITH(law.set_damping_ratio(model::Vector6::Zero()), Catch::Contains("> 0"));
  const auto s = arm->start(law, seconds(0.1));
  while (s->step()) {
  }
  CHECK(s->result().completed);
  CHECK(law.changes_taken() == 0);
  CHECK(law.running().cartesian_stiffness == arm->impedance_params().cartesian_stiffness);
}

TEST_CASE("impedance laws: the joint law holds a new joint target", "[impedance-laws]") {
  auto arm = api::RobotSession::simulated(lwr7());
  const int n = lwr7().model.n;
  api::JointImpedance law(lwr7(), arm->impedance_params(), model::VectorJ::Constant(n, 2000.0), model::VectorJ::Constant(n, 30.0));
  CHECK_THROWS_WITH(law.set_link_stiffness(model::VectorJ::Constant(n, -1.0)), Catch::Contains("> 0"));
  CHECK_THROWS_WITH(law.set_target(model::VectorJ::Zero(n - 1)), Catch::Contains("6 values for 7"));
  model::VectorJ target = robot::equilibrium(lwr7().config);
  target[3] += 0.1;
  const auto s = arm->start(law, seconds(3.0));
  run_cycles(*s, 300);
  law.set_target(target);
  while (s->step()) {
  }
  CHECK(s->result().completed);
  const model::VectorJ q = arm->simulation().plant().state().q;
  CHECK(std::abs(q[3] - target[3]) < 0.01);  // the spring deflection under gravity at 2000 Nm/rad
  CHECK(law.running().mode == control::Mode::kJoint);
}

TEST_CASE("impedance laws: a callback may answer with a Cartesian target for the built-in law", "[impedance-laws]") {
  auto arm = api::RobotSession::simulated(lwr7());
  const Eigen::Vector3d start = link_tip(*arm);
  Eigen::Isometry3d goal = Eigen::Isometry3d::Identity();
  goal.linear() = arm->impedance_params().desired_orientation.toRotationMatrix();
  const api::Callback reach = [&](const api::State& s) {
    const double a = std::min(1.0, s.time_s / 1.0);  // 1 s of a smooth ramp, 2 cm along x
    goal.translation() = start + Eigen::Vector3d(0.02 * a * a * (3.0 - 2.0 * a), 0.0, 0.0);
    return api::Command::cartesian_target(goal);
  };
  api::ControlOptions o = seconds(2.5);
  o.budget_s = 1.0;  // function, not timing: a sanitizer build on a loaded CI machine overran 50 ms once
  const api::ControlResult r = arm->control(reach, o);
  INFO(r.reason);
  CHECK(r.completed);
  CHECK((link_tip(*arm) - goal.translation()).norm() < 3e-3);
}

TEST_CASE("impedance laws: a callback sees the link positions the torque sensors imply and the model at theta", "[impedance-laws]") {
  auto arm = api::RobotSession::simulated(lwr7());
  double worst_q_rad = 0.0, worst_g_Nm = 0.0;
  const api::Callback look = [&](const api::State& s) {
    const model::VectorJ q_true = arm->simulation().plant().state().q;
    worst_q_rad = std::max(worst_q_rad, (s.q_rad - q_true).cwiseAbs().maxCoeff());
    model::Data data(s.model());
    worst_g_Nm = std::max(worst_g_Nm, (s.gravity() - model::gravity(s.model(), data, s.theta)).cwiseAbs().maxCoeff());
    CHECK(s.tip().translation() == model::forward_kinematics(s.model(), data, s.theta).translation());
    CHECK(s.jacobian().cols() == s.model().n);
    CHECK(s.mass().rows() == s.model().n);
    return api::Command::torques(s.gravity());
  };
  api::ControlOptions o = seconds(0.2);
  o.budget_s = 1.0;  // function, not timing: a sanitizer build on a loaded CI machine overran 50 ms once
  const api::ControlResult r = arm->control(look, o);
  CHECK(r.completed);
  CHECK(worst_g_Nm == 0.0);
  CHECK(worst_q_rad < 2e-3);  // sensor noise and quantization over K, one cycle of transport
}
