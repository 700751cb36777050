// One joint numbering for users: joints count from 1 (joint 3) in every message, with the YAML
// list index (joints[2], counted from 0) beside it as the path into the file:
//   r.yaml:84: joint 3 (joints[2]): unknown key 'dampng_Nms_per_rad'
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace flex::io {

// "joints[2]" for the list index 2.
std::string joint_path(std::size_t index);
// "joint 3 (joints[2])" for the list index 2.
std::string joint_label(std::size_t index);

// The list index of the joint a key path starts with ("joints[2]" or "joints[2].name": 2), or
// nullopt if it names no joint. `rest` receives what follows "joints[2]." ("name"; "" for none).
std::optional<std::size_t> joint_of_path(const std::string& path, std::string* rest = nullptr);

// How a message names key `key` of the map at `path`: for a joint's map, the joint as subject and
// the key inside it ({"joint 3 (joints[2]): ", "damping_Nms_per_rad"}); elsewhere no subject and
// the full dotted path ({"", "controller.mode"}). A message reads subject + "... 'key' ...".
struct MessageKey {
  std::string subject;
  std::string key;
};
MessageKey message_key(const std::string& path, const std::string& key);

// How a message names the map at `path` itself: "joint 3 (joints[2])", "'controller'".
std::string message_path(const std::string& path);

}  // namespace flex::io
