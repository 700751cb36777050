// A robot as the tools use it: its config (ROBOT.yaml) and its model (the URDF it names), checked
// against each other (the config's joints are the chain's joints, in order).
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
// command line's --set KEY=VALUE (io::apply_overrides), applied to the file's text before it is
// read: they pass the file's own checks.
Robot load_robot(const std::string& config_path = "", const std::vector<std::string>& overrides = {});

// The plant's physical parameters from the config.
sim::PlantParams plant_params(const io::RobotConfig& config);

// Sensor models of joint i from the config.
sim::SensorParams sensor_params(const io::JointConfig& joint);

// Joint stiffnesses K as a vector.
model::VectorJ stiffness(const io::RobotConfig& config);

}  // namespace flex::robot
