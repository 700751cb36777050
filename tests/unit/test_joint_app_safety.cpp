// The joint board's safety branches, each pinned to its exact value or tick: the watchdog's
// deadline, the safe stop's hold (the measured torque, with local damping) and the brake's engage
// time, both signs of every limit and check, every transition of the state table (allowed and
// refused), parameter writes outside ready, the counters' resynchronization at a reset, and the
// board's heartbeat schedule. tests/unit/test_joint_app.cpp has the behaviour around them.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "flex/firmware/board_io.hpp"
#include "flex/firmware/joint_app.hpp"
#include "flex/protocol/joint_heartbeat.hpp"
#include "joint_bench.hpp"

using namespace joint_bench;

namespace {

const fw::JointAppConfig kDefaults{};

// The torque loop of a board with `p`, one step from a fresh estimator: tau' = 0, as on a board
// whose measured torque has been constant since its loop started.
TorqueQ loop_output(const TorqueLoopParams& p, TorqueQ u, TorqueQ tau) {
  fw::TorqueLoopCoefficients c;
  REQUIRE(fw::design_torque_loop(p, c).ok());
  fw::TorqueLoop loop(c);
  return loop.step(u, tau).tau_m_Nm;
}

int emergencies(const Bench& b) {
  int n = 0;
  for (const auto& f : b.sent) {
    EmergencyMsg e;
    n += decode_emergency(f, 2, e) == DecodeStatus::kOk ? 1 : 0;
  }
  return n;
}

// Enabled at a measured torque (bumpless: u starts there), the loop's estimator started at it.
void enable_at(Bench& b, const JointInputs& in) {
  b.tick({b.heartbeat()}, in);
  b.tick({b.command(in.tau_Nm.to_double()), b.control(ControlCommand::kEnable)}, in);
  REQUIRE(b.app.state() == JointState::kEnabled);
}

}  // namespace

TEST_CASE("joint safety: the watchdog trips at exactly watchdog_ticks + 1 after the last valid command", "[joint-app]") {
  Bench b;
  b.to_enabled();
  b.tick({b.command(0.0)});
  const std::uint32_t last = b.app.now_ticks();
  for (std::uint32_t k = 1; k <= kDefaults.watchdog_ticks; ++k) {
    b.tick();
    INFO("tick " << k << " after the last command");
    REQUIRE(b.app.state() == JointState::kEnabled);
  }
  b.tick();
  CHECK(b.app.now_ticks() == last + kDefaults.watchdog_ticks + 1);
  CHECK(b.app.state() == JointState::kSafeStop);
  CHECK(b.app.fault() == FaultCode::kCommandTimeout);
  CHECK(emergencies(b) == 1);
}

TEST_CASE("joint safety: the safe stop holds the measured tau (not the last u) with local damping until the brake engages",
          "[joint-app]") {
  Bench b;
  JointInputs in = at_torque(12.0);
  in.theta_dot = ThetaDotWire::from_double(0.5);  // the motor still moving: the damping acts
  enable_at(b, in);
  for (int k = 0; k < 10; ++k) b.tick({b.command(5.0)}, in);  // u = 5 Nm != tau = 12 Nm
  REQUIRE(b.app.command_Nm() == TorqueQ::from_double(5.0));
  b.tick({b.control(ControlCommand::kStop)}, in);
  REQUIRE(b.app.state() == JointState::kSafeStop);
  CHECK(b.app.fault() == FaultCode::kNodeRequest);
  const std::uint32_t since = b.app.now_ticks();
  const TorqueQ damping = fw::damping_torque(fw::design_limits(kDefaults.params).safe_stop_damping_Nms_per_rad, in.theta_dot);
  const TorqueQ expected = loop_output(b.app.params(), in.tau_Nm - damping, in.tau_Nm);
  // a = 5, u = 12 - 20 x 0.5 = 2 Nm: tau_m = 5 (2 - 12) + 12 = -38 Nm.
  CHECK(expected.to_double() == Approx(-38.0).margin(1e-4));
  CHECK(expected != loop_output(b.app.params(), TorqueQ::from_double(5.0) - damping, in.tau_Nm));  // not the last u
  CHECK(expected != loop_output(b.app.params(), in.tau_Nm, in.tau_Nm));                           // not undamped
  CHECK(b.last.motor_torque_Nm == expected);
  CHECK(b.last.brake);
  CHECK(b.app.command_Nm() == in.tau_Nm);
  for (std::uint32_t k = 1; k + 1 < kDefaults.brake_engage_ticks; ++k) {
    b.tick({b.command(50.0)}, in);  // commands in a safe stop change nothing
    INFO("tick " << k << " of the safe stop");
    REQUIRE(b.app.state() == JointState::kSafeStop);
    REQUIRE(b.last.motor_torque_Nm == expected);
    REQUIRE(b.last.brake);
  }
  // The hold is the torque at the stop, not what the sensor reads later.
  JointInputs later = in;
  later.tau_Nm = TorqueQ::from_double(14.0);
  b.tick({}, later);
  CHECK(b.app.command_Nm() == in.tau_Nm);
  CHECK(b.last.motor_torque_Nm != expected);  // the loop sees the new tau (and tau')
  b.tick({}, in);
  CHECK(b.app.now_ticks() == since + kDefaults.brake_engage_ticks);
  CHECK(b.app.state() == JointState::kFault);
  CHECK(b.last.motor_torque_Nm.raw() == 0);
  CHECK(b.last.brake);
}

TEST_CASE("joint safety: a stop forgets the node's last u: after the reset only a new command moves the joint", "[joint-app]") {
  Bench b;
  const JointInputs in = at_torque(20.0);
  enable_at(b, in);
  for (int k = 0; k < 5; ++k) b.tick({b.command(30.0)}, in);
  REQUIRE(b.app.command_Nm() == TorqueQ::from_double(30.0));
  b.tick({b.control(ControlCommand::kStop)}, in);
  for (std::uint32_t k = 0; k < kDefaults.brake_engage_ticks; ++k) b.tick({b.command(50.0)}, in);
  REQUIRE(b.app.state() == JointState::kFault);
  for (int k = 0; k < 5; ++k) b.tick({b.command(50.0)}, in);  // ignored in fault too
  b.tick({b.control(ControlCommand::kReset)}, in);
  REQUIRE(b.app.state() == JointState::kReady);
  b.tick({b.control(ControlCommand::kEnable)}, in);  // no command since the reset
  REQUIRE(b.app.state() == JointState::kEnabled);
  CHECK(b.app.command_Nm().raw() == 0);  // from the held 20 Nm one step (33 Nm) toward 0, not toward 30 or 50
  b.tick({b.command(7.0)}, in);
  CHECK(b.app.command_Nm() == TorqueQ::from_double(7.0));
}

namespace {

enum class Event { kHeartbeat, kOtherVersion, kEnable, kDisable, kStop, kReset, kCommand };

const char* name(Event e) {
  switch (e) {
    case Event::kHeartbeat: return "heartbeat";
    case Event::kOtherVersion: return "heartbeat of another major version";
    case Event::kEnable: return "enable";
    case Event::kDisable: return "disable";
    case Event::kStop: return "stop";
    case Event::kReset: return "reset";
    case Event::kCommand: return "command";
  }
  return "?";
}

void reach(Bench& b, JointState s) {
  if (s == JointState::kBoot) return;
  if (s == JointState::kReady) {
    b.tick({b.heartbeat()});
    return;
  }
  b.to_enabled();
  if (s == JointState::kEnabled) return;
  b.tick({b.control(ControlCommand::kStop)});
  if (s == JointState::kSafeStop) return;
  for (std::uint32_t k = 0; k < kDefaults.brake_engage_ticks; ++k) b.tick();
}

CanFrame frame(Bench& b, Event e) {
  switch (e) {
    case Event::kHeartbeat: return b.heartbeat();
    case Event::kOtherVersion: return b.heartbeat(kVersionMajor + 1);
    case Event::kEnable: return b.control(ControlCommand::kEnable);
    case Event::kDisable: return b.control(ControlCommand::kDisable);
    case Event::kStop: return b.control(ControlCommand::kStop);
    case Event::kReset: return b.control(ControlCommand::kReset);
    case Event::kCommand: return b.command(1.0);
  }
  return {};
}

}  // namespace

