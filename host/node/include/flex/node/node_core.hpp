// The central node's side of the CAN protocol, whatever carries the frames (the simulated bus,
// SocketCAN): one call per node cycle with the frames that arrived since the last, out come the
// frames to send. It gathers the joints' states, supervises them, computes u by a control law
// (control_law.hpp: the impedance law of flex/control, or a user's) and sends it. No allocation
// after construction; fixed-size frame buffers.
//
// Phases:
//   configuring (configure_boards only) every joint's torque-loop parameters written and its
//             configuration CRC confirmed (board_configurator.hpp), an idle command each cycle
//             (it paces a lockstep plant) and no heartbeat: the boards stay in boot, where they
//             take parameters. A refusal, a silent board or another CRC ends the session here
//             (stopped, reason kConfiguration): nothing is enabled.
//   starting  every cycle a node heartbeat (the boards leave boot for ready on it) and an idle
//             command (u = 0, not applied by boards that are not enabled; it paces a lockstep
//             plant). Once every joint has reported its state, the first real command
//             u = gbar(theta) goes out, followed by enable: the boards start bumplessly.
//   running   heartbeat every heartbeat_cycles, command every cycle. A joint whose state is
//             missing missing_limit cycles in a row (2: within 3 cycles of its last state), a
//             joint that reports a safe stop or a fault of its own (a failed sensor, bus-off,
//             its watchdog), or a law that fails (gbar not converged), throws, overruns its budget
//             or returns a u that is not finite, makes the node order every joint to a safe stop
//             (control frame kStop) and go quiet: stopped.
//   restart() from stopped: a reset for every joint (fault -> ready) and the starting phase
//             again, which waits until every joint reports ready (the operator's recovery).
//   finished  finish(): disable for every joint (motor off, brake on) and one last command frame,
//             so that a lockstep plant advances to apply it.
#pragma once

#include <cstdint>

#include "flex/control/impedance_controller.hpp"
#include "flex/node/board_configurator.hpp"
#include "flex/node/control_law.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::node {

struct NodeCoreOptions {
  int joints = 7;
  bool fd = true;                        // the command as one FD frame, or as classic parts
  int missing_limit = 2;                 // one lost state is tolerated: the last one is used
  std::uint64_t heartbeat_cycles = 100;  // 100 ms at 1 kHz (the boards' heartbeat supervision)
  // Stopped, the node still sends an idle command each cycle (boards in safe stop or fault ignore
  // it) so that a lockstep plant keeps advancing its time through the safe reaction.
  bool pace_when_stopped = false;
  // Configure the boards before the start-up (board_params: each joint's set); joints is taken
  // from above.
  bool configure_boards = false;
  BoardConfigOptions board_params{};
};

enum class NodePhase : std::uint8_t { kConfiguring, kStarting, kRunning, kStopped, kFinished };

enum class StopReason : std::uint8_t {
  kNone, kMissingStates, kJointFault, kLawFailed, kConfiguration,
  kLawThrew, kLawNotFinite, kLawOverran,
};
const char* describe(StopReason reason);

struct NodeStats {
  std::uint64_t cycles = 0;  // running cycles (the simulator's count: from the first command on)
  std::uint64_t commands_sent = 0, states_received = 0, states_missing = 0;
  int max_consecutive_missing = 0;
  bool stopped = false;          // the node ordered a safe stop
  int stopped_for_joint = 0;     // the joint it lost or that reported a fault (0: its own law failed)
  std::uint64_t stop_cycle = 0;  // the running cycle in which it did
  StopReason stop_reason = StopReason::kNone;
  protocol::FaultCode joint_fault = protocol::FaultCode::kNone;  // kJointFault: what the joint reported
  std::uint64_t restarts = 0;
  std::uint64_t starting_cycles = 0;  // configuring included
  ConfigResult config{};              // kConfiguration: what failed
};

class NodeCore {
 public:
  static constexpr int kMaxFramesPerCycle = 16;
  static constexpr int kMaxPendingControls = 8;
  struct Output {
    protocol::CanFrame frames[kMaxFramesPerCycle];
    int count = 0;
  };

  // Throws std::invalid_argument for more joints than the protocol carries.
  explicit NodeCore(const NodeCoreOptions& options);

  // One node cycle: rx are the frames received since the last cycle. Appends to out.
  void cycle(ControlLaw& law, const protocol::CanFrame* rx, int count, Output& out);
  // The same with the impedance law (ImpedanceLaw).
  void cycle(const model::Model& model, const control::ImpedanceParams& params, control::ControllerData& controller,
             const protocol::CanFrame* rx, int count, Output& out);
  void set_period(double period_s) { period_s_ = period_s; }  // for RobotState::time_s (default 1 ms)

  // Ends the session: disable every joint (and a last command frame); finished.
  void finish(Output& out);
  // From stopped: resets every joint and starts again (starting phase). False if not stopped or
  // the control queue is full.
  bool restart();

  // Queues a control frame (reset, enable ...) for the start of the next cycle; false if full.
  bool send_control(protocol::ControlCommand command, int target = 0);
  void set_silent(bool silent) { silent_ = silent; }  // sends nothing (fault injection)

  NodePhase phase() const { return phase_; }
  const NodeStats& stats() const { return stats_; }
  const protocol::FrameCounts& counts() const { return inbox_.counts(); }
  const model::VectorJ& theta() const { return theta_; }          // as last reported (wire formats)
  const model::VectorJ& theta_dot() const { return theta_dot_; }
  const model::VectorJ& tau() const { return tau_; }
  const model::VectorJ& u() const { return u_; }  // the law's last u (Nm)
  bool all_reported() const;  // every joint has reported a state since the start (or restart)
  int configuration_answers_awaited() const { return phase_ == NodePhase::kConfiguring ? configurator_.awaiting() : 0; }
  protocol::JointState joint_state(int j) const { return joint_state_[j]; }  // j: 0-based, as last reported

 private:
  void ingest(const protocol::CanFrame* rx, int count, bool* seen);
  void push(const protocol::CanFrame& f, Output& out);
  void push_heartbeat(Output& out);
  void push_command(const model::VectorJ& u, Output& out);
  void push_idle_command(Output& out);
  void push_control(protocol::ControlCommand c, int target, Output& out);
  void configure_cycle(Output& out);
  StopReason run_law(ControlLaw& law, std::uint64_t cycle);  // u_ from the law, or why not

  NodeCoreOptions options_;
  protocol::NodeInbox inbox_;
  NodePhase phase_ = NodePhase::kStarting;
  BoardConfigurator configurator_;
  NodeStats stats_;
  model::VectorJ theta_, theta_dot_, tau_, idle_u_, u_;
  double period_s_ = 1e-3;
  int missing_[protocol::kMaxJoints] = {};
  bool reported_[protocol::kMaxJoints] = {};
  protocol::JointState joint_state_[protocol::kMaxJoints] = {};
  protocol::FaultCode joint_fault_[protocol::kMaxJoints] = {};
  protocol::ControlMsg pending_[kMaxPendingControls];
  int pending_count_ = 0;
  bool silent_ = false;
  bool enabled_ = false;  // the enable went out (a stop before it, as a failed configuration, has nothing to restart)
  std::uint8_t command_counter_ = 0, control_counter_ = 0, heartbeat_counter_ = 0;
};

}  // namespace flex::node
