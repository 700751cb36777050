// A robot config against its URDF model, as a robot engineer checks it before anything moves:
// the config's joints are the chain's joints, in order, and the equilibrium theta_0 lies within
// every joint's position limits (the URDF's <limit lower upper> of a revolute joint; a continuous
// joint has none). The config has no position limits of its own; its torque and speed limits are
// checked by the loader (> 0).
#pragma once

#include "flex/io/robot_config.hpp"
#include "flex/model/model.hpp"

namespace flex::robot {

// Throws io::InputError at the config's line (or the --set argument) of the offending value,
// naming the joint (counted from 1) and, for a limit, the URDF's range.
void check_config_against_model(const io::RobotConfig& config, const model::Model& model);

}  // namespace flex::robot
