#include "flex/io/yaml_fields.hpp"

#include <fstream>
#include <sstream>

#include "flex/common/joint_params.hpp"
#include "flex/io/input_error.hpp"
#include "flex/io/joint_numbering.hpp"
#include "flex/io/numbers.hpp"

namespace flex::io {

int line_of(const YAML::Node& node) {
  // Mark() throws InvalidNode for a missing key's zombie node; a null mark is line -1.
  if (!node.IsDefined()) return 0;
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

YAML::Node load_yaml_text(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(file, e.mark.line + 1, "not valid YAML: " + e.msg);
  }
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open for reading");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void check_keys(const YAML::Node& map, const YamlSource& source, const std::string& path,
                const std::set<std::string>& allowed, const std::set<std::string>& required) {
  if (!map.IsMap()) {
    throw InputError(source.at(map), message_path(path) + " must be a map of keys");
  }
  std::set<std::string> seen;
  for (const auto& entry : map) {
    const Location where = source.at(entry.first);
    // A key in a config is a plain name; `? {a: 1}`, `[1, 2]: x` or `~: x` has no name to check.
    if (!entry.first.IsScalar()) {
      throw InputError(where, "a key " + (path.empty() ? std::string("at the top level") : "in " + message_path(path)) +
                                  " is not a plain name (a YAML complex key, or a list, map or null as a key)");
    }
    const MessageKey name = message_key(path, entry.first.Scalar());
    if (!seen.insert(entry.first.Scalar()).second) throw InputError(where, name.subject + "duplicate key '" + name.key + "'");
    if (!allowed.count(entry.first.Scalar())) throw InputError(where, name.subject + "unknown key '" + name.key + "'");
  }
  for (const auto& key : required) {
    if (!seen.count(key)) {
      const MessageKey name = message_key(path, key);
      throw InputError(source.at(map), name.subject + "missing key '" + name.key + "'");
    }
  }
}

double number_at(const YAML::Node& map, const std::string& key, const YamlSource& source,
                 const std::string& path) {
  const YAML::Node value = map[key];
  const MessageKey name = message_key(path, key);
  const std::string quoted = name.subject + "'" + name.key + "'";
  if (!value.IsScalar()) throw InputError(source.at(value), quoted + " must be a number");
  const std::string scalar = value.Scalar();
  const auto number = parse_double(scalar);
  if (!number) throw InputError(source.at(value), quoted + ": '" + scalar + "' is not a number");
  if (!is_finite(*number)) throw InputError(source.at(value), quoted + ": '" + scalar + "' is not finite");
  return *number;
}

std::vector<double> numbers_at(const YAML::Node& map, const std::string& key, const YamlSource& source,
                               const std::string& path, std::size_t size) {
  const YAML::Node value = map[key];
  const MessageKey name = message_key(path, key);
  if (!value.IsSequence()) throw InputError(source.at(value), name.subject + "'" + name.key + "' must be a list of numbers");
  if (size > 0 && value.size() != size) {
    throw InputError(source.at(value), name.subject + "'" + name.key + "' must have " + std::to_string(size) +
                                           " numbers, has " + std::to_string(value.size()));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const YAML::Node item = value[i];
    const std::string where = name.subject + "'" + name.key + "[" + std::to_string(i) + "]'";
    if (!item.IsScalar()) throw InputError(source.at(item), where + " must be a number");
    const auto number = parse_double(item.Scalar());
    if (!number || !is_finite(*number)) {
      throw InputError(source.at(item), where + ": '" + item.Scalar() + "' is not a finite number");
    }
    out.push_back(*number);
  }
  return out;
}

std::string string_at(const YAML::Node& map, const std::string& key, const YamlSource& source,
                      const std::string& path) {
  const YAML::Node value = map[key];
  if (!value.IsScalar()) {
    const MessageKey name = message_key(path, key);
    throw InputError(source.at(value), name.subject + "'" + name.key + "' must be a string");
  }
  return value.Scalar();
}

}  // namespace flex::io
