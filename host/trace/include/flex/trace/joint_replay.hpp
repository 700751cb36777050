// Replay into a joint board: the frames the node sent go, step by step, into the host build of
// joint N's board (fw::JointApp with the configuration `flexctl virtual-robot` gives it), and the
// frames it sends are compared byte for byte with what joint N sent in the trace. For a lockstep
// trace (`flexctl virtual-robot --lockstep`) the steps are exact: each command frame starts one
// node cycle of ticks_per_cycle ticks, the frames for the boards logged since the previous command
// (the node's, and scope requests) reach the board in its first tick (frames after the command,
// in the next step). The board's sensor
// inputs are taken from its own state frame of the step (theta, theta', tau on the wire; all of
// them exact there), held over the step's ticks. The motor torque is not on the bus: the scope
// capture replays that.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "flex/robot/robot.hpp"
#include "flex/trace/candump_log.hpp"

namespace flex::trace {

struct JointReplayResult {
  bool bit_exact = false;
  std::uint64_t steps = 0, frames_compared = 0;
  std::uint64_t corrupted_skipped = 0;  // recorded frames changed on the bus (failing their CRC)
  std::string first_mismatch;
  std::optional<std::size_t> first_mismatch_frame;  // its index in the trace (none: a frame the trace lacks)
  double first_mismatch_t_s = -1.0;                 // its time (a frame the trace lacks: the last that matched)
};

JointReplayResult replay_into_joint(const robot::Robot& robot, const std::vector<TraceFrame>& frames, bool fd, int joint);

}  // namespace flex::trace
