#include "flex/io/yaml_source.hpp"

#include "flex/io/yaml_fields.hpp"

namespace flex::io {

namespace {

void collect(const YAML::Node& node, std::vector<YAML::Node>& out) {
  out.push_back(node);
  if (node.IsSequence()) {
    for (const auto& item : node) collect(item, out);
  } else if (node.IsMap()) {
    for (const auto& entry : node) {
      collect(entry.first, out);
      collect(entry.second, out);
    }
  }
}

}  // namespace

void YamlSource::add_override(const YAML::Node& value, const std::string& argument) {
  Override o;
  o.argument = argument;
  collect(value, o.nodes);
  overrides_.push_back(std::move(o));
}

Location YamlSource::at(const YAML::Node& node) const {
  if (!node.IsDefined()) return {file_, 0, {}};  // a missing key: no node to compare (is() would throw)
  for (auto o = overrides_.rbegin(); o != overrides_.rend(); ++o) {
    for (const YAML::Node& n : o->nodes) {
      if (n.is(node)) return {file_, 0, o->argument};
    }
  }
  return {file_, line_of(node), {}};
}

}  // namespace flex::io
