// Parameter safety on the YAML and command-line paths, with a robot running: a reload of
// ROBOT.yaml with --set overrides that breaks a rule is refused with a message naming it, and the
// running parameters stay in force (bit for bit), the arm keeps holding; a valid one applies.
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/robot/params_update.hpp"
#include "flex/io/robot_config.hpp"
#include "flex/robot/controller_setup.hpp"

using namespace flex;

namespace {

bool same(const control::ImpedanceParams& a, const control::ImpedanceParams& b) {
  return a.cartesian_stiffness == b.cartesian_stiffness && a.damping_ratio == b.damping_ratio && a.desired_position_m == b.desired_position_m &&
         a.torque_limit_Nm == b.torque_limit_Nm && a.torque_rate_limit_Nm_per_s == b.torque_rate_limit_Nm_per_s &&
         a.nullspace_damping_Nms_per_rad == b.nullspace_damping_Nms_per_rad && a.damping_design == b.damping_design;
}

bool all_enabled(const closedloop::ClosedLoop& loop) {
  for (int j = 1; j <= 7; ++j) {
    if (loop.board(j).state() != protocol::JointState::kEnabled) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("params update: a violating reload is refused by name, the running parameters stay", "[sim][params]") {
  const robot::Robot robot = robot::load_robot();
  closedloop::ClosedLoopOptions o;
  o.can_bus = true;
  closedloop::ClosedLoop loop(robot, robot::node_params(robot), o);
  for (int k = 0; k < 200; ++k) loop.cycle();
  const std::string path = io::default_robot_config_path();
  struct Case {
    std::vector<std::string> sets;
    const char* names;  // what the message must say
  };
  const std::vector<Case> cases = {
      {{"controller.link_stiffness_N_per_m=[-800,5000,5000]"}, "link_stiffness_N_per_m' values must be > 0"},  // K_x > 0
      {{"controller.link_stiffness_N_per_m=[800,5e7,5000]"}, "K_ex^-1 - J K^-1 J^T"},                         // K - K_e > 0
      {{"joint1.torque_derivative_gain_Nms_per_rad=300"}, "condition (18)"},
      {{"controller.torque_rate_limit_Nm_per_s=-5"}, "torque_rate_limit_Nm_per_s' must be > 0"},
      {{"joints[1].joint_torque_limit_Nm=0"}, "joint 2 (joints[1]): 'joint_torque_limit_Nm' must be > 0"},
      {{"controller.damping_ratio=[1,1,.nan,1,1,1]"}, "not a finite number"},
      {{"controller.equilibrium_rad=[0,0.6,0,-1.4,0,1.1,.inf]"}, "not a finite number"},
      {{"controller.no_such_key=1"}, "no key 'controller.no_such_key'"},
      {{"joint3.stiffness_Nm_per_rad=12000"}, "torque loop differs"},  // the boards' parameters
  };
  for (const auto& c : cases) {
    INFO(c.sets.front());
    const control::ImpedanceParams before = loop.params();
    const robot::ParamsUpdate u = robot::update_params(robot, path, c.sets, loop.params());
    CHECK_FALSE(u.applied);
    CHECK_THAT(u.error, Catch::Contains(c.names));
    CHECK(same(loop.params(), before));
    for (int k = 0; k < 50; ++k) loop.cycle();
    CHECK(all_enabled(loop));
    CHECK(loop.controller().pose_error.head<3>().norm() < 1e-3);
  }
  // A valid change applies whole: xi = 0.7 everywhere.
  const robot::ParamsUpdate ok =
      robot::update_params(robot, path, {"controller.damping_ratio=[0.7,0.7,0.7,0.7,0.7,0.7]"}, loop.params());
  CHECK(ok.applied);
  CHECK(ok.error.empty());
  CHECK(loop.params().damping_ratio == model::Vector6::Constant(0.7));
  for (int k = 0; k < 200; ++k) loop.cycle();
  CHECK(all_enabled(loop));
}

TEST_CASE("params update: another robot is refused", "[sim][params]") {
  const robot::Robot robot = robot::load_robot();
  control::ImpedanceParams active = robot::node_params(robot);
  const control::ImpedanceParams before = active;
  const auto u = robot::update_params(robot, FLEX_TEST_IIWA14_CONFIG, {}, active);
  CHECK_FALSE(u.applied);
  CHECK_THAT(u.error, Catch::Contains("another robot"));
  CHECK(same(active, before));
}
