// joint_vector: the bit-exact vectors of the joint board (firmware/board_io.hpp).
//   joint_vector record DIR [JOINT]   runs the simulated robot over CAN and records one board's
//                                     inputs: DIR/config.bin, sensors.bin, can_rx.bin
//   joint_vector synth DIR fd|classic a scripted vector through every path the recorded one
//                                     misses: a parameter set staged and committed (and one
//                                     refused), a scope capture and its upload (FD), the u clamp
//                                     and rate limit, the motor-torque clamp, every sensor fault
//                                     (full scale, encoder jump, over-speed, bus-off, the motor
//                                     residual), a version mismatch; prints what it covered
//   joint_vector replay DIR PREFIX    runs the host build of the board over them: DIR/PREFIXmotor.bin,
//                                     DIR/PREFIXcan_tx.bin (the M4 image writes the same files)
// The recorded run: start-up and enable, 1 s of holding the pose, the node silent for 30 ms (the
// watchdog expires: safe stop, brake, fault), commands resume (ignored; the node sees the faults
// and stops every joint), the node restarts (reset, starting, enable), 1 s,
// a stop request (fault), with 0.2 % of frames corrupted on the bus (rejected by the E2E check).
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <set>
#include <vector>
#include <iostream>
#include <string>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/firmware/board_io.hpp"
#include "flex/hal/file_can_port.hpp"
#include "flex/protocol/joint_heartbeat.hpp"
#include "flex/robot/controller_setup.hpp"

using namespace flex;

namespace {

struct File {
  File(const std::string& file, const char* mode) : f(std::fopen(file.c_str(), mode)), path(file) {
    if (f == nullptr) {
      std::cerr << "joint_vector: cannot open " << path << "\n";
      std::exit(1);
    }
  }
  ~File() { std::fclose(f); }
  int read(std::uint8_t* out, int n) { return static_cast<int>(std::fread(out, 1, static_cast<std::size_t>(n), f)); }
  bool write(const std::uint8_t* in, int n) { return std::fwrite(in, 1, static_cast<std::size_t>(n), f) == static_cast<std::size_t>(n); }
  std::FILE* f;
  std::string path;
};

int record(const std::string& dir, int joint) {
  const robot::Robot robot = robot::load_robot();
  closedloop::ClosedLoopOptions options;
  options.can_bus = true;
  options.bus.corruption_probability = 0.002;
  options.seed = 7;
  // After the reset below (time from 0): 1000 cycles, the node silent for 30, then it sees the
  // boards' faults and stops every joint.
  const double period_s = 1.0 / robot.config.node_rate_hz;
  options.faults.node_silent.push_back({1000 * period_s, 1030 * period_s});
  closedloop::ClosedLoop loop(robot, robot::impedance_params(robot), options);
  File config(dir + "/config.bin", "wb"), sensors(dir + "/sensors.bin", "wb"), can_rx(dir + "/can_rx.bin", "wb");
  std::uint8_t c[fw::board_io::kConfigBytes];
  fw::board_io::encode_config(closedloop::board_config(robot, joint - 1, loop.params(), options), c);
  config.write(c, fw::board_io::kConfigBytes);
  std::uint64_t ticks = 0;
  bool overflow = false;
  loop.set_board_tap([&](int j, const fw::JointInputs& in, const protocol::CanFrame* frames, int count) {
    if (j != joint) return;
    std::uint8_t s[fw::board_io::kSensorBytes];
    fw::board_io::encode_inputs(in, s);
    sensors.write(s, fw::board_io::kSensorBytes);
    overflow = overflow || count > fw::board_io::kMaxFramesPerTick;
    fw::board_io::write_frames(can_rx, frames, count);
    ++ticks;
  });
  loop.reset_at_rest(robot::equilibrium(robot.config));  // again, with the tap: the start-up tick too
  const auto run = [&](int cycles) {
    for (int k = 0; k < cycles; ++k) loop.cycle();
  };
  run(1080);
  if (!loop.restart_node()) {  // the operator's recovery: reset, starting, enable
    std::cerr << "joint_vector: the node did not stop on the boards' faults\n";
    return 1;
  }
  run(1000);
  loop.send_control(protocol::ControlCommand::kStop);
  run(50);
  if (overflow) {
    std::cerr << "joint_vector: more than " << fw::board_io::kMaxFramesPerTick << " frames in one tick\n";
    return 1;
  }
  const auto& b = loop.board(joint);
  std::cout << "{\"ticks\":" << ticks << ",\"joint\":" << joint << ",\"frames_rejected\":" << b.counts().total_rejected()
            << ",\"final_state\":" << static_cast<int>(b.state()) << ",\"final_fault\":" << static_cast<int>(b.fault()) << "}\n";
  return 0;
}


// The scripted vector: the board (joint 2, the default robot's torque loop and limits) on a small
// plant of its own (the motor on a spring to a fixed link), driven by a scripted node, with the
// sensors overridden where a fault is injected. The inputs are recorded as the board saw them.
class Synth {
 public:
  Synth(const std::string& dir, bool classic)
      : config_(dir + "/config.bin", "wb"), sensors_(dir + "/sensors.bin", "wb"), can_rx_(dir + "/can_rx.bin", "wb"), classic_(classic) {
    const robot::Robot robot = robot::load_robot();
    closedloop::ClosedLoopOptions options;
    options.bus.fd = !classic;
    c_ = closedloop::board_config(robot, kJoint - 1, robot::impedance_params(robot), options);
    c_.heartbeat_ticks = 150;  // more heartbeats in a short vector
    std::uint8_t bytes[fw::board_io::kConfigBytes];
    fw::board_io::encode_config(c_, bytes);
    config_.write(bytes, fw::board_io::kConfigBytes);
    if (!fw::JointApp::create(c_, app_)) throw std::runtime_error("the board refuses the synthetic config");
  }
  static constexpr int kJoint = 2;

