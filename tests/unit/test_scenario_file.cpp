// The scenario file (scenarios/scenario_file.hpp): every override read, the robot file resolved
// against the scenario file's folder, and every bad value refused as file:line with the key.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "flex/io/input_error.hpp"
#include "flex/scenarios/scenario_file.hpp"

namespace fs = std::filesystem;
using flex::scenarios::read_scenario_file;

namespace {

struct TempFile {
  fs::path path;
  explicit TempFile(const std::string& text)
      : path(fs::temp_directory_path() / ("flex_test_scenario_" + std::to_string(::getpid()) + "/run.yaml")) {
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
  }
  ~TempFile() { fs::remove_all(path.parent_path()); }
};

std::string error_of(const std::string& text) {
  const TempFile f(text);
  try {
    read_scenario_file(f.path.string());
  } catch (const flex::io::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("scenario file: every override is read, and the robot file is relative to the scenario file", "[scenario-file]") {
  const TempFile f(
      "scenario: impact\nconfig: robots/arm.yaml\nplant_steps_per_tick: 4\ntransport_delay_cycles: 2\nsensors: ideal\nseed: 7\n"
      "velocity_cutoff_hz: 150.5\ntorque_feedback: false\nmotor_friction: true\ntransport: direct\nbus_loss_probability: 0.01\n"
      "bus_corruption_probability: 0.002\n");
  const auto s = read_scenario_file(f.path.string());
  CHECK(s.scenario == "impact");
  CHECK(s.config == (f.path.parent_path() / "robots/arm.yaml").string());
  CHECK(s.options.plant_steps_per_tick == 4);
  CHECK(s.options.transport_delay_cycles == 2);
  CHECK(s.options.ideal_sensors);
  CHECK(s.options.seed == 7);
  CHECK(s.options.velocity_cutoff_hz == 150.5);
  CHECK_FALSE(s.options.torque_feedback);
  CHECK(s.options.motor_friction);
  CHECK_FALSE(s.options.can_bus);
  CHECK(s.options.bus.loss_probability == 0.01);
  CHECK(s.options.bus.corruption_probability == 0.002);
}

TEST_CASE("scenario file: only the scenario given, the run is over the simulated CAN bus with its defaults", "[scenario-file]") {
  const TempFile f("scenario: free-motion\n");
  const auto s = read_scenario_file(f.path.string());
  const flex::closedloop::ClosedLoopOptions defaults;
  CHECK(s.scenario == "free-motion");
  CHECK(s.config.empty());
  CHECK(s.options.can_bus);
  CHECK(s.options.plant_steps_per_tick == defaults.plant_steps_per_tick);
  CHECK(s.options.seed == defaults.seed);
}

TEST_CASE("scenario file: a bad value is refused as file:line naming the key and the rule", "[scenario-file]") {
  CHECK_THAT(error_of("scenario: impact\nplant_steps_per_tick: 0\n"), Catch::Contains("run.yaml:2") && Catch::Contains("'plant_steps_per_tick' must be a whole number from 1 to 64"));
  CHECK_THAT(error_of("scenario: impact\nseed: 1e300\n"), Catch::Contains("'seed' must be a whole number"));
  CHECK_THAT(error_of("scenario: impact\ntransport_delay_cycles: 1.5\n"), Catch::Contains("'transport_delay_cycles' must be a whole number"));
  CHECK_THAT(error_of("scenario: impact\ntransport: wifi\n"), Catch::Contains("'transport' must be direct or can"));
  CHECK_THAT(error_of("scenario: impact\nbus_loss_probability: 2\n"), Catch::Contains("'bus_loss_probability' must be in [0, 1]"));
  CHECK_THAT(error_of("scenario: impact\nsensors: perfect\n"), Catch::Contains("'sensors' must be ideal or modeled"));
  CHECK_THAT(error_of("scenario: impact\ntorque_feedback: yes\n"), Catch::Contains("'torque_feedback' must be true or false"));
  CHECK_THAT(error_of("scenario: impact\nvelocity_cutoff_hz: -1\n"), Catch::Contains("'velocity_cutoff_hz' must be > 0"));
  CHECK_THAT(error_of("scenario: impact\nspeed: 3\n"), Catch::Contains("speed"));
  CHECK_THAT(error_of("seed: 3\n"), Catch::Contains("scenario"));
  CHECK_THAT(error_of("scenario: [unclosed\n"), Catch::Contains("run.yaml"));
}
