#include "flex/io/config_overrides.hpp"

#include <cctype>
#include <charconv>

#include "flex/io/input_error.hpp"
#include "flex/io/yaml_fields.hpp"

namespace flex::io {

namespace {

bool is_index(const std::string& s) {
  if (s.empty()) return false;
  for (const char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

[[noreturn]] void bad(const std::string& path, const std::string& override_text, const std::string& why) {
  throw InputError(path + ": --set " + override_text + ": " + why);
}

std::string rewrite(const std::string& yaml_text, const std::vector<std::string>& overrides, const std::string& path) {
  YAML::Node root = load_yaml_text(yaml_text, path);
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) bad(path, o, "expected KEY=VALUE");
    const std::string key = o.substr(0, eq), value_text = o.substr(eq + 1);
    YAML::Node value;
    try {
      value = YAML::Load(value_text);
    } catch (const YAML::Exception& e) {
      bad(path, o, std::string("the value is not YAML (") + e.what() + ")");
    }
    // Walk to the parent of the last part: every part must exist (an override never adds a key).
    std::vector<std::string> parts;
    for (std::size_t start = 0;;) {
      const auto dot = key.find('.', start);
      parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    YAML::Node node = root;
    std::string so_far;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const std::string& part = parts[i];
      so_far += (i == 0 ? "" : ".") + part;
      YAML::Node next;
      if (node.IsSequence() && is_index(part)) {
        // Digits only, but maybe more than a size_t holds (std::stoul would throw): past the end.
        std::size_t index = 0;
        if (std::from_chars(part.data(), part.data() + part.size(), index).ec != std::errc()) index = node.size();
        if (index >= node.size()) bad(path, o, "'" + so_far + "' is past the end of its list (" + std::to_string(node.size()) + " entries)");
        next = node[index];
      } else if (node.IsMap() && node[part]) {
        next = node[part];
      } else {
        bad(path, o, "the file has no key '" + so_far + "'");
      }
      if (i + 1 == parts.size()) {
        next = value;  // assigns into the tree (yaml-cpp nodes are references)
      } else {
        node.reset(next);
      }
    }
  }
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

}  // namespace

std::string apply_overrides(const std::string& yaml_text, const std::vector<std::string>& overrides, const std::string& path) {
  if (overrides.empty()) return yaml_text;
  return read_guarded(path, [&] { return rewrite(yaml_text, overrides, path); });
}

}  // namespace flex::io