  // One tick with these frames; inject changes the sensors the board sees this tick.
  void tick(std::vector<protocol::CanFrame> frames = {}, const std::function<void(fw::JointInputs&)>& inject = {}) {
    fw::JointInputs in;
    in.theta = protocol::ThetaWire::from_double(theta_);
    in.theta_dot = protocol::ThetaDotWire::from_double(theta_dot_);
    in.tau_Nm = fw::TorqueQ::from_double(c_.params.stiffness_Nm_per_rad * theta_);
    if (inject) inject(in);
    std::uint8_t s[fw::board_io::kSensorBytes];
    fw::board_io::encode_inputs(in, s);
    sensors_.write(s, fw::board_io::kSensorBytes);
    fw::board_io::write_frames(can_rx_, frames.data(), static_cast<int>(frames.size()));
    const fw::JointOutputs out = app_.tick(frames.data(), static_cast<int>(frames.size()), in);
    note(out);
    // The plant: the motor's inertia on the spring, semi-implicit Euler over one tick.
    const double dt = 1.0 / c_.params.rate_hz;
    const double tau_m = out.motor_torque_Nm.to_double(), tau = c_.params.stiffness_Nm_per_rad * theta_;
    theta_dot_ += dt * (tau_m - tau) / c_.params.motor_inertia_kgm2 - dt * 5.0 * theta_dot_;  // some friction
    theta_ += dt * theta_dot_;
    ++ticks_;
  }
  // A node cycle (three ticks): a command first, the other frames with it.
  void cycle(double u_Nm, std::vector<protocol::CanFrame> more = {}, const std::function<void(fw::JointInputs&)>& inject = {}) {
    std::vector<protocol::CanFrame> frames = command(u_Nm);
    frames.insert(frames.end(), more.begin(), more.end());
    tick(frames, inject);
    tick({}, inject);
    tick({}, inject);
  }
  std::vector<protocol::CanFrame> command(double u_Nm) {
    protocol::CommandMsg m;
    m.counter = command_counter_++;
    for (auto& u : m.u) u = protocol::TorqueWire::from_double(std::clamp(u_Nm, -500.0, 500.0));
    if (!classic_) return {protocol::encode_command(m)};
    return {protocol::encode_command_part(m, 1), protocol::encode_command_part(m, 2), protocol::encode_command_part(m, 3)};
  }
  protocol::CanFrame control(protocol::ControlCommand what) { return protocol::encode_control({0, what, control_counter_++}); }
  protocol::CanFrame heartbeat(std::uint8_t major = protocol::kVersionMajor) {
    protocol::HeartbeatMsg h;
    h.version_major = major;
    h.counter = heartbeat_counter_++;
    return protocol::encode_node_heartbeat(h);
  }
  protocol::CanFrame param(TorqueLoopField f, protocol::ParamOp op, double value) {
    protocol::ParamWriteMsg w;
    w.param = static_cast<std::uint8_t>(f);
    w.op = op;
    w.value_bits = std::bit_cast<std::uint32_t>(static_cast<float>(value));
    w.counter = param_counter_++;
    return protocol::encode_param_write(w, kJoint);
  }
  protocol::CanFrame scope(protocol::ScopeOp op, protocol::ScopeTrigger trigger, int ticks) {
    return protocol::encode_scope_request({op, static_cast<std::uint16_t>(ticks), trigger, scope_counter_++}, kJoint);
  }
  // Back to ready from a latched fault (the brake's time, then a reset) and enabled again.
  void recover() {
    for (int k = 0; k < 25; ++k) cycle(0.0);
    cycle(0.0, {control(protocol::ControlCommand::kReset)});
    theta_ = theta_dot_ = 0.0;
    cycle(0.0, {control(protocol::ControlCommand::kEnable)});
  }
  const fw::JointApp& app() const { return app_; }
  const fw::JointAppConfig& config() const { return c_; }

