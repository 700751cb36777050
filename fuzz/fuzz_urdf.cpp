// Fuzz target: the URDF loader. Any text ends in a model or an InputError: no other exception,
// no crash.
#include <cstddef>
#include <cstdint>
#include <string>

#include "flex/io/input_error.hpp"
#include "flex/model/urdf_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    flex::model::parse_urdf(text, "fuzz.urdf");
  } catch (const flex::io::InputError&) {
  }
  return 0;
}
