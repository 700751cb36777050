#include "flex/io/joint_params_yaml.hpp"

#include "flex/io/input_error.hpp"
#include "flex/io/joint_numbering.hpp"
#include "flex/io/yaml_fields.hpp"

namespace flex::io {


TorqueLoopParams read_torque_loop_params(const YAML::Node& map, const YamlSource& source, const std::string& path,
                                         const std::set<std::string>& other_keys, std::optional<double> rate_hz) {
  std::set<std::string> keys;
  for (const TorqueLoopFieldInfo& k : kTorqueLoopFields) {
    if (k.in_yaml && !(rate_hz && k.field == TorqueLoopField::kRate)) keys.insert(key_name(k.field));
  }
  std::set<std::string> allowed = keys;
  allowed.insert(other_keys.begin(), other_keys.end());
  check_keys(map, source, path, allowed, keys);
  TorqueLoopParams params;  // the supervision limits (not in YAML) at their defaults: the robot's set-up derives them
  for (const TorqueLoopFieldInfo& k : kTorqueLoopFields) {
    if (!k.in_yaml) continue;
    params.*k.member = rate_hz && k.field == TorqueLoopField::kRate ? *rate_hz : number_at(map, key_name(k.field), source, path);
  }
  const ParamCheck check = validate(params);
  if (!check.ok()) {
    const MessageKey name = message_key(path, key_name(check.field));
    // A rate given by the caller has no node here: the map's line (the caller checks its rate).
    const YAML::Node at = map[key_name(check.field)];
    throw InputError(source.at(at.IsDefined() ? at : map), name.subject + "'" + name.key + "': " + describe(check.status));
  }
  return params;
}

TorqueLoopParams parse_joint_params(const std::string& text, const std::string& name) {
  return read_guarded(name, [&] {
    const YAML::Node root = load_yaml_text(text, name);
    if (!root.IsMap() || !root["joint"]) throw InputError(name, 1, "expected a top-level 'joint:' map");
    check_keys(root, name, "", {"joint"}, {"joint"});
    return read_torque_loop_params(root["joint"], name, "joint", {});
  });
}

TorqueLoopParams load_joint_params(const std::string& path) {
  return parse_joint_params(read_text_file(path), path);
}

}  // namespace flex::io
