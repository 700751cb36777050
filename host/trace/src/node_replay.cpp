#include "flex/trace/node_replay.hpp"

#include <algorithm>
#include <cstdio>

#include "flex/closedloop/closed_loop.hpp"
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

bool corrupted_on_bus(const protocol::CanFrame& f) {
  int joint = 0;
  const protocol::Layout* l = protocol::layout_for_id(f.id, joint);
  if (l == nullptr) return false;
  std::int32_t raw[protocol::kMaxSignals];
  const protocol::DecodeStatus s = protocol::decode_raw(*l, joint, f, raw);
  return s == protocol::DecodeStatus::kBadCrc || s == protocol::DecodeStatus::kBadPadding;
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

namespace {
bool usable_frame(const TraceFrame& f) { return !f.remote && !f.error && !f.extended; }
}  // namespace

std::size_t sim_startup_cycle_end(const std::vector<TraceFrame>& frames, std::size_t first) {
  enum class Seen { kBeforeCommand, kCommand, kControlAfter } seen = Seen::kBeforeCommand;
  std::size_t i = first;
  for (; i < frames.size() && frames[i].t_ns == 0; ++i) {
    const TraceFrame& f = frames[i];
    if (!usable_frame(f)) continue;
    if (!is_node_frame(f.id)) break;
    int joint = 0;
    const protocol::Layout* l = protocol::layout_for_id(f.id, joint);
    const bool command = l == &protocol::kCommandLayout || l == &protocol::kCommandPartLayout;
    const bool control = l == &protocol::kControlLayout;
    if (seen == Seen::kBeforeCommand) {
      if (command) seen = Seen::kCommand;
    } else if (seen == Seen::kCommand && !command) {
      if (!control) break;
      seen = Seen::kControlAfter;
    } else if (seen == Seen::kControlAfter && !control) {
      break;
    }
  }
  return i;
}

bool sim_startup_cycle_ahead(const std::vector<TraceFrame>& frames, std::size_t from) {
  for (std::size_t j = from; j < frames.size() && frames[j].t_ns == 0; ++j) {
    if (usable_frame(frames[j]) && is_node_frame(frames[j].id)) return true;
  }
  return false;
}

namespace {

// One recorded node frame (trace index) against the computed one: skipped if the bus changed it,
// else counted and compared; false (and the mismatch named) if they differ.
// Where the first mismatch is: the trace frame (index, time) or, for a frame the trace lacks, the
// time of the cycle that computed it.
void mark_mismatch(NodeReplayResult& r, std::optional<std::size_t> frame, std::int64_t t_ns) {
  r.first_mismatch_frame = frame;
  r.first_mismatch_t_s = 1e-9 * static_cast<double>(t_ns);
}

bool compare_frame(const TraceFrame& recorded, std::size_t index, const protocol::CanFrame& c, NodeReplayResult& r) {
  const protocol::CanFrame& f = recorded.frame;
  if (corrupted_on_bus(f)) {
    ++r.corrupted_skipped;
    return true;
  }
  ++r.frames_compared;
  if (f.id == c.id && f.len == c.len && f.fd == c.fd && std::equal(f.data, f.data + f.len, c.data)) return true;
  char where[96];
  std::snprintf(where, sizeof where, "frame %zu (cycle %llu, id %03X): ", index, static_cast<unsigned long long>(r.cycles), f.id);
  r.first_mismatch = where + first_signal_difference(f, c);
  mark_mismatch(r, index, recorded.t_ns);
  return false;
}

// Compares a cycle's computed frames with the node frames the trace logged for it (trace_ended:
// the trace stopped within the cycle, so the frames it lacks at its end are not a mismatch).
bool compare_cycle(const node::NodeCore::Output& out, const std::vector<std::size_t>& logged, const std::vector<TraceFrame>& frames,
                   std::int64_t cycle_t_ns, bool trace_ended, NodeReplayResult& r) {
  char where[96];
  for (std::size_t m = 0; m < std::max<std::size_t>(logged.size(), static_cast<std::size_t>(out.count)); ++m) {
    std::snprintf(where, sizeof where, "cycle %llu: ", static_cast<unsigned long long>(r.cycles));
    if (m >= logged.size() && trace_ended) return true;
    if (m >= logged.size()) {
      char id[16];
      std::snprintf(id, sizeof id, "%03X", out.frames[m].id);
      r.first_mismatch = std::string(where) + "the node computed a frame (id " + id + ") the trace does not have";
      mark_mismatch(r, std::nullopt, cycle_t_ns);
      return false;
    }
    if (m >= static_cast<std::size_t>(out.count)) {
      std::snprintf(where, sizeof where, "frame %zu (cycle %llu): ", logged[m], static_cast<unsigned long long>(r.cycles));
      r.first_mismatch = std::string(where) + "the trace has a node frame the node did not compute";
      mark_mismatch(r, logged[m], frames[logged[m]].t_ns);
      return false;
    }
    if (!compare_frame(frames[logged[m]], logged[m], out.frames[m], r)) return false;
  }
  return true;
}

// What a replay does with each node cycle: runs the node on the cycle's joint frames (its own
// law), then checks the node's frames against those the trace logged for it; false ends it.
class CycleDriver {
 public:
  virtual ~CycleDriver() = default;
  virtual void run(node::NodeCore& core, const protocol::CanFrame* rx, int count, node::NodeCore::Output& out) = 0;
  virtual bool check(const node::NodeCore& core, const node::NodeCore::Output& out, const std::vector<std::size_t>& logged,
                     const std::vector<TraceFrame>& frames, std::int64_t cycle_t_ns, bool trace_ended) = 0;
};

// The bit-exact replay: the node's own law with the recorded parameters, every frame compared.
class ExactDriver final : public CycleDriver {
 public:
  ExactDriver(const robot::Robot& robot, const control::ImpedanceParams& params, const NodeInputs* inputs, NodeReplayResult& r)
      : robot_(robot), params_(params), inputs_(inputs), r_(r), controller_(robot.model) {}
  void run(node::NodeCore& core, const protocol::CanFrame* rx, int count, node::NodeCore::Output& out) override {
    // The node's parameters of this cycle: the recorded ones where given, else the config's.
    const control::ImpedanceParams* recorded = inputs_ != nullptr ? inputs_->at(r_.cycles) : nullptr;
    core.cycle(robot_.model, recorded != nullptr ? *recorded : params_, controller_, rx, count, out);
    ++r_.cycles;
  }
  bool check(const node::NodeCore&, const node::NodeCore::Output& out, const std::vector<std::size_t>& logged,
             const std::vector<TraceFrame>& frames, std::int64_t cycle_t_ns, bool trace_ended) override {
    return compare_cycle(out, logged, frames, cycle_t_ns, trace_ended, r_);
  }

 private:
  const robot::Robot& robot_;
  const control::ImpedanceParams& params_;
  const NodeInputs* inputs_;
  NodeReplayResult& r_;
  control::ControllerData controller_;
};

// A law of one's own: only the torques it commands are compared with the recorded node's.
class LawDriver final : public CycleDriver {
 public:
  LawDriver(node::ControlLaw& law, int joints, LawReplayResult& r) : law_(law), joints_(joints), r_(r) {}
  void run(node::NodeCore& core, const protocol::CanFrame* rx, int count, node::NodeCore::Output& out) override {
    core.cycle(law_, rx, count, out);
    ++r_.cycles;
  }
  bool check(const node::NodeCore& core, const node::NodeCore::Output& out, const std::vector<std::size_t>& logged,
             const std::vector<TraceFrame>& frames, std::int64_t, bool) override {
    protocol::CommandMsg computed, recorded;
    bool have_computed = false, have_recorded = false;
    for (int m = 0; m < out.count; ++m) have_computed = take_command(out.frames[m], computed) || have_computed;
    for (const std::size_t i : logged) have_recorded = take_command(frames[i].frame, recorded) || have_recorded;
    if (have_computed && have_recorded && core.phase() == node::NodePhase::kRunning) {  // the law's u, not a start-up's idle one
      ++r_.commands_compared;
      for (int j = 0; j < joints_; ++j) {
        const double d = std::abs(computed.u[j].to_double() - recorded.u[j].to_double());
        if (d > r_.max_u_difference_Nm) {
          r_.max_u_difference_Nm = d;
          r_.max_u_difference_joint = j + 1;
        }
      }
    }
    if (core.phase() == node::NodePhase::kStopped) {
      r_.stopped = true;
      r_.stop_reason = core.stats().stop_reason;
      return false;
    }
    return true;
  }

 private:
  // The command (or a classic part of it) a frame carries, into m; false if it carries none.
  static bool take_command(const protocol::CanFrame& f, protocol::CommandMsg& m) {
    int group = 0;
    const protocol::Layout* l = protocol::layout_for_id(f.id, group);
    if (l == &protocol::kCommandLayout) return protocol::decode_command(f, m) == protocol::DecodeStatus::kOk;
    if (l == &protocol::kCommandPartLayout) return protocol::decode_command_part(f, group, m) == protocol::DecodeStatus::kOk;
    return false;
  }
  node::ControlLaw& law_;
  int joints_;
  LawReplayResult& r_;
};

// A log of the simulator whose node configured its boards (a parameter write in its start-up at
// t = 0; older logs have none).
bool configures_boards(const std::vector<TraceFrame>& frames) {
  for (const TraceFrame& f : frames) {
    if (f.t_ns != 0) break;
    int joint = 0;
    if (usable_frame(f) && protocol::layout_for_id(f.id, joint) == &protocol::kParamWriteLayout) return true;
  }
  return false;
}

// A trace of flexctl sim: the start-up at t = 0 (outside the clock: the node's configuration of
// the boards where it has one, its first frames, the boards' first states, the node's first
// command and enable), then a node cycle at every
// t = k / node_rate on the frames delivered by then; its frames are those the trace logged after
// t and by the next cycle, in arbitration order. False: the driver ended it.
bool replay_simulated(const std::vector<TraceFrame>& frames, double period_s, node::NodeCore& core, CycleDriver& driver) {
  const std::size_t n = frames.size();
  std::size_t i = 0;
  std::vector<protocol::CanFrame> rx;
  std::vector<std::size_t> logged;
  // The start-up: the node cycles at t = 0 (its configuration of the boards, then the two of its
  // starting phase), each with the boards' frames since the one before.
  while (sim_startup_cycle_ahead(frames, i)) {
    rx.clear();
    logged.clear();
    while (i < n && frames[i].t_ns == 0 && !(usable_frame(frames[i]) && is_node_frame(frames[i].id))) {
      if (usable_frame(frames[i])) rx.push_back(frames[i].frame);
      ++i;
    }
    for (const std::size_t end = sim_startup_cycle_end(frames, i); i < end; ++i) {
      if (usable_frame(frames[i])) logged.push_back(i);
    }
    node::NodeCore::Output out;
    driver.run(core, rx.data(), static_cast<int>(rx.size()), out);
    if (!driver.check(core, out, logged, frames, 0, false)) return false;
  }
  while (i < n && frames[i].t_ns == 0) ++i;  // anything else of the start-up
  for (std::uint64_t k = 0; i < n; ++k) {
    const auto now_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(k) * period_s * 1e9));
    const auto next_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(k + 1) * period_s * 1e9));
    rx.clear();
    logged.clear();
    // The joint frames delivered by now (the node frames among them belong to earlier cycles).
    while (i < n && frames[i].t_ns <= now_ns) {
      if (usable_frame(frames[i]) && !is_node_frame(frames[i].id)) rx.push_back(frames[i].frame);
      ++i;
    }
    node::NodeCore::Output out;
    driver.run(core, rx.data(), static_cast<int>(rx.size()), out);
    std::stable_sort(out.frames, out.frames + out.count, [](const protocol::CanFrame& a, const protocol::CanFrame& b) { return a.id < b.id; });
    for (std::size_t j = i; j < n && frames[j].t_ns <= next_ns; ++j) {
      if (usable_frame(frames[j]) && is_node_frame(frames[j].id)) logged.push_back(j);
    }
    if (i >= n && logged.empty()) break;  // the trace ended
    if (!driver.check(core, out, logged, frames, now_ns, false)) return false;
  }
  return true;
}

