// JOINT.yaml: the parameters of one joint's torque loop.
//
//   joint:
//     rate_hz: 3000
//     motor_inertia_kgm2: 0.5                  # B
//     desired_motor_inertia_kgm2: 0.1          # B_theta
//     stiffness_Nm_per_rad: 10000              # K
//     damping_Nms_per_rad: 20                  # D
//     torque_derivative_gain_Nms_per_rad: 10   # K_s
//     tau_dot_cutoff_hz: 300
//     motor_torque_limit_Nm: 500
//
// Every key is required, no other key is allowed, each value is one finite number, and the set
// must pass flex::validate. Errors are InputErrors with the file and line. The supervision limits
// of the set (kTorqueLoopFields without in_yaml) are not in the file: they keep their defaults
// here, and a robot's set-up derives them from its ratings (robot::board_params).
#pragma once

#include <yaml-cpp/yaml.h>

#include <optional>
#include <set>
#include <string>

#include "flex/common/joint_params.hpp"
#include "flex/io/yaml_source.hpp"

namespace flex::io {

TorqueLoopParams load_joint_params(const std::string& path);

// The same from text; `name` stands for the file in messages.
TorqueLoopParams parse_joint_params(const std::string& text, const std::string& name);

// The torque-loop keys (kTorqueLoopFields with in_yaml) from a YAML map at `path` (e.g. "joints[2]"), validated; the map
// may also hold `other_keys` (read by the caller). With `rate_hz` given (a robot's joints: the
// robot's joint_rate_hz), the map has the seven others and no rate_hz of its own.
TorqueLoopParams read_torque_loop_params(const YAML::Node& map, const YamlSource& source, const std::string& path,
                                         const std::set<std::string>& other_keys,
                                         std::optional<double> rate_hz = std::nullopt);

}  // namespace flex::io
