// Command-line overrides of a YAML config: `--set KEY=VALUE`, KEY a dotted path to a key the file
// already has (maps by key, lists by 0-based index: controller.link_stiffness_N_per_m,
// joints.1.torque_derivative_gain_Nms_per_rad), VALUE any YAML value ([800, 5000, 5000], 0.7,
// none). The result is the file's text with the values replaced, read by the same loader as the
// file itself: an override passes the same checks as the YAML it stands for.
#pragma once

#include <string>
#include <vector>

namespace flex::io {

// Throws InputError naming the override for a malformed one (no '='), a key the file does not
// have, or a value that is not YAML.
std::string apply_overrides(const std::string& yaml_text, const std::vector<std::string>& overrides,
                            const std::string& path);

}  // namespace flex::io
