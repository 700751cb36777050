#include "flex/io/robot_config.hpp"

#include <filesystem>

#include "flex/io/input_error.hpp"
#include "flex/io/joint_params_yaml.hpp"
#include "flex/io/yaml_fields.hpp"

namespace flex::io {

namespace {

struct ExtraKey {
  const char* key;
  double JointConfig::*member;
  bool (*valid)(double);
  const char* rule;
};

bool non_negative(double v) { return v >= 0.0; }
bool positive(double v) { return v > 0.0; }

const ExtraKey kExtraKeys[] = {
    {"viscous_friction_Nms_per_rad", &JointConfig::viscous_friction_Nms_per_rad, non_negative, "must be >= 0"},
    {"coulomb_friction_Nm", &JointConfig::coulomb_friction_Nm, non_negative, "must be >= 0"},
    {"joint_torque_limit_Nm", &JointConfig::joint_torque_limit_Nm, positive, "must be > 0"},
    {"speed_limit_rad_per_s", &JointConfig::speed_limit_rad_per_s, positive, "must be > 0"},
    {"gear_ratio", &JointConfig::gear_ratio, positive, "must be > 0"},
    {"encoder_counts_per_rev", &JointConfig::encoder_counts_per_rev, positive, "must be > 0"},
    {"torque_sensor_noise_Nm", &JointConfig::torque_sensor_noise_Nm, non_negative, "must be >= 0"},
    {"torque_sensor_resolution_Nm", &JointConfig::torque_sensor_resolution_Nm, non_negative, "must be >= 0"},
    {"torque_sensor_offset_Nm", &JointConfig::torque_sensor_offset_Nm, [](double) { return true; }, ""},
};

}  // namespace

namespace {

RobotConfig read_robot_config(const std::string& text, const std::string& path) {
  const YAML::Node root = load_yaml_text(text, path);
  if (!root.IsMap()) throw InputError(path, 1, "expected the top-level maps 'robot:' and 'joints:'");
  check_keys(root, path, "", {"robot", "joints", "controller", "bus"}, {"robot", "joints", "controller"});
  RobotConfig config;
  config.source = path;
  const YAML::Node robot = root["robot"];
  check_keys(robot, path, "robot", {"name", "urdf", "base_link", "tip_link", "joint_rate_hz", "node_rate_hz"},
             {"name", "urdf", "base_link", "tip_link", "joint_rate_hz", "node_rate_hz"});
  config.name = string_at(robot, "name", path, "robot");
  const std::filesystem::path urdf = string_at(robot, "urdf", path, "robot");
  config.urdf_path = (urdf.is_absolute() ? urdf : std::filesystem::path(path).parent_path() / urdf).lexically_normal().string();
  config.base_link = string_at(robot, "base_link", path, "robot");
  config.tip_link = string_at(robot, "tip_link", path, "robot");
  config.joint_rate_hz = number_at(robot, "joint_rate_hz", path, "robot");
  config.node_rate_hz = number_at(robot, "node_rate_hz", path, "robot");
  if (!(config.node_rate_hz > 0.0) || config.node_rate_hz > config.joint_rate_hz) {
    throw InputError(path, line_of(robot["node_rate_hz"]), "'robot.node_rate_hz' must be > 0 and <= joint_rate_hz");
  }

  const YAML::Node joints = root["joints"];
  if (!joints.IsSequence() || joints.size() == 0) {
    throw InputError(path, line_of(joints), "'joints' must be a non-empty list");
  }
  std::set<std::string> other_keys{"name"};
  for (const auto& k : kExtraKeys) other_keys.insert(k.key);
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const YAML::Node j = joints[i];
    const std::string where = "joints[" + std::to_string(i) + "]";
    if (!j.IsMap()) throw InputError(path, line_of(j), "'" + where + "' must be a map of keys");
    // The joint rate is the robot's; the torque-loop reader wants it in the map.
    YAML::Node with_rate = YAML::Clone(j);
    if (with_rate["rate_hz"]) throw InputError(path, line_of(j["rate_hz"]), "unknown key '" + where + ".rate_hz' (the rate is robot.joint_rate_hz)");
    with_rate["rate_hz"] = config.joint_rate_hz;
    JointConfig joint;
    if (!j["name"]) throw InputError(path, line_of(j), "missing key '" + where + ".name'");
    joint.name = string_at(j, "name", path, where);
    joint.torque_loop = read_torque_loop_params(with_rate, path, where, other_keys);
    for (const auto& k : kExtraKeys) {
      if (!j[k.key]) throw InputError(path, line_of(j), "missing key '" + where + "." + k.key + "'");
      const double value = number_at(j, k.key, path, where);
      if (!k.valid(value)) throw InputError(path, line_of(j[k.key]), "'" + where + "." + k.key + "' " + k.rule);
      joint.*k.member = value;
    }
    config.joints.push_back(joint);
  }

