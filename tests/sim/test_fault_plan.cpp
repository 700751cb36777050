// The run's fault plan (closed_loop.hpp's FaultPlan), given before the run: the node-silent,
// joint-silent and bus-burst windows cover exactly the node cycles that start inside them; a plan
// naming a joint the robot lacks is refused. (Bus-off and the sensor faults: the fault table's
// entries, board_faults.cpp.)
#include <catch2/catch.hpp>
#include <cstdint>
#include <vector>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/robot/controller_setup.hpp"

using namespace flex;

TEST_CASE("fault plan: a node-silent window silences exactly the cycles that start inside it", "[sim][fault-plan]") {
  const robot::Robot robot = robot::load_robot();
  const double period_s = 1.0 / robot.config.node_rate_hz;
  for (const bool can : {false, true}) {
    INFO((can ? "over CAN" : "ideal bus"));
    closedloop::ClosedLoopOptions o;
    o.can_bus = can;
    // Cycles 10 and 11 (a longer silence trips the boards' watchdog, three cycles, and the node
    // stops on their faults: it sends no more commands).
    o.faults.node_silent.push_back({10 * period_s, 12 * period_s});
    closedloop::ClosedLoop loop(robot, robot::impedance_params(robot), o);
    std::vector<std::uint64_t> sent;
    for (int c = 0; c < 20; ++c) {
      const std::uint64_t before = loop.node_stats().commands_sent;
      loop.cycle();
      sent.push_back(loop.node_stats().commands_sent - before);
    }
    for (int c = 0; c < 20; ++c) {
      INFO("cycle " << c);
      CHECK(sent[static_cast<std::size_t>(c)] == (c >= 10 && c < 12 ? 0u : 1u));
    }
    CHECK_FALSE(loop.node_stats().stopped);
  }
}

TEST_CASE("fault plan: a joint silent for one cycle is ridden through, for two it stops the node", "[sim][fault-plan]") {
  const robot::Robot robot = robot::load_robot();
  const double period_s = 1.0 / robot.config.node_rate_hz;
  for (const int silent_cycles : {1, 2}) {
    INFO(silent_cycles << " silent cycles");
    closedloop::ClosedLoopOptions o;
    o.faults.joint_silent.push_back({2, {20 * period_s, (20 + silent_cycles) * period_s}});
    closedloop::ClosedLoop loop(robot, robot::impedance_params(robot), o);
    for (int c = 0; c < 40; ++c) loop.cycle();
    CHECK(loop.node_stats().stopped == (silent_cycles == 2));
    if (silent_cycles == 2) CHECK(loop.node_stats().stopped_for_joint == 2);
  }
}

TEST_CASE("fault plan: a bus burst corrupts only inside its window, then the bus is the config's again", "[sim][fault-plan]") {
  const robot::Robot robot = robot::load_robot();
  const double period_s = 1.0 / robot.config.node_rate_hz;
  closedloop::ClosedLoopOptions o;
  o.can_bus = true;
  o.faults.bus_bursts.push_back({{5 * period_s, 6 * period_s}, 0.0, 1.0});
  closedloop::ClosedLoop loop(robot, robot::impedance_params(robot), o);
  std::vector<std::uint64_t> corrupted;
  for (int c = 0; c < 10; ++c) {
    const std::uint64_t before = loop.bus().stats().corrupted;
    loop.cycle();
    corrupted.push_back(loop.bus().stats().corrupted - before);
  }
  for (int c = 0; c < 10; ++c) {
    INFO("cycle " << c);
    if (c == 5) {
      CHECK(corrupted[5] > 0u);
    } else if (c != 6) {  // cycle 6 transmits what the burst's cycle left queued
      CHECK(corrupted[static_cast<std::size_t>(c)] == 0u);
    }
  }
}

TEST_CASE("fault plan: a window naming a joint the robot does not have is refused before the run", "[sim][fault-plan]") {
  const robot::Robot robot = robot::load_robot();
  for (const int joint : {0, 8}) {
    INFO("joint " << joint);
    closedloop::ClosedLoopOptions o;
    o.faults.bus_off.push_back({joint, {0.01, 0.02}});
    CHECK_THROWS_WITH(closedloop::ClosedLoop(robot, robot::impedance_params(robot), o), Catch::Contains("names joint"));
  }
}
