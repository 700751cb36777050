#include "flex/trace/joint_replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/closedloop/virtual_robot.hpp"
#include "flex/protocol/messages.hpp"
#include "flex/trace/node_replay.hpp"
#include "flex/robot/controller_setup.hpp"
#include "flex/trace/node_replay.hpp"

namespace flex::trace {

namespace {

// The joint (1 ...) that sent a frame, 0 for frames to the joints and unknown identifiers.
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

bool usable(const TraceFrame& f) { return !f.remote && !f.error && !f.extended; }

// The board under replay: ticks it, takes its sensor inputs from its own next recorded state
// frame whenever a state falls due, and compares what it sends with what it sent, identifier by
// identifier (on a bus a board's frames of different identifiers can pass each other in
// arbitration; frames of one identifier keep their order).
class BoardReplay {
 public:
  BoardReplay(const robot::Robot& robot, const std::vector<TraceFrame>& frames, bool fd, int joint)
      : fd_(fd), joint_(joint), frames_(&frames) {
    closedloop::ClosedLoopOptions options;
    options.can_bus = true;
    options.external_node = true;
    options.bus.fd = fd;
    config_ = closedloop::board_config(robot, joint - 1, robot::node_params(robot), options);
    fw::JointApp::create(config_, app_);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (usable(frames[i]) && sender(frames[i].id) == joint) {
        recorded_[frames[i].id].push_back(i);
        ++remaining_;
      }
    }
  }

  // One tick with the frames for the boards; false at the first mismatch.
  bool tick(const std::vector<protocol::CanFrame>& rx, JointReplayResult& r) {
    const bool state_due =
        (app_.now_ticks() + 1) % config_.state_period_ticks == config_.state_phase_ticks % config_.state_period_ticks;
    if (state_due) take_inputs_from_next_state();
    const fw::JointOutputs out = app_.tick(rx.data(), static_cast<int>(rx.size()), in_);
    ++r.steps;
    for (int m = 0; m < out.frame_count; ++m) {
      const protocol::CanFrame& c = out.frames[m];
      if (remaining_ == 0) {
        ended_ = true;  // the recording stopped before the board's frames did
        return true;
      }
      auto& queue = recorded_[c.id];
      char where[96];
      std::snprintf(where, sizeof where, "tick %llu, joint %d, id %03X: ", static_cast<unsigned long long>(r.steps), joint_, c.id);
      if (queue.empty()) {
        r.first_mismatch = std::string(where) + "the board sent a frame the trace does not have";
        r.first_mismatch_t_s = 1e-9 * static_cast<double>(last_compared_ns_);  // after the last frame that matched
        return false;
      }
      const std::size_t index = queue.front();
      queue.pop_front();
      --remaining_;
      last_compared_ns_ = std::max(last_compared_ns_, (*frames_)[index].t_ns);
      const TraceFrame& rec = (*frames_)[index];
      if (corrupted_on_bus(rec.frame)) {
        ++r.corrupted_skipped;
        continue;
      }
      ++r.frames_compared;
      if (!(rec.frame.id == c.id && rec.frame.len == c.len && std::equal(rec.frame.data, rec.frame.data + c.len, c.data))) {
        r.first_mismatch = std::string(where) + "trace frame " + std::to_string(index) + ": " + first_signal_difference(rec.frame, c);
        r.first_mismatch_frame = index;
        r.first_mismatch_t_s = 1e-9 * static_cast<double>(rec.t_ns);
        return false;
      }
    }
    return true;
  }
  bool ended() const { return ended_; }

  // After the replayed span: a recorded frame from within it that the board never sent.
  bool check_leftovers(JointReplayResult& r) const {
    for (const auto& [id, queue] : recorded_) {
      for (const std::size_t index : queue) {
        if ((*frames_)[index].t_ns < last_compared_ns_) {
          char buf[128];
          std::snprintf(buf, sizeof buf, "joint %d, id %03X, trace frame %zu: the trace has a frame the board did not send",
                        joint_, id, index);
          r.first_mismatch = buf;
          r.first_mismatch_frame = index;
          r.first_mismatch_t_s = 1e-9 * static_cast<double>((*frames_)[index].t_ns);
          return false;
        }
      }
    }
    return true;
  }

 private:
  void take_inputs_from_next_state() {
    const std::uint32_t id = fd_ ? protocol::frame_id(protocol::kStateLayout, joint_) : protocol::frame_id(protocol::kStateALayout, joint_);
    const auto& queue = recorded_[id];
    if (queue.empty()) return;
    protocol::StateMsg s;
    const protocol::CanFrame& f = (*frames_)[queue.front()].frame;
    if (fd_ ? protocol::decode_state(f, joint_, s) == protocol::DecodeStatus::kOk
            : protocol::decode_state_a(f, joint_, s) == protocol::DecodeStatus::kOk) {
      in_.theta = s.theta;
      in_.theta_dot = s.theta_dot;
      if (fd_) in_.tau_Nm = fx::convert<fw::TorqueQ::kFracBits>(s.tau);
    }
    if (!fd_) {
      const auto& b = recorded_[protocol::frame_id(protocol::kStateBLayout, joint_)];
      if (!b.empty() && protocol::decode_state_b((*frames_)[b.front()].frame, joint_, s) == protocol::DecodeStatus::kOk) {
        in_.tau_Nm = fx::convert<fw::TorqueQ::kFracBits>(s.tau);
      }
    }
  }