TEST_CASE("joint safety: every transition of the state table, allowed and refused", "[joint-app]") {
  using S = JointState;
  using F = FaultCode;
  struct Row {
    S from;
    Event event;
    S to;
    F fault;
  };
  const Row table[] = {
      {S::kBoot, Event::kHeartbeat, S::kReady, F::kNone},
      {S::kBoot, Event::kOtherVersion, S::kSafeStop, F::kVersionMismatch},
      {S::kBoot, Event::kEnable, S::kBoot, F::kNone},
      {S::kBoot, Event::kDisable, S::kBoot, F::kNone},
      {S::kBoot, Event::kStop, S::kBoot, F::kNone},
      {S::kBoot, Event::kReset, S::kBoot, F::kNone},
      {S::kBoot, Event::kCommand, S::kBoot, F::kNone},
      {S::kReady, Event::kHeartbeat, S::kReady, F::kNone},
      {S::kReady, Event::kOtherVersion, S::kSafeStop, F::kVersionMismatch},
      {S::kReady, Event::kEnable, S::kEnabled, F::kNone},
      {S::kReady, Event::kDisable, S::kReady, F::kNone},
      {S::kReady, Event::kStop, S::kSafeStop, F::kNodeRequest},
      {S::kReady, Event::kReset, S::kReady, F::kNone},
      {S::kReady, Event::kCommand, S::kReady, F::kNone},
      {S::kEnabled, Event::kHeartbeat, S::kEnabled, F::kNone},
      {S::kEnabled, Event::kOtherVersion, S::kSafeStop, F::kVersionMismatch},
      {S::kEnabled, Event::kEnable, S::kEnabled, F::kNone},
      {S::kEnabled, Event::kDisable, S::kReady, F::kNone},
      {S::kEnabled, Event::kStop, S::kSafeStop, F::kNodeRequest},
      {S::kEnabled, Event::kReset, S::kEnabled, F::kNone},
      {S::kEnabled, Event::kCommand, S::kEnabled, F::kNone},
      {S::kSafeStop, Event::kHeartbeat, S::kSafeStop, F::kNodeRequest},
      {S::kSafeStop, Event::kOtherVersion, S::kSafeStop, F::kNodeRequest},
      {S::kSafeStop, Event::kEnable, S::kSafeStop, F::kNodeRequest},
      {S::kSafeStop, Event::kDisable, S::kSafeStop, F::kNodeRequest},
      {S::kSafeStop, Event::kStop, S::kSafeStop, F::kNodeRequest},
      {S::kSafeStop, Event::kReset, S::kSafeStop, F::kNodeRequest},
      {S::kSafeStop, Event::kCommand, S::kSafeStop, F::kNodeRequest},
      {S::kFault, Event::kHeartbeat, S::kFault, F::kNodeRequest},
      {S::kFault, Event::kOtherVersion, S::kFault, F::kNodeRequest},
      {S::kFault, Event::kEnable, S::kFault, F::kNodeRequest},
      {S::kFault, Event::kDisable, S::kFault, F::kNodeRequest},
      {S::kFault, Event::kStop, S::kFault, F::kNodeRequest},
      {S::kFault, Event::kReset, S::kReady, F::kNone},
      {S::kFault, Event::kCommand, S::kFault, F::kNodeRequest},
  };
  for (const Row& r : table) {
    INFO("from state " << static_cast<int>(r.from) << " on " << name(r.event));
    Bench b;
    reach(b, r.from);
    REQUIRE(b.app.state() == r.from);
    const int before = emergencies(b);
    b.tick({frame(b, r.event)});
    CHECK(b.app.state() == r.to);
    CHECK(b.app.fault() == r.fault);
    // One emergency frame exactly when the event started a safe stop.
    CHECK(emergencies(b) - before == (r.to == S::kSafeStop && r.from != S::kSafeStop ? 1 : 0));
    // The outputs of the state it is in: the motor runs only when enabled, the brake is off only then.
    CHECK(b.last.brake == (r.to != S::kEnabled));
    if (r.to == S::kBoot || r.to == S::kReady || r.to == S::kFault) CHECK(b.last.motor_torque_Nm.raw() == 0);
  }
}

TEST_CASE("joint safety: u is clamped at +-torque_limit and each step is at most torque_step_limit, up and down", "[joint-app]") {
  Bench b;
  b.to_enabled();
  const auto raw = [](int nm) { return static_cast<std::int32_t>(nm) * (1 << 21); };
  REQUIRE(fw::design_limits(kDefaults.params).torque_step_limit_Nm.raw() == raw(33));  // 99000 Nm/s at 3 kHz
  REQUIRE(fw::design_limits(kDefaults.params).torque_limit_Nm.raw() == raw(176));
  const int up[] = {33, 66, 99, 100, 100};
  for (const int u : up) {
    b.tick({b.command(100.0)});
    CHECK(b.app.command_Nm().raw() == raw(u));
  }
  const int down[] = {67, 34, 1, -32, -65, -98, -100, -100};
  for (const int u : down) {
    b.tick({b.command(-100.0)});
    CHECK(b.app.command_Nm().raw() == raw(u));
  }
  for (int k = 0; k < 10; ++k) b.tick({b.command(-500.0)});
  CHECK(b.app.command_Nm().raw() == -raw(176));
  for (int k = 0; k < 15; ++k) b.tick({b.command(500.0)});
  CHECK(b.app.command_Nm().raw() == raw(176));
}

TEST_CASE("joint safety: design_limits turns a set's limits into the fixed point the checks compare", "[joint-app]") {
  TorqueLoopParams p;
  p.joint_torque_limit_Nm = 100.0;
  p.torque_rate_limit_Nm_per_s = 60000.0;  // 20 Nm per tick at 3 kHz
  p.safe_stop_damping_Nms_per_rad = 12.5;
  p.speed_limit_rad_per_s = 2.0;
  p.torque_sensor_limit_Nm = 300.0;
  p.encoder_step_limit_rad = 0.001;
  p.residual_limit_Nm = 10.0;
  const fw::BoardLimits l = fw::design_limits(p);
  CHECK(l.torque_limit_Nm.raw() == 100 * (1 << 21));
  CHECK(l.torque_step_limit_Nm.raw() == 20 * (1 << 21));
  CHECK(l.safe_stop_damping_Nms_per_rad.value().raw() == 25 * (1 << 20));
  CHECK(l.checks.speed.lo == -2 * (1 << 15));
  CHECK(l.checks.speed.hi == 2 * (1 << 15));
  CHECK(l.checks.tau.hi == 300 * (1 << 21) - 1);  // at the limit: outside
  CHECK(l.checks.tau.lo == -(300 * (1 << 21) - 1));
  CHECK(l.checks.residual.hi == 10 * (1 << 21));  // above the limit: outside
  CHECK(l.checks.window_step == 4 * 1049);        // 0.001 rad = 1048.576 counts of Q3.20, x 4 ticks
  p.torque_sensor_limit_Nm = p.encoder_step_limit_rad = p.residual_limit_Nm = 0.0;  // off
  const fw::BoardLimits off = fw::design_limits(p);
  CHECK(off.checks.tau.lo == INT32_MIN);
  CHECK(off.checks.tau.hi == INT32_MAX);
  CHECK(off.checks.residual.lo == INT32_MIN);
  CHECK(off.checks.residual.hi == INT32_MAX);
  CHECK(off.checks.window_step == 0);
}

TEST_CASE("joint safety: the supervision limits are bus parameters: a committed set's clamp, rate limit, speed limit and damping take effect whole",
          "[joint-app]") {
  Bench b;
  b.tick({b.heartbeat()});
  const std::uint32_t crc_before = b.app.config_crc();
  // Staged field by field (binary32, as the node sends them), then one commit.
  b.tick({b.param(TorqueLoopField::kJointTorqueLimit, ParamOp::kStage, 50.0f)});
  b.tick({b.param(TorqueLoopField::kTorqueRateLimit, ParamOp::kStage, 30000.0f)});  // 10 Nm per tick at 3 kHz
  b.tick({b.param(TorqueLoopField::kSpeedLimit, ParamOp::kStage, 1.0f)});
  b.tick({b.param(TorqueLoopField::kSafeStopDamping, ParamOp::kStage, 8.0f)});
  b.tick({b.param(TorqueLoopField::kSpeedLimit, ParamOp::kCommit)});
  REQUIRE(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kApplied));
  CHECK(b.app.params().joint_torque_limit_Nm == 50.0);
  CHECK(b.app.config_crc() != crc_before);
  CHECK(b.app.config_crc() == params_record_crc(b.app.params()));
  b.tick({b.command(0.0), b.control(ControlCommand::kEnable)});
  REQUIRE(b.app.state() == JointState::kEnabled);
  const auto raw = [](int nm) { return static_cast<std::int32_t>(nm) * (1 << 21); };
  for (const int u : {10, 20, 30, 40, 50, 50}) {  // the new step and the new clamp (the old: 33 and 176 Nm)
    b.tick({b.command(100.0)});
    CHECK(b.app.command_Nm().raw() == raw(u));
  }
  // The new speed limit: 1 rad/s at the limit runs, one count past it stops.
  JointInputs at, past;
  at.theta_dot = ThetaDotWire::from_double(1.0);
  past.theta_dot = ThetaDotWire::from_raw(at.theta_dot.raw() + 1);
  for (std::uint32_t k = 0; k < 2 * fw::JointApp::kCheckTicks; ++k) b.tick({b.command(50.0)}, at);
  REQUIRE(b.app.state() == JointState::kEnabled);
  for (std::uint32_t k = 0; k < 2 * fw::JointApp::kCheckTicks; ++k) b.tick({b.command(50.0)}, past);
  CHECK(b.app.state() == JointState::kSafeStop);
  CHECK(b.app.fault() == FaultCode::kOverSpeed);
  // The safe stop damps with the new 8 Nms/rad: u = tau - 8 theta'.
  const JointInputs moving = past;
  b.tick({}, moving);
  const TorqueQ damping = fw::damping_torque(fw::DampingQ::from_double(8.0), moving.theta_dot);
  CHECK(b.last.motor_torque_Nm == loop_output(b.app.params(), moving.tau_Nm - damping, moving.tau_Nm));
}

TEST_CASE("joint safety: a supervision limit the rules refuse is refused by name on commit, and the set in force stays", "[joint-app]") {
  Bench b;
  b.tick({b.heartbeat()});
  const TorqueLoopParams before = b.app.params();
  struct Case {
    TorqueLoopField field;
    float value;
    ParamStatus status;
  };
  const Case cases[] = {
      {TorqueLoopField::kJointTorqueLimit, 0.0f, ParamStatus::kJointTorqueLimitOutOfRange},
      {TorqueLoopField::kJointTorqueLimit, 1000.5f, ParamStatus::kJointTorqueLimitOutOfRange},
      {TorqueLoopField::kTorqueRateLimit, -1.0f, ParamStatus::kTorqueRateLimitOutOfRange},
      {TorqueLoopField::kTorqueRateLimit, 3.0001e6f, ParamStatus::kTorqueRateLimitOutOfRange},  // > 1000 Nm per tick at 3 kHz
      {TorqueLoopField::kSpeedLimit, 0.0f, ParamStatus::kSpeedLimitOutOfRange},
      {TorqueLoopField::kSafeStopDamping, -0.5f, ParamStatus::kSafeStopDampingOutOfRange},
      {TorqueLoopField::kTorqueSensorLimit, -1.0f, ParamStatus::kCheckLimitOutOfRange},
      {TorqueLoopField::kEncoderStepLimit, 8.0f, ParamStatus::kCheckLimitOutOfRange},
      {TorqueLoopField::kResidualLimit, 1000.0f, ParamStatus::kCheckLimitOutOfRange},
      {TorqueLoopField::kResidualBandwidth, 3000.0f, ParamStatus::kResidualGainOutOfRange},
  };
  for (const Case& k : cases) {
    INFO(key_name(k.field) << " = " << k.value);
    b.tick({b.param(k.field, ParamOp::kStage, k.value)});
    b.tick({b.param(k.field, ParamOp::kCommit)});
    CHECK(b.last_ack().status == static_cast<std::uint8_t>(static_cast<int>(AckStatus::kInvalidBase) + static_cast<int>(k.status)));
    CHECK(std::memcmp(&b.app.params(), &before, sizeof before) == 0);
  }
}