// A trace of flexctl node (any other interface): a cycle's input is the joint frames logged before
// the node's next frame; its frames the next node frames, as many as the node computed (joint
// frames logged in between reached the node after its read: they belong to the next cycle). The
// node's session end (disable) is its finish(), no cycle. False: the driver ended it, or the
// node computed nothing where the trace has node frames (why, in *problem).
bool replay_recorded(const std::vector<TraceFrame>& frames, node::NodeCore& core, CycleDriver& driver, std::string* problem) {
  std::vector<protocol::CanFrame> rx, carry;
  std::vector<std::size_t> logged;
  std::size_t i = 0;
  const std::size_t n = frames.size();
  while (i < n) {
    rx.swap(carry);
    carry.clear();
    while (i < n && !(usable_frame(frames[i]) && is_node_frame(frames[i].id))) {
      if (usable_frame(frames[i])) rx.push_back(frames[i].frame);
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
      driver.run(core, rx.data(), static_cast<int>(rx.size()), out);
    }
    if (out.count == 0 && !session_end) {
      *problem = "the recomputed node sent nothing in a cycle where the trace has node frames";
      return false;
    }
    logged.clear();
    while (static_cast<int>(logged.size()) < out.count && i < n) {
      const TraceFrame& f = frames[i++];
      if (!usable_frame(f)) continue;
      if (!is_node_frame(f.id)) {
        carry.push_back(f.frame);
        continue;
      }
      logged.push_back(i - 1);
    }
    if (!driver.check(core, out, logged, frames, logged.empty() ? 0 : frames[logged.front()].t_ns, i >= n)) return false;
  }
  return true;
}

