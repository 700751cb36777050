// A robot as the tools use it: its config (ROBOT.yaml) and its model (the URDF it names), checked
// against each other (model_checks.hpp: the chain's joints in order, the equilibrium within the
// URDF's joint limits) and against the bus (bus_load.hpp: the node cycle fits on the CAN bus).
#pragma once

#include <string>
#include <vector>

#include "flex/io/robot_config.hpp"
#include "flex/model/model.hpp"
#include "flex/sim/plant.hpp"
#include "flex/sim/sensors.hpp"

namespace flex::robot {

struct Robot {
  io::RobotConfig config;
  model::Model model;
};

// Loads ROBOT.yaml and its URDF; an empty path means the default robot. `overrides` are the
// command line's --set KEY=VALUE (io::apply_overrides), applied to the parsed file before it is
// read: they pass the file's own checks. Throws io::InputError ("FILE:LINE: problem", or "FILE:
// --set ARG: problem" for a value from an override) for a config the checks refuse, a bus load
// above 100 % among them; a load above bus.load_limit is a warning on stderr.
Robot load_robot(const std::string& config_path = "", const std::vector<std::string>& overrides = {});

// The plant's physical parameters from the config.
sim::PlantParams plant_params(const io::RobotConfig& config);

// Sensor models of joint i from the config.
sim::SensorParams sensor_params(const io::JointConfig& joint);

// Joint stiffnesses K as a vector.
model::VectorJ stiffness(const io::RobotConfig& config);

}  // namespace flex::robot