namespace {

// Ticks with `in` and a command equal to its torque each tick; the fault of the stop, or kNone.
FaultCode run_checks(const fw::JointAppConfig& config, const JointInputs& enable, const JointInputs& in, int ticks) {
  Bench b(2, false, config);
  enable_at(b, enable);
  for (int k = 0; k < ticks && b.app.state() == JointState::kEnabled; ++k) b.tick({b.command(in.tau_Nm.to_double())}, in);
  return b.app.state() == JointState::kEnabled ? FaultCode::kNone : b.app.fault();
}

constexpr int kTicks = 4 * static_cast<int>(fw::JointApp::kCheckTicks);

// The scope statuses among a tick's frames (joint 2's).
std::vector<ScopeStatusMsg> scope_statuses(const fw::JointOutputs& out) {
  std::vector<ScopeStatusMsg> v;
  for (int i = 0; i < out.frame_count; ++i) {
    ScopeStatusMsg st;
    if (decode_scope_status(out.frames[i], 2, st) == DecodeStatus::kOk) v.push_back(st);
  }
  return v;
}

}  // namespace

TEST_CASE("joint safety: over-speed on both signs, at the limit not a fault, one count past it a stop", "[joint-app]") {
  const std::int32_t limit = ThetaDotWire::from_double(kDefaults.params.speed_limit_rad_per_s).raw();
  for (const int sign : {1, -1}) {
    INFO("sign " << sign);
    JointInputs at, past;
    at.theta_dot = ThetaDotWire::from_raw(sign * limit);
    past.theta_dot = ThetaDotWire::from_raw(sign * (limit + 1));
    CHECK(run_checks(kDefaults, JointInputs{}, at, kTicks) == FaultCode::kNone);
    CHECK(run_checks(kDefaults, JointInputs{}, past, kTicks) == FaultCode::kOverSpeed);
  }
}

TEST_CASE("joint safety: the smallest speed limit (one count) allows only standing still, and 0 or less is refused", "[joint-app]") {
  fw::JointAppConfig c;
  c.params.speed_limit_rad_per_s = ThetaDotWire::from_raw(1).to_double();  // exact in a double
  JointInputs still, one, forward, back;
  one.theta_dot = ThetaDotWire::from_raw(-1);
  forward.theta_dot = ThetaDotWire::from_raw(2);
  back.theta_dot = ThetaDotWire::from_raw(-2);
  CHECK(run_checks(c, still, still, kTicks) == FaultCode::kNone);
  CHECK(run_checks(c, still, one, kTicks) == FaultCode::kNone);
  CHECK(run_checks(c, still, forward, kTicks) == FaultCode::kOverSpeed);
  CHECK(run_checks(c, still, back, kTicks) == FaultCode::kOverSpeed);
  for (const double refused : {0.0, -1.0, 256.0}) {
    c.params.speed_limit_rad_per_s = refused;
    JointApp app;
    CHECK_FALSE(JointApp::create(c, app));
    CHECK(validate(c.params).status == ParamStatus::kSpeedLimitOutOfRange);
    CHECK(validate(c.params).field == TorqueLoopField::kSpeedLimit);
  }
}

TEST_CASE("joint safety: the torque sensor at either rail is a stop, one count inside is not", "[joint-app]") {
  fw::JointAppConfig c;
  c.params.torque_sensor_limit_Nm = 80.0;
  const std::int32_t limit = TorqueQ::from_double(80.0).raw();
  for (const int sign : {1, -1}) {
    INFO("sign " << sign);
    JointInputs inside, rail;
    inside.tau_Nm = TorqueQ::from_raw(sign * (limit - 1));
    rail.tau_Nm = TorqueQ::from_raw(sign * limit);
    CHECK(run_checks(c, inside, inside, kTicks) == FaultCode::kNone);
    CHECK(run_checks(c, inside, rail, kTicks) == FaultCode::kTorqueSensor);
  }
}

TEST_CASE("joint safety: an encoder jump either way is a stop, a step of exactly the window's limit is not", "[joint-app]") {
  fw::JointAppConfig c;
  c.params.encoder_step_limit_rad = 0.002;
  const std::int32_t window = ThetaWire::from_double(0.002).raw() * static_cast<std::int32_t>(fw::JointApp::kCheckTicks);
  for (const int sign : {1, -1}) {
    INFO("sign " << sign);
    JointInputs at, past;
    at.theta = ThetaWire::from_raw(sign * window);
    past.theta = ThetaWire::from_raw(sign * (window + 1));
    CHECK(run_checks(c, JointInputs{}, at, kTicks) == FaultCode::kNone);
    CHECK(run_checks(c, JointInputs{}, past, kTicks) == FaultCode::kEncoder);
  }
}

TEST_CASE("joint safety: an encoder jump across the whole input range is a stop either way: the difference neither overflows nor wraps",
          "[joint-app]") {
  // theta is an absolute position in 32 bits: differences of up to 2^32 - 1 counts. In 32-bit
  // arithmetic these overflowed (undefined), and end to end wrapped into a step of one count.
  fw::JointAppConfig c;
  c.params.encoder_step_limit_rad = 0.002;
  const std::int32_t window = ThetaWire::from_double(0.002).raw() * static_cast<std::int32_t>(fw::JointApp::kCheckTicks);
  constexpr std::int32_t kMin = INT32_MIN, kMax = INT32_MAX;
  struct Case {
    std::int32_t from, to;
    FaultCode expected;
  };
  const Case cases[] = {
      {kMin, kMax, FaultCode::kEncoder},  // end to end: 2^32 - 1 counts (wrapped: -1)
      {kMax, kMin, FaultCode::kEncoder},  // (wrapped: +1)
      {-1, kMax, FaultCode::kEncoder},    // 2^31 counts: one past the 32-bit range
      {1, kMin, FaultCode::kEncoder},     // -2^31 - 1 counts
      {kMax - window, kMax, FaultCode::kNone},  // at the range's ends, within the window
      {kMin + window, kMin, FaultCode::kNone},
      {kMax - window - 1, kMax, FaultCode::kEncoder},
      {kMin + window + 1, kMin, FaultCode::kEncoder},
  };
  for (const Case& k : cases) {
    INFO("theta " << k.from << " at the enable, " << k.to << " at the check");
    JointInputs from, to;
    from.theta = ThetaWire::from_raw(k.from);
    to.theta = ThetaWire::from_raw(k.to);
    CHECK(run_checks(c, from, to, kTicks) == k.expected);
  }
}

TEST_CASE("joint safety: the largest encoder step limit the rules accept keeps its window exact: at the window no stop, one count past it a stop",
          "[joint-app]") {
  // One count below 8 rad (theta's wire range, Q3.20): the window, 4 x (2^23 - 1) counts, is
  // compared in 64 bits; 8 rad itself is refused by name.
  fw::JointAppConfig c;
  c.params.encoder_step_limit_rad = ThetaWire::from_raw((1 << 23) - 1).to_double();  // exact in a double
  const std::int64_t window = 4 * ((std::int64_t{1} << 23) - 1);
  const std::int32_t low = -(1 << 24), high = static_cast<std::int32_t>(low + window);
  REQUIRE(std::int64_t{high} - low == window);
  for (const int sign : {1, -1}) {
    INFO("sign " << sign);
    JointInputs from, at, past;
    from.theta = ThetaWire::from_raw(sign > 0 ? low : high);
    at.theta = ThetaWire::from_raw(sign > 0 ? high : low);
    past.theta = ThetaWire::from_raw(sign > 0 ? high + 1 : low - 1);
    CHECK(run_checks(c, from, at, kTicks) == FaultCode::kNone);
    CHECK(run_checks(c, from, past, kTicks) == FaultCode::kEncoder);
  }
  c.params.encoder_step_limit_rad = 8.0;
  JointApp app;
  CHECK_FALSE(JointApp::create(c, app));
  CHECK(validate(c.params).status == ParamStatus::kCheckLimitOutOfRange);
  CHECK(validate(c.params).field == TorqueLoopField::kEncoderStepLimit);
}

TEST_CASE("joint safety: parameter writes are refused in a safe stop and in fault, and nothing is staged", "[joint-app]") {
  Bench b;
  reach(b, JointState::kSafeStop);
  b.tick({b.param(TorqueLoopField::kStiffness, ParamOp::kStage, 20000.0f)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kNotWhileEnabled));
  for (std::uint32_t k = 0; k < kDefaults.brake_engage_ticks; ++k) b.tick();
  REQUIRE(b.app.state() == JointState::kFault);
  b.tick({b.param(TorqueLoopField::kDamping, ParamOp::kStage, 1.0f)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kNotWhileEnabled));
  b.tick({b.param(TorqueLoopField::kDamping, ParamOp::kCommit)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kNotWhileEnabled));
  b.tick({b.control(ControlCommand::kReset)});
  REQUIRE(b.app.state() == JointState::kReady);
  b.tick({b.param(TorqueLoopField::kDamping, ParamOp::kCommit)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kNothingStaged));
  CHECK(b.app.params().stiffness_Nm_per_rad == TorqueLoopParams{}.stiffness_Nm_per_rad);
}