  // What the vector covered, from the board's own outputs.
  std::set<int> faults, states;
  std::set<int> ack_statuses;
  int scope_data_frames = 0;
  bool u_clamped = false, rate_limited = false, motor_clamped = false;
  std::uint32_t ticks_ = 0, frames_out = 0;

 private:
  void note(const fw::JointOutputs& out) {
    states.insert(static_cast<int>(app_.state()));
    faults.insert(static_cast<int>(app_.fault()));
    const std::int32_t u = app_.command_Nm().raw();
    if (app_.state() == protocol::JointState::kEnabled) {
      const fw::BoardLimits l = fw::design_limits(app_.params());  // the set in force
      u_clamped = u_clamped || u == l.torque_limit_Nm.raw() || u == -l.torque_limit_Nm.raw();
      const std::int64_t step = static_cast<std::int64_t>(u) - last_u_;
      rate_limited = rate_limited || step == l.torque_step_limit_Nm.raw() || step == -l.torque_step_limit_Nm.raw();
      const std::int32_t limit = fw::TorqueQ::from_double(c_.params.motor_torque_limit_Nm).raw();
      motor_clamped = motor_clamped || out.motor_torque_Nm.raw() == limit || out.motor_torque_Nm.raw() == -limit;
    }
    last_u_ = u;
    for (int i = 0; i < out.frame_count; ++i) {
      ++frames_out;
      protocol::ParamAckMsg a;
      protocol::ScopeDataMsg d;
      if (protocol::decode_param_ack(out.frames[i], kJoint, a) == protocol::DecodeStatus::kOk) ack_statuses.insert(a.status);
      if (protocol::decode_scope_data(out.frames[i], kJoint, d) == protocol::DecodeStatus::kOk) ++scope_data_frames;
    }
  }
  File config_, sensors_, can_rx_;
  bool classic_;
  fw::JointAppConfig c_;
  fw::JointApp app_;
  double theta_ = 0.0, theta_dot_ = 0.0;
  std::int64_t last_u_ = 0;
  std::uint8_t command_counter_ = 0, control_counter_ = 0, heartbeat_counter_ = 0, param_counter_ = 0, scope_counter_ = 0;
};

int synth(const std::string& dir, const std::string& bus) {
  if (bus != "fd" && bus != "classic") {
    std::cerr << "joint_vector: synth needs fd or classic, not " << bus << "\n";
    return 2;
  }
  const bool classic = bus == "classic";
  Synth s(dir, classic);
  using protocol::ControlCommand;
  using protocol::ParamOp;
  const TorqueLoopParams p = s.config().params;
  s.tick({s.heartbeat()});
  for (int k = 0; k < 3; ++k) s.cycle(0.0);
  // A parameter set while ready: every field staged (stiffness 1 % softer), committed; then one
  // refused (a rate of 0), and an abort.
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) {
    const double v = f.field == TorqueLoopField::kStiffness ? 0.99 * p.stiffness_Nm_per_rad : p.*f.member;
    s.cycle(0.0, {s.param(f.field, ParamOp::kStage, v)});
  }
  // The commit in the tick after the command's: its background pass (the set validated and
  // designed in software double, ~1 tick of the AN386's 25 MHz) and three classic command parts do
  // not fit into one 3 kHz tick, and a frame taken a tick late is not the host's fixed order.
  s.tick(s.command(0.0));
  s.tick({s.param(TorqueLoopField::kRate, ParamOp::kCommit, 0.0)});
  s.tick();
  s.cycle(0.0, {s.param(TorqueLoopField::kRate, ParamOp::kStage, 0.0)});
  s.cycle(0.0, {s.param(TorqueLoopField::kRate, ParamOp::kCommit, 0.0)});  // refused: invalid
  s.cycle(0.0, {s.param(TorqueLoopField::kRate, ParamOp::kStage, p.rate_hz), s.param(TorqueLoopField::kRate, ParamOp::kAbort, 0.0)});
  // A scope armed on the enable (FD only), then enabled: u far above the board's clamp, jumps
  // the rate limit cuts, the motor torque at its clamp.
  if (!classic) s.cycle(0.0, {s.scope(protocol::ScopeOp::kArm, protocol::ScopeTrigger::kEnable, 120)});
  s.cycle(0.0, {s.control(ControlCommand::kEnable)});
  for (int k = 0; k < 40; ++k) s.cycle(k % 2 == 0 ? 400.0 : -400.0);  // each jump cut by the rate limit
  for (int k = 0; k < 10; ++k) s.cycle(400.0);                          // held at the |u| clamp
  for (int k = 0; k < 20; ++k) s.cycle(20.0);
  s.cycle(0.0, {s.control(ControlCommand::kDisable)});
  if (!classic) {
    s.cycle(0.0, {s.scope(protocol::ScopeOp::kUpload, protocol::ScopeTrigger::kNow, 1)});
    for (int k = 0; k < 15; ++k) s.cycle(0.0);
  }
  // Every sensor fault, each from enabled, each recovered.
  const fw::BoardLimits c = fw::design_limits(s.app().params());
  const TorqueLoopParams& set = s.app().params();
  s.cycle(0.0, {s.control(ControlCommand::kEnable)});
  for (int k = 0; k < 5; ++k) s.cycle(5.0);
  const std::vector<std::function<void(fw::JointInputs&)>> faults = {
      [&](fw::JointInputs& in) { in.tau_Nm = fw::TorqueQ::from_raw(c.checks.tau.hi + 1); },  // at full scale
      [&](fw::JointInputs& in) { in.theta = protocol::ThetaWire::from_raw(static_cast<std::int32_t>(in.theta.raw() + c.checks.window_step + 1000)); },
      [&](fw::JointInputs& in) { in.theta_dot = protocol::ThetaDotWire::from_raw(c.checks.speed.hi + 64); },
      [&](fw::JointInputs& in) { in.bus_off = true; },
      [&](fw::JointInputs& in) { in.tau_Nm = fw::TorqueQ::from_double(-0.5 * set.joint_torque_limit_Nm); },  // stuck: the residual
  };
  std::vector<int> injected;
  for (const auto& inject : faults) {
    for (int k = 0; k < 8 && s.app().state() == protocol::JointState::kEnabled; ++k) s.cycle(60.0, {}, inject);
    injected.push_back(static_cast<int>(s.app().fault()));
    s.recover();
    for (int k = 0; k < 5; ++k) s.cycle(5.0);
  }
  // A node of another major version: a safe stop from enabled.
  s.cycle(5.0, {s.heartbeat(protocol::kVersionMajor + 1)});
  for (int k = 0; k < 30; ++k) s.cycle(0.0);
  std::cout << "{\"ticks\":" << s.ticks_ << ",\"joint\":" << Synth::kJoint << ",\"classic\":" << (classic ? "true" : "false")
            << ",\"frames_out\":" << s.frames_out << ",\"faults\":[";
  const char* sep = "";
  for (const int f : s.faults) std::cout << sep << f, sep = ",";
  std::cout << "],\"states\":[";
  sep = "";
  for (const int st : s.states) std::cout << sep << st, sep = ",";
  std::cout << "],\"ack_statuses\":[";
  sep = "";
  for (const int a : s.ack_statuses) std::cout << sep << a, sep = ",";
  std::cout << "],\"injected_faults\":[";
  sep = "";
  for (const int f : injected) std::cout << sep << f, sep = ",";
  std::cout << "],\"scope_data_frames\":" << s.scope_data_frames << ",\"u_clamped\":" << (s.u_clamped ? "true" : "false")
            << ",\"rate_limited\":" << (s.rate_limited ? "true" : "false") << ",\"motor_clamped\":" << (s.motor_clamped ? "true" : "false")
            << "}\n";
  return 0;
}

int replay(const std::string& dir, const std::string& prefix) {
  File config(dir + "/config.bin", "rb"), sensors(dir + "/sensors.bin", "rb"), can_rx(dir + "/can_rx.bin", "rb");
  File motor(dir + "/" + prefix + "motor.bin", "wb"), can_tx(dir + "/" + prefix + "can_tx.bin", "wb");
  fw::JointApp app;
  std::uint32_t ticks = 0;
  hal::FileCanPort<File, File> port(can_rx, can_tx);
  const auto status = fw::board_io::run(config, sensors, port, motor, [] {}, app, ticks);
  std::cout << "{\"status\":" << static_cast<int>(status) << ",\"ticks\":" << ticks << "}\n";
  return status == fw::board_io::RunStatus::kOk ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "record" && (argc == 3 || argc == 4)) return record(argv[2], argc == 4 ? std::atoi(argv[3]) : 2);
  if (cmd == "replay" && argc == 4) return replay(argv[2], argv[3]);
  if (cmd == "synth" && argc == 4) return synth(argv[2], argv[3]);
  std::cerr << "usage: joint_vector record DIR [JOINT] | joint_vector synth DIR fd|classic | joint_vector replay DIR PREFIX\n";
  return 2;
}
