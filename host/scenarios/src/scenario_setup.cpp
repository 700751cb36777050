#include "flex/scenarios/scenario_setup.hpp"

#include <stdexcept>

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

PreparedScenario prepare_scenario(const std::string& scenario, const std::string& config, const std::vector<std::string>& overrides,
                                  const std::string& transport) {
  if (!transport.empty() && transport != "can" && transport != "direct") {
    throw std::invalid_argument("transport '" + transport + "': can or direct");
  }
  ScenarioFile setup = scenario_setup(scenario);
  if (!config.empty()) setup.config = config;
  if (!transport.empty()) setup.options.can_bus = transport == "can";
  robot::Robot robot = robot::load_robot(setup.config, overrides);
  apply_robot_bus(setup.options, robot);
  ScenarioContext context = scenario_context(setup.config, overrides);
  return PreparedScenario{std::move(setup), std::move(robot), std::move(context)};
}

std::string unexpected_fault(const nlohmann::json& summary) {
  const std::size_t faulted = summary["loop"]["faulted_cycles"].get<std::size_t>();
  const std::string name = summary["scenario"].get<std::string>();
  const ScenarioInfo* info = find_scenario(name);
  if (faulted == 0 || info == nullptr || info->injects_faults) return "";
  return "the node faulted in " + std::to_string(faulted) + " of " + std::to_string(summary["loop"]["cycles"].get<std::size_t>()) +
         " cycles of " + name +
         ", which injects no fault (gbar did not converge within gravity_max_iterations, or over CAN it lost a joint; the "
         "trace and summary say when): check the config's equilibrium, limits and bus";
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
