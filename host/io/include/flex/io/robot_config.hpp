// ROBOT.yaml: the robot (URDF, chain, rates) and per joint its flexible-joint, friction, limit and
// sensor parameters. Format: config/robots/lwr7/robot.yaml (the default robot) documents every
// key. All keys are required; unknown keys are errors; the torque-loop part of every joint must
// pass flex::validate; joint names must equal the URDF chain's joints, in order (robot::load_robot
// checks that and the rest against the URDF and the bus). Messages count joints from 1 and show the
// YAML list index beside it: "r.yaml:84: joint 3 (joints[2]): unknown key 'dampng_Nms_per_rad'".
#pragma once

#include <map>
#include <string>
#include <vector>

#include "flex/common/joint_params.hpp"
#include "flex/io/input_error.hpp"

namespace flex::io {

struct JointConfig {
  std::string name;
  TorqueLoopParams torque_loop;  // rate_hz is the robot's joint_rate_hz
  double viscous_friction_Nms_per_rad = 0.0;
  double coulomb_friction_Nm = 0.0;
  double joint_torque_limit_Nm = 0.0;
  double speed_limit_rad_per_s = 0.0;
  double gear_ratio = 1.0;
  double encoder_counts_per_rev = 0.0;
  double torque_sensor_noise_Nm = 0.0;
  double torque_sensor_resolution_Nm = 0.0;
  double torque_sensor_offset_Nm = 0.0;
};

// The Cartesian impedance controller of the central node (section V of the paper: Table I).
struct ControllerConfig {
  std::vector<double> equilibrium_rad;                 // theta_0: set point x_s = f(theta_0), null-space reference
  std::vector<double> link_stiffness_N_per_m;          // requested link-side K_ex, x y z (base frame)
  std::vector<double> link_stiffness_Nm_per_rad;       // requested link-side K_ex, about x y z
  std::vector<double> damping_ratio;                   // xi, 6 values
  std::string damping_design = "double_diagonalization";  // or "factorization"
  // Optional: "none" (default: (35) as is) or "delay" ((35) corrected for the loop's delays,
  // README "Damping on the real loop").
  std::string damping_loop_correction = "none";
  // Optional: "cartesian" (default, (5)) or "joint": joint-space impedance (9) towards
  // equilibrium_rad, with the link-side joint stiffness below realized by (25) and this damping.
  std::string mode = "cartesian";
  std::vector<double> joint_link_stiffness_Nm_per_rad;  // n values, mode joint
  std::vector<double> joint_damping_Nms_per_rad;        // n values, mode joint
  double nullspace_stiffness_Nm_per_rad = 0.0;
  double nullspace_damping_Nms_per_rad = 0.0;
  double torque_rate_limit_Nm_per_s = 1e5;
  double gravity_tolerance_rad = 1e-12;
  double gravity_max_iterations = 20;
};

// The CAN bus between node and joints (optional `bus:` section; these are the defaults).
struct BusSettings {
  std::string format = "fd";  // "fd" (CAN FD with bit-rate switch) or "classic" (CAN 2.0)
  double nominal_bitrate_bps = 1e6;
  double data_bitrate_bps = 5e6;  // FD data phase
  double sporadic_reserve_frames = 1;  // frames kept free per cycle for faults, parameters, heartbeats
  double load_limit = 0.6;        // worst-case load the cycle must stay under
};

struct RobotConfig {
  std::string source;  // the YAML file
  std::string name;
  std::string urdf_path;  // resolved against the YAML file's folder
  std::string base_link, tip_link;
  double joint_rate_hz = 3000.0;
  double node_rate_hz = 1000.0;
  std::vector<JointConfig> joints;
  ControllerConfig controller;
  BusSettings bus;

  // Where values came from, for the checks made after loading (against the URDF, the bus load),
  // by key path: "robot.urdf", "robot.node_rate_hz", "joints", "joints[2]", "joints[2].name",
  // "controller.equilibrium_rad", "controller.equilibrium_rad[3]", "bus" and "bus.KEY" (those the
  // file has). A line of the file, or the --set argument that gave the value.
  std::map<std::string, Location> locations;
  // The location of `key_path`; the file as a whole if it was not recorded.
  Location where(const std::string& key_path) const;
};

// `overrides` are the command line's --set KEY=VALUE (config_overrides.hpp), applied to the parsed
// file before it is read: they pass the file's own checks, and a message names the --set argument
// for a value it gave and the file's own line for every other.
RobotConfig load_robot_config(const std::string& path, const std::vector<std::string>& overrides = {});
// The same from the file's text; `path` names it in messages and resolves the URDF's path.
RobotConfig parse_robot_config(const std::string& text, const std::string& path,
                               const std::vector<std::string>& overrides = {});

// The project's default robot: config/robots/lwr7/robot.yaml of the source tree, or an installed
// share/flexjoint/robots/lwr7/robot.yaml (io::data_file).
std::string default_robot_config_path();

}  // namespace flex::io
