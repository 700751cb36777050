// --set KEY=VALUE: a joint named as users count it (joint3, from 1) or by its YAML list index
// (joints[2], from 0), any list entry as LIST[i], the ambiguous dotted number refused with both
// accepted forms named (issue 19 item 8).
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "flex/io/input_error.hpp"
#include "flex/io/robot_config.hpp"
#include "robot_yaml_lines.hpp"

namespace {

const std::string& robot_path() {
  static const std::string path = flex::test::default_robot_yaml().write("overrides");
  return path;
}

std::string set_error(const std::string& set) {
  try {
    flex::io::load_robot_config(robot_path(), {set});
  } catch (const flex::io::InputError& e) {
    return e.what();
  }
  return "";
}

// The message for `--set SET`: "PATH: --set SET: problem".
std::string refused(const std::string& set, const std::string& problem) { return robot_path() + ": --set " + set + ": " + problem; }

}  // namespace

TEST_CASE("config overrides (--set): joint3 (counted from 1) and joints[2] (the list index) name the same joint", "[io]") {
  const auto plain = flex::io::load_robot_config(robot_path());
  for (const std::string key : {"joint3", "joints[2]"}) {
    INFO(key);
    const auto c = flex::io::load_robot_config(robot_path(), {key + ".stiffness_Nm_per_rad=12000"});
    for (std::size_t i = 0; i < c.joints.size(); ++i) {
      CHECK(c.joints[i].torque_loop.stiffness_Nm_per_rad == (i == 2 ? 12000.0 : plain.joints[i].torque_loop.stiffness_Nm_per_rad));
    }
  }
  CHECK(flex::io::load_robot_config(robot_path(), {"joint7.gear_ratio=50"}).joints[6].gear_ratio == 50.0);
  CHECK(flex::io::load_robot_config(robot_path(), {"joint1.gear_ratio=50"}).joints[0].gear_ratio == 50.0);
  const auto xi = flex::io::load_robot_config(robot_path(), {"controller.damping_ratio[5]=0.7"}).controller.damping_ratio;
  CHECK(xi == std::vector<double>{1, 1, 1, 1, 1, 0.7});
}

TEST_CASE("config overrides (--set): the dotted joints.N is refused, naming both accepted forms", "[io]") {
  CHECK(set_error("joints.2.stiffness_Nm_per_rad=12000") ==
        refused("joints.2.stiffness_Nm_per_rad=12000",
                "'joints.2' is ambiguous (joints count from 1 as messages count them, the YAML list index joints[i] from 0): "
                "write joint2 or joints[1] for joint 2, joint3 or joints[2] for joint 3"));
  CHECK(set_error("joints.0.name=x") ==
        refused("joints.0.name=x", "'joints.0' is ambiguous (joints count from 1 as messages count them, the YAML list index "
                                   "joints[i] from 0): write joint1 or joints[0] for joint 1"));
  CHECK(set_error("controller.damping_ratio.5=0.7") ==
        refused("controller.damping_ratio.5=0.7",
                "'controller.damping_ratio.5' is ambiguous: name a list entry as controller.damping_ratio[5] (the YAML list index, from 0)"));
}

TEST_CASE("config overrides (--set): a joint or an entry the file does not have, and malformed paths", "[io]") {
  CHECK(set_error("joint0.gear_ratio=50") ==
        refused("joint0.gear_ratio=50", "joints count from 1: 'joint0' names no joint (joint1 is the first, or joints[0])"));
  CHECK(set_error("joint8.gear_ratio=50") == refused("joint8.gear_ratio=50", "joint8: the file has 7 joints (joint1 to joint7)"));
  CHECK(set_error("joints[7].gear_ratio=50") == refused("joints[7].gear_ratio=50", "'joints[7]' is past the end of its list (7 entries)"));
  CHECK(set_error("joint3.dampng=1") == refused("joint3.dampng=1", "joint 3 (joints[2]): the file has no key 'dampng'"));
  CHECK(set_error("joints.name=x") ==
        refused("joints.name=x", "'joints' is a list: name an entry as joints[0] or joint1 (joint 1), not by a key 'name'"));
  CHECK(set_error("controller.mode[0]=x") == refused("controller.mode[0]=x", "the file has no key 'controller.mode'"));
  CHECK(set_error("controller.damping_design[0]=x") == refused("controller.damping_design[0]=x", "'controller.damping_design' is not a list"));
  CHECK(set_error("joints[x].name=a") == refused("joints[x].name=a", "'joints[x].name': expected a list index [0], [1], ... after 'joints'"));
  CHECK(set_error("joints[2]x=1") == refused("joints[2]x=1", "'joints[2]x': expected '.' or '[' after 'joints[2]'"));
  CHECK_THAT(set_error("controller..mode=x"), Catch::StartsWith(refused("controller..mode=x", "'controller..mode' has an empty part")));
  CHECK(set_error("controller.mode") == refused("controller.mode", "expected KEY=VALUE"));
}