// The node as the trace's node was set up: flexctl node configures the boards and paces a
// lockstep robot while stopped; the simulator's node (its traces are logged on the interface
// sim0) configures them too, with the sets its node inputs give (the robot's where they give
// none), and does not pace. Empty *problem: ready.
node::NodeCoreOptions replay_node_options(const robot::Robot& robot, const std::vector<TraceFrame>& frames, bool fd,
                                         const NodeInputs* inputs, std::string* problem) {
  const bool simulated = !frames.empty() && frames.front().iface == kSimInterface;
  node::NodeCoreOptions options = robot::node_core_options(robot, fd, !simulated || configures_boards(frames));
  if (simulated && inputs != nullptr && !inputs->boards.empty()) {
    if (inputs->boards.size() != static_cast<std::size_t>(options.joints)) {
      *problem = "the node inputs give " + std::to_string(inputs->boards.size()) + " boards' sets; the robot has " +
                 std::to_string(options.joints) + " joints";
      return options;
    }
    for (int j = 0; j < options.joints; ++j) options.board_params.params[j] = inputs->boards[static_cast<std::size_t>(j)];
  }
  options.pace_when_stopped = !simulated;
  return options;
}

bool replay(const std::vector<TraceFrame>& frames, double period_s, node::NodeCore& core, CycleDriver& driver, std::string* problem) {
  const bool simulated = !frames.empty() && frames.front().iface == kSimInterface;
  return simulated ? replay_simulated(frames, period_s, core, driver) : replay_recorded(frames, core, driver, problem);
}

}  // namespace

