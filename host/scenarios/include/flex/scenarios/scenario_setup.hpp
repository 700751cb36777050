// What a scenario run is set up from, for every front end (flexctl sim, the Python module): the
// scenario given by name or as a scenario file, the robot file's bus, and where the paper's
// experiments take their gains from.
#pragma once

#include <string>
#include <vector>

#include "flex/robot/robot.hpp"
#include "flex/scenarios/scenario.hpp"
#include "flex/scenarios/scenario_file.hpp"

namespace flex::scenarios {

// A scenario name, or a scenario FILE.yaml / FILE.yml (read_scenario_file: its errors name the
// file and line).
bool is_scenario_file(const std::string& scenario);
ScenarioFile scenario_setup(const std::string& scenario);

// The run's bus as the robot file has it (format, bit rates) and the run's seed.
void apply_robot_bus(closedloop::ClosedLoopOptions& options, const robot::Robot& robot);

// What a front end runs a scenario from, set up as flexctl sim sets it up: the scenario (a name or
// a file), the robot file (empty: the scenario file's, else the project's), the --set overrides,
// the transport ("": the scenario file's, else "can" or "direct"; another is std::invalid_argument).
struct PreparedScenario {
  ScenarioFile setup;
  robot::Robot robot;
  ScenarioContext context;
};
PreparedScenario prepare_scenario(const std::string& scenario, const std::string& config, const std::vector<std::string>& overrides,
                                  const std::string& transport);

// The error of a run whose node faulted although its scenario injects no fault (gbar did not
// converge, or over CAN a joint was lost); empty when there is none.
std::string unexpected_fault(const nlohmann::json& summary);

// ScenarioContext::user_gains: empty for the project's default robot without --set controller.*;
// otherwise "the controller: section of CONFIG", with the --set controller.* arguments named.
ScenarioContext scenario_context(const std::string& config, const std::vector<std::string>& sets);

}  // namespace flex::scenarios