  const YAML::Node c = root["controller"];
  const std::set<std::string> controller_keys{
      "equilibrium_rad", "link_stiffness_N_per_m", "link_stiffness_Nm_per_rad", "damping_ratio", "damping_design",
      "nullspace_stiffness_Nm_per_rad", "nullspace_damping_Nms_per_rad", "torque_rate_limit_Nm_per_s",
      "gravity_tolerance_rad", "gravity_max_iterations"};
  std::set<std::string> controller_allowed = controller_keys;
  for (const char* k : {"damping_loop_correction", "mode", "joint_link_stiffness_Nm_per_rad", "joint_damping_Nms_per_rad"}) {
    controller_allowed.insert(k);
  }
  check_keys(c, path, "controller", controller_allowed, controller_keys);
  ControllerConfig& cc = config.controller;
  cc.equilibrium_rad = numbers_at(c, "equilibrium_rad", path, "controller", config.joints.size());
  cc.link_stiffness_N_per_m = numbers_at(c, "link_stiffness_N_per_m", path, "controller", 3);
  cc.link_stiffness_Nm_per_rad = numbers_at(c, "link_stiffness_Nm_per_rad", path, "controller", 3);
  cc.damping_ratio = numbers_at(c, "damping_ratio", path, "controller", 6);
  cc.damping_design = string_at(c, "damping_design", path, "controller");
  if (cc.damping_design != "double_diagonalization" && cc.damping_design != "factorization") {
    throw InputError(path, line_of(c["damping_design"]),
                     "'controller.damping_design' must be double_diagonalization or factorization");
  }
  if (c["damping_loop_correction"]) {
    cc.damping_loop_correction = string_at(c, "damping_loop_correction", path, "controller");
    if (cc.damping_loop_correction != "delay" && cc.damping_loop_correction != "none") {
      throw InputError(path, line_of(c["damping_loop_correction"]),
                       "'controller.damping_loop_correction' must be delay or none");
    }
  }
  if (c["mode"]) {
    cc.mode = string_at(c, "mode", path, "controller");
    if (cc.mode != "cartesian" && cc.mode != "joint") {
      throw InputError(path, line_of(c["mode"]), "'controller.mode' must be cartesian or joint");
    }
  }
  if (cc.mode == "joint") {
    for (const char* key : {"joint_link_stiffness_Nm_per_rad", "joint_damping_Nms_per_rad"}) {
      if (!c[key]) throw InputError(path, line_of(c), std::string("'controller.mode: joint' needs 'controller.") + key + "'");
    }
    cc.joint_link_stiffness_Nm_per_rad = numbers_at(c, "joint_link_stiffness_Nm_per_rad", path, "controller", config.joints.size());
    cc.joint_damping_Nms_per_rad = numbers_at(c, "joint_damping_Nms_per_rad", path, "controller", config.joints.size());
    for (std::size_t i = 0; i < config.joints.size(); ++i) {
      if (!(cc.joint_link_stiffness_Nm_per_rad[i] > 0.0)) {
        throw InputError(path, line_of(c["joint_link_stiffness_Nm_per_rad"]),
                         "'controller.joint_link_stiffness_Nm_per_rad' values must be > 0");
      }
      if (!(cc.joint_damping_Nms_per_rad[i] >= 0.0)) {
        throw InputError(path, line_of(c["joint_damping_Nms_per_rad"]), "'controller.joint_damping_Nms_per_rad' values must be >= 0");
      }
    }
  }
  const auto positive_list = [&](const std::vector<double>& v, const char* key) {
    for (const double x : v) {
      if (!(x > 0.0)) throw InputError(path, line_of(c[key]), std::string("'controller.") + key + "' values must be > 0");
    }
  };
  positive_list(cc.link_stiffness_N_per_m, "link_stiffness_N_per_m");
  positive_list(cc.link_stiffness_Nm_per_rad, "link_stiffness_Nm_per_rad");
  for (const double xi : cc.damping_ratio) {
    if (!(xi >= 0.0)) throw InputError(path, line_of(c["damping_ratio"]), "'controller.damping_ratio' values must be >= 0");
  }
  const auto number = [&](const char* key, double& out, bool (*ok)(double), const char* rule) {
    out = number_at(c, key, path, "controller");
    if (!ok(out)) throw InputError(path, line_of(c[key]), std::string("'controller.") + key + "' " + rule);
  };
  number("nullspace_stiffness_Nm_per_rad", cc.nullspace_stiffness_Nm_per_rad, non_negative, "must be >= 0");
  number("nullspace_damping_Nms_per_rad", cc.nullspace_damping_Nms_per_rad, non_negative, "must be >= 0");
  number("torque_rate_limit_Nm_per_s", cc.torque_rate_limit_Nm_per_s, positive, "must be > 0");
  number("gravity_tolerance_rad", cc.gravity_tolerance_rad, positive, "must be > 0");
  number("gravity_max_iterations", cc.gravity_max_iterations, [](double v) { return v >= 1 && v <= 1000 && v == static_cast<int>(v); },
         "must be a whole number from 1 to 1000");
  if (const YAML::Node b = root["bus"]) {
    const std::set<std::string> bus_keys{"format", "nominal_bitrate_bps", "data_bitrate_bps", "sporadic_reserve_frames",
                                         "load_limit"};
    check_keys(b, path, "bus", bus_keys, {});
    BusSettings& bs = config.bus;
    if (b["format"]) {
      bs.format = string_at(b, "format", path, "bus");
      if (bs.format != "fd" && bs.format != "classic") {
        throw InputError(path, line_of(b["format"]), "'bus.format' must be fd or classic");
      }
    }
    const auto optional = [&](const char* key, double& out, bool (*ok)(double), const char* rule) {
      if (!b[key]) return;
      out = number_at(b, key, path, "bus");
      if (!ok(out)) throw InputError(path, line_of(b[key]), std::string("'bus.") + key + "' " + rule);
    };
    optional("nominal_bitrate_bps", bs.nominal_bitrate_bps, [](double v) { return v >= 1e4 && v <= 1e6; },
             "must be from 10000 to 1000000 (ISO 11898: at most 1 Mbit/s nominal)");
    optional("data_bitrate_bps", bs.data_bitrate_bps, [](double v) { return v >= 1e4 && v <= 1.2e7; },
             "must be from 10000 to 12000000");
    optional("sporadic_reserve_frames", bs.sporadic_reserve_frames, [](double v) { return v >= 0 && v <= 16 && v == static_cast<int>(v); },
             "must be a whole number from 0 to 16");
    optional("load_limit", bs.load_limit, [](double v) { return v > 0 && v <= 1; }, "must be in (0, 1]");
  }
  return config;
}

}  // namespace

RobotConfig load_robot_config(const std::string& path) { return parse_robot_config(read_text_file(path), path); }

RobotConfig parse_robot_config(const std::string& text, const std::string& path) {
  return read_guarded(path, [&] { return read_robot_config(text, path); });
}

std::string default_robot_config_path() { return FLEX_DEFAULT_ROBOT_CONFIG; }

}  // namespace flex::io
