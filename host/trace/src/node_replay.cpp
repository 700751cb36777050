#include "flex/trace/node_replay.hpp"

#include <algorithm>
#include <cstdio>

#include "flex/node/node_core.hpp"
#include "flex/protocol/messages.hpp"
#include "flex/robot/controller_setup.hpp"

namespace flex::trace {

bool is_node_frame(std::uint32_t id) {
  int joint = 0;
  const protocol::Layout* l = protocol::layout_for_id(id, joint);
  // Scope requests come from a tool on the bus (flexctl scope), never from the node.
  return l != nullptr && l->direction == protocol::Direction::kNodeToJoint && l != &protocol::kScopeRequestLayout;
}

std::string first_signal_difference(const protocol::CanFrame& recorded, const protocol::CanFrame& computed) {
  int joint = 0;
  const protocol::Layout* l = protocol::layout_for_id(recorded.id, joint);
  char buf[160];
  if (recorded.id != computed.id) {
    std::snprintf(buf, sizeof buf, "identifier: recorded %03X, computed %03X", recorded.id, computed.id);
    return buf;
  }
  if (l == nullptr) return "an unknown identifier";
  if (recorded.len != computed.len) {
    std::snprintf(buf, sizeof buf, "length: recorded %d, computed %d", recorded.len, computed.len);
    return buf;
  }
  for (int k = 0; k < l->signal_count; ++k) {
    const protocol::Signal& s = l->signals[k];
    const std::uint32_t a = protocol::get_bits(recorded.data, s.start_bit, s.length);
    const std::uint32_t b = protocol::get_bits(computed.data, s.start_bit, s.length);
    if (a != b) {
      std::snprintf(buf, sizeof buf, "%s: recorded raw %u, computed raw %u", s.name, a, b);
      return buf;
    }
  }
  return "the CRC or padding bytes";
}

NodeReplayResult replay_into_node(const robot::Robot& robot, const std::vector<TraceFrame>& frames, bool fd) {
  NodeReplayResult r;
  const control::ImpedanceParams params = robot::impedance_params(robot);
  control::ControllerData controller(robot.model);
  node::NodeCoreOptions options;
  options.joints = robot.model.n;
  options.fd = fd;
  options.pace_when_stopped = true;  // as flexctl node runs it
  node::NodeCore core(options);
  std::vector<protocol::CanFrame> rx, carry;
  std::size_t i = 0;
  const std::size_t n = frames.size();
  const auto usable = [&](const TraceFrame& f) { return !f.remote && !f.error && !f.extended; };
  while (i < n) {
    // This cycle's input: joint frames carried over, then those logged before the node's next frame.
    rx.swap(carry);
    carry.clear();
    while (i < n && !(usable(frames[i]) && is_node_frame(frames[i].id))) {
      if (usable(frames[i])) rx.push_back(frames[i].frame);
      ++i;
    }
    if (i >= n) break;  // joint frames after the node's last cycle
    node::NodeCore::Output out;
    protocol::ControlMsg control;
    const bool session_end = protocol::decode_control(frames[i].frame, control) == protocol::DecodeStatus::kOk &&
                             control.command == protocol::ControlCommand::kDisable;
    if (session_end) {
      core.finish(out);  // the node's end: disable and a last command, no cycle
    } else {
      core.cycle(robot.model, params, controller, rx.data(), static_cast<int>(rx.size()), out);
      ++r.cycles;
    }
    if (out.count == 0 && !session_end) {
      r.first_mismatch = "the recomputed node sent nothing in a cycle where the trace has node frames";
      return r;
    }
    // The node's frames of this cycle: the next out.count node frames. Joint frames logged in
    // between reached the node after its read: they belong to the next cycle.
    int matched = 0;
    while (matched < out.count && i < n) {
      const TraceFrame& f = frames[i++];
      if (!usable(f)) continue;
      if (!is_node_frame(f.id)) {
        carry.push_back(f.frame);
        continue;
      }
      const protocol::CanFrame& c = out.frames[matched++];
      ++r.frames_compared;
      const bool same = f.frame.id == c.id && f.frame.len == c.len && f.frame.fd == c.fd &&
                        std::equal(f.frame.data, f.frame.data + f.frame.len, c.data);
      if (!same) {
        char where[96];
        std::snprintf(where, sizeof where, "frame %zu (cycle %llu, id %03X): ", i - 1,
                      static_cast<unsigned long long>(r.cycles), f.frame.id);
        r.first_mismatch = where + first_signal_difference(f.frame, c);
        return r;
      }
    }
  }
  r.bit_exact = r.frames_compared > 0;
  if (!r.bit_exact && r.first_mismatch.empty()) r.first_mismatch = "no node frame in the trace";
  return r;
}

}  // namespace flex::trace
