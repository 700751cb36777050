#include "flex/scenarios/scenario_setup.hpp"

namespace flex::scenarios {

bool is_scenario_file(const std::string& scenario) {
  return scenario.size() > 5 && (scenario.ends_with(".yaml") || scenario.ends_with(".yml"));
}

ScenarioFile scenario_setup(const std::string& scenario) {
  if (is_scenario_file(scenario)) return read_scenario_file(scenario);
  ScenarioFile setup;
  setup.scenario = scenario;
  return setup;
}

void apply_robot_bus(closedloop::ClosedLoopOptions& options, const robot::Robot& robot) {
  options.bus.fd = robot.config.bus.format == "fd";
  options.bus.nominal_bitrate_bps = robot.config.bus.nominal_bitrate_bps;
  options.bus.data_bitrate_bps = robot.config.bus.data_bitrate_bps;
  options.bus.seed = options.seed;
}

ScenarioContext scenario_context(const std::string& config, const std::vector<std::string>& sets) {
  std::string controller_sets;
  for (const auto& s : sets) {
    if (s.starts_with("controller.")) controller_sets += (controller_sets.empty() ? "--set " : ", --set ") + s;
  }
  std::string source = config.empty() ? "" : "the controller: section of " + config;
  if (!controller_sets.empty()) source += (source.empty() ? "the project's robot config with " : ", with ") + controller_sets;
  return ScenarioContext{source};
}

}  // namespace flex::scenarios
