#include "flex/io/config_overrides.hpp"

#include <cctype>
#include <charconv>
#include <optional>

#include "flex/io/input_error.hpp"
#include "flex/io/joint_numbering.hpp"

namespace flex::io {

namespace {

// One step of a KEY: a map key, an entry of a list, or both (jointN stands for joints[N-1]);
// `written` is the step as the user wrote it ("joint3", "[2]"), for messages.
struct Step {
  std::string key;
  std::optional<std::size_t> index;
  std::string written;
};

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (const char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

// Digits as an index; more than a size_t holds saturates (it is past the end of any list).
std::size_t index_of(const std::string& digits) {
  std::size_t index = 0;
  if (std::from_chars(digits.data(), digits.data() + digits.size(), index).ec != std::errc()) return static_cast<std::size_t>(-1);
  return index;
}

// `joints.N` could count from 1 (joint N) or from 0 (the list index N): both forms, both readings.
std::string ambiguous_joint(const std::string& digits) {
  const std::size_t n = index_of(digits);
  const auto forms = [](std::size_t number) {  // joint `number`, counted from 1
    return "joint" + std::to_string(number) + " or joints[" + std::to_string(number - 1) + "] for joint " + std::to_string(number);
  };
  std::string text = "'joints." + digits + "' is ambiguous (joints count from 1 as messages count them, the YAML list index joints[i] from 0): write ";
  if (n == 0 || n == static_cast<std::size_t>(-1)) return text + forms(1);
  return text + forms(n) + ", " + forms(n + 1);
}

class Override {
 public:
  Override(const std::string& text, const YamlSource& source) : text_(text), file_(source.file()) {}

  [[noreturn]] void fail(const std::string& why) const { throw InputError(Location{file_, 0, text_}, why); }

  // KEY -> steps: dotted map keys, [INDEX] after a key, jointN as the first part.
  std::vector<Step> parse(const std::string& key) const {
    std::vector<Step> steps;
    std::string shown;  // the key so far, for messages
    std::size_t pos = 0;
    while (true) {
      const std::size_t end = key.find_first_of(".[", pos);
      const std::string name = key.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
      if (name.empty()) fail("'" + key + "' has an empty part (expected KEY=VALUE, KEY a path such as controller.mode or joint3.stiffness_Nm_per_rad)");
      if (steps.empty() && name.rfind("joint", 0) == 0 && all_digits(name.substr(5))) {
        const std::size_t number = index_of(name.substr(5));
        if (number == 0) fail("joints count from 1: 'joint0' names no joint (joint1 is the first, or joints[0])");
        steps.push_back({"joints", number - 1, name});
      } else if (all_digits(name) && !shown.empty()) {
        if (shown == "joints") fail(ambiguous_joint(name));
        fail("'" + shown + "." + name + "' is ambiguous: name a list entry as " + shown + "[" + name + "] (the YAML list index, from 0)");
      } else {
        steps.push_back({name, std::nullopt, name});
      }
      shown += (shown.empty() ? "" : ".") + name;
      pos = end;
      while (pos != std::string::npos && key[pos] == '[') {
        const std::size_t close = key.find(']', pos);
        const std::string digits = close == std::string::npos ? std::string() : key.substr(pos + 1, close - pos - 1);
        if (!all_digits(digits)) fail("'" + key + "': expected a list index [0], [1], ... after '" + shown + "'");
        steps.push_back({"", index_of(digits), "[" + digits + "]"});
        shown += "[" + digits + "]";
        pos = close + 1 < key.size() ? close + 1 : std::string::npos;
      }
      if (pos == std::string::npos) break;
      if (key[pos] != '.') fail("'" + key + "': expected '.' or '[' after '" + shown + "'");
      ++pos;
    }
    return steps;
  }

  // The node the steps lead to in `root`; every step must exist (an override never adds a key).
  YAML::Node find(YAML::Node root, const std::vector<Step>& steps) const {
    YAML::Node node = root;
    std::string path;  // the YAML path so far: joints[2].name
    for (const Step& step : steps) {
      // node.reset(...) moves along the tree; `node = ...` would overwrite the node it is on.
      if (!step.key.empty()) {
        if (node.IsSequence()) {
          fail(message_path(path) + " is a list: name an entry as " + path + "[0]" + (path == "joints" ? " or joint1 (joint 1)" : "") +
               ", not by a key '" + step.key + "'");
        }
        if (!node.IsMap() || !node[step.key]) {
          const MessageKey name = message_key(path, step.key);
          fail(name.subject + "the file has no key '" + name.key + "'");
        }
        node.reset(node[step.key]);
        path += (path.empty() ? "" : ".") + step.key;
      }
      if (step.index) {
        if (!node.IsSequence()) fail(message_path(path) + " is not a list");
        if (*step.index >= node.size()) {
          if (!step.key.empty()) {  // jointN
            fail(step.written + ": the file has " + std::to_string(node.size()) + " joints (joint1 to joint" + std::to_string(node.size()) + ")");
          }
          fail("'" + path + step.written + "' is past the end of its list (" + std::to_string(node.size()) + " entries)");
        }
        node.reset(node[*step.index]);
        path += "[" + std::to_string(*step.index) + "]";
      }
    }
    return node;
  }

 private:
  const std::string& text_;
  const std::string& file_;
};

}  // namespace

void apply_overrides(YAML::Node& root, const std::vector<std::string>& overrides, YamlSource& source) {
  for (const std::string& text : overrides) {
    const Override o(text, source);
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0) o.fail("expected KEY=VALUE");
    YAML::Node value;
    try {
      value = YAML::Load(text.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      o.fail(std::string("the value is not YAML (") + e.what() + ")");
    }
    YAML::Node target = o.find(root, o.parse(text.substr(0, eq)));
    target = value;  // assigns into the tree (yaml-cpp nodes are references)
    source.add_override(value, text);
  }
}

}  // namespace flex::io
