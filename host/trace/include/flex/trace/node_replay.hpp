// Replay into the node: the joint frames a trace recorded go, cycle by cycle, into the host build
// of the central node (NodeCore and the impedance law, the code `flexctl node` runs), and what it
// computes is compared byte for byte with the node frames the trace recorded. For a trace of
// `flexctl node` against `flexctl virtual-robot --lockstep` the match is bit-exact.
//
// Cycles: the node reads every frame that arrived before it sends anything, so the frames of
// cycle k are the joint frames logged after the node's first frame of cycle k - 1 and before its
// first frame of cycle k. The node's frames of a cycle are then the next ones it logged.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "flex/node/node_core.hpp"
#include "flex/robot/robot.hpp"
#include "flex/trace/candump_log.hpp"
#include "flex/trace/node_inputs.hpp"

namespace flex::trace {

// The interface name of the traces flexctl sim writes (DIR/can.log): the simulated bus.
inline constexpr const char* kSimInterface = "sim0";

struct NodeReplayResult {
  bool bit_exact = false;
  std::uint64_t cycles = 0, frames_compared = 0;
  std::uint64_t corrupted_skipped = 0;  // recorded frames that fail their end-to-end check: changed on the bus
  std::string first_mismatch;  // empty if none: the frame (index in the trace), its id, the first signal that differs
  std::optional<std::size_t> first_mismatch_frame;  // its index in the trace (none: a frame the trace lacks)
  double first_mismatch_t_s = -1.0;                 // its time in the trace, or the computing cycle's
};

// A frame the node sends: control, command, node heartbeat, parameter write (not scope
// requests, which a tool sends).
bool is_node_frame(std::uint32_t id);

// The simulator's start-up is logged at t = 0 (outside its clock), so its node cycles are told
// apart by their frames: each ends with its command (a frame, or classic CAN's parts) and the
// control frames right after it (the last one's enable). The end (one past) of the start-up cycle
// whose node frames begin at frames[first].
std::size_t sim_startup_cycle_end(const std::vector<TraceFrame>& frames, std::size_t first);
// Whether another of those cycles follows: a node frame at t = 0 from frames[from] on.
bool sim_startup_cycle_ahead(const std::vector<TraceFrame>& frames, std::size_t from);

// inputs: the node's parameters as the simulated node had them (a simulator log's node_inputs.json);
// nullptr: the config's (robot::node_params).
NodeReplayResult replay_into_node(const robot::Robot& robot, const std::vector<TraceFrame>& frames, bool fd,
                                  const NodeInputs* inputs = nullptr);

// A law of one's own over a recorded trace (the robot API's replay): the node (NodeCore, its
// supervision) runs `law` on the trace's joint frames cycle by cycle, as replay_into_node runs the
// node's own, but its frames need not match the recording: only the torques it commands are
// compared with those the recorded node sent. It ends at the trace's end or where the node stops.
struct LawReplayResult {
  std::uint64_t cycles = 0;             // node cycles replayed (the start-up's included)
  std::uint64_t commands_compared = 0;  // running cycles in which both the law and the recording commanded u
  double max_u_difference_Nm = 0.0;     // the largest |u_law - u_recorded| over them, every joint
  int max_u_difference_joint = 0;
  bool stopped = false;  // the node stopped the arm (the law failed, threw, overran; a joint's fault)
  node::StopReason stop_reason = node::StopReason::kNone;
  std::string problem;  // the trace could not be replayed (empty: it was)
};
LawReplayResult replay_law_into_node(const robot::Robot& robot, const std::vector<TraceFrame>& frames, bool fd, node::ControlLaw& law,
                                     const NodeInputs* inputs = nullptr);

// A frame that fails its end-to-end check (CRC, padding): what the trace holds is not what was
// sent, so it cannot be compared with a recomputation.
bool corrupted_on_bus(const protocol::CanFrame& f);

// The first signal that differs between two frames of the same identifier, as "name: a vs b".
std::string first_signal_difference(const protocol::CanFrame& recorded, const protocol::CanFrame& computed);

}  // namespace flex::trace
