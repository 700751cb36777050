// Strict number parsing and exact number printing for the text formats (CSV, YAML, CLI).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace flex::io {

// The whole of `text` (spaces and tabs around it allowed) as a double, or nullopt if it is not
// exactly one number. "nan" and "inf" parse; callers reject them with is_finite.
std::optional<double> parse_double(std::string_view text);

// The shortest text that reads back as exactly `value` (std::to_chars round trip).
std::string format_double(double value);
// The same text appended to out (no temporary string: the simulator writes millions of them).
void append_double(std::string& out, double value);

// value with `decimals` digits after the point (%.Nf), for messages.
std::string format_fixed(double value, int decimals);

// Spaces, tabs and a trailing carriage return removed from both ends.
std::string_view trim(std::string_view text);

}  // namespace flex::io
