#include "flex/io/input_error.hpp"

namespace flex::io {

std::string to_string(const Location& where) {
  std::string text = where.file;
  if (!where.set_argument.empty()) return text.append(": --set ").append(where.set_argument);
  if (where.line > 0) text.append(":").append(std::to_string(where.line));
  return text;
}

InputError::InputError(const std::string& file, int line, const std::string& problem)
    : InputError(Location{file, line, {}}, problem) {}

InputError::InputError(const Location& where, const std::string& problem)
    : std::runtime_error(to_string(where) + ": " + problem) {}

}  // namespace flex::io