TEST_CASE("joint safety: a commit whose torque loop is in range but whose motor residual cannot hold is refused by name", "[joint-app]") {
  Bench b;
  b.tick({b.heartbeat()});
  // B = 100 kgm^2, B_theta = 2: a = 50 is inside the loop's range, but K_O B = 5000 Nms/rad
  // exceeds the residual's Q12.19 gain (4096): the set's rules name the residual's bandwidth.
  TorqueLoopParams wanted = b.app.params();
  wanted.motor_inertia_kgm2 = 100.0;
  wanted.desired_motor_inertia_kgm2 = 2.0;
  REQUIRE(validate(wanted).status == ParamStatus::kResidualGainOutOfRange);
  REQUIRE(validate(wanted).field == TorqueLoopField::kResidualBandwidth);
  wanted.residual_bandwidth_rad_per_s = 40.0;  // K_O B = 4000: the same set holds with a slower residual
  REQUIRE(validate(wanted).ok());
  const auto before = b.app.params();
  b.tick({b.param(TorqueLoopField::kMotorInertia, ParamOp::kStage, 100.0f)});
  b.tick({b.param(TorqueLoopField::kDesiredMotorInertia, ParamOp::kStage, 2.0f)});
  b.tick({b.param(TorqueLoopField::kMotorInertia, ParamOp::kCommit)});
  CHECK(b.last_ack().status ==
        static_cast<std::uint8_t>(static_cast<int>(AckStatus::kInvalidBase) + static_cast<int>(ParamStatus::kResidualGainOutOfRange)));
  const auto after = b.app.params();
  CHECK(std::memcmp(&before, &after, sizeof before) == 0);
}

TEST_CASE("joint safety: a reset resynchronizes every stream: a restarted node's counters are accepted at once", "[joint-app]") {
  Bench b;
  reach(b, JointState::kFault);
  b.tick({b.control(ControlCommand::kReset)});
  REQUIRE(b.app.state() == JointState::kReady);
  const std::uint32_t accepted = b.app.counts().accepted;
  b.command_counter = static_cast<std::uint8_t>(b.command_counter + 100);  // far from where the streams were
  b.control_counter = static_cast<std::uint8_t>(b.control_counter + 100);
  b.tick({b.command(3.0), b.control(ControlCommand::kEnable)});
  CHECK(b.app.counts().accepted == accepted + 2);
  CHECK(b.app.counts().total_rejected() == 0);
  CHECK(b.app.state() == JointState::kEnabled);
}

TEST_CASE("joint safety: each board sends its heartbeat every heartbeat_ticks at its own phase, with state and counter",
          "[joint-app]") {
  for (const int joint : {2, 7}) {
    INFO("joint " << joint);
    Bench b(joint);
    b.tick({b.heartbeat()});
    std::vector<std::uint32_t> ticks;  // counted as calls of tick() since create: the board's own clock is not trusted here
    std::vector<HeartbeatMsg> beats;
    for (std::uint32_t call = 2; call <= 900; ++call) {  // 3 beats for every joint's phase (at most 7 x 37 ticks)
      b.tick();
      for (int i = 0; i < b.last.frame_count; ++i) {
        HeartbeatMsg h;
        if (decode_joint_heartbeat(b.last.frames[i], joint, h) == DecodeStatus::kOk) {
          ticks.push_back(call);
          beats.push_back(h);
        }
      }
    }
    const std::uint32_t phase = static_cast<std::uint32_t>(joint) * (kDefaults.heartbeat_ticks / (kMaxJoints + 1));
    REQUIRE(ticks.size() == 3);
    for (std::size_t i = 0; i < ticks.size(); ++i) {
      CHECK(ticks[i] == phase + static_cast<std::uint32_t>(i) * kDefaults.heartbeat_ticks);
      CHECK(beats[i].counter == i);
      CHECK(beats[i].state == JointState::kReady);
      CHECK(beats[i].fault == FaultCode::kNone);
      CHECK(beats[i].version_major == kVersionMajor);
    }
  }
}

TEST_CASE("joint safety: create refuses every configuration outside its rules, at each boundary", "[joint-app]") {
  struct Case {
    const char* what;
    void (*edit)(fw::JointAppConfig&);
    bool accepted;
  };
  const Case cases[] = {
      {"joint 1", [](fw::JointAppConfig& c) { c.joint = 1; }, true},
      {"joint 0", [](fw::JointAppConfig& c) { c.joint = 0; }, false},
      {"joint 7", [](fw::JointAppConfig& c) { c.joint = kMaxJoints; }, true},
      {"joint 8", [](fw::JointAppConfig& c) { c.joint = kMaxJoints + 1; }, false},
      {"state period 1", [](fw::JointAppConfig& c) { c.state_period_ticks = 1; }, true},
      {"state period 0", [](fw::JointAppConfig& c) { c.state_period_ticks = 0; }, false},
      {"watchdog 1", [](fw::JointAppConfig& c) { c.watchdog_ticks = 1; }, true},
      {"watchdog 0", [](fw::JointAppConfig& c) { c.watchdog_ticks = 0; }, false},
      {"heartbeat 1", [](fw::JointAppConfig& c) { c.heartbeat_ticks = 1; }, true},
      {"heartbeat 0", [](fw::JointAppConfig& c) { c.heartbeat_ticks = 0; }, false},
      {"counter gap 0", [](fw::JointAppConfig& c) { c.max_counter_gap = 0; }, true},
      {"counter gap -1", [](fw::JointAppConfig& c) { c.max_counter_gap = -1; }, false},
      {"sync frames 1", [](fw::JointAppConfig& c) { c.counter_sync_frames = 1; }, true},
      {"sync frames 0", [](fw::JointAppConfig& c) { c.counter_sync_frames = 0; }, false},
      {"torque loop refused", [](fw::JointAppConfig& c) { c.params.stiffness_Nm_per_rad = 0.0; }, false},
      {"residual refused (K_O dt >= 1)", [](fw::JointAppConfig& c) { c.params.residual_bandwidth_rad_per_s = 3000.0; }, false},
      {"residual refused (K_O B too large)", [](fw::JointAppConfig& c) { c.params.residual_bandwidth_rad_per_s = 10000.0 / c.params.motor_inertia_kgm2; }, false},
      {"residual just inside (K_O dt < 1)", [](fw::JointAppConfig& c) { c.params.residual_bandwidth_rad_per_s = 2999.0; }, true},
  };
  for (const Case& k : cases) {
    INFO(k.what);
    fw::JointAppConfig c;
    k.edit(c);
    JointApp app;
    // A refused configuration leaves the app as it was: still the board it was (joint 5, say).
    fw::JointAppConfig before;
    before.joint = 5;
    REQUIRE(JointApp::create(before, app));
    CHECK(JointApp::create(c, app) == k.accepted);
    const int joint = k.accepted ? c.joint : 5;
    HeartbeatMsg h;
    const CanFrame hb = encode_node_heartbeat(h);
    bool own_state = false;
    for (int t = 0; t < 3; ++t) {  // a state period at most: the board's state frame, under its identifier
      const fw::JointOutputs out = app.tick(&hb, t == 0 ? 1 : 0, JointInputs{});
      for (int i = 0; i < out.frame_count; ++i) {
        StateMsg s;
        own_state = own_state || decode_state(out.frames[i], joint, s) == DecodeStatus::kOk;
      }
    }
    CHECK(app.state() == JointState::kReady);
    CHECK(own_state);
  }
}

TEST_CASE("joint safety: every setting of the configuration's lists is checked by create and carried by the config record", "[joint-app]") {
  // A setting added to kTickSettings or kCounterSettings travels: its least value is taken and one
  // below refused, and board_io's record carries a value of its own without touching another field.
  const auto record_of = [](const fw::JointAppConfig& c) {
    std::vector<std::uint8_t> bytes(fw::board_io::kConfigBytes);
    REQUIRE(fw::board_io::encode_config(c, bytes.data()) == fw::board_io::kConfigBytes);
    return bytes;
  };
  int checked = 0, mark = 1000;
  const auto check_setting = [&](const auto& t) {
    using T = std::remove_reference_t<decltype(fw::JointAppConfig{}.*t.member)>;
    INFO(t.name);
    JointApp app;
    fw::JointAppConfig c;
    c.*t.member = t.least;
    CHECK(JointApp::create(c, app));
    if (t.least > std::numeric_limits<T>::min()) {
      c.*t.member = static_cast<T>(t.least - 1);
      CHECK_FALSE(JointApp::create(c, app));
    }
    fw::JointAppConfig marked, back;
    marked.*t.member = static_cast<T>(++mark);
    REQUIRE(fw::board_io::decode_config(record_of(marked).data(), back));
    CHECK(back.*t.member == static_cast<T>(mark));
    back.*t.member = fw::JointAppConfig{}.*t.member;
    CHECK(record_of(back) == record_of(fw::JointAppConfig{}));  // nothing else moved
    ++checked;
  };
  for (const fw::TickSetting& t : fw::kTickSettings) check_setting(t);
  for (const fw::CounterSetting& t : fw::kCounterSettings) check_setting(t);
  CHECK(checked == 7);  // the board's five periods and two counter rules
}

