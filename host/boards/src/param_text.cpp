#include "flex/boards/param_text.hpp"

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "flex/io/numbers.hpp"

namespace flex::boards {

std::vector<std::string> param_keys() {
  std::vector<std::string> keys;
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) keys.emplace_back(f.key);
  return keys;
}

const TorqueLoopFieldInfo& field_named(const std::string& key) {
  std::string known;
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) {
    if (key == f.key) return f;
    known += (known.empty() ? "" : ", ") + std::string(f.key);
  }
  throw std::invalid_argument("unknown parameter '" + key + "': the board's parameters (torque loop and supervision) are " + known);
}

ParamChange parse_changes(const std::vector<std::string>& texts, const TorqueLoopParams& before) {
  ParamChange c;
  c.after = before;
  for (const std::string& text : texts) {
    const std::size_t eq = text.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("--set " + text + ": KEY=VALUE expected");
    const TorqueLoopFieldInfo& f = field_named(std::string(io::trim(std::string_view(text).substr(0, eq))));
    const std::optional<double> v = io::parse_double(std::string_view(text).substr(eq + 1));
    if (!v || !is_finite(*v)) throw std::invalid_argument("--set " + text + ": the value is not a finite number");
    for (const auto& [field, value] : c.values) {
      if (field == f.field) throw std::invalid_argument("--set " + text + ": " + f.key + " is given twice");
    }
    c.values.push_back({f.field, *v});
    c.after.*(f.member) = static_cast<double>(static_cast<float>(*v));
  }
  const ParamCheck check = validate(c.after);
  if (!check.ok()) {
    throw std::invalid_argument(std::string("refused, nothing was sent: ") + describe(check.status) + " (" + key_name(check.field) + ")");
  }
  return c;
}

double binary32_decimal(double v) {
  char text[32];
  const auto r = std::to_chars(text, text + sizeof text - 1, static_cast<float>(v));
  *r.ptr = '\0';
  return std::strtod(text, nullptr);
}

ParamValues all_fields(const TorqueLoopParams& p) {
  ParamValues v;
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) v.push_back({f.field, p.*(f.member)});
  return v;
}

std::string configuration_text(const node::ConfigResult& c) {
  std::string t = "joint " + std::to_string(c.joint) + ": " + node::describe(c.failure);
  if (c.failure == node::ConfigFailure::kRefused) {
    const char* key = key_name(static_cast<TorqueLoopField>(c.param));
    t += std::string(": ") + (c.param != 0 && key[0] != '\0' ? std::string(key) + ": " : "") + ack_text(c.status);
  } else if (c.failure == node::ConfigFailure::kCrcMismatch) {
    char text[80];
    std::snprintf(text, sizeof text, " (reports 0x%08x, the robot's set is 0x%08x)", c.reported_crc, c.expected_crc);
    t += text;
  }
  return t;
}

}  // namespace flex::boards
