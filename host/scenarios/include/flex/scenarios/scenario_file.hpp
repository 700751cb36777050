// A scenario file (flexctl sim --scenario FILE.yaml): `scenario: NAME` plus optional overrides of
// the run (config, plant_steps_per_tick, transport_delay_cycles, sensors, seed, velocity_cutoff_hz,
// torque_feedback, motor_friction, transport, bus_loss_probability, bus_corruption_probability).
// Every error is an io::InputError naming the file, the line and the key.
#pragma once

#include <string>

#include "flex/closedloop/closed_loop.hpp"

namespace flex::scenarios {

struct ScenarioFile {
  ScenarioFile() { options.can_bus = true; }  // over the simulated CAN bus unless `transport: direct`
  std::string scenario;
  std::string config;  // the robot file, relative paths resolved against the scenario file's folder
  closedloop::ClosedLoopOptions options;
};

ScenarioFile read_scenario_file(const std::string& path);

}  // namespace flex::scenarios
