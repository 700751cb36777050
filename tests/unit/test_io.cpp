#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "flex/io/atomic_file.hpp"
#include "flex/io/config_overrides.hpp"
#include "flex/io/input_error.hpp"
#include "flex/io/joint_params_yaml.hpp"
#include "flex/io/numbers.hpp"
#include "flex/io/numeric_csv.hpp"
#include "flex/io/robot_config.hpp"
#include "flex/io/yaml_fields.hpp"

namespace fs = std::filesystem;
using flex::io::InputError;

namespace {

const char* kJoint =
    "joint:\n"
    "  rate_hz: 3000\n"
    "  motor_inertia_kgm2: 0.5\n"
    "  desired_motor_inertia_kgm2: 0.1\n"
    "  stiffness_Nm_per_rad: 10000\n"
    "  damping_Nms_per_rad: 20\n"
    "  torque_derivative_gain_Nms_per_rad: 10\n"
    "  tau_dot_cutoff_hz: 300\n"
    "  motor_torque_limit_Nm: 500\n";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

std::string error_of(const std::string& yaml) {
  try {
    flex::io::parse_joint_params(yaml, "J.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// An input that once crashed a fuzz target (fuzz/regressions/TARGET/NAME), found from the
// default robot's path (SOURCE/config/robots/lwr7/robot.yaml).
std::string regression(const std::string& target, const std::string& name) {
  const fs::path source = fs::path(flex::io::default_robot_config_path()).parent_path().parent_path().parent_path().parent_path();
  const fs::path path = source / "fuzz" / "regressions" / target / name;
  REQUIRE(fs::exists(path));
  return path.string();
}

std::string text_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

template <class Load>
std::string input_error_of(Load&& load) {
  try {
    load();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

fs::path temp_dir() {
  const fs::path dir = fs::temp_directory_path() / ("flex_test_io_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

}  // namespace

TEST_CASE("parse_double takes exactly one number", "[io]") {
  CHECK(flex::io::parse_double("1.5").value() == 1.5);
  CHECK(flex::io::parse_double(" -2e3 ").value() == -2000.0);
  CHECK(flex::io::parse_double("+7").value() == 7.0);
  CHECK_FALSE(flex::io::parse_double(""));
  CHECK_FALSE(flex::io::parse_double("1.5x"));
  CHECK_FALSE(flex::io::parse_double("abc"));
  CHECK_FALSE(flex::io::parse_double("1 2"));
  CHECK(std::isnan(flex::io::parse_double("nan").value()));
}

TEST_CASE("format_double round-trips exactly", "[io]") {
  for (const double v : {0.1, 1.0 / 3.0, -1e-300, 123456789.123456789, 5e-324}) {
    CHECK(flex::io::parse_double(flex::io::format_double(v)).value() == v);
  }
}

TEST_CASE("JOINT.yaml: the issue's example loads", "[io]") {
  const auto p = flex::io::parse_joint_params(kJoint, "J.yaml");
  CHECK(p.rate_hz == 3000.0);
  CHECK(p.motor_inertia_kgm2 == 0.5);
  CHECK(p.desired_motor_inertia_kgm2 == 0.1);
  CHECK(p.stiffness_Nm_per_rad == 10000.0);
  CHECK(p.damping_Nms_per_rad == 20.0);
  CHECK(p.torque_derivative_gain_Nms_per_rad == 10.0);
  CHECK(p.tau_dot_cutoff_hz == 300.0);
  CHECK(p.motor_torque_limit_Nm == 500.0);
}

TEST_CASE("JOINT.yaml: every kind of bad input names the file, line and problem", "[io]") {
  CHECK(error_of(replaced(kJoint, "  rate_hz: 3000\n", "")) ==
        "J.yaml:2: missing key 'joint.rate_hz'");
  CHECK(error_of(std::string(kJoint) + "  extra_key: 1\n") == "J.yaml:10: unknown key 'joint.extra_key'");
  CHECK(error_of(std::string(kJoint) + "other: 1\n") == "J.yaml:10: unknown key 'other'");
  CHECK(error_of(std::string(kJoint) + "  rate_hz: 1000\n") == "J.yaml:10: duplicate key 'joint.rate_hz'");
  CHECK(error_of(replaced(kJoint, "20\n", "twenty\n")) ==
        "J.yaml:6: 'joint.damping_Nms_per_rad': 'twenty' is not a number");
  CHECK(error_of(replaced(kJoint, "20\n", ".nan\n")).find("J.yaml:6:") == 0);
  CHECK(error_of(replaced(kJoint, "20\n", "nan\n")) ==
        "J.yaml:6: 'joint.damping_Nms_per_rad': 'nan' is not finite");
  CHECK(error_of(replaced(kJoint, "20\n", "[1, 2]\n")) ==
        "J.yaml:6: 'joint.damping_Nms_per_rad' must be a number");
  CHECK(error_of(replaced(kJoint, "10000\n", "-5\n")) ==
        "J.yaml:5: 'joint.stiffness_Nm_per_rad': joint stiffness K must be > 0");
  CHECK(error_of(replaced(kJoint, "tau_dot_cutoff_hz: 300", "tau_dot_cutoff_hz: 2000"))
            .find("J.yaml:8: 'joint.tau_dot_cutoff_hz': tau' cut-off must be below") == 0);
  CHECK(error_of("joint: 5\n") == "J.yaml:1: 'joint' must be a map of keys");
  CHECK(error_of("- 1\n- 2\n") == "J.yaml:1: expected a top-level 'joint:' map");
  CHECK(error_of("joint: [1,\n").find("J.yaml:") == 0);
  CHECK(error_of("").find("J.yaml:1: expected a top-level") == 0);
}

TEST_CASE("numeric CSV: header, field count, numbers, finiteness", "[io]") {
  const fs::path dir = temp_dir();
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  const std::vector<std::string> header{"a", "b"};
  const auto error_of_csv = [&](const std::string& text) -> std::string {
    const auto path = write("x.csv", text);
    try {
      flex::io::NumericCsvReader reader(path, header);
      std::vector<double> row;
      while (reader.next(row)) {
      }
    } catch (const InputError& e) {
      std::string message = e.what();
      return message.substr(message.find(':') + 1);
    }
    return "";
  };
  CHECK(error_of_csv("a,b\n1,2\r\n\n3,4\n") == "");
  CHECK(error_of_csv("") == "1: empty file; expected the header 'a,b'");
  CHECK(error_of_csv("a,c\n") == "1: header is 'a,c'; expected 'a,b'");
  CHECK(error_of_csv("a,b\n1,2\n3\n") == "3: expected 2 fields, found 1");
  CHECK(error_of_csv("a,b\n1,2,3\n") == "2: expected 2 fields, found 3");
  CHECK(error_of_csv("a,b\n1,x\n") == "2: column 'b': 'x' is not a number");
  CHECK(error_of_csv("a,b\n1,\n") == "2: column 'b': '' is not a number");
  CHECK(error_of_csv("a,b\ninf,1\n") == "2: column 'a': 'inf' is not finite");
  CHECK(error_of_csv("a,b\n1,NaN\n") == "2: column 'b': 'NaN' is not finite");
  CHECK_THROWS_AS(flex::io::NumericCsvReader((dir / "missing.csv").string(), header), InputError);
  fs::remove_all(dir);
}

TEST_CASE("AtomicFile: the target appears only on commit", "[io]") {
  const fs::path dir = temp_dir();
  const fs::path target = dir / "out.csv";
  {
    flex::io::AtomicFile file(target.string());
    file.stream() << "partial";
    CHECK_FALSE(fs::exists(target));
  }  // no commit: nothing left behind
  CHECK_FALSE(fs::exists(target));
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}) == 0);
  {
    flex::io::AtomicFile file(target.string());
    file.stream() << "complete";
    file.commit();
  }
  std::ifstream in(target);
  std::string text;
  std::getline(in, text);
  CHECK(text == "complete");
  CHECK_THROWS_AS(flex::io::AtomicFile((dir / "no" / "such" / "dir.csv").string()), InputError);
  fs::remove_all(dir);
}

TEST_CASE("YAML loaders: a key that is not a plain name is an InputError at its line (fuzz finding)", "[io]") {
  // fuzz/regressions/config_yaml/complex-key.yaml: `?  motor_torque_limit_Nm: 500` on line 9 is a
  // complex key (a map as the key) of the top-level map; yaml-cpp's TypedBadConversion escaped.
  const std::string path = regression("config_yaml", "complex-key.yaml");
  const std::string expected = path + ":9: a key at the top level is not a plain name (a YAML complex key, or a list, map or null as a key)";
  CHECK(input_error_of([&] { flex::io::load_joint_params(path); }) == expected);
  // The robot loader meets the unknown key 'joint' on line 1 first.
  CHECK(input_error_of([&] { flex::io::load_robot_config(path); }) == path + ":1: unknown key 'joint'");
  // Through an override: the tree keeps the complex key at its line of the file, the key check names it there.
  YAML::Node tree = flex::io::load_yaml_text(text_of(path), path);
  flex::io::YamlSource source(path);
  flex::io::apply_overrides(tree, {"joint.rate_hz=1000"}, source);
  CHECK(input_error_of([&] { flex::io::check_keys(tree, source, "", {"joint"}, {"joint"}); }) == expected);
  // Every kind of key without a name, in the joint map and at the top level.
  CHECK(error_of(replaced(kJoint, "  rate_hz: 3000\n", "  [1, 2]: 3000\n")) ==
        "J.yaml:2: a key in 'joint' is not a plain name (a YAML complex key, or a list, map or null as a key)");
  CHECK(error_of(replaced(kJoint, "  rate_hz: 3000\n", "  ? {a: 1}\n  : 3000\n")).rfind("J.yaml:2: a key in 'joint' is not", 0) == 0);
  CHECK(error_of(std::string(kJoint) + "~: 1\n").rfind("J.yaml:10: a key at the top level is not", 0) == 0);
  CHECK(error_of(std::string(kJoint) + "? [a]\n").rfind("J.yaml:10: a key at the top level is not", 0) == 0);
}

TEST_CASE("config overrides (--set): whatever the text or the override, an InputError naming the file", "[io]") {
  const std::string text = "robot:\n  name: r\njoints:\n  - name: a\n";
  const auto error_of_set = [&](const std::string& yaml, const std::string& o) {
    return input_error_of([&] {
      YAML::Node tree = flex::io::load_yaml_text(yaml, "R.yaml");
      flex::io::YamlSource source("R.yaml");
      flex::io::apply_overrides(tree, {o}, source);
    });
  };
  // An index with more digits than a size_t holds (std::stoul threw std::out_of_range).
  CHECK(error_of_set(text, "joints[99999999999999999999999].name=b") ==
        "R.yaml: --set joints[99999999999999999999999].name=b: 'joints[99999999999999999999999]' is past the end of its list (1 entries)");
  CHECK(error_of_set(text, "joint99999999999999999999999.name=b") ==
        "R.yaml: --set joint99999999999999999999999.name=b: joint99999999999999999999999: the file has 1 joints (joint1 to joint1)");
  CHECK(error_of_set(text, "joints[0].name=b") == "");
  CHECK(error_of_set(text, "joint1.name=b") == "");
  CHECK(error_of_set("? [a]\n: 1\n", "a=1").rfind("R.yaml: --set a=1: the file has no key 'a'", 0) == 0);
  CHECK(input_error_of([] { flex::io::parse_robot_config("a: [1,\n", "R.yaml", {"a=1"}); }).rfind("R.yaml:", 0) == 0);
}
