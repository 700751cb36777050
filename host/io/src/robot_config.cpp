#include "flex/io/robot_config.hpp"

#include <filesystem>

#include "flex/io/config_overrides.hpp"
#include "flex/io/data_dir.hpp"
#include "flex/io/input_error.hpp"
#include "flex/io/joint_numbering.hpp"
#include "flex/io/joint_params_yaml.hpp"
#include "flex/io/numbers.hpp"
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

RobotConfig read_robot_config(const std::string& text, const std::string& path, const std::vector<std::string>& overrides) {
  YAML::Node tree = load_yaml_text(text, path);
  YamlSource source(path);
  apply_overrides(tree, overrides, source);
  const YAML::Node root = tree;  // read-only from here: a missing key must not be added
  if (!root.IsMap()) throw InputError(source.at(root), "expected the top-level maps 'robot:' and 'joints:'");
  check_keys(root, source, "", {"robot", "joints", "controller", "bus"}, {"robot", "joints", "controller"});
  RobotConfig config;
  config.source = path;
  const auto remember = [&](const std::string& key_path, const YAML::Node& node) { config.locations[key_path] = source.at(node); };
  const YAML::Node robot = root["robot"];
  check_keys(robot, source, "robot", {"name", "urdf", "base_link", "tip_link", "joint_rate_hz", "node_rate_hz"},
             {"name", "urdf", "base_link", "tip_link", "joint_rate_hz", "node_rate_hz"});
  config.name = string_at(robot, "name", source, "robot");
  const std::filesystem::path urdf = string_at(robot, "urdf", source, "robot");
  config.urdf_path = (urdf.is_absolute() ? urdf : std::filesystem::path(path).parent_path() / urdf).lexically_normal().string();
  remember("robot.urdf", robot["urdf"]);
  config.base_link = string_at(robot, "base_link", source, "robot");
  config.tip_link = string_at(robot, "tip_link", source, "robot");
  config.joint_rate_hz = number_at(robot, "joint_rate_hz", source, "robot");
  if (!(config.joint_rate_hz >= TorqueLoopLimits::kMinRate_hz && config.joint_rate_hz <= TorqueLoopLimits::kMaxRate_hz)) {
    throw InputError(source.at(robot["joint_rate_hz"]), "'robot.joint_rate_hz': " + std::string(describe(ParamStatus::kRateOutOfRange)));
  }
  config.node_rate_hz = number_at(robot, "node_rate_hz", source, "robot");
  remember("robot.node_rate_hz", robot["node_rate_hz"]);
  if (!(config.node_rate_hz > 0.0) || config.node_rate_hz > config.joint_rate_hz) {
    throw InputError(source.at(robot["node_rate_hz"]), "'robot.node_rate_hz' must be > 0 and <= joint_rate_hz");
  }

  const YAML::Node joints = root["joints"];
  if (!joints.IsSequence() || joints.size() == 0) {
    throw InputError(source.at(joints), "'joints' must be a non-empty list");
  }
  remember("joints", joints);
  std::set<std::string> other_keys{"name"};
  for (const auto& k : kExtraKeys) other_keys.insert(k.key);
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const YAML::Node j = joints[i];
    const std::string where = joint_path(i);
    if (!j.IsMap()) throw InputError(source.at(j), joint_label(i) + " must be a map of keys");
    remember(where, j);
    // The joint rate is the robot's (robot.joint_rate_hz), never a joint's own.
    if (j["rate_hz"]) {
      throw InputError(source.at(j["rate_hz"]), joint_label(i) + ": unknown key 'rate_hz' (the rate is robot.joint_rate_hz)");
    }
    JointConfig joint;
    if (!j["name"]) throw InputError(source.at(j), joint_label(i) + ": missing key 'name'");
    joint.name = string_at(j, "name", source, where);
    remember(where + ".name", j["name"]);
    joint.torque_loop = read_torque_loop_params(j, source, where, other_keys, config.joint_rate_hz);
    for (const auto& k : kExtraKeys) {
      if (!j[k.key]) throw InputError(source.at(j), joint_label(i) + ": missing key '" + k.key + "'");
      const double value = number_at(j, k.key, source, where);
      if (!k.valid(value)) throw InputError(source.at(j[k.key]), joint_label(i) + ": '" + k.key + "' " + k.rule);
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
  check_keys(c, source, "controller", controller_allowed, controller_keys);
  ControllerConfig& cc = config.controller;
  cc.equilibrium_rad = numbers_at(c, "equilibrium_rad", source, "controller", config.joints.size());
  remember("controller.equilibrium_rad", c["equilibrium_rad"]);
  for (std::size_t i = 0; i < cc.equilibrium_rad.size(); ++i) {
    remember("controller.equilibrium_rad[" + std::to_string(i) + "]", c["equilibrium_rad"][i]);
  }
  cc.link_stiffness_N_per_m = numbers_at(c, "link_stiffness_N_per_m", source, "controller", 3);
  cc.link_stiffness_Nm_per_rad = numbers_at(c, "link_stiffness_Nm_per_rad", source, "controller", 3);
  cc.damping_ratio = numbers_at(c, "damping_ratio", source, "controller", 6);
  cc.damping_design = string_at(c, "damping_design", source, "controller");
  if (cc.damping_design != "double_diagonalization" && cc.damping_design != "factorization") {
    throw InputError(source.at(c["damping_design"]),
                     "'controller.damping_design' must be double_diagonalization or factorization");
  }
  if (c["damping_loop_correction"]) {
    cc.damping_loop_correction = string_at(c, "damping_loop_correction", source, "controller");
    if (cc.damping_loop_correction != "delay" && cc.damping_loop_correction != "none") {
      throw InputError(source.at(c["damping_loop_correction"]),
                       "'controller.damping_loop_correction' must be delay or none");
    }
  }
  if (c["mode"]) {
    cc.mode = string_at(c, "mode", source, "controller");
    if (cc.mode != "cartesian" && cc.mode != "joint") {
      throw InputError(source.at(c["mode"]), "'controller.mode' must be cartesian or joint");
    }
  }
  if (cc.mode == "joint") {
    for (const char* key : {"joint_link_stiffness_Nm_per_rad", "joint_damping_Nms_per_rad"}) {
      if (!c[key]) throw InputError(source.at(c), std::string("'controller.mode: joint' needs 'controller.") + key + "'");
    }
    cc.joint_link_stiffness_Nm_per_rad = numbers_at(c, "joint_link_stiffness_Nm_per_rad", source, "controller", config.joints.size());
    cc.joint_damping_Nms_per_rad = numbers_at(c, "joint_damping_Nms_per_rad", source, "controller", config.joints.size());
    // One value per joint: a message names the joint (counted from 1) and the entry.
    const auto per_joint = [&](const char* key, const std::vector<double>& v, bool (*ok)(double), const char* rule) {
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (ok(v[i])) continue;
        throw InputError(source.at(c[key][i]), "joint " + std::to_string(i + 1) + " (controller." + key + "[" + std::to_string(i) +
                                                   "]): " + rule + ", is " + format_double(v[i]));
      }
    };
    per_joint("joint_link_stiffness_Nm_per_rad", cc.joint_link_stiffness_Nm_per_rad, positive, "must be > 0");
    per_joint("joint_damping_Nms_per_rad", cc.joint_damping_Nms_per_rad, non_negative, "must be >= 0");
  }
  // At the offending entry: its own line, or the --set that gave it.
  const auto check_list = [&](const std::vector<double>& v, const char* key, bool (*ok)(double), const char* rule) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!ok(v[i])) throw InputError(source.at(c[key][i]), std::string("'controller.") + key + "' values " + rule);
    }
  };
  check_list(cc.link_stiffness_N_per_m, "link_stiffness_N_per_m", positive, "must be > 0");
  check_list(cc.link_stiffness_Nm_per_rad, "link_stiffness_Nm_per_rad", positive, "must be > 0");
  check_list(cc.damping_ratio, "damping_ratio", non_negative, "must be >= 0");
  const auto number = [&](const char* key, double& out, bool (*ok)(double), const char* rule) {
    out = number_at(c, key, source, "controller");
    if (!ok(out)) throw InputError(source.at(c[key]), std::string("'controller.") + key + "' " + rule);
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
    check_keys(b, source, "bus", bus_keys, {});
    remember("bus", b);
    for (const auto& key : bus_keys) {
      if (b[key]) remember("bus." + key, b[key]);
    }
    BusSettings& bs = config.bus;
    if (b["format"]) {
      bs.format = string_at(b, "format", source, "bus");
      if (bs.format != "fd" && bs.format != "classic") {
        throw InputError(source.at(b["format"]), "'bus.format' must be fd or classic");
      }
    }
    const auto optional = [&](const char* key, double& out, bool (*ok)(double), const char* rule) {
      if (!b[key]) return;
      out = number_at(b, key, source, "bus");
      if (!ok(out)) throw InputError(source.at(b[key]), std::string("'bus.") + key + "' " + rule);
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

RobotConfig load_robot_config(const std::string& path, const std::vector<std::string>& overrides) {
  return parse_robot_config(read_text_file(path), path, overrides);
}

RobotConfig parse_robot_config(const std::string& text, const std::string& path, const std::vector<std::string>& overrides) {
  return read_guarded(path, [&] { return read_robot_config(text, path, overrides); });
}

Location RobotConfig::where(const std::string& key_path) const {
  const auto found = locations.find(key_path);
  return found != locations.end() ? found->second : Location{source, 0, {}};
}

std::string default_robot_config_path() { return data_file("robots/lwr7/robot.yaml", FLEX_DEFAULT_ROBOT_CONFIG); }

}  // namespace flex::io