TEST_CASE("joint safety: create on a used board starts it afresh: the same outputs as a new board", "[joint-app]") {
  // A board with other parameters, driven through a bus-off, a staging, a scope armed for the
  // enable, an enable with the encoder moving, a disable, and a command kept in ready...
  fw::JointAppConfig first;
  first.params.desired_motor_inertia_kgm2 = 0.2;
  Bench used(2, false, first);
  JointInputs moving = at_torque(3.0);
  moving.bus_off = true;
  for (int k = 0; k < 8; ++k) used.tick({}, moving);
  moving.bus_off = false;
  used.tick({used.heartbeat()}, moving);
  used.tick({used.param(TorqueLoopField::kStiffness, ParamOp::kStage, 123.0f)}, moving);
  used.tick({used.command(10.0), used.control(ControlCommand::kEnable)}, moving);
  for (int k = 0; k < 20; ++k) {
    moving.theta = ThetaWire::from_raw(moving.theta.raw() + 40);
    moving.theta_dot = ThetaDotWire::from_raw(300);
    moving.tau_Nm = TorqueQ::from_double(3.0 + 0.1 * k);
    // A capture started mid-run: its start state holds a previous tau and a tau' (not a reset estimator).
    std::vector<CanFrame> rx = {used.command(10.0)};
    if (k == 10) rx.push_back(encode_scope_request({ScopeOp::kArm, 8, ScopeTrigger::kNow, 0}, 2));
    used.tick(rx, moving);
  }
  REQUIRE(used.app.scope_phase() == ScopePhase::kComplete);
  used.tick({used.control(ControlCommand::kDisable), used.command(10.0)}, moving);
  REQUIRE(used.app.state() == JointState::kReady);
  std::vector<CanFrame> writes;  // eight acks in one tick: some dropped
  for (int k = 0; k < 8; ++k) writes.push_back(used.param(TorqueLoopField::kStiffness, ParamOp::kStage, 123.0f));
  used.tick(writes, moving);
  REQUIRE(used.app.frames_dropped() > 0);
  moving.bus_off = true;  // ends in a bus-off: a new board must count the next one
  for (int k = 0; k < 8; ++k) used.tick({}, moving);
  REQUIRE(used.app.bus_off_count() == 2);
  // ...created again, then run side by side with a new board on the same frames and inputs.
  fw::JointAppConfig c;
  c.joint = 2;
  c.params.torque_sensor_limit_Nm = 80.0;
  c.params.encoder_step_limit_rad = 0.002;
  c.params.residual_limit_Nm = 5.0;
  c.params.damping_Nms_per_rad = 25.0;  // neither the boot default nor the used board's
  REQUIRE(JointApp::create(c, used.app));
  Bench fresh(2, false, c);
  CHECK(std::memcmp(&used.app.params(), &c.params, sizeof(TorqueLoopParams)) == 0);
  CHECK(std::memcmp(&fresh.app.params(), &c.params, sizeof(TorqueLoopParams)) == 0);
  CHECK(used.app.frames_dropped() == 0);
  CHECK(used.app.bus_off_count() == 0);
  std::uint8_t hb = 0, ctl = 0, cmd = 0, prm = 0, scope = 0;
  bool first_status_seen = false;
  for (int k = 0; k < 1200; ++k) {
    std::vector<CanFrame> rx;
    if (k % 100 == 1) {
      HeartbeatMsg h;
      h.counter = hb++;
      rx.push_back(encode_node_heartbeat(h));
    }
    if (k == 3) rx.push_back(encode_scope_request({ScopeOp::kUpload, 1, ScopeTrigger::kNow, scope++}, 2));  // nothing captured
    if (k == 5) rx.push_back(encode_param_write({static_cast<std::uint8_t>(TorqueLoopField::kStiffness), ParamOp::kCommit, 0, prm++}, 2));
    if (k == 10) rx.push_back(encode_control({0, ControlCommand::kEnable, ctl++}));  // before any command: u from 0
    if (k == 20) rx.push_back(encode_scope_request({ScopeOp::kArm, 16, ScopeTrigger::kNow, scope++}, 2));
    if (k >= 12 && k % 3 == 0 && k < 900) {
      CommandMsg m;
      m.counter = cmd++;
      for (auto& u : m.u) u = TorqueWire::from_double(5.0 + 0.01 * k);
      rx.push_back(encode_command(m));
    }
    if (k == 1000) rx.push_back(encode_scope_request({ScopeOp::kUpload, 1, ScopeTrigger::kNow, scope++}, 2));
    JointInputs in = at_torque(4.0 + 0.002 * k);
    in.theta = ThetaWire::from_raw(5 * k);
    in.theta_dot = ThetaDotWire::from_raw(100);
    in.bus_off = k < 8 || (k >= 600 && k < 640);
    used.tick(rx, in);
    fresh.tick(rx, in);
    INFO("tick " << k);
    REQUIRE(used.app.state() == fresh.app.state());
    REQUIRE(used.app.command_Nm() == fresh.app.command_Nm());
    REQUIRE(used.last.motor_torque_Nm == fresh.last.motor_torque_Nm);
    REQUIRE(used.last.brake == fresh.last.brake);
    REQUIRE(used.last.frame_count == fresh.last.frame_count);
    for (int i = 0; i < used.last.frame_count; ++i) {
      REQUIRE(used.last.frames[i].id == fresh.last.frames[i].id);
      REQUIRE(std::memcmp(used.last.frames[i].data, fresh.last.frames[i].data, used.last.frames[i].len) == 0);
      ScopeStatusMsg st;
      if (!first_status_seen && decode_scope_status(fresh.last.frames[i], 2, st) == DecodeStatus::kOk) {
        first_status_seen = true;  // a new board's first status: nothing captured, counter 0, no start state
        CHECK(st.phase == ScopePhase::kIdle);
        CHECK(st.captured == 0);
        CHECK(st.counter == 0);
        CHECK_FALSE(st.has_previous);
      }
    }
  }
  CHECK(first_status_seen);
  CHECK(used.app.bus_off_count() == 2);  // the one at the start and the one at 600 ticks
  CHECK(fresh.app.bus_off_count() == 2);
  CHECK(used.app.frames_dropped() == fresh.app.frames_dropped());
}

TEST_CASE("joint safety: a tick with more frames to send than its slots keeps the first ones and counts the rest", "[joint-app]") {
  Bench b;
  b.tick({b.heartbeat()});
  std::vector<CanFrame> writes;
  for (int k = 0; k < 8; ++k) writes.push_back(b.param(TorqueLoopField::kStiffness, ParamOp::kStage, 1000.0f + static_cast<float>(k)));
  b.tick(writes);  // eight acks for six slots
  constexpr int kSlots = static_cast<int>(sizeof b.last.frames / sizeof b.last.frames[0]);
  CHECK(b.last.frame_count == kSlots);
  CHECK(b.app.frames_dropped() == 8 - kSlots);
  for (int i = 0; i < kSlots; ++i) {
    ParamAckMsg a;
    REQUIRE(decode_param_ack(b.last.frames[i], 2, a) == DecodeStatus::kOk);
    CHECK(a.counter == i);  // the first six, in order
  }
}

TEST_CASE("joint safety: a tick with more replies than slots still sends its emergency, state and heartbeat, and the heartbeat carries the drops",
          "[joint-app]") {
  // Joint 2's heartbeat falls on tick 74 (2 x 300 / 8 ticks into each 300); the state phase puts a
  // state frame on the same tick. Seven parameter writes and a stop arrive on it: seven acks, the
  // stop's emergency, the state (two halves on classic CAN) and the heartbeat, for six slots.
  constexpr std::uint32_t kBeatTick = 74;
  for (const bool classic : {false, true}) {
    for (const bool stop_first : {false, true}) {
      INFO((classic ? "classic" : "FD") << ", the stop " << (stop_first ? "before" : "after") << " the writes");
      fw::JointAppConfig c;
      c.state_phase_ticks = kBeatTick % c.state_period_ticks;
      Bench b(2, classic, c);
      b.tick({b.heartbeat()});
      while (b.app.now_ticks() < kBeatTick - 1) b.tick();
      REQUIRE(b.app.frames_dropped() == 0);
      std::vector<CanFrame> rx;
      if (stop_first) rx.push_back(b.control(ControlCommand::kStop));
      for (int k = 0; k < 7; ++k) rx.push_back(b.param(TorqueLoopField::kStiffness, ParamOp::kStage, 1000.0f + static_cast<float>(k)));
      if (!stop_first) rx.push_back(b.control(ControlCommand::kStop));
      b.tick(rx);
      REQUIRE(b.app.now_ticks() == kBeatTick);
      REQUIRE(b.app.state() == JointState::kSafeStop);
      const int states = classic ? 2 : 1;
      const int urgent = 1 + states + 1, acks_kept = fw::JointOutputs::kFrameSlots - urgent;
      CHECK(b.last.frame_count == fw::JointOutputs::kFrameSlots);
      CHECK(b.app.frames_dropped() == static_cast<std::uint32_t>(7 + urgent - fw::JointOutputs::kFrameSlots));
      // What went out, in order: the first acks, then emergency, state, heartbeat as emitted.
      std::vector<char> kinds;
      std::vector<int> ack_counters;
      JointHealth health{99999};
      for (int i = 0; i < b.last.frame_count; ++i) {
        const CanFrame& f = b.last.frames[i];
        EmergencyMsg e;
        ParamAckMsg a;
        StateMsg st;
        HeartbeatMsg h;
        if (decode_emergency(f, 2, e) == DecodeStatus::kOk) {
          kinds.push_back('E');
          CHECK(e.fault == FaultCode::kNodeRequest);
        } else if (decode_param_ack(f, 2, a) == DecodeStatus::kOk) {
          kinds.push_back('A');
          ack_counters.push_back(a.counter);
        } else if (decode_state(f, 2, st) == DecodeStatus::kOk || decode_state_a(f, 2, st) == DecodeStatus::kOk ||
                   decode_state_b(f, 2, st) == DecodeStatus::kOk) {
          kinds.push_back('S');
        } else if (decode_joint_heartbeat(f, 2, h, health) == DecodeStatus::kOk) {
          kinds.push_back('H');
          CHECK(h.state == JointState::kSafeStop);
        } else {
          kinds.push_back('?');
        }
      }
      const std::string sent(kinds.begin(), kinds.end());
      // Either order: the stop takes effect at the control interrupt's tick boundary, so its
      // emergency follows the replies the background wrote while it decoded the tick's frames.
      const std::string expected_urgent = std::string("E") + std::string(static_cast<std::size_t>(states), 'S') + "H";
      CHECK(sent == std::string(static_cast<std::size_t>(acks_kept), 'A') + expected_urgent);
      for (std::size_t i = 0; i < ack_counters.size(); ++i) CHECK(ack_counters[i] == static_cast<int>(i));  // the first ones kept
      CHECK(health.frames_dropped == b.app.frames_dropped());  // this tick's drops included
      // The next heartbeat still carries them (a count, not a per-tick figure).
      const std::uint32_t dropped = b.app.frames_dropped();
      while (b.app.now_ticks() < kBeatTick + c.heartbeat_ticks) b.tick();
      JointHealth next{0};
      HeartbeatMsg h;
      bool beat = false;
      for (int i = 0; i < b.last.frame_count; ++i) beat = beat || decode_joint_heartbeat(b.last.frames[i], 2, h, next) == DecodeStatus::kOk;
      REQUIRE(beat);
      CHECK(next.frames_dropped == dropped);
      CHECK(b.app.frames_dropped() == dropped);
    }
  }
}

