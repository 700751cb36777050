// robot.yaml: the default robot loads; the controller's optional damping_loop_correction key;
// every message at the real line of the user's file (inside joints: too, and under --set), a
// joint counted from 1 with its list index beside it.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "flex/io/input_error.hpp"
#include "flex/io/robot_config.hpp"
#include "robot_yaml_lines.hpp"

namespace fs = std::filesystem;

namespace {

std::string default_text() {
  std::ifstream in(flex::io::default_robot_config_path());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A copy of the default robot.yaml beside its URDF with one line replaced (or removed).
fs::path variant(const std::string& name, const std::string& line_start, const std::string& replacement) {
  std::istringstream in(default_text());
  const fs::path dir = fs::path(flex::io::default_robot_config_path()).parent_path();
  const fs::path out_path = fs::temp_directory_path() / ("flex_robot_" + name + ".yaml");
  std::ofstream out(out_path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("  urdf:", 0) == 0) line = "  urdf: " + (dir / "lwr7.urdf").string();
    if (line.rfind(line_start, 0) == 0) {
      if (replacement.empty()) continue;
      line = replacement;
    }
    out << line << "\n";
  }
  return out_path;
}

}  // namespace

TEST_CASE("robot.yaml: the default robot uses (35) as is (README: Damping on the real loop)", "[io]") {
  const auto c = flex::io::load_robot_config(flex::io::default_robot_config_path());
  CHECK(c.joints.size() == 7);
  CHECK(c.controller.damping_loop_correction == "none");
}

TEST_CASE("robot.yaml: damping_loop_correction is optional, delay or none", "[io]") {
  const auto without = variant("no_correction_key", "  damping_loop_correction:", "");
  CHECK(flex::io::load_robot_config(without.string()).controller.damping_loop_correction == "none");
  const auto delay = variant("correction_delay", "  damping_loop_correction:", "  damping_loop_correction: delay");
  CHECK(flex::io::load_robot_config(delay.string()).controller.damping_loop_correction == "delay");
  const auto bad = variant("correction_bad", "  damping_loop_correction:", "  damping_loop_correction: maybe");
  CHECK_THROWS_WITH(flex::io::load_robot_config(bad.string()),
                    Catch::Contains(bad.string() + ":") &&
                        Catch::Contains("'controller.damping_loop_correction' must be delay or none"));
  for (const auto& p : {without, delay, bad}) fs::remove(p);
}

TEST_CASE("robot.yaml: controller.mode joint needs its stiffness and damping lists", "[io]") {
  const auto joint = variant("mode_joint", "  damping_loop_correction:", "  mode: joint");
  CHECK_THROWS_WITH(flex::io::load_robot_config(joint.string()),
                    Catch::Contains("needs 'controller.joint_link_stiffness_Nm_per_rad'"));
  const auto bad = variant("mode_bad", "  damping_loop_correction:", "  mode: hybrid");
  CHECK_THROWS_WITH(flex::io::load_robot_config(bad.string()), Catch::Contains("'controller.mode' must be cartesian or joint"));
  fs::remove(joint);
  fs::remove(bad);
}

namespace {

std::string config_error(const std::string& path, const std::vector<std::string>& overrides = {}) {
  try {
    flex::io::load_robot_config(path, overrides);
  } catch (const flex::io::InputError& e) {
    return e.what();
  }
  return "";
}

std::string at(const std::string& path, int line) { return path + ":" + std::to_string(line) + ": "; }

}  // namespace

TEST_CASE("robot.yaml: a problem inside joints is at its own line, the joint counted from 1 (issue 19 item 7)", "[io]") {
  using flex::test::default_robot_yaml;
  {  // The example: a typo in joint 3's damping key (was reported at line 1).
    auto y = default_robot_yaml();
    const int line = y.find("    damping_Nms_per_rad:", 3);
    y.at(line) = "    dampng_Nms_per_rad: 8.0";
    const std::string path = y.write("typo_joint3");
    CHECK(config_error(path) == at(path, line) + "joint 3 (joints[2]): unknown key 'dampng_Nms_per_rad'");
  }
  {
    auto y = default_robot_yaml();
    const int line = y.find("    stiffness_Nm_per_rad:", 5);
    y.at(line) = "    stiffness_Nm_per_rad: x";
    const std::string path = y.write("nan_joint5");
    CHECK(config_error(path) == at(path, line) + "joint 5 (joints[4]): 'stiffness_Nm_per_rad': 'x' is not a number");
  }
  {  // A rule of flex::validate, at the key it blames.
    auto y = default_robot_yaml();
    const int line = y.find("    stiffness_Nm_per_rad:", 2);
    y.at(line) = "    stiffness_Nm_per_rad: -1";
    const std::string path = y.write("negative_joint2");
    CHECK_THAT(config_error(path), Catch::StartsWith(at(path, line) + "joint 2 (joints[1]): 'stiffness_Nm_per_rad': "));
  }
  {
    auto y = default_robot_yaml();
    const int line = y.find("    joint_torque_limit_Nm:", 7);
    y.at(line) = "    joint_torque_limit_Nm: 0";
    const std::string path = y.write("limit_joint7");
    CHECK(config_error(path) == at(path, line) + "joint 7 (joints[6]): 'joint_torque_limit_Nm' must be > 0");
  }
  {  // A missing key: at the joint's map, its first line.
    auto y = default_robot_yaml();
    y.at(y.find("    gear_ratio:", 4)) = "";
    const std::string path = y.write("missing_joint4");
    CHECK(config_error(path) == at(path, y.find("  - name: lwr_joint_4")) + "joint 4 (joints[3]): missing key 'gear_ratio'");
  }
  {
    auto y = default_robot_yaml();
    const int line = y.find("    tau_dot_cutoff_hz:", 1);
    y.at(line) += "\n    rate_hz: 3000";
    const std::string path = y.write("rate_joint1");
    CHECK(config_error(path) == at(path, line + 1) + "joint 1 (joints[0]): unknown key 'rate_hz' (the rate is robot.joint_rate_hz)");
  }
  {  // A list entry at its own line when the list spans lines.
    auto y = default_robot_yaml();
    const int line = y.find("  damping_ratio:");
    y.at(line) = "  damping_ratio: [1, 1, 1,\n    1, -1, 1]";
    const std::string path = y.write("xi_lines");
    CHECK(config_error(path) == at(path, line + 1) + "'controller.damping_ratio' values must be >= 0");
  }
}