NodeReplayResult replay_into_node(const robot::Robot& robot, const std::vector<TraceFrame>& frames, bool fd, const NodeInputs* inputs) {
  NodeReplayResult r;
  const control::ImpedanceParams params = robot::node_params(robot);
  const node::NodeCoreOptions options = replay_node_options(robot, frames, fd, inputs, &r.first_mismatch);
  if (!r.first_mismatch.empty()) return r;
  node::NodeCore core(options);
  ExactDriver driver(robot, params, inputs, r);
  std::string problem;
  if (!replay(frames, params.period_s, core, driver, &problem)) {
    if (!problem.empty()) r.first_mismatch = problem;
    return r;
  }
  r.bit_exact = r.frames_compared > 0;
  if (!r.bit_exact && r.first_mismatch.empty()) r.first_mismatch = "no node frame in the trace";
  return r;
}

LawReplayResult replay_law_into_node(const robot::Robot& robot, const std::vector<TraceFrame>& frames, bool fd, node::ControlLaw& law,
                                     const NodeInputs* inputs) {
  LawReplayResult r;
  const node::NodeCoreOptions options = replay_node_options(robot, frames, fd, inputs, &r.problem);
  if (!r.problem.empty()) return r;
  node::NodeCore core(options);
  core.set_period(1.0 / robot.config.node_rate_hz);
  LawDriver driver(law, options.joints, r);
  replay(frames, 1.0 / robot.config.node_rate_hz, core, driver, &r.problem);
  return r;
}

}  // namespace flex::trace
