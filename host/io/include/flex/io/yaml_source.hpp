// Where the nodes of a parsed YAML config came from, so that a message names what the user
// wrote: the line of the user's file ("r.yaml:84: ..."), or, for a value a --set override put
// into the tree, that argument ("r.yaml: --set controller.x=-1: ..."). The overrides change the
// parsed tree, never the text: every node from the file keeps its line.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "flex/io/input_error.hpp"

namespace flex::io {

class YamlSource {
 public:
  // Implicit: a file name alone is a source without overrides.
  YamlSource(std::string file) : file_(std::move(file)) {}  // NOLINT(google-explicit-constructor)

  const std::string& file() const { return file_; }

  // `value` and every node inside it came from `--set argument` (argument without "--set ").
  void add_override(const YAML::Node& value, const std::string& argument);

  // Where `node` came from: the override that gave it (the latest, if several), else its line in
  // the file (0, the file as a whole, for a node without a mark such as a missing key).
  Location at(const YAML::Node& node) const;

 private:
  struct Override {
    std::vector<YAML::Node> nodes;
    std::string argument;
  };
  std::string file_;
  std::vector<Override> overrides_;
};

}  // namespace flex::io