TEST_CASE("robot.yaml under --set: the argument for the values it gave, the file's own line for the others", "[io]") {
  using flex::test::default_robot_yaml;
  auto y = default_robot_yaml();
  const int typo = y.find("    damping_Nms_per_rad:", 3);
  y.at(typo) = "    dampng_Nms_per_rad: 8.0";
  const std::string typo_path = y.write("typo_under_set");
  // The file's line, not one of a rewritten text: an override leaves every other line where it is.
  CHECK(config_error(typo_path, {"controller.torque_rate_limit_Nm_per_s=5", "joint1.stiffness_Nm_per_rad=12000"}) ==
        at(typo_path, typo) + "joint 3 (joints[2]): unknown key 'dampng_Nms_per_rad'");

  const std::string path = default_robot_yaml().write("for_set");
  CHECK(config_error(path, {"controller.torque_rate_limit_Nm_per_s=-1"}) ==
        path + ": --set controller.torque_rate_limit_Nm_per_s=-1: 'controller.torque_rate_limit_Nm_per_s' must be > 0");
  CHECK(config_error(path, {"joint3.stiffness_Nm_per_rad=abc"}) ==
        path + ": --set joint3.stiffness_Nm_per_rad=abc: joint 3 (joints[2]): 'stiffness_Nm_per_rad': 'abc' is not a number");
  CHECK(config_error(path, {"joints[2]={name: lwr_joint_3}"}) ==
        path + ": --set joints[2]={name: lwr_joint_3}: joint 3 (joints[2]): missing key 'damping_Nms_per_rad'");
  // An entry of a list from the file, and a list from one --set with an entry from a later one:
  // the argument that gave the offending value.
  CHECK(config_error(path, {"controller.damping_ratio[4]=-1"}) ==
        path + ": --set controller.damping_ratio[4]=-1: 'controller.damping_ratio' values must be >= 0");
  CHECK(config_error(path, {"controller.damping_ratio=[1,1,1,1,1,1]", "controller.damping_ratio[4]=-1"}) ==
        path + ": --set controller.damping_ratio[4]=-1: 'controller.damping_ratio' values must be >= 0");
  CHECK(config_error(path, {"controller.damping_ratio=[1,1,1,1,-1,1]", "controller.damping_ratio[0]=0.5"}) ==
        path + ": --set controller.damping_ratio=[1,1,1,1,-1,1]: 'controller.damping_ratio' values must be >= 0");
  // A problem in the file beside an overridden value stays at its line.
  auto z = default_robot_yaml();
  const int limit = z.find("    joint_torque_limit_Nm:", 3);
  z.at(limit) = "    joint_torque_limit_Nm: 0";
  const std::string limit_path = z.write("limit_beside_set");
  CHECK(config_error(limit_path, {"joint3.stiffness_Nm_per_rad=12000"}) ==
        at(limit_path, limit) + "joint 3 (joints[2]): 'joint_torque_limit_Nm' must be > 0");
}

TEST_CASE("robot.yaml: the loader records where the values the later checks need came from", "[io]") {
  using flex::test::default_robot_yaml;
  const auto y = default_robot_yaml();
  const std::string path = y.write("locations");
  const auto c = flex::io::load_robot_config(path, {"controller.equilibrium_rad[3]=-1.2"});
  CHECK(flex::io::to_string(c.where("joints[2].name")) == path + ":" + std::to_string(y.find("  - name: lwr_joint_3")));
  CHECK(flex::io::to_string(c.where("robot.node_rate_hz")) == path + ":" + std::to_string(y.find("  node_rate_hz:")));
  CHECK(flex::io::to_string(c.where("controller.equilibrium_rad[2]")) == path + ":" + std::to_string(y.find("  equilibrium_rad:")));
  CHECK(flex::io::to_string(c.where("controller.equilibrium_rad[3]")) == path + ": --set controller.equilibrium_rad[3]=-1.2");
  CHECK(c.controller.equilibrium_rad[3] == -1.2);
  CHECK(flex::io::to_string(c.where("bus.format")) == path);  // not in the file: the file as a whole
}

TEST_CASE("robot.yaml: controller.mode joint names the joint of a bad per-joint value", "[io]") {
  using flex::test::default_robot_yaml;
  auto y = default_robot_yaml();
  const int line = y.find("  damping_loop_correction:");
  y.at(line) = "  mode: joint\n  joint_link_stiffness_Nm_per_rad: [100, 100, 100, 100, 100, 100, 100]\n"
               "  joint_damping_Nms_per_rad: [1, 1, 1, 1, 1, -2, 1]";
  const std::string path = y.write("joint_mode_values");
  CHECK(config_error(path) == at(path, line + 2) + "joint 6 (controller.joint_damping_Nms_per_rad[5]): must be >= 0, is -2");
}
