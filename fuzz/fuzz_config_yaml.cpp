// Fuzz target: the YAML loaders (ROBOT.yaml, JOINT.yaml). Anything a file holds must end in a
// parsed config or an InputError naming the file and line: no other exception, no crash.
#include <cstddef>
#include <cstdint>
#include <string>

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
  return 0;
}
