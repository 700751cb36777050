// robot.yaml: the default robot loads; the controller's optional damping_loop_correction key.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "flex/io/input_error.hpp"
#include "flex/io/robot_config.hpp"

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
