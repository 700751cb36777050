// The boards' set-up from a robot file (robot/board_setup.hpp) and the board image's defaults
// generated from it (board_config_source.hpp): the committed header is what the generator prints
// now, and its tables give every field robot::board_config gives.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "flex/hal/mps2_an386/default_robot_boards.hpp"
#include "flex/robot/board_config_source.hpp"
#include "flex/robot/board_setup.hpp"

using namespace flex;

TEST_CASE("board set-up: the M4 image's default_robot_boards.hpp is what flexctl board-config prints now", "[unit][board-setup]") {
  const robot::Robot robot = robot::load_robot();
  const std::string path = std::string(FLEX_SOURCE_DIR) + "/hal/mps2_an386/include/flex/hal/mps2_an386/default_robot_boards.hpp";
  std::ifstream in(path);
  REQUIRE(in);
  std::stringstream committed;
  committed << in.rdbuf();
  INFO("regenerate: build/host/tools/flexctl board-config --format cpp > " << path);
  CHECK(committed.str() == robot::board_config_header(robot, "config/robots/lwr7/robot.yaml"));
}

TEST_CASE("board set-up: the generated tables carry every field of every joint's board_config", "[unit][board-setup]") {
  const robot::Robot robot = robot::load_robot();
  REQUIRE(hal::robot_boards::kJoints == robot.model.n);
  for (int j = 0; j < robot.model.n; ++j) {
    INFO("joint " << j + 1);
    const fw::JointAppConfig want = robot::board_config(robot, j, robot.config.controller.torque_rate_limit_Nm_per_s);
    fw::JointAppConfig got;
    fw::apply(hal::robot_boards::kBoards[j], got);
    for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) {
      INFO(f.key);
      CHECK(got.params.*f.member == want.params.*f.member);  // %.17g: the same binary64
    }
    for (const fw::TickSetting& s : fw::kTickSettings) {
      INFO(s.name);
      CHECK(got.*s.member == want.*s.member);
    }
    for (const fw::CounterSetting& s : fw::kCounterSettings) {
      INFO(s.name);
      CHECK(got.*s.member == want.*s.member);
    }
    CHECK(got.classic == want.classic);
  }
  // The text form names every field of every joint.
  const std::string text = robot::board_config_text(robot);
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) CHECK(text.find(std::string(" ") + f.key + "=") != std::string::npos);
  CHECK(text.find("joint " + std::to_string(robot.model.n) + ":") != std::string::npos);
}

TEST_CASE("board set-up: a classic-CAN robot's boards use classic frames, a refused set is an error naming the joint", "[unit][board-setup]") {
  robot::Robot classic = robot::load_robot();
  classic.config.bus.format = "classic";  // (the default file has no bus section to --set)
  CHECK(robot::board_config_text(classic).find("classic=true") != std::string::npos);
  const robot::Robot robot = robot::load_robot();
  CHECK_THROWS_WITH(robot::board_config(robot, 0, -5.0), Catch::Contains("joint") && Catch::Contains("refuses"));
  for (const double engage_s : {-0.01, std::nan(""), 1e9}) {
    INFO(engage_s);
    robot::BoardOptions o;
    o.brake_engage_s = engage_s;
    CHECK_THROWS_WITH(robot::board_config(robot, 0, 1000.0, o), Catch::Contains("brake_engage_s"));
  }
}
