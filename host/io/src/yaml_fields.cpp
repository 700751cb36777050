#include "flex/io/yaml_fields.hpp"

#include <fstream>
#include <sstream>

#include "flex/common/joint_params.hpp"
#include "flex/io/input_error.hpp"
#include "flex/io/numbers.hpp"

namespace flex::io {

namespace {

std::string dotted(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

}  // namespace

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

void check_keys(const YAML::Node& map, const std::string& file, const std::string& path,
                const std::set<std::string>& allowed, const std::set<std::string>& required) {
  if (!map.IsMap()) {
    throw InputError(file, line_of(map), "'" + path + "' must be a map of keys");
  }
  std::set<std::string> seen;
  for (const auto& entry : map) {
    const int line = line_of(entry.first);
    // A key in a config is a plain name; `? {a: 1}`, `[1, 2]: x` or `~: x` has no name to check.
    if (!entry.first.IsScalar()) {
      throw InputError(file, line, "a key " + (path.empty() ? std::string("at the top level") : "in '" + path + "'") +
                                       " is not a plain name (a YAML complex key, or a list, map or null as a key)");
    }
    const std::string key = entry.first.Scalar();
    if (!seen.insert(key).second) throw InputError(file, line, "duplicate key '" + dotted(path, key) + "'");
    if (!allowed.count(key)) throw InputError(file, line, "unknown key '" + dotted(path, key) + "'");
  }
  for (const auto& key : required) {
    if (!seen.count(key)) throw InputError(file, line_of(map), "missing key '" + dotted(path, key) + "'");
  }
}

double number_at(const YAML::Node& map, const std::string& key, const std::string& file,
                 const std::string& path) {
  const YAML::Node value = map[key];
  const std::string name = dotted(path, key);
  if (!value.IsScalar()) throw InputError(file, line_of(value), "'" + name + "' must be a number");
  const std::string scalar = value.Scalar();
  const auto number = parse_double(scalar);
  if (!number) throw InputError(file, line_of(value), "'" + name + "': '" + scalar + "' is not a number");
  if (!is_finite(*number)) {
    throw InputError(file, line_of(value), "'" + name + "': '" + scalar + "' is not finite");
  }
  return *number;
}

std::vector<double> numbers_at(const YAML::Node& map, const std::string& key, const std::string& file,
                               const std::string& path, std::size_t size) {
  const YAML::Node value = map[key];
  const std::string name = dotted(path, key);
  if (!value.IsSequence()) throw InputError(file, line_of(value), "'" + name + "' must be a list of numbers");
  if (size > 0 && value.size() != size) {
    throw InputError(file, line_of(value), "'" + name + "' must have " + std::to_string(size) + " numbers, has " +
                                               std::to_string(value.size()));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const YAML::Node item = value[i];
    const std::string where = name + "[" + std::to_string(i) + "]";
    if (!item.IsScalar()) throw InputError(file, line_of(item), "'" + where + "' must be a number");
    const auto number = parse_double(item.Scalar());
    if (!number || !is_finite(*number)) {
      throw InputError(file, line_of(item), "'" + where + "': '" + item.Scalar() + "' is not a finite number");
    }
    out.push_back(*number);
  }
  return out;
}

std::string string_at(const YAML::Node& map, const std::string& key, const std::string& file,
                      const std::string& path) {
  const YAML::Node value = map[key];
  if (!value.IsScalar()) {
    throw InputError(file, line_of(value), "'" + dotted(path, key) + "' must be a string");
  }
  return value.Scalar();
}

}  // namespace flex::io
