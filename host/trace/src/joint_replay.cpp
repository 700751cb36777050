#include "flex/trace/joint_replay.hpp"

#include <algorithm>
#include <cstdio>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/closedloop/virtual_robot.hpp"
#include "flex/protocol/messages.hpp"
#include "flex/robot/controller_setup.hpp"
#include "flex/trace/node_replay.hpp"

namespace flex::trace {

namespace {

// The joint (1 ...) that sent a frame, 0 for node frames and unknown identifiers.
int sender(std::uint32_t id) {
  int joint = 0;
  const protocol::Layout* l = protocol::layout_for_id(id, joint);
  return l != nullptr && l->direction == protocol::Direction::kJointToNode ? joint : 0;
}

// A frame for the boards, from the node or a tool (scope requests).
bool to_joints(std::uint32_t id) {
  int joint = 0;
  const protocol::Layout* l = protocol::layout_for_id(id, joint);
  return l != nullptr && l->direction == protocol::Direction::kNodeToJoint;
}

}  // namespace

JointReplayResult replay_into_joint(const robot::Robot& robot, const std::vector<TraceFrame>& frames, bool fd, int joint) {
  JointReplayResult r;
  if (joint < 1 || joint > robot.model.n) {
    r.first_mismatch = "joint " + std::to_string(joint) + " is not one of the robot's 1 ... " + std::to_string(robot.model.n);
    return r;
  }
  closedloop::ClosedLoopOptions options;
  options.can_bus = true;
  options.external_node = true;
  options.bus.fd = fd;
  const control::ImpedanceParams params = robot::impedance_params(robot);
  fw::JointApp app;
  fw::JointApp::create(closedloop::board_config(robot, joint - 1, params, options), app);
  const int ticks = static_cast<int>(std::lround(robot.config.joint_rate_hz / robot.config.node_rate_hz));
  const auto usable = [](const TraceFrame& f) { return !f.remote && !f.error && !f.extended; };
  std::vector<protocol::CanFrame> pending;
  // The sensor inputs: from the board's latest state frame (decoded as the node decodes it).
  fw::JointInputs in;
  const std::size_t n = frames.size();
  for (std::size_t i = 0; i < n; ++i) {
    const TraceFrame& f = frames[i];
    if (!usable(f) || !to_joints(f.id)) continue;
    pending.push_back(f.frame);
    if (!closedloop::completes_command(f.frame, fd, robot.model.n)) continue;
    // One step. Its recorded frames from this joint: up to the next command.
    std::vector<protocol::CanFrame> recorded;
    std::size_t k = i + 1;
    for (; k < n; ++k) {
      if (usable(frames[k]) && to_joints(frames[k].id) && closedloop::completes_command(frames[k].frame, fd, robot.model.n)) break;
      if (usable(frames[k]) && sender(frames[k].id) == joint) recorded.push_back(frames[k].frame);
    }
    // This step's sensor values, from its (first) state frame: a lingering robot's later states
    // belong to no step.
    bool have_state = false;
    for (const auto& rf : recorded) {
      protocol::StateMsg s;
      if (fd && protocol::decode_state(rf, joint, s) == protocol::DecodeStatus::kOk) {
        in.theta = s.theta;
        in.theta_dot = s.theta_dot;
        in.tau_Nm = fx::convert<fw::TorqueQ::kFracBits>(s.tau);
        have_state = true;
      } else if (!fd && protocol::decode_state_a(rf, joint, s) == protocol::DecodeStatus::kOk) {
        in.theta = s.theta;
        in.theta_dot = s.theta_dot;
      } else if (!fd && protocol::decode_state_b(rf, joint, s) == protocol::DecodeStatus::kOk) {
        in.tau_Nm = fx::convert<fw::TorqueQ::kFracBits>(s.tau);
        have_state = true;
      }
      if (have_state) break;
    }
    std::vector<protocol::CanFrame> computed;
    for (int t = 0; t < ticks; ++t) {
      const fw::JointOutputs out = t == 0 ? app.tick(pending.data(), static_cast<int>(pending.size()), in) : app.tick(nullptr, 0, in);
      computed.insert(computed.end(), out.frames, out.frames + out.frame_count);
    }
    pending.clear();
    ++r.steps;
    // The last step: the recording may end inside it, or go on after the session (a virtual
    // robot lingering on the wall clock): compared as far as both go.
    const bool last_step = k >= n;
    for (std::size_t m = 0; m < std::max(recorded.size(), computed.size()); ++m) {
      if (last_step && (m >= recorded.size() || m >= computed.size())) break;
      char where[96];
      std::snprintf(where, sizeof where, "step %llu (command at frame %zu), joint %d frame %zu: ",
                    static_cast<unsigned long long>(r.steps), i, joint, m + 1);
      if (m >= recorded.size() || m >= computed.size()) {
        r.first_mismatch = std::string(where) + (m >= recorded.size() ? "computed a frame the trace does not have"
                                                                        : "the trace has a frame the board did not send");
        return r;
      }
      ++r.frames_compared;
      const auto& a = recorded[m];
      const auto& b = computed[m];
      if (!(a.id == b.id && a.len == b.len && std::equal(a.data, a.data + a.len, b.data))) {
        r.first_mismatch = where + first_signal_difference(a, b);
        return r;
      }
    }
  }
  r.bit_exact = r.frames_compared > 0;
  if (!r.bit_exact && r.first_mismatch.empty()) r.first_mismatch = "no frame of joint " + std::to_string(joint) + " in the trace";
  return r;
}

}  // namespace flex::trace
