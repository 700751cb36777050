// The simulated robot behind the session (api/robot_session.hpp) as flexctl sim's scenarios use it:
// a run under the simulation's own law is the closed loop itself, cycle for cycle, on both
// transports; every run starts afresh, and a law given from outside runs as the built-in one;
// after a stop the world runs on (coast) and restart() is the node's recovery; a law that gives no
// u at the start-up enables nothing; finish() disables every joint whatever the bus's delay; the
// options the session cannot honour are refused; a restart that does not come back ends the run
// and says so; a duration of 0 asks the law nothing; a start-up that throws leaves no law behind;
// control() ends once a stop reached the boards.
#include <catch2/catch.hpp>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

#include "flex/api/robot_session.hpp"
#include "flex/robot/controller_setup.hpp"

using namespace flex;

namespace {

const robot::Robot& lwr7() {
  static const robot::Robot r = robot::load_robot();
  return r;
}

bool same_bits(const model::VectorJ& a, const model::VectorJ& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

api::ControlOptions unlimited() {
  api::ControlOptions o;
  o.duration_s = std::numeric_limits<double>::infinity();
  return o;
}

bool every_board_in(const closedloop::ClosedLoop& loop, protocol::JointState s) {
  for (int j = 1; j <= lwr7().model.n; ++j) {
    if (loop.board(j).state() != s) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("simulated session: a run under the simulation's own law is the closed loop itself, cycle for cycle", "[robot-api][sim]") {
  const robot::Robot& robot = lwr7();
  model::VectorJ rest = robot::equilibrium(robot.config);
  rest[1] += 0.03;  // off the set point: the arm moves
  rest[4] -= 0.04;
  struct Transport {
    const char* name;
    bool can_bus;
    int delay;
  };
  for (const Transport t : {Transport{"can", true, 1}, Transport{"direct", false, 1}, Transport{"direct, delay 2", false, 2}}) {
    INFO(t.name);
    closedloop::ClosedLoopOptions o;
    o.can_bus = t.can_bus;
    o.transport_delay_cycles = t.delay;
    const control::ImpedanceParams params = robot::impedance_params(robot);
    closedloop::ClosedLoop bare(robot, params, o);
    bare.reset_at_rest(rest);
    auto arm = api::RobotSession::simulated(robot, api::SimulationOptions{o, params, rest});
    const auto run = arm->start(unlimited());
    const closedloop::ClosedLoop& loop = arm->simulation();
    REQUIRE(same_bits(loop.plant().state().theta, rest));
    bool moved = false;
    for (int c = 0; c < 400; ++c) {
      REQUIRE(run->step());
      bare.cycle();
      REQUIRE(same_bits(loop.plant().state().q, bare.plant().state().q));
      REQUIRE(same_bits(loop.plant().state().theta, bare.plant().state().theta));
      REQUIRE(same_bits(loop.command(), bare.command()));
      moved = moved || (loop.plant().state().theta - rest).norm() > 1e-3;
    }
    CHECK(moved);
    CHECK(loop.node_stats().cycles == bare.node_stats().cycles);
    CHECK(loop.node_counts().accepted == bare.node_counts().accepted);
  }
}

TEST_CASE("simulated session: every run starts afresh, and a given law runs as the built-in one", "[robot-api][sim]") {
  const robot::Robot& robot = lwr7();
  closedloop::ClosedLoopOptions o;
  o.can_bus = true;  // the modeled sensors' noise: a run that does not start afresh drifts from a fresh loop
  const control::ImpedanceParams params = robot::impedance_params(robot);
  auto arm = api::RobotSession::simulated(robot, api::SimulationOptions{o, params, std::nullopt});
  {
    const auto first = arm->start(unlimited());
    arm->simulation().params().desired_position_m.z() -= 0.01;  // retuned in the first run only
    for (int c = 0; c < 200; ++c) REQUIRE(first->step());
  }
  closedloop::ClosedLoop bare(robot, params, o);
  const auto second = arm->start(unlimited());
  for (int c = 0; c < 300; ++c) {
    REQUIRE(second->step());
    bare.cycle();
    REQUIRE(same_bits(arm->simulation().plant().state().q, bare.plant().state().q));
  }
  // The same law given from outside (node::ImpedanceLaw on the same parameters): the same run.
  auto other = api::RobotSession::simulated(robot, api::SimulationOptions{o, params, std::nullopt});
  control::ControllerData data(robot.model);
  node::ImpedanceLaw law(robot.model, other->simulation().params(), data);
  const auto given = other->start(law, unlimited());
  closedloop::ClosedLoop reference(robot, params, o);
  for (int c = 0; c < 300; ++c) {
    REQUIRE(given->step());
    reference.cycle();
    REQUIRE(same_bits(other->simulation().plant().state().q, reference.plant().state().q));
    REQUIRE(same_bits(other->simulation().command(), reference.command()));
  }
}

TEST_CASE("simulated session: a law that never gives u at the start-up enables nothing, ever", "[robot-api][sim]") {
  struct NoAnswer final : node::ControlLaw {
    int calls = 0;
    node::LawStatus compute(const node::RobotState&, model::VectorJ&) override {
      ++calls;
      return node::LawStatus::kFailed;
    }
  };
  const robot::Robot& robot = lwr7();
  auto arm = api::RobotSession::simulated(robot);
  NoAnswer law;
  const auto run = arm->start(law, unlimited());  // throws nothing
  CHECK(law.calls > 0);
  CHECK(run->done());
  CHECK_FALSE(run->step());
  const api::ControlResult r = run->result();
  CHECK_FALSE(r.started);
  CHECK(r.reason == "the start-up did not end: the law gave no u for the boards to enable on");
  const model::VectorJ theta = arm->simulation().plant().state().theta;
  const int calls = law.calls;
  for (int c = 0; c < 100; ++c) run->coast();
  CHECK(law.calls == calls);  // the node ended: the law is not asked again
  for (int j = 1; j <= robot.model.n; ++j) CHECK(arm->simulation().board(j).state() != protocol::JointState::kEnabled);
  CHECK((arm->simulation().plant().state().theta - theta).norm() < 1e-9);  // the brakes hold
}

TEST_CASE("simulated session: finish() disables every joint on the ideal bus with a delay too", "[robot-api][sim]") {
  for (const int delay : {0, 1, 2, 3}) {
    INFO("delay " << delay);
    api::SimulationOptions o;
    o.loop.transport_delay_cycles = delay;
    auto arm = api::RobotSession::simulated(lwr7(), o);
    const auto run = arm->start(unlimited());
    for (int c = 0; c < 50; ++c) REQUIRE(run->step());
    run->finish();
    CHECK(run->result().completed);
    CHECK(arm->simulation().node().phase() == node::NodePhase::kFinished);
    CHECK(every_board_in(arm->simulation(), protocol::JointState::kReady));
  }
}

TEST_CASE("simulated session: after a stop the world runs on (coast) and restart() starts the node again", "[robot-api][sim]") {
  const robot::Robot& robot = lwr7();
  constexpr int kJoint = 3;
  api::SimulationOptions o = api::simulated_can_bus();
  o.loop.faults.joint_silent.push_back({kJoint, {0.1, 0.12}});  // 20 cycles without joint 3's state
  auto arm = api::RobotSession::simulated(robot, o);
  const auto run = arm->start(unlimited());
  CHECK_FALSE(run->restart());  // nothing to recover from while it runs
  int steps = 0;
  while (run->step()) ++steps;
  CHECK(steps >= 100);
  CHECK(steps <= 104);  // two states missing in a row (node_core.hpp), from the window's start
  const api::ControlResult stopped = run->result();
  CHECK(stopped.started);
  CHECK_FALSE(stopped.completed);
  CHECK(stopped.stop_reason == node::StopReason::kMissingStates);
  CHECK(stopped.stopped_for_joint == kJoint);
  CHECK(stopped.reason == api::stop_text(node::StopReason::kMissingStates, kJoint));
  const closedloop::ClosedLoop& loop = arm->simulation();
  const double t_stop_s = loop.time_s();
  for (int c = 0; c < 100; ++c) run->coast();  // the safe reaction, past the silence
  CHECK(loop.time_s() == Approx(t_stop_s + 0.1).margin(1e-9));
  // The node's stop taken by every board: the safe stop ran its course, the fault latched.
  CHECK(every_board_in(loop, protocol::JointState::kFault));
  for (int j = 1; j <= robot.model.n; ++j) CHECK(loop.board(j).fault() == protocol::FaultCode::kNodeRequest);
  CHECK_FALSE(run->step());  // the run ended: step() does nothing more
  REQUIRE(run->restart());
  for (int c = 0; c < 300; ++c) REQUIRE(run->step());
  CHECK(arm->simulation().node().phase() == node::NodePhase::kRunning);
  CHECK(every_board_in(arm->simulation(), protocol::JointState::kEnabled));
  run->finish();
  const api::ControlResult finished = run->result();
  CHECK(finished.completed);
  CHECK(finished.stop_reason == node::StopReason::kNone);  // the restart's run ended as asked
  CHECK(finished.reason.empty());
  CHECK(arm->simulation().node().phase() == node::NodePhase::kFinished);
  CHECK(every_board_in(arm->simulation(), protocol::JointState::kReady));
  CHECK_FALSE(run->restart());  // a finished run is not a stop to recover from
}

TEST_CASE("simulated session: a duration without end runs until finish(), and an external node is refused", "[robot-api][sim]") {
  CHECK(api::running_cycles(std::numeric_limits<double>::infinity(), 1e-3) == std::numeric_limits<std::uint64_t>::max());
  CHECK(api::running_cycles(2.0, 1e-3) == 2000);
  CHECK(api::running_cycles(0.0, 1e-3) == 0);
  api::SimulationOptions o = api::simulated_can_bus();
  o.loop.external_node = true;
  CHECK_THROWS_AS(api::RobotSession::simulated(lwr7(), o), std::invalid_argument);
}

TEST_CASE("simulated session: a restart that does not come back ends the run after kStartCycles, and says so", "[robot-api][sim]") {
  api::SimulationOptions o = api::simulated_can_bus();
  o.loop.faults.joint_silent.push_back({3, {0.1}});  // joint 3 silent from 0.1 s on: it never starts again
  auto arm = api::RobotSession::simulated(lwr7(), o);
  const auto run = arm->start(unlimited());
  while (run->step()) {
  }
  REQUIRE(run->result().stop_reason == node::StopReason::kMissingStates);
  REQUIRE(run->restart());
  std::uint64_t steps = 1;
  while (run->step()) ++steps;
  CHECK(steps == api::ControlSession::kStartCycles);  // the 2000th cycle of the start-up is its last
  const api::ControlResult r = run->result();
  CHECK_FALSE(r.completed);
  CHECK(r.reason == "the boards were not all enabled again within 2000 node cycles of the restart");
}

TEST_CASE("simulated session: a duration of 0 never asks the law, a start-up that throws leaves no law behind", "[robot-api][sim]") {
  struct Counting final : node::ControlLaw {
    int calls = 0;
    node::LawStatus compute(const node::RobotState&, model::VectorJ& u) override {
      ++calls;
      u.setZero();
      return node::LawStatus::kOk;
    }
  };
  auto arm = api::RobotSession::simulated(lwr7());
  Counting law;
  api::ControlOptions zero;
  zero.duration_s = 0.0;
  const auto run = arm->start(law, zero);
  const int at_start = law.calls;  // the start-up's
  CHECK_FALSE(run->step());
  CHECK(law.calls == at_start);
  CHECK(run->result().completed);
  CHECK(run->result().cycles == 0);

  api::SimulationOptions o;
  int power_ups = 0;
  o.loop.bus_power_up = [&] {  // at construction, then at the run's start-up
    if (++power_ups > 1) throw std::runtime_error("the bus failed at the second power-up");
  };
  auto failing = api::RobotSession::simulated(lwr7(), o);
  Counting other;
  CHECK_THROWS_AS(failing->start(other, unlimited()), std::runtime_error);
  CHECK(&failing->simulation().law() != &other);
}

TEST_CASE("simulated session: control() ends after the stop reached the boards, on the ideal bus with a delay too", "[robot-api][sim]") {
  for (const int delay : {0, 1, 2, 3}) {
    INFO("delay " << delay);
    api::SimulationOptions o;
    o.loop.transport_delay_cycles = delay;
    o.loop.faults.joint_silent.push_back({3, {0.1}});
    auto arm = api::RobotSession::simulated(lwr7(), o);
    const api::ControlResult r = arm->control([](const api::State& s) { return api::Command::torques(s.gravity()); }, unlimited());
    CHECK(r.stop_reason == node::StopReason::kMissingStates);
    for (int j = 1; j <= lwr7().model.n; ++j) CHECK(arm->simulation().board(j).state() != protocol::JointState::kEnabled);
  }
}
