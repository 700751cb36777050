#include "flex/robot/bus_load.hpp"

#include <sstream>
#include <stdexcept>
#include <vector>

#include "flex/io/input_error.hpp"
#include "flex/io/numbers.hpp"

namespace flex::robot {

namespace {

// "state_a_3" -> {"state_a", 3}; a name without a trailing _N -> {name, 0}.
std::pair<std::string, int> stem_and_number(const std::string& name) {
  const auto underscore = name.rfind('_');
  if (underscore == std::string::npos || underscore + 1 == name.size()) return {name, 0};
  int number = 0;
  for (std::size_t i = underscore + 1; i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') return {name, 0};
    number = number * 10 + (name[i] - '0');
  }
  return {name.substr(0, underscore), number};
}

// The frames of one cycle, consecutive instances of a frame with the same time folded:
// "state_a_1..7 7 x 135.0 us = 945.0 us".
std::string frame_list(const canbus::Budget& budget) {
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < budget.frames.size();) {
    const auto& first = budget.frames[i];
    const auto [stem, number] = stem_and_number(first.name);
    std::size_t end = i + 1;
    while (number > 0 && end < budget.frames.size()) {
      const auto [next_stem, next_number] = stem_and_number(budget.frames[end].name);
      if (next_stem != stem || next_number != number + static_cast<int>(end - i) ||
          budget.frames[end].worst_case_time_s != first.worst_case_time_s) {
        break;
      }
      ++end;
    }
    const std::size_t count = end - i;
    const double us = first.worst_case_time_s * 1e6;
    if (count == 1) {
      parts.push_back(first.name + " " + io::format_fixed(us, 1) + " us");
    } else {
      parts.push_back(first.name + ".." + std::to_string(number + static_cast<int>(count) - 1) + " " + std::to_string(count) + " x " +
                      io::format_fixed(us, 1) + " us = " + io::format_fixed(us * static_cast<double>(count), 1) + " us");
    }
    i = end;
  }
  std::string text;
  for (std::size_t k = 0; k < parts.size(); ++k) text += (k == 0 ? "" : ", ") + parts[k];
  return text;
}

std::string bus_name(const canbus::BusConfig& bus) {
  std::string text = bus.fd ? "CAN FD" : "classic CAN";
  text += " at " + io::format_double(bus.nominal_bitrate_bps / 1e6) + " Mbit/s";
  if (bus.fd) text += " (data " + io::format_double(bus.data_bitrate_bps / 1e6) + " Mbit/s)";
  return text;
}

io::Location where_the_bus_is(const io::RobotConfig& config) {
  for (const char* key : {"bus.format", "bus"}) {
    if (config.locations.count(key)) return config.where(key);
  }
  return config.where("robot.node_rate_hz");
}

}  // namespace

canbus::BusConfig bus_config(const io::BusSettings& s) {
  canbus::BusConfig b;
  b.fd = s.format == "fd";
  b.nominal_bitrate_bps = s.nominal_bitrate_bps;
  b.data_bitrate_bps = s.data_bitrate_bps;
  b.sporadic_reserve_frames = static_cast<int>(s.sporadic_reserve_frames);
  b.load_limit = s.load_limit;
  return b;
}

canbus::Budget config_bus_budget(const io::RobotConfig& config) {
  try {
    return canbus::bus_budget(bus_config(config.bus), static_cast<int>(config.joints.size()), config.node_rate_hz);
  } catch (const std::invalid_argument& e) {
    throw io::InputError(config.where("joints"), e.what());
  }
}

BusLoadCheck check_bus_load(const io::RobotConfig& config, const canbus::Budget& b) {
  const std::string where = io::to_string(where_the_bus_is(config));
  const std::string load = io::format_fixed(b.load * 100.0, 1) + " %";
  const std::string limit = "bus.load_limit " + io::format_fixed(b.bus.load_limit * 100.0, 0) + " %";
  const std::string frames = "the cycle's frames need " + io::format_fixed(b.worst_case_bus_time_s * 1e6, 1) + " us of its " +
                             io::format_fixed(1e6 / b.cycle_rate_hz, 1) + " us (" + io::format_fixed(b.cycle_rate_hz, 0) + " Hz) on " + bus_name(b.bus) +
                             " with " + std::to_string(b.joints) + " joints: " + frame_list(b);
  if (b.load > 1.0) {
    return {BusLoadVerdict::kOverloaded,
            where + ": the CAN bus cannot carry the node cycle (load " + load + ", at most 100 % fits): " + frames +
                "; this bus carries at most " + io::format_fixed(b.max_rate_hz, 0) + " Hz (" + io::format_fixed(b.max_rate_at_load_limit_hz, 0) + " Hz within " +
                limit + "). Refused: use " + std::string(b.bus.fd ? "" : "bus.format fd, ") +
                "a higher bit rate, fewer bus.sporadic_reserve_frames or a lower robot.node_rate_hz (flexctl bus-budget --config "
                "shows the budget)"};
  }
  if (b.load > b.bus.load_limit) {
    return {BusLoadVerdict::kAboveLimit, where + ": warning: the CAN bus load of the node cycle is " + load + ", above " + limit + ": " +
                                             frames + "; little room is left for retransmissions and sporadic frames (" +
                                             io::format_fixed(b.max_rate_at_load_limit_hz, 0) + " Hz would stay within the limit)"};
  }
  return {};
}

}  // namespace flex::robot