TEST_CASE("joint safety: the dropped-frame count saturates at the heartbeat's 65535, never wraps", "[joint-app]") {
  fw::JointAppConfig c;
  c.joint = 2;
  c.heartbeat_ticks = 64;
  JointApp app;
  REQUIRE(JointApp::create(c, app));
  HeartbeatMsg nh;
  const CanFrame start = encode_node_heartbeat(nh);
  fw::JointOutputs out;
  app.tick(&start, 1, JointInputs{}, out);
  REQUIRE(app.state() == JointState::kReady);
  // Eight stage writes a tick: eight acks for six slots, two or more dropped every tick.
  std::vector<CanFrame> writes;
  for (int n = 0; n < 256; ++n) {
    writes.push_back(encode_param_write({static_cast<std::uint8_t>(TorqueLoopField::kStiffness), ParamOp::kStage, 0x447A0000u,
                                         static_cast<std::uint8_t>(n)}, 2));
  }
  std::uint32_t last_beat = 0, beats = 0, ticks = 0;
  const auto run = [&](std::uint32_t n) {
    for (std::uint32_t k = 0; k < n; ++k, ++ticks) {
      const std::uint32_t before = app.frames_dropped();
      CanFrame rx[8];
      for (int i = 0; i < 8; ++i) rx[i] = writes[(8 * ticks + static_cast<std::uint32_t>(i)) % 256];
      app.tick(rx, 8, JointInputs{}, out);
      REQUIRE(app.frames_dropped() >= before);  // never back to a small count
      REQUIRE(app.frames_dropped() <= kMaxFramesDropped);
      for (int i = 0; i < out.frame_count; ++i) {
        HeartbeatMsg h;
        JointHealth health;
        if (decode_joint_heartbeat(out.frames[i], 2, h, health) == DecodeStatus::kOk) {
          REQUIRE(health.frames_dropped >= last_beat);
          REQUIRE(health.frames_dropped == app.frames_dropped());
          last_beat = health.frames_dropped;
          ++beats;
        }
      }
    }
  };
  run(32768);  // at least 65536 drops
  CHECK(app.counts().total_rejected() == 0);
  CHECK(app.frames_dropped() == kMaxFramesDropped);
  run(1000);
  CHECK(app.frames_dropped() == kMaxFramesDropped);
  CHECK(beats > 500);
  CHECK(last_beat == kMaxFramesDropped);
}

TEST_CASE("joint safety: an abort and a commit each end the staging: a second commit finds nothing staged", "[joint-app]") {
  Bench b;
  b.tick({b.heartbeat()});
  const auto before = b.app.params();
  b.tick({b.param(TorqueLoopField::kDamping, ParamOp::kStage, 30.0f)});
  b.tick({b.param(TorqueLoopField::kDamping, ParamOp::kAbort)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kAborted));
  b.tick({b.param(TorqueLoopField::kDamping, ParamOp::kCommit)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kNothingStaged));
  const auto after_abort = b.app.params();
  CHECK(std::memcmp(&before, &after_abort, sizeof before) == 0);
  b.tick({b.param(TorqueLoopField::kDamping, ParamOp::kStage, 30.0f)});
  b.tick({b.param(TorqueLoopField::kDamping, ParamOp::kCommit)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kApplied));
  CHECK(b.app.params().damping_Nms_per_rad == 30.0);
  b.tick({b.param(TorqueLoopField::kDamping, ParamOp::kCommit)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kNothingStaged));
  // A new staging starts from the set in force (30), not from what an earlier staging left.
  b.tick({b.param(TorqueLoopField::kStiffness, ParamOp::kStage, 12000.0f)});
  b.tick({b.param(TorqueLoopField::kStiffness, ParamOp::kCommit)});
  CHECK(b.app.params().damping_Nms_per_rad == 30.0);
  CHECK(b.app.params().stiffness_Nm_per_rad == 12000.0);
}

TEST_CASE("joint safety: a committed set drives the loop and the residual exactly as a board created with it", "[joint-app]") {
  fw::JointAppConfig target;
  target.params.motor_inertia_kgm2 = 1.0;
  target.params.desired_motor_inertia_kgm2 = static_cast<double>(0.2f);  // the value a binary32 frame carries
  target.params.damping_Nms_per_rad = 30.0;
  Bench committed, created(2, false, target);
  committed.tick({committed.heartbeat()});
  committed.tick({committed.param(TorqueLoopField::kMotorInertia, ParamOp::kStage, 1.0f)});
  committed.tick({committed.param(TorqueLoopField::kDesiredMotorInertia, ParamOp::kStage, 0.2f)});
  committed.tick({committed.param(TorqueLoopField::kDamping, ParamOp::kStage, 30.0f)});
  committed.tick({committed.param(TorqueLoopField::kDamping, ParamOp::kCommit)});
  REQUIRE(committed.last_ack().status == static_cast<std::uint8_t>(AckStatus::kApplied));
  created.tick({created.heartbeat()});
  for (Bench* b : {&committed, &created}) b->tick({b->command(10.0), b->control(ControlCommand::kEnable)});
  bool residual_moved = false;
  for (int k = 0; k < 200; ++k) {
    JointInputs in = at_torque(2.0 + 0.05 * k);
    in.theta_dot = ThetaDotWire::from_double(0.3 * std::sin(0.05 * k));
    for (Bench* b : {&committed, &created}) b->tick({b->command(12.0)}, in);
    INFO("tick " << k);
    REQUIRE(committed.last.motor_torque_Nm == created.last.motor_torque_Nm);
    REQUIRE(committed.app.motor_residual_Nm() == created.app.motor_residual_Nm());
    residual_moved = residual_moved || committed.app.motor_residual_Nm().raw() != 0;
  }
  CHECK(residual_moved);
  // And not what the boot set gives: a = 5 there, 5 here too, but D differs (the tau' term).
  Bench boot_set;
  boot_set.to_enabled();
  JointInputs ramp = at_torque(0.0);
  for (int k = 0; k < 5; ++k) {
    ramp.tau_Nm = TorqueQ::from_double(0.5 * k);
    boot_set.tick({boot_set.command(0.0)}, ramp);
  }
  Bench ramped(2, false, target);
  ramped.to_enabled();
  for (int k = 0; k < 5; ++k) {
    ramp.tau_Nm = TorqueQ::from_double(0.5 * k);
    ramped.tick({ramped.command(0.0)}, ramp);
  }
  CHECK(boot_set.last.motor_torque_Nm != ramped.last.motor_torque_Nm);
}

TEST_CASE("joint safety: each board takes its own joint's u from the command", "[joint-app]") {
  for (int joint = 1; joint <= kMaxJoints; ++joint) {
    INFO("joint " << joint);
    Bench b(joint);
    b.to_enabled();
    CommandMsg m;
    m.counter = b.command_counter++;
    for (int j = 0; j < kMaxJoints; ++j) m.u[j] = TorqueWire::from_double(1.0 + j);  // joint j + 1: 1 + j Nm
    b.tick({encode_command(m)});
    CHECK(b.app.command_Nm() == TorqueQ::from_double(joint));
  }
}

TEST_CASE("joint safety: an enable after a disable starts the torque loop from rest, as on a new board", "[joint-app]") {
  Bench again, fresh;
  again.to_enabled();
  for (int k = 0; k < 20; ++k) again.tick({again.command(5.0)}, at_torque(0.5 * k));  // tau' far from 0
  again.tick({again.control(ControlCommand::kDisable)}, at_torque(10.0));
  again.tick({}, at_torque(10.0));
  fresh.tick({fresh.heartbeat()}, at_torque(10.0));
  for (Bench* b : {&again, &fresh}) b->tick({b->command(12.0), b->control(ControlCommand::kEnable)}, at_torque(20.0));
  REQUIRE(again.app.state() == JointState::kEnabled);
  for (int k = 0; k < 5; ++k) {
    for (Bench* b : {&again, &fresh}) b->tick({b->command(12.0)}, at_torque(20.0 + k));
    CHECK(again.last.motor_torque_Nm == fresh.last.motor_torque_Nm);
  }
}

TEST_CASE("joint safety: supervision runs on exactly every kCheckTicks-th tick of the board's clock", "[joint-app]") {
  for (std::uint32_t offset = 0; offset < 2 * fw::JointApp::kCheckTicks; ++offset) {
    INFO("over-speed from tick " << offset << " after the enable");
    Bench b;
    b.to_enabled();
    for (std::uint32_t k = 0; k < offset; ++k) b.tick({b.command(0.0)});
    JointInputs fast;
    fast.theta_dot = ThetaDotWire::from_double(5.0);
    const std::uint32_t from = b.app.now_ticks() + 1;
    const std::uint32_t expected = (from + fw::JointApp::kCheckTicks - 1) / fw::JointApp::kCheckTicks * fw::JointApp::kCheckTicks;
    while (b.app.state() == JointState::kEnabled && b.app.now_ticks() < from + 10) b.tick({b.command(0.0)}, fast);
    CHECK(b.app.fault() == FaultCode::kOverSpeed);
    CHECK(b.app.now_ticks() == expected);
  }
}

TEST_CASE("joint safety: a check set to 0 is off, one count above 0 is on", "[joint-app]") {
  // Off: the encoder moving, the torque at 900 Nm, the residual far from 0: no stop.
  JointInputs moving = at_torque(900.0);
  moving.theta = ThetaWire::from_double(1.0);
  CHECK(run_checks(kDefaults, at_torque(900.0), moving, kTicks) == FaultCode::kNone);
  // On at 1 count each: any reading at or past it stops the joint.
  fw::JointAppConfig tau_on;
  tau_on.params.torque_sensor_limit_Nm = TorqueQ::from_raw(1).to_double();  // exact in a double
  CHECK(run_checks(tau_on, JointInputs{}, at_torque(0.001), kTicks) == FaultCode::kTorqueSensor);
  fw::JointAppConfig encoder_on;
  encoder_on.params.encoder_step_limit_rad = ThetaWire::from_raw(1).to_double();
  JointInputs step;
  step.theta = ThetaWire::from_raw(static_cast<std::int32_t>(fw::JointApp::kCheckTicks) + 1);
  CHECK(run_checks(encoder_on, JointInputs{}, step, kTicks) == FaultCode::kEncoder);
  fw::JointAppConfig residual_on;
  residual_on.params.residual_limit_Nm = TorqueQ::from_raw(1).to_double();
  CHECK(run_checks(residual_on, at_torque(10.0), at_torque(11.0), kTicks) == FaultCode::kTorqueSensor);
}

