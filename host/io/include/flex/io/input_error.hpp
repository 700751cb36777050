// The one error type for bad input files and arguments: it carries "FILE:LINE: problem".
#pragma once

#include <stdexcept>
#include <string>

namespace flex::io {

// Where a value or a problem is: a line of the user's file (0: the file as a whole), or, for a
// value the command line gave, the --set argument (then the file is the one it overrides).
struct Location {
  std::string file;
  int line = 0;
  std::string set_argument;  // "controller.x=5" for `--set controller.x=5`; empty: from the file
};

// "FILE:LINE", "FILE" (line 0) or "FILE: --set ARGUMENT".
std::string to_string(const Location& where);

class InputError : public std::runtime_error {
 public:
  // line 0 means "the file as a whole".
  InputError(const std::string& file, int line, const std::string& problem);
  // "WHERE: problem" (to_string above).
  InputError(const Location& where, const std::string& problem);
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace flex::io
