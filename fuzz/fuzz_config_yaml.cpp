// Fuzz target: the YAML loaders (ROBOT.yaml, JOINT.yaml) and the command line's --set overrides.
// Anything a file or an override holds must end in a parsed config or an InputError naming the
// file (and line, or the override): no other exception, no crash. The input's last line, if it
// holds an '=', is taken as an override of the rest.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "flex/io/input_error.hpp"
#include "flex/io/joint_params_yaml.hpp"
#include "flex/io/robot_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    flex::io::parse_joint_params(text, "fuzz-joint.yaml");
  } catch (const flex::io::InputError&) {
  }
  try {
    flex::io::parse_robot_config(text, "/fuzz/robot.yaml");
  } catch (const flex::io::InputError&) {
  }
  const auto last = text.rfind('\n');
  if (last != std::string::npos && text.find('=', last) != std::string::npos) {
    try {
      flex::io::parse_robot_config(text.substr(0, last), "/fuzz/robot.yaml", {text.substr(last + 1)});
    } catch (const flex::io::InputError&) {
    }
  }
  return 0;
}
