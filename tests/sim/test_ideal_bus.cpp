// The direct transport is an ideal in-process bus in front of the same boards and node as the
// simulated CAN bus (closed_loop.hpp): the node sees the state of the cycle's last tick, its u
// reaches the boards transport_delay_cycles after the theta it came from, and the boards' own
// checks (the wire's quantization, the watchdog) hold on it.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <vector>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/robot/controller_setup.hpp"

using namespace flex;

namespace {

constexpr int kTicks = 3;  // 3 kHz boards, 1 kHz node (the default robot)

struct Tapped {
  std::vector<double> theta1;      // joint 1's encoder reading at every tick
  std::vector<int> command_ticks;  // the tick of its cycle in which joint 1 got a command frame
};

std::unique_ptr<closedloop::ClosedLoop> moving_loop(const robot::Robot& robot, int delay, Tapped& tap) {
  closedloop::ClosedLoopOptions o;
  o.transport_delay_cycles = delay;
  auto made = std::make_unique<closedloop::ClosedLoop>(robot, robot::impedance_params(robot), o);
  closedloop::ClosedLoop& loop = *made;
  loop.params().desired_position_m += Eigen::Vector3d(0.0, 0.002, 0.0);  // 2 mm sideways: joint 1 turns, within every rate limit
  loop.set_board_tap([&tap](int joint, const fw::JointInputs& in, const protocol::CanFrame* frames, int count) {
    if (joint != 1) return;
    for (int i = 0; i < count; ++i) {
      if (frames[i].id == protocol::kCommandLayout.base_id) tap.command_ticks.push_back(static_cast<int>(tap.theta1.size() % kTicks));
    }
    tap.theta1.push_back(in.theta.to_double());
  });
  return made;
}

}  // namespace

TEST_CASE("ideal bus: the node's theta is the boards' sample of the last tick before its cycle", "[sim][ideal-bus]") {
  const robot::Robot robot = robot::load_robot();
  Tapped tap;
  const auto made = moving_loop(robot, 1, tap);
  closedloop::ClosedLoop& loop = *made;
  for (int c = 0; c < 50; ++c) {
    const bool has_previous = !tap.theta1.empty();
    const double last = has_previous ? tap.theta1.back() : 0.0;
    loop.cycle();
    if (has_previous) CHECK(loop.node().theta()[0] == last);
  }
  REQUIRE(tap.theta1.size() == 50u * kTicks);
  CHECK(tap.theta1.front() != tap.theta1.back());  // it moved: the check compared changing values
}

TEST_CASE("ideal bus: u reaches the boards transport_delay_cycles after the theta it came from", "[sim][ideal-bus]") {
  const robot::Robot robot = robot::load_robot();
  for (const int delay : {0, 1, 3}) {
    INFO("delay " << delay);
    Tapped tap;
    const auto made = moving_loop(robot, delay, tap);
    closedloop::ClosedLoop& loop = *made;
    std::vector<double> u1;  // the node's u for joint 1, cycle by cycle
    std::vector<double> applied_after_delivery;
    for (int c = 0; c < 40; ++c) {
      loop.cycle();
      u1.push_back(loop.controller().u[0]);
      applied_after_delivery.push_back(loop.board(1).command_Nm().to_double());
    }
    // One command frame a cycle, in the tick the delay puts it in: the first without delay (one
    // tick from the sample), else the last (the sample one tick old plus delay - 1 cycles and
    // two ticks).
    REQUIRE(tap.command_ticks.size() == 40u);
    for (const int k : tap.command_ticks) CHECK(k == (delay == 0 ? 0 : kTicks - 1));
    // The board applies cycle c's u (as the wire carries it) from cycle c + max(delay - 1, 0) on.
    const int lag = delay > 0 ? delay - 1 : 0;
    bool changed = false;
    for (std::size_t c = 0; c + static_cast<std::size_t>(lag) < u1.size(); ++c) {
      const double wire = protocol::TorqueWire::from_double(u1[c]).to_double();
      CHECK(applied_after_delivery[c + static_cast<std::size_t>(lag)] == Approx(wire).margin(1e-12));
      changed = changed || (c > 0 && u1[c] != u1[c - 1]);
    }
    CHECK(changed);
  }
}

TEST_CASE("ideal bus: the boards' own checks hold on it (the wire's resolution, the watchdog)", "[sim][ideal-bus]") {
  const robot::Robot robot = robot::load_robot();
  closedloop::ClosedLoopOptions o;
  o.faults.node_silent.push_back({20 / robot.config.node_rate_hz});  // from cycle 20 on the node sends nothing
  closedloop::ClosedLoop loop(robot, robot::impedance_params(robot), o);
  for (int c = 0; c < 20; ++c) loop.cycle();
  for (int j = 1; j <= 7; ++j) {
    const double u = loop.board(j).command_Nm().to_double();
    CHECK(std::abs(u * 64.0 - std::round(u * 64.0)) < 1e-9);  // Q9.6 on the wire: 1/64 Nm
    CHECK(loop.board(j).state() == protocol::JointState::kEnabled);
  }
  for (int c = 0; c < 5; ++c) loop.cycle();  // every board's watchdog (3 cycles) stops it
  for (int j = 1; j <= 7; ++j) {
    INFO("joint " << j);
    CHECK(loop.board(j).state() == protocol::JointState::kSafeStop);
  }
}
