#include "flex/robot/robot.hpp"

#include "flex/io/config_overrides.hpp"
#include "flex/io/input_error.hpp"
#include "flex/io/yaml_fields.hpp"
#include "flex/model/urdf_loader.hpp"

namespace flex::robot {

Robot load_robot(const std::string& config_path, const std::vector<std::string>& overrides) {
  const std::string path = config_path.empty() ? io::default_robot_config_path() : config_path;
  Robot r;
  try {
    r.config = io::parse_robot_config(io::apply_overrides(io::read_text_file(path), overrides, path), path);
  } catch (const io::InputError& e) {
    if (overrides.empty()) throw;
    // The loader read the file as rewritten with the overrides: its line numbers count there.
    throw io::InputError(std::string(e.what()) + " (with the --set overrides; lines count in the rewritten file)");
  }
  r.model = model::load_urdf(r.config.urdf_path, r.config.base_link, r.config.tip_link);
  if (static_cast<int>(r.config.joints.size()) != r.model.n) {
    throw io::InputError(path, 0, std::to_string(r.config.joints.size()) + " joints in 'joints', but the chain " +
                                      r.config.base_link + " -> " + r.config.tip_link + " of " + r.config.urdf_path +
                                      " has " + std::to_string(r.model.n));
  }
  for (int i = 0; i < r.model.n; ++i) {
    const auto& name = r.config.joints[static_cast<std::size_t>(i)].name;
    if (name != r.model.joint_names[static_cast<std::size_t>(i)]) {
      throw io::InputError(path, 0, "joints[" + std::to_string(i) + "] is '" + name + "', but joint " +
                                        std::to_string(i + 1) + " of the chain is '" +
                                        r.model.joint_names[static_cast<std::size_t>(i)] + "'");
    }
  }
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