TEST_CASE("joint safety: the motor residual's limit on both signs: exactly at it is no fault, one count inside it is", "[joint-app]") {
  // The residual after the first check, measured on a board with the check off; then boards
  // whose limit is exactly |r| (no stop at that check) and |r| - 1 count (a stop at it).
  for (const double offset_Nm : {8.0, -8.0}) {
    INFO("torque reading off by " << offset_Nm << " Nm");
    const auto first_check = [&](const fw::JointAppConfig& c, TorqueQ* r) {
      Bench b(2, false, c);
      enable_at(b, at_torque(30.0));
      const JointInputs off = at_torque(30.0 + offset_Nm);
      do {
        b.tick({b.command(30.0)}, off);
      } while (b.app.now_ticks() % fw::JointApp::kCheckTicks != 0);
      if (r != nullptr) *r = b.app.motor_residual_Nm();
      return b.app.state();
    };
    TorqueQ r;
    REQUIRE(first_check(kDefaults, &r) == JointState::kEnabled);
    REQUIRE(r.raw() != 0);
    CHECK((r.raw() > 0) == (offset_Nm > 0));  // the unexplained torque's sign
    fw::JointAppConfig at, inside;
    const std::int32_t magnitude = r.raw() > 0 ? r.raw() : -r.raw();
    at.params.residual_limit_Nm = TorqueQ::from_raw(magnitude).to_double();  // exact in a double
    inside.params.residual_limit_Nm = TorqueQ::from_raw(magnitude - 1).to_double();
    CHECK(first_check(at, nullptr) == JointState::kEnabled);
    CHECK(first_check(inside, nullptr) == JointState::kSafeStop);
  }
}

TEST_CASE("joint safety: a re-enable restarts the checks' window and the residual where the joint is now", "[joint-app]") {
  fw::JointAppConfig c;
  c.params.encoder_step_limit_rad = 0.002;
  c.params.residual_limit_Nm = 5.0;
  Bench again(2, false, c), fresh(2, false, c);
  JointInputs in = at_torque(10.0);
  in.theta_dot = ThetaDotWire::from_double(0.2);  // moving steadily from the enable on: nothing unexplained
  enable_at(again, in);
  for (int k = 0; k < 30; ++k) again.tick({again.command(10.0)}, in);
  REQUIRE(again.app.state() == JointState::kEnabled);
  again.tick({again.control(ControlCommand::kDisable)}, in);
  // Moved by hand while ready (motor off, brake released by the service switch): 50 mrad.
  JointInputs moved = at_torque(12.0);
  moved.theta = ThetaWire::from_double(0.05);
  moved.theta_dot = ThetaDotWire::from_double(-0.1);
  for (int k = 0; k < 7; ++k) again.tick({}, moved);
  fresh.tick({fresh.heartbeat()}, moved);
  while (fresh.app.now_ticks() < again.app.now_ticks()) fresh.tick({}, moved);  // the same clock phase
  for (Bench* b : {&again, &fresh}) b->tick({b->command(12.0), b->control(ControlCommand::kEnable)}, moved);
  for (int k = 0; k < 40; ++k) {
    for (Bench* b : {&again, &fresh}) b->tick({b->command(12.0)}, moved);
    INFO("tick " << k << " after the re-enable");
    REQUIRE(again.app.state() == JointState::kEnabled);
    REQUIRE(again.app.motor_residual_Nm() == fresh.app.motor_residual_Nm());
    REQUIRE(again.last.motor_torque_Nm == fresh.last.motor_torque_Nm);
  }
}

TEST_CASE("joint safety: the in-place tick starts each tick's outputs afresh", "[joint-app]") {
  Bench b;
  fw::JointOutputs out;
  const CanFrame hb = b.heartbeat();
  b.app.tick(&hb, 1, JointInputs{}, out);
  const CanFrame writes[] = {b.param(TorqueLoopField::kStiffness, ParamOp::kStage, 1.0f),
                             b.param(TorqueLoopField::kStiffness, ParamOp::kAbort)};
  b.app.tick(writes, 2, JointInputs{}, out);
  REQUIRE(out.frame_count >= 2);
  b.app.tick(nullptr, 0, JointInputs{}, out);  // tick 3: a state frame, nothing else
  CHECK(out.frame_count == 1);
  CHECK(out.brake);
  CHECK(out.motor_torque_Nm.raw() == 0);
  // Through enabled (brake off, torque on), a safe stop and the fault, on the same outputs.
  const CanFrame enable[] = {b.command(40.0), b.control(ControlCommand::kEnable)};
  b.app.tick(enable, 2, at_torque(40.0), out);
  REQUIRE(b.app.state() == JointState::kEnabled);
  CHECK_FALSE(out.brake);
  CHECK(out.motor_torque_Nm.raw() != 0);
  const CanFrame disable = b.control(ControlCommand::kDisable);
  b.app.tick(&disable, 1, at_torque(40.0), out);  // ready straight after enabled: brake on, motor off
  REQUIRE(b.app.state() == JointState::kReady);
  CHECK(out.brake);
  CHECK(out.motor_torque_Nm.raw() == 0);
  const CanFrame again[] = {b.command(40.0), b.control(ControlCommand::kEnable)};
  b.app.tick(again, 2, at_torque(40.0), out);
  REQUIRE(b.app.state() == JointState::kEnabled);
  const CanFrame stop = b.control(ControlCommand::kStop);
  b.app.tick(&stop, 1, at_torque(40.0), out);
  REQUIRE(b.app.state() == JointState::kSafeStop);
  CHECK(out.brake);
  CHECK(out.motor_torque_Nm.raw() != 0);  // the hold
  for (std::uint32_t k = 0; k < kDefaults.brake_engage_ticks; ++k) b.app.tick(nullptr, 0, at_torque(40.0), out);
  REQUIRE(b.app.state() == JointState::kFault);
  CHECK(out.brake);
  CHECK(out.motor_torque_Nm.raw() == 0);
}

TEST_CASE("joint safety: a scope capture records the loop's inputs and output and uploads them only when not enabled",
          "[joint-app]") {
  Bench b;
  enable_at(b, at_torque(1.0));
  std::uint8_t scope = 0;
  const auto request = [&](ScopeOp op, std::uint16_t ticks) { return encode_scope_request({op, ticks, ScopeTrigger::kNow, scope++}, 2); };
  const auto statuses = [&] { return scope_statuses(b.last); };
  b.tick({request(ScopeOp::kArm, 4), b.command(3.0)}, at_torque(1.5));
  auto st = statuses();
  REQUIRE(st.size() == 2);  // armed, then capturing in the same tick (trigger: now)
  CHECK(st[0].phase == ScopePhase::kArmed);
  CHECK(st[1].phase == ScopePhase::kCapturing);
  std::vector<ScopeRecord> seen = {{TorqueQ::from_double(1.5).raw(), b.app.command_Nm().raw(), b.last.motor_torque_Nm.raw()}};
  for (int k = 0; k < 3; ++k) {
    const TorqueQ tau = TorqueQ::from_double(2.0 + k);
    b.tick({b.command(3.0)}, at_torque(2.0 + k));
    seen.push_back({tau.raw(), b.app.command_Nm().raw(), b.last.motor_torque_Nm.raw()});
  }
  st = statuses();
  REQUIRE(st.size() == 1);
  CHECK(st[0].phase == ScopePhase::kComplete);
  CHECK(st[0].captured == 4);
  b.tick({request(ScopeOp::kUpload, 1), b.command(3.0)});
  st = statuses();
  REQUIRE(st.size() == 1);
  CHECK(st[0].phase == ScopePhase::kRefusedEnabled);
  b.tick({b.control(ControlCommand::kDisable)});
  b.tick({request(ScopeOp::kUpload, 1)});
  st = statuses();
  REQUIRE(st.size() == 1);
  CHECK(st[0].phase == ScopePhase::kComplete);
  ScopeDataMsg d;
  bool got = false;
  for (int i = 0; i < b.last.frame_count; ++i) got = got || decode_scope_data(b.last.frames[i], 2, d) == DecodeStatus::kOk;
  REQUIRE(got);
  CHECK(d.index == 0);
  for (int r = 0; r < 4; ++r) {
    INFO("record " << r);
    CHECK(d.records[r].tau_raw == seen[static_cast<std::size_t>(r)].tau_raw);
    CHECK(d.records[r].u_raw == seen[static_cast<std::size_t>(r)].u_raw);
    CHECK(d.records[r].tau_m_raw == seen[static_cast<std::size_t>(r)].tau_m_raw);
  }
  b.tick({request(ScopeOp::kAbort, 1)});
  st = statuses();
  REQUIRE(st.size() == 1);
  CHECK(st[0].phase == ScopePhase::kIdle);
  CHECK(st[0].captured == 0);
}

TEST_CASE("joint safety: state frames carry the readings, the state, the fault and a running counter, FD and classic", "[joint-app]") {
  for (const bool classic : {false, true}) {
    INFO((classic ? "classic" : "FD"));
    Bench b(2, classic);
    b.tick({b.heartbeat()});
    std::uint8_t expected_counter = 0;
    for (int k = 0; k < 12; ++k) {
      JointInputs in = at_torque(-3.25 + k);
      in.theta = ThetaWire::from_raw(-123456 + 1000 * k);
      in.theta_dot = ThetaDotWire::from_raw(7777 - 100 * k);
      if (k == 6) b.tick({b.control(ControlCommand::kStop)}, in);
      else b.tick({}, in);
      int halves = 0;
      for (int i = 0; i < b.last.frame_count; ++i) {
        StateMsg s;
        const CanFrame& f = b.last.frames[i];
        const bool a = classic && decode_state_a(f, 2, s) == DecodeStatus::kOk;
        const bool bb = classic && decode_state_b(f, 2, s) == DecodeStatus::kOk;
        const bool fd = !classic && decode_state(f, 2, s) == DecodeStatus::kOk;
        if (!(a || bb || fd)) continue;
        ++halves;
        CHECK(s.counter == expected_counter);
        if (a || fd) {
          CHECK(s.theta == in.theta);
          CHECK(s.theta_dot == in.theta_dot);
        }
        if (bb || fd) {
          CHECK(s.tau == fx::convert<kTorqueFrac>(in.tau_Nm));
          CHECK(s.state == b.app.state());
          CHECK(s.fault == b.app.fault());
        }
      }
      const bool due = b.app.now_ticks() % kDefaults.state_period_ticks == 0;
      CHECK(halves == (due ? (classic ? 2 : 1) : 0));
      if (due) ++expected_counter;
    }
    CHECK(expected_counter == 4);
  }
}

