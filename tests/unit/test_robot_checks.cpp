// A robot config checked as a robot engineer would (issue 19 item 6), through robot::load_robot,
// which sim, design, node and virtual-robot use: the equilibrium within the URDF's joint limits,
// the config's joints the chain's, and the node cycle's bus load (refused above 100 % with its
// frame budget named, a warning on stderr above bus.load_limit), each at the line of the user's
// file or the --set argument that gave the value.
#include <catch2/catch.hpp>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "flex/io/input_error.hpp"
#include "flex/robot/bus_load.hpp"
#include "flex/robot/robot.hpp"
#include "robot_yaml_lines.hpp"

using flex::test::default_robot_yaml;

namespace {

// std::cerr into a string while it lives.
class CapturedStderr {
 public:
  CapturedStderr() : old_(std::cerr.rdbuf(text_.rdbuf())) {}
  ~CapturedStderr() { std::cerr.rdbuf(old_); }
  CapturedStderr(const CapturedStderr&) = delete;
  CapturedStderr& operator=(const CapturedStderr&) = delete;
  std::string text() const { return text_.str(); }

 private:
  std::ostringstream text_;
  std::streambuf* old_;
};

std::string robot_error(const std::string& path, const std::vector<std::string>& overrides = {}) {
  try {
    flex::robot::load_robot(path, overrides);
  } catch (const flex::io::InputError& e) {
    return e.what();
  }
  return "";
}

std::string at(const std::string& path, int line) { return path + ":" + std::to_string(line) + ": "; }

const std::string kUrdf = "lwr7.urdf";

}  // namespace

TEST_CASE("robot config: an equilibrium outside the URDF's joint limits is refused at its line, the joint named", "[robot]") {
  auto y = default_robot_yaml();
  const int line = y.find("  equilibrium_rad:");
  // The mistake: degrees where radians belong.
  y.at(line) = "  equilibrium_rad: [0, 34, 0, -80, 0, 63, 0]";
  const std::string path = y.write("equilibrium_degrees");
  CHECK_THAT(robot_error(path), Catch::StartsWith(at(path, line) + "joint 2 (controller.equilibrium_rad[1]): the equilibrium 34 rad (1948.1 deg) "
                                                                   "is outside the URDF's limits of lwr_joint_2, [-2.0944, 2.0944] rad "
                                                                   "([-120.0, 120.0] deg, ") &&
                                 Catch::Contains(kUrdf));
  // One entry per line: the entry's own line.
  y.at(line) = "  equilibrium_rad:\n    - 0\n    - 0.6\n    - 0\n    - -1.4\n    - 0\n    - 2.5\n    - 0";
  const std::string lines_path = y.write("equilibrium_lines");
  CHECK_THAT(robot_error(lines_path), Catch::StartsWith(at(lines_path, line + 6) + "joint 6 (controller.equilibrium_rad[5]): the equilibrium 2.5 rad"));
  // From --set: the argument named.
  const std::string plain = default_robot_yaml().write("equilibrium_set");
  CHECK_THAT(robot_error(plain, {"controller.equilibrium_rad[6]=-3.1"}),
             Catch::StartsWith(plain + ": --set controller.equilibrium_rad[6]=-3.1: joint 7 (controller.equilibrium_rad[6]): the equilibrium -3.1 rad"));
  // Just past a limit (lwr_joint_2: lower="-2.094395102" upper="2.094395102").
  CHECK_THAT(robot_error(plain, {"controller.equilibrium_rad[1]=2.0944"}), Catch::Contains("outside the URDF's limits of lwr_joint_2"));
  CHECK_THAT(robot_error(plain, {"controller.equilibrium_rad[1]=-2.0944"}), Catch::Contains("outside the URDF's limits of lwr_joint_2"));
}

TEST_CASE("robot config: an equilibrium on or inside the limits loads", "[robot]") {
  const std::string plain = default_robot_yaml().write("equilibrium_inside");
  for (const char* set : {"controller.equilibrium_rad[1]=2.094395102", "controller.equilibrium_rad[1]=-2.094395102",
                          "controller.equilibrium_rad[0]=2.967059728", "controller.equilibrium_rad[6]=-2.9"}) {
    INFO(set);
    CHECK(robot_error(plain, {set}).empty());
  }
}

TEST_CASE("robot config: the joints are the chain's, in order, the joint counted from 1 at its name's line", "[robot]") {
  auto y = default_robot_yaml();
  const int third = y.find("  - name: lwr_joint_3"), fourth = y.find("  - name: lwr_joint_4");
  y.at(third) = "  - name: lwr_joint_4";
  y.at(fourth) = "  - name: lwr_joint_3";
  const std::string path = y.write("swapped_joints");
  CHECK_THAT(robot_error(path), Catch::StartsWith(at(path, third) + "joint 3 (joints[2]) is named 'lwr_joint_4', but joint 3 of the chain "
                                                                    "lwr_base -> lwr_tcp of ") &&
                                    Catch::EndsWith(kUrdf + " is 'lwr_joint_3' (the config lists the chain's joints in order, from the base)"));
  const std::string plain = default_robot_yaml().write("renamed_joint");
  CHECK_THAT(robot_error(plain, {"joint5.name=wrist"}),
             Catch::StartsWith(plain + ": --set joint5.name=wrist: joint 5 (joints[4]) is named 'wrist', but joint 5 of the chain"));
}

