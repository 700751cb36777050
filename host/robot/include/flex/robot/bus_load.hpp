// The CAN bus load of a config's node cycle (canbus::bus_budget, the computation flexctl
// bus-budget reports: every cyclic frame of the config's joints and its reserve of sporadic
// frames, each at its worst-case stuffed length, at robot.node_rate_hz), judged as a robot
// engineer would: above 100 % the cycle's frames do not fit in the cycle (the node would miss
// state frames and fault), so a config is refused; above its planning limit bus.load_limit
// (default 60 %) it runs with a warning (little room for retransmissions and sporadic frames).
#pragma once

#include <string>

#include "flex/canbus/budget.hpp"
#include "flex/io/robot_config.hpp"

namespace flex::robot {

canbus::BusConfig bus_config(const io::BusSettings& settings);

// The budget of the config's node cycle; an io::InputError at the config's line if the protocol
// cannot carry its joints.
canbus::Budget config_bus_budget(const io::RobotConfig& config);

enum class BusLoadVerdict { kWithinLimit, kAboveLimit, kOverloaded };

struct BusLoadCheck {
  BusLoadVerdict verdict = BusLoadVerdict::kWithinLimit;
  // kOverloaded: "FILE:LINE: the CAN bus cannot carry the node cycle: ..." with every frame's
  // share of the cycle; kAboveLimit: "FILE:LINE: warning: ..."; empty when within the limit. The
  // line is bus.format's (else the bus: section's, else robot.node_rate_hz's), or its --set.
  std::string message;
};

BusLoadCheck check_bus_load(const io::RobotConfig& config, const canbus::Budget& budget);

}  // namespace flex::robot
