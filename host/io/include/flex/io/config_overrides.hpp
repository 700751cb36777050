// Command-line overrides of a YAML config: `--set KEY=VALUE`, VALUE any YAML value
// ([800, 5000, 5000], 0.7, none), KEY a path to a key the file already has:
//   controller.link_stiffness_N_per_m       map keys, dotted
//   joint3.stiffness_Nm_per_rad             joint 3, counted from 1 as every message counts joints
//   joints[2].stiffness_Nm_per_rad          the same joint by its YAML list index (from 0), the
//                                           path messages print beside the joint's number
//   controller.damping_ratio[5]             an entry of any list by its index (from 0)
// A dotted number (joints.2.x) is refused: it could mean either count.
//
// The overrides replace values in the parsed tree of the file, read then by the same loader as
// the file itself: an override passes the same checks as the YAML it stands for, and the YamlSource
// records which values came from which argument, so that a message names the --set argument for
// those and the file's own line for all others.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "flex/io/yaml_source.hpp"

namespace flex::io {

// Throws InputError naming the file and the override for a malformed one (no '='), a path the
// file does not have or that is ambiguous, or a value that is not YAML.
void apply_overrides(YAML::Node& root, const std::vector<std::string>& overrides, YamlSource& source);

}  // namespace flex::io
