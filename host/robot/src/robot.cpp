#include "flex/robot/robot.hpp"

#include <iostream>

#include "flex/io/input_error.hpp"
#include "flex/model/urdf_loader.hpp"
#include "flex/robot/bus_load.hpp"
#include "flex/robot/model_checks.hpp"

namespace flex::robot {

Robot load_robot(const std::string& config_path, const std::vector<std::string>& overrides) {
  const std::string path = config_path.empty() ? io::default_robot_config_path() : config_path;
  Robot r;
  r.config = io::load_robot_config(path, overrides);
  r.model = model::load_urdf(r.config.urdf_path, r.config.base_link, r.config.tip_link);
  check_config_against_model(r.config, r.model);
  const BusLoadCheck bus = check_bus_load(r.config, config_bus_budget(r.config));
  if (bus.verdict == BusLoadVerdict::kOverloaded) throw io::InputError(bus.message);
  if (bus.verdict == BusLoadVerdict::kAboveLimit) std::cerr << bus.message << "\n";
  return r;
}

sim::PlantParams plant_params(const io::RobotConfig& config) {
  sim::PlantParams p;
  for (const auto& j : config.joints) {
    p.joints.push_back({j.torque_loop.stiffness_Nm_per_rad, j.torque_loop.motor_inertia_kgm2,
                        j.torque_loop.damping_Nms_per_rad, j.viscous_friction_Nms_per_rad, j.coulomb_friction_Nm});
  }
  return p;
}

sim::SensorParams sensor_params(const io::JointConfig& j) {
  // The ADC's range: 16 bits of the resolution (robot.yaml: "16-bit ADC over +-R").
  return {j.gear_ratio, j.encoder_counts_per_rev, j.torque_sensor_noise_Nm, j.torque_sensor_resolution_Nm,
          j.torque_sensor_offset_Nm, 32768.0 * j.torque_sensor_resolution_Nm};
}

model::VectorJ stiffness(const io::RobotConfig& config) {
  model::VectorJ k(static_cast<Eigen::Index>(config.joints.size()));
  for (std::size_t i = 0; i < config.joints.size(); ++i) {
    k[static_cast<Eigen::Index>(i)] = config.joints[i].torque_loop.stiffness_Nm_per_rad;
  }
  return k;
}

}  // namespace flex::robot
