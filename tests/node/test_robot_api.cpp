// The robot as a library (api/robot_session.hpp) on the simulated robot: a user's own joint-space
// law holds the arm; the paper's impedance law through the same API; the library's limits hold
// whatever the callback returns; a callback that throws, returns NaN or overruns its budget stops
// the arm with the reason; the start-up refuses to enable on such a callback.
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "flex/api/robot_session.hpp"
#include "flex/model/algorithms.hpp"

using namespace flex;

namespace {

const robot::Robot& lwr7() {
  static const robot::Robot r = robot::load_robot();
  return r;
}

bool every_board(const api::RobotSession& arm, protocol::JointState s) {
  for (int j = 1; j <= arm.model().n; ++j) {
    if (arm.simulation().board(j).state() != s) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("robot api: a user's own joint-space law in 30 lines holds the arm on the simulated robot", "[robot-api]") {
  auto arm = api::RobotSession::simulated(lwr7());
  // The user's law: gravity at the motor position, a joint spring towards where it started and a damper.
  model::Data data(arm->model());
  model::VectorJ theta0;
  const api::Callback hold = [&](const node::RobotState& s) {
    if (s.cycle == 0) theta0 = s.theta;
    api::Torques t;
    t.u_Nm = model::gravity(arm->model(), data, s.theta) - 300.0 * (s.theta - theta0) - 30.0 * s.theta_dot;
    return t;
  };
  api::ControlOptions o;
  o.duration_s = 1.0;
  o.budget_s = 1.0;  // function, not timing: a loaded machine may preempt a call (a sanitizer build once overran 50 ms)
  const api::ControlResult r = arm->control(hold, o);
  CHECK(r.started);
  CHECK(r.completed);
  CHECK(r.stop_reason == node::StopReason::kNone);
  CHECK(r.reason.empty());
  CHECK(r.cycles == 1000);
  CHECK(r.robot_time_s == Approx(1.0));
  const model::VectorJ q = arm->simulation().plant().state().q;
  CHECK((q - theta0).cwiseAbs().maxCoeff() < 0.02);  // held within about a degree (spring deflection under gravity)
  CHECK(every_board(*arm, protocol::JointState::kReady));  // the run's end disabled every joint
  CHECK(r.callback_worst_s > 0.0);
}

TEST_CASE("robot api: the paper's impedance law runs through the same API and holds the tip", "[robot-api]") {
  auto arm = api::RobotSession::simulated(lwr7());
  control::ControllerData controller(arm->model());
  node::ImpedanceLaw law(arm->model(), arm->impedance_params(), controller);
  model::Data data(arm->model());
  const Eigen::Vector3d tip0 = model::forward_kinematics(arm->model(), data, arm->simulation().plant().state().q).translation();
  api::ControlOptions o;
  o.duration_s = 0.5;
  const api::ControlResult r = arm->control(law, o);
  CHECK(r.completed);
  CHECK(r.cycles == 500);
  const Eigen::Vector3d tip = model::forward_kinematics(arm->model(), data, arm->simulation().plant().state().q).translation();
  CHECK((tip - tip0).norm() < 5e-3);
}

TEST_CASE("robot api: whatever the callback returns, the library holds u to the joint's rated torque and the rate limit", "[robot-api]") {
  auto arm = api::RobotSession::simulated(lwr7());
  const double limit_Nm = lwr7().config.joints[0].joint_torque_limit_Nm;
  const double step_Nm = arm->impedance_params().torque_rate_limit_Nm_per_s * arm->impedance_params().period_s;
  double worst_step_Nm = 0.0, worst_Nm = 0.0, last = 0.0;
  std::uint64_t seen = 0;
  const api::Callback wild = [&](const node::RobotState& s) {
    // What the boards were last commanded is what the node sent the cycle before.
    const double now = arm->simulation().board(1).command_Nm().to_double();
    if (s.cycle > 2) worst_step_Nm = std::max(worst_step_Nm, std::abs(now - last));
    worst_Nm = std::max(worst_Nm, std::abs(now));
    last = now;
    ++seen;
    api::Torques t;
    t.u_Nm = model::VectorJ::Constant(arm->model().n, s.cycle % 2 == 0 ? 1e6 : -1e6);
    return t;
  };
  api::ControlOptions o;
  o.budget_s = 1.0;  // function, not timing: a sanitizer build on a loaded CI machine overran 50 ms once
  o.duration_s = 0.01;  // u jumps by the rate limit every cycle: longer, and the boards' own checks stop the joints
  const api::ControlResult r = arm->control(wild, o);
  INFO(r.reason);
  CHECK(r.completed);
  CHECK(seen == 11);  // the start-up's command and 10 cycles
  CHECK(r.limited_cycles == 11);
  CHECK(worst_Nm <= limit_Nm + 1e-3);
  CHECK(worst_step_Nm <= step_Nm + 0.1);  // the wire's torque resolution
}

TEST_CASE("robot api: a callback that throws, returns NaN or overruns its budget stops every joint, with the reason", "[robot-api]") {
  struct Case {
    const char* what;
    node::StopReason reason;
    const char* text;
  };
  const Case cases[] = {
      {"throws", node::StopReason::kLawThrew, "the control law threw an exception"},
      {"nan", node::StopReason::kLawNotFinite, "the control law returned a torque that is not finite"},
      {"slow", node::StopReason::kLawOverran, "the control law overran its time budget"},
  };
  for (const Case& k : cases) {
    INFO(k.what);
    auto arm = api::RobotSession::simulated(lwr7());
    model::Data data(arm->model());
    const std::string what = k.what;
    const api::Callback law = [&](const node::RobotState& s) {
      api::Torques t;
      t.u_Nm = model::gravity(arm->model(), data, s.theta);
      if (s.cycle == 100) {
        if (what == "throws") throw std::runtime_error("a bug in the user's law");
        if (what == "nan") t.u_Nm[3] = std::nan("");
        if (what == "slow") std::this_thread::sleep_for(std::chrono::milliseconds(1500));
      }
      return t;
    };
    api::ControlOptions o;
    o.duration_s = 1.0;
    o.budget_s = 0.5;  // far above a call's time even preempted on a loaded machine, far below the slow call's 1.5 s
    const api::ControlResult r = arm->control(law, o);
    CHECK(r.started);
    CHECK_FALSE(r.completed);
    CHECK(r.stop_reason == k.reason);
    CHECK(r.reason == k.text);
    CHECK(r.cycles == 100);
    CHECK(every_board(*arm, protocol::JointState::kSafeStop));
  }
}

TEST_CASE("robot api: a callback that fails at the start-up enables nothing", "[robot-api]") {
  auto arm = api::RobotSession::simulated(lwr7());
  const api::Callback broken = [&](const node::RobotState&) -> api::Torques { throw std::logic_error("not ready"); };
  api::ControlOptions o;
  o.budget_s = 1.0;  // function, not timing: a sanitizer build on a loaded CI machine overran 50 ms once
  const api::ControlResult r = arm->control(broken, o);
  CHECK_FALSE(r.started);
  CHECK_FALSE(r.completed);
  CHECK(r.stop_reason == node::StopReason::kLawThrew);
  CHECK(r.cycles == 0);
  for (int j = 1; j <= arm->model().n; ++j) CHECK(arm->simulation().board(j).state() != protocol::JointState::kEnabled);
}

TEST_CASE("robot api: a callback may end the run early: the joints are disabled there", "[robot-api]") {
  auto arm = api::RobotSession::simulated(lwr7());
  model::Data data(arm->model());
  const api::Callback short_run = [&](const node::RobotState& s) {
    api::Torques t;
    t.u_Nm = model::gravity(arm->model(), data, s.theta);
    t.finished = s.cycle == 20;
    return t;
  };
  api::ControlOptions o;
  o.duration_s = 10.0;
  o.budget_s = 1.0;  // function, not timing: a sanitizer build on a loaded CI machine overran 50 ms once
  const api::ControlResult r = arm->control(short_run, o);
  CHECK(r.completed);
  CHECK(r.cycles == 20);
  CHECK(every_board(*arm, protocol::JointState::kReady));
}
