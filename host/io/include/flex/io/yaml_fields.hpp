// Strict reading of YAML maps for the config loaders: every key known, none twice, every value
// of the expected kind; errors are InputErrors with where the value came from (the file's line,
// or the --set argument that gave it: YamlSource) and the key path, a joint's keys after the
// joint ("joint 3 (joints[2]): unknown key 'dampng_Nms_per_rad'", joint_numbering.hpp).
#pragma once

#include <yaml-cpp/yaml.h>

#include <exception>
#include <set>
#include <string>
#include <vector>

#include "flex/io/input_error.hpp"
#include "flex/io/yaml_source.hpp"

namespace flex::io {

// The loaders' boundary: runs `read` and turns whatever yaml-cpp or the standard library throws
// out of it into an InputError naming `file` (with the line of yaml-cpp's mark where it has one),
// so that a loader throws InputError and nothing else, whatever the text. The explicit checks
// give the better messages; this is the net under them (fuzz_config_yaml found a complex key's
// TypedBadConversion escaping without the file's name).
template <class Read>
auto read_guarded(const std::string& file, Read&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const InputError&) {
    throw;
  } catch (const YAML::Exception& e) {
    throw InputError(file, e.mark.is_null() ? 0 : e.mark.line + 1, "cannot read the YAML: " + e.msg);
  } catch (const std::exception& e) {
    throw InputError(file, 0, std::string("cannot read: ") + e.what());
  }
}

// The 1-based line of a node; 0 (the file as a whole) for a node without a mark (a missing key,
// a value set by the loader).
int line_of(const YAML::Node& node);

// YAML text -> root node; a syntax error is an InputError with its line.
YAML::Node load_yaml_text(const std::string& text, const std::string& file);
std::string read_text_file(const std::string& path);

// Rejects keys that are not plain names (a complex key, a list or map as key, a null), unknown
// and duplicate keys of `map` (the path names it in messages, e.g. "joint"), and missing
// required ones.
void check_keys(const YAML::Node& map, const YamlSource& source, const std::string& path,
                const std::set<std::string>& allowed, const std::set<std::string>& required);

// One finite number / one string at map[key]; the key must exist.
double number_at(const YAML::Node& map, const std::string& key, const YamlSource& source,
                 const std::string& path);
// A list of finite numbers at map[key]; `size` > 0 requires exactly that many.
std::vector<double> numbers_at(const YAML::Node& map, const std::string& key, const YamlSource& source,
                               const std::string& path, std::size_t size = 0);
std::string string_at(const YAML::Node& map, const std::string& key, const YamlSource& source,
                      const std::string& path);

}  // namespace flex::io