TEST_CASE("robot config: a joint count other than the chain's is refused at the joints list", "[robot]") {
  auto y = default_robot_yaml();
  // Drop joint 7 (its block runs up to controller:) and one equilibrium entry.
  const int seventh = y.find("  - name: lwr_joint_7"), controller = y.find("controller:");
  for (int line = seventh; line < controller; ++line) y.at(line) = "";
  y.at(y.find("  equilibrium_rad:")) = "  equilibrium_rad: [0.0, 0.6, 0.0, -1.4, 0.0, 1.1]";
  const std::string path = y.write("six_joints");
  CHECK_THAT(robot_error(path), Catch::StartsWith(at(path, y.find("  - name: lwr_joint_1")) + "6 joints in 'joints', but the chain "
                                                                                              "lwr_base -> lwr_tcp of ") &&
                                    Catch::EndsWith(" has 7"));
}

TEST_CASE("robot config: a bus load above 100 % is refused with the frame budget named", "[robot]") {
  auto y = default_robot_yaml();
  y.lines.push_back("bus:");
  y.lines.push_back("  format: classic");
  const int format = static_cast<int>(y.lines.size());
  const std::string path = y.write("classic_bus");
  const std::string error = robot_error(path);
  // The budget the message names is flexctl bus-budget's (canbus::bus_budget); its figures are
  // checked against ISO 11898-1 by tests/cli/test_bus_budget_cli.py.
  const auto budget = flex::robot::config_bus_budget(flex::io::load_robot_config(path));
  REQUIRE(budget.load > 2.0);
  CHECK_THAT(error, Catch::StartsWith(at(path, format) + "the CAN bus cannot carry the node cycle (load 222.0 %, at most 100 % fits): "
                                                         "the cycle's frames need 2220.0 us of its 1000.0 us (1000 Hz) on classic CAN at "
                                                         "1 Mbit/s with 7 joints: command_part_1..3 3 x 135.0 us = 405.0 us, state_a_1..7 "
                                                         "7 x 135.0 us = 945.0 us, state_b_1..7 7 x 105.0 us = 735.0 us, reserve_1 "
                                                         "(largest sporadic: param_write) 135.0 us; "));
  CHECK_THAT(error, Catch::Contains("Refused: use bus.format fd, a higher bit rate"));
  // From --set, over a bus: section of the file.
  auto fd = default_robot_yaml();
  fd.lines.push_back("bus:");
  fd.lines.push_back("  format: fd");
  const std::string fd_path = fd.write("fd_bus");
  CHECK(robot_error(fd_path).empty());
  CHECK_THAT(robot_error(fd_path, {"bus.format=classic"}),
             Catch::StartsWith(fd_path + ": --set bus.format=classic: the CAN bus cannot carry the node cycle (load 222.0 %"));
  // Without a bus: section, at the node rate: 3 kHz on the default CAN FD bus.
  const std::string plain = default_robot_yaml().write("fast_node");
  const std::string fast = robot_error(plain, {"robot.node_rate_hz=3000"});
  CHECK_THAT(fast, Catch::StartsWith(plain + ": --set robot.node_rate_hz=3000: the CAN bus cannot carry the node cycle") &&
                       Catch::Contains("on CAN FD at 1 Mbit/s (data 5 Mbit/s) with 7 joints: command ") &&
                       Catch::Contains("state_1..7 7 x ") && !Catch::Contains("use bus.format fd"));
}

TEST_CASE("robot config: a bus load above bus.load_limit is a warning on stderr, and it loads", "[robot]") {
  auto y = default_robot_yaml();
  y.lines.push_back("bus:");
  y.lines.push_back("  data_bitrate_bps: 3000000");
  const std::string path = y.write("busy_bus");
  const int data_rate = static_cast<int>(y.lines.size());
  std::string warning;
  {
    const CapturedStderr captured;
    CHECK_NOTHROW(flex::robot::load_robot(path));
    warning = captured.text();
  }
  // The bus: section has no format: the message is at the section (its map starts at its first key).
  CHECK_THAT(warning, Catch::StartsWith(at(path, data_rate) + "warning: the CAN bus load of the node cycle is 78.0 %, above bus.load_limit "
                                                              "60 %: the cycle's frames need 780.0 us of its 1000.0 us (1000 Hz) on CAN FD "
                                                              "at 1 Mbit/s (data 3 Mbit/s) with 7 joints: "));
  CHECK_THAT(warning, Catch::EndsWith("little room is left for retransmissions and sporadic frames (769 Hz would stay within the limit)\n"));
  // The default robot: no word.
  {
    const CapturedStderr captured;
    flex::robot::load_robot();
    CHECK(captured.text().empty());
  }
}

TEST_CASE("bus load verdicts: within the limit, above it, above 100 %", "[robot]") {
  const auto config = flex::io::load_robot_config(flex::io::default_robot_config_path());
  flex::canbus::Budget b = flex::robot::config_bus_budget(config);
  const auto verdict = [&](double load) {
    b.load = load;
    return flex::robot::check_bus_load(config, b).verdict;
  };
  using flex::robot::BusLoadVerdict;
  CHECK(verdict(0.3) == BusLoadVerdict::kWithinLimit);
  CHECK(verdict(0.6) == BusLoadVerdict::kWithinLimit);  // bus.load_limit 60 % itself
  CHECK(verdict(0.61) == BusLoadVerdict::kAboveLimit);
  CHECK(verdict(1.0) == BusLoadVerdict::kAboveLimit);  // full, but it fits
  CHECK(verdict(1.01) == BusLoadVerdict::kOverloaded);
  b.load = 0.3;
  CHECK(flex::robot::check_bus_load(config, b).message.empty());
}
