#include "flex/io/joint_numbering.hpp"

#include <charconv>

namespace flex::io {

std::string joint_path(std::size_t index) { return "joints[" + std::to_string(index) + "]"; }

std::string joint_label(std::size_t index) { return "joint " + std::to_string(index + 1) + " (" + joint_path(index) + ")"; }

std::optional<std::size_t> joint_of_path(const std::string& path, std::string* rest) {
  const std::string head = "joints[";
  if (path.rfind(head, 0) != 0) return std::nullopt;
  const auto close = path.find(']', head.size());
  if (close == std::string::npos || close == head.size()) return std::nullopt;
  std::size_t index = 0;
  const char* first = path.data() + head.size();
  const char* last = path.data() + close;
  const auto [end, ec] = std::from_chars(first, last, index);
  if (ec != std::errc() || end != last) return std::nullopt;
  if (close + 1 < path.size() && path[close + 1] != '.') return std::nullopt;  // "joints[2][0]": not a joint's key
  if (rest != nullptr) *rest = close + 1 < path.size() ? path.substr(close + 2) : std::string();
  return index;
}

MessageKey message_key(const std::string& path, const std::string& key) {
  std::string inside;
  if (const auto joint = joint_of_path(path, &inside)) {
    return {joint_label(*joint) + ": ", inside.empty() ? key : inside + "." + key};
  }
  return {"", path.empty() ? key : path + "." + key};
}

std::string message_path(const std::string& path) {
  std::string inside;
  if (const auto joint = joint_of_path(path, &inside)) {
    return inside.empty() ? joint_label(*joint) : joint_label(*joint) + ": '" + inside + "'";
  }
  return "'" + path + "'";
}

}  // namespace flex::io
