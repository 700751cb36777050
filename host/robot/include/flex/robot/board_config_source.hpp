// A robot's board configurations (board_config, joint by joint: the parameter sets its node writes,
// the periods and counters) as text: a C++ header a board image takes its defaults from
// (fw::ConfigTables, generated, not copied by hand), and lines for a reader. Both walk the
// configuration's field lists.
#pragma once

#include <string>

#include "flex/robot/robot.hpp"

namespace flex::robot {

// The header: kJoints and kBoards[j] (joint j + 1) in namespace flex::hal::robot_boards, and a
// first line naming `source` (the robot file) and the command that wrote it.
std::string board_config_header(const Robot& robot, const std::string& source);
// One line a joint: "joint N: key=value ..." (every field, as %.17g: the exact binary64).
std::string board_config_text(const Robot& robot);

}  // namespace flex::robot