TEST_CASE("joint safety: a capture longer than a frame uploads in order, and ends when the loop stops", "[joint-app]") {
  Bench b;
  std::uint8_t scope = 0;
  const auto request = [&](ScopeOp op, std::uint16_t ticks) { return encode_scope_request({op, ticks, ScopeTrigger::kNow, scope++}, 2); };
  // Captures of 8 ticks (exactly two frames) and then 6 (the second frame half full, over the
  // first capture's records): the upload sends what was captured, nothing past it.
  for (const int ticks : {8, 6}) {
    INFO(ticks << " ticks captured");
    enable_at(b, at_torque(1.0));
    b.tick({request(ScopeOp::kArm, 16), b.command(2.0)}, at_torque(1.0 + 0.25 * ticks));
    std::vector<std::int32_t> taus = {TorqueQ::from_double(1.0 + 0.25 * ticks).raw()};
    for (int k = 1; k < ticks; ++k) {
      b.tick({b.command(2.0)}, at_torque(1.0 + k));
      taus.push_back(TorqueQ::from_double(1.0 + k).raw());
    }
    b.tick({b.control(ControlCommand::kDisable)});  // the loop stops: the capture ends
    ScopeStatusMsg st;
    bool ended = false;
    for (int i = 0; i < b.last.frame_count; ++i) ended = ended || decode_scope_status(b.last.frames[i], 2, st) == DecodeStatus::kOk;
    REQUIRE(ended);
    CHECK(st.phase == ScopePhase::kComplete);
    CHECK(st.captured == ticks);
    b.tick({request(ScopeOp::kUpload, 1)});
    std::vector<ScopeDataMsg> data;
    for (int t = 0; t < 4; ++t) {
      for (int i = 0; i < b.last.frame_count; ++i) {
        ScopeDataMsg d;
        if (decode_scope_data(b.last.frames[i], 2, d) == DecodeStatus::kOk) data.push_back(d);
      }
      b.tick();
    }
    REQUIRE(data.size() == 2);  // two frames of 4 records, then the upload is over
    for (std::size_t f = 0; f < data.size(); ++f) {
      CHECK(data[f].index == 4 * f);
      for (int r = 0; r < kScopeRecordsPerFrame; ++r) {
        const std::size_t k = 4 * f + static_cast<std::size_t>(r);
        CHECK(data[f].records[r].tau_raw == (k < taus.size() ? taus[k] : 0));
      }
    }
  }
}

TEST_CASE("joint safety: the heartbeat reports a latched fault", "[joint-app]") {
  Bench b;
  reach(b, JointState::kFault);
  HeartbeatMsg h;
  bool beat = false;
  for (std::uint32_t k = 0; k <= kDefaults.heartbeat_ticks && !beat; ++k) {
    b.tick();
    for (int i = 0; i < b.last.frame_count; ++i) beat = beat || decode_joint_heartbeat(b.last.frames[i], 2, h) == DecodeStatus::kOk;
  }
  REQUIRE(beat);
  CHECK(h.state == JointState::kFault);
  CHECK(h.fault == FaultCode::kNodeRequest);
}

TEST_CASE("motor residual design: every input outside its rule is refused", "[joint-app]") {
  fw::MotorResidualCoefficients c;
  CHECK(fw::design_motor_residual(50.0, 0.5, 3000.0, c));
  CHECK_FALSE(fw::design_motor_residual(0.0, 0.5, 3000.0, c));
  CHECK_FALSE(fw::design_motor_residual(-50.0, 0.5, 3000.0, c));
  CHECK_FALSE(fw::design_motor_residual(50.0, 0.0, 3000.0, c));
  CHECK_FALSE(fw::design_motor_residual(50.0, -0.5, 3000.0, c));
  CHECK_FALSE(fw::design_motor_residual(50.0, 0.5, 0.0, c));
  CHECK_FALSE(fw::design_motor_residual(50.0, 0.5, -3000.0, c));
  CHECK_FALSE(fw::design_motor_residual(3000.0, 0.5, 3000.0, c));  // K_O dt = 1
  CHECK(fw::design_motor_residual(2999.0, 0.001, 3000.0, c));
  CHECK_FALSE(fw::design_motor_residual(100.0, 41.0, 3000.0, c));  // K_O B = 4100 past Q12.19
  CHECK(fw::design_motor_residual(100.0, 40.0, 3000.0, c));
  CHECK(c.gain_inertia == fw::MomentumGainQ::from_double(4000.0));
  CHECK(c.gain_dt == fw::PoleQ::from_double(100.0 / 3000.0));
}

TEST_CASE("joint safety: an emergency frame carries the fault and the state the board entered", "[joint-app]") {
  Bench b;
  b.to_enabled();
  b.tick({b.control(ControlCommand::kStop)});
  int emergencies = 0;
  for (const CanFrame& f : b.sent) {
    EmergencyMsg e;
    if (decode_emergency(f, 2, e) != DecodeStatus::kOk) continue;
    ++emergencies;
    CHECK(e.fault == FaultCode::kNodeRequest);
    CHECK(e.state == JointState::kSafeStop);
  }
  CHECK(emergencies == 1);
}

TEST_CASE("joint safety: a command after two requests in one pass waits for both: after a reset it is kept", "[joint-app]") {
  Bench b;
  b.to_enabled();
  b.tick({b.control(ControlCommand::kStop)});
  for (std::uint32_t k = 0; k <= kDefaults.brake_engage_ticks; ++k) b.tick();
  REQUIRE(b.app.state() == JointState::kFault);
  // One pass: a scope arm, the reset, a command. The control interrupt takes one request a tick:
  // the command must not be taken (and dropped, the board being latched) before the reset.
  const CanFrame arm = encode_scope_request({ScopeOp::kArm, 4, ScopeTrigger::kEnable, 0}, 2);
  b.tick({arm, b.control(ControlCommand::kReset), b.command(5.0)});
  b.tick();
  REQUIRE(b.app.state() == JointState::kReady);
  b.tick({b.control(ControlCommand::kEnable)}, at_torque(5.0));
  REQUIRE(b.app.state() == JointState::kEnabled);
  CHECK(b.app.command_Nm().to_double() == Approx(5.0));  // the command sent with the reset, kept
}

TEST_CASE("joint safety: bus-off episodes are counted on the supervision's ticks only, in any state", "[joint-app]") {
  for (std::uint32_t phase = 0; phase < fw::JointApp::kCheckTicks; ++phase) {
    INFO("the bus-off tick's phase " << phase);
    Bench b;
    b.tick({b.heartbeat()});  // ready: no safe stop, only the count
    while (b.app.now_ticks() % fw::JointApp::kCheckTicks != (fw::JointApp::kCheckTicks - 1 + phase) % fw::JointApp::kCheckTicks) b.tick();
    JointInputs off;
    off.bus_off = true;
    b.tick({}, off);  // one tick of bus-off, at now % kCheckTicks == phase
    REQUIRE(b.app.now_ticks() % fw::JointApp::kCheckTicks == phase);
    for (int k = 0; k < 8; ++k) b.tick();
    // A real bus-off lasts its recovery, longer than the checks' period; a one-tick one is seen only on a check tick.
    CHECK(b.app.bus_off_count() == (phase == 0 ? 1u : 0u));
  }
}

TEST_CASE("joint safety: after an abort the board has nothing to upload, and an upload's header carries the capture's start state",
          "[joint-app]") {
  Bench b;
  enable_at(b, at_torque(1.0));
  std::uint8_t scope = 0;
  const auto request = [&](ScopeOp op) { return encode_scope_request({op, 4, ScopeTrigger::kNow, scope++}, 2); };
  const auto statuses = [&] { return scope_statuses(b.last); };
  for (int k = 0; k < 5; ++k) b.tick({b.command(3.0)}, at_torque(1.0 + 0.5 * k));  // the tau' estimator away from rest
  b.tick({request(ScopeOp::kArm), b.command(3.0)}, at_torque(4.0));
  auto st = statuses();
  REQUIRE(st.size() == 2);
  REQUIRE(st[1].phase == ScopePhase::kCapturing);
  const ScopeStatusMsg start = st[1];  // the estimator's state at the capture's start
  CHECK((start.has_previous && start.tau_dot_raw != 0));
  for (int k = 0; k < 3; ++k) b.tick({b.command(3.0)}, at_torque(4.0 + k));
  b.tick({b.control(ControlCommand::kDisable)});
  b.tick({request(ScopeOp::kUpload)});
  st = statuses();
  REQUIRE(st.size() == 1);
  CHECK(st[0].phase == ScopePhase::kComplete);
  CHECK(st[0].previous_tau_raw == start.previous_tau_raw);
  CHECK(st[0].tau_dot_raw == start.tau_dot_raw);
  CHECK(st[0].has_previous == start.has_previous);
  for (int k = 0; k < 3; ++k) b.tick();
  b.tick({request(ScopeOp::kAbort)});
  b.tick({request(ScopeOp::kUpload)});
  st = statuses();
  REQUIRE(st.size() == 1);
  CHECK(st[0].phase == ScopePhase::kIdle);  // nothing to upload after the abort
  for (int i = 0; i < b.last.frame_count; ++i) {
    ScopeDataMsg d;
    CHECK(decode_scope_data(b.last.frames[i], 2, d) != DecodeStatus::kOk);
  }
}