  bool fd_;
  int joint_;
  const std::vector<TraceFrame>* frames_;
  fw::JointAppConfig config_;
  fw::JointApp app_;
  fw::JointInputs in_;
  mutable std::map<std::uint32_t, std::deque<std::size_t>> recorded_;
  std::size_t remaining_ = 0;
  std::int64_t last_compared_ns_ = 0;
  bool ended_ = false;
};

// Lockstep: each command frame starts ticks_per_cycle ticks; the frames for the boards since the
// previous command reach the board in the first.
bool replay_lockstep(const robot::Robot& robot, const std::vector<TraceFrame>& frames, bool fd, int ticks, BoardReplay& board,
                     JointReplayResult& r) {
  std::vector<protocol::CanFrame> pending;
  const std::vector<protocol::CanFrame> none;
  for (const TraceFrame& f : frames) {
    if (!usable(f) || !to_joints(f.id)) continue;
    pending.push_back(f.frame);
    if (!closedloop::completes_command(f.frame, fd, robot.model.n)) continue;
    for (int t = 0; t < ticks && !board.ended(); ++t) {
      if (!board.tick(t == 0 ? pending : none, r)) return false;
    }
    pending.clear();
  }
  return true;
}

// The simulator (flexctl sim, interface sim0): the start-up outside the clock at t = 0 (each of the
// node's cycles, then ticks_per_cycle ticks; after its last, up to enable, one tick), then
// one tick every 1 / joint_rate s from t = 0 on, each with the frames delivered by then.
bool replay_simulated(const robot::Robot& robot, const std::vector<TraceFrame>& frames, int ticks, BoardReplay& board,
                      JointReplayResult& r) {
  const std::vector<protocol::CanFrame> none;
  std::size_t i = 0;
  const std::size_t n = frames.size();
  const auto node_group = [&](std::vector<protocol::CanFrame>& out) {  // the next run of t = 0 frames to the joints
    out.clear();
    while (i < n && frames[i].t_ns == 0 && !(usable(frames[i]) && to_joints(frames[i].id))) ++i;
    for (const std::size_t end = sim_startup_cycle_end(frames, i); i < end; ++i) {
      if (usable(frames[i])) out.push_back(frames[i].frame);
    }
  };
  // Each start-up cycle of the node (its configuration of the boards, heartbeat and an idle
  // command) is followed by a node cycle's ticks; its last (heartbeat, the first command, enable)
  // by one.
  std::vector<protocol::CanFrame> group;
  node_group(group);
  while (sim_startup_cycle_ahead(frames, i)) {
    for (int t = 0; t < ticks; ++t) {
      if (!board.tick(t == 0 ? group : none, r)) return false;
    }
    node_group(group);
  }
  if (!board.tick(group, r)) return false;
  while (i < n && frames[i].t_ns == 0) ++i;
  const double tick_s = 1.0 / robot.config.joint_rate_hz;
  for (std::uint64_t k = 0; i < n && !board.ended(); ++k) {
    const auto due_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(k) * tick_s * 1e9));
    std::vector<protocol::CanFrame> rx;
    while (i < n && frames[i].t_ns <= due_ns) {
      if (usable(frames[i]) && to_joints(frames[i].id)) rx.push_back(frames[i].frame);
      ++i;
    }
    if (!board.tick(rx, r)) return false;
  }
  return true;
}

}  // namespace

JointReplayResult replay_into_joint(const robot::Robot& robot, const std::vector<TraceFrame>& frames, bool fd, int joint) {
  JointReplayResult r;
  if (joint < 1 || joint > robot.model.n) {
    r.first_mismatch = "joint " + std::to_string(joint) + " is not one of the robot's 1 ... " + std::to_string(robot.model.n);
    return r;
  }
  BoardReplay board(robot, frames, fd, joint);
  const int ticks = static_cast<int>(std::lround(robot.config.joint_rate_hz / robot.config.node_rate_hz));
  const bool simulated = !frames.empty() && frames.front().iface == kSimInterface;
  const bool ok = (simulated ? replay_simulated(robot, frames, ticks, board, r) : replay_lockstep(robot, frames, fd, ticks, board, r)) &&
                  board.check_leftovers(r);
  r.bit_exact = ok && r.frames_compared > 0;
  if (ok && r.frames_compared == 0) r.first_mismatch = "no frame of joint " + std::to_string(joint) + " in the trace";
  return r;
}

}  // namespace flex::trace
