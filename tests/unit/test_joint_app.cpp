// The joint board's application: states, watchdog, safe reaction, parameters, limits, frames.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "flex/firmware/joint_app.hpp"
#include "joint_bench.hpp"

using namespace flex;
using namespace flex::protocol;
using fw::JointApp;
using fw::JointInputs;
using fw::TorqueQ;

using namespace joint_bench;

TEST_CASE("joint app: boot waits for the node's heartbeat, another major version is a fault", "[joint-app]") {
  Bench b;
  for (int i = 0; i < 10; ++i) b.tick();
  CHECK(b.app.state() == JointState::kBoot);
  CHECK(b.last.brake);
  b.tick({b.heartbeat()});
  CHECK(b.app.state() == JointState::kReady);

  Bench other;
  other.tick({other.heartbeat(kVersionMajor + 1)});
  CHECK(other.app.fault() == FaultCode::kVersionMismatch);
  CHECK(other.app.state() == JointState::kSafeStop);
}

TEST_CASE("joint app: ready keeps the motor off, enabled follows u through the torque loop", "[joint-app]") {
  Bench b;
  b.tick({b.heartbeat()});
  b.tick({b.command(12.0)});
  CHECK(b.last.motor_torque_Nm.raw() == 0);
  CHECK(b.last.brake);
  b.tick({b.command(12.0), b.control(ControlCommand::kEnable)}, at_torque(12.0));
  REQUIRE(b.app.state() == JointState::kEnabled);
  CHECK_FALSE(b.last.brake);
  for (int i = 0; i < 6; ++i) b.tick({b.command(12.0)}, at_torque(12.0));
  CHECK(b.last.motor_torque_Nm.to_double() == Approx(12.0).margin(1e-3));  // tau = u: tau_m = u
  b.tick({b.control(ControlCommand::kDisable)});
  CHECK(b.app.state() == JointState::kReady);
  CHECK(b.last.brake);
}

TEST_CASE("joint app: the watchdog, fed only by valid commands, stops the joint, the fault latches", "[joint-app]") {
  Bench b;
  b.to_enabled();
  for (int i = 0; i < 300; ++i) b.tick(i % 3 == 0 ? std::vector<CanFrame>{b.command(5.0)} : std::vector<CanFrame>{}, at_torque(5.0));
  CHECK(b.app.state() == JointState::kEnabled);
  SECTION("a silent node") {
    int ticks = 0;
    while (b.app.state() == JointState::kEnabled && ticks < 100) {
      b.tick({}, at_torque(5.0));
      ++ticks;
    }
    CHECK(ticks <= 10);  // 3 ms at 3 kHz after the last command
    CHECK(b.app.state() == JointState::kSafeStop);
    CHECK(b.app.fault() == FaultCode::kCommandTimeout);
    CHECK(b.last.brake);
    // The last u held while the brake engages (here tau = u: the motor torque stays ~5 Nm).
    CHECK(b.last.motor_torque_Nm.to_double() == Approx(5.0).margin(0.05));
    EmergencyMsg e;
    bool emergency = false;
    for (const auto& f : b.sent) emergency = emergency || decode_emergency(f, 2, e) == DecodeStatus::kOk;
    CHECK(emergency);
    CHECK(e.fault == FaultCode::kCommandTimeout);
    for (int i = 0; i < 60; ++i) b.tick({}, at_torque(5.0));
    CHECK(b.app.state() == JointState::kFault);
    CHECK(b.last.motor_torque_Nm.raw() == 0);
    // Commands that resume do not move anything, nor does an enable, until a reset.
    for (int i = 0; i < 30; ++i) b.tick({b.command(5.0)}, at_torque(5.0));
    b.tick({b.control(ControlCommand::kEnable)});
    CHECK(b.app.state() == JointState::kFault);
    CHECK(b.last.motor_torque_Nm.raw() == 0);
    b.tick({b.control(ControlCommand::kReset)});
    CHECK(b.app.state() == JointState::kReady);
    CHECK(b.app.fault() == FaultCode::kNone);
    b.tick({b.command(5.0), b.control(ControlCommand::kEnable)}, at_torque(5.0));
    CHECK(b.app.state() == JointState::kEnabled);
  }
  SECTION("commands that arrive but fail their check do not feed it") {
    for (int i = 0; i < 30 && b.app.state() == JointState::kEnabled; ++i) {
      CanFrame bad = b.command(5.0);
      bad.data[3] ^= 0x10;  // a bit error the bus did not catch
      b.tick({bad}, at_torque(5.0));
    }
    CHECK(b.app.fault() == FaultCode::kCommandTimeout);
    CHECK(b.app.counts().rejected[static_cast<int>(DecodeStatus::kBadCrc)] > 0);
  }
  SECTION("a repeated command (a stuck sender) does not feed it either") {
    const CanFrame same = b.command(5.0);
    for (int i = 0; i < 30 && b.app.state() == JointState::kEnabled; ++i) b.tick({same}, at_torque(5.0));
    CHECK(b.app.fault() == FaultCode::kCommandTimeout);
  }
}

// Ticks with `in` (and a command each tick) until the board leaves enabled; how many it took.
int ticks_to_stop(Bench& b, const JointInputs& in, int max_ticks) {
  for (int k = 1; k <= max_ticks; ++k) {
    b.tick({b.command(in.tau_Nm.to_double())}, in);
    if (b.app.state() != JointState::kEnabled) return k;
  }
  return -1;
}

TEST_CASE("joint app: over-speed is a safe stop within one supervision period", "[joint-app]") {
  Bench b;
  b.to_enabled();
  JointInputs fast;
  fast.theta_dot = ThetaDotWire::from_double(5.0);
  const int ticks = ticks_to_stop(b, fast, 10);
  CHECK(ticks >= 1);
  CHECK(ticks <= static_cast<int>(JointApp::kCheckTicks));
  CHECK(b.app.fault() == FaultCode::kOverSpeed);
}

namespace {

fw::JointAppConfig supervised() {
  fw::JointAppConfig c;
  c.params.torque_sensor_limit_Nm = 80.0;
  c.params.encoder_step_limit_rad = 0.002;
  c.params.residual_limit_Nm = 5.0;
  return c;
}

}  // namespace

TEST_CASE("joint app: sensor checks stay quiet on plausible readings", "[joint-app]") {
  Bench b(2, false, supervised());
  b.to_enabled();
  // Holding 30 Nm with u = tau: tau_m = tau, nothing unexplained; encoder creeping 1 count a tick.
  JointInputs in = at_torque(30.0);
  for (int k = 0; k < 3000; ++k) {
    in.theta = ThetaWire::from_raw(in.theta.raw() + 10);
    b.tick({b.command(30.0)}, in);
  }
  CHECK(b.app.state() == JointState::kEnabled);
  CHECK(std::abs(b.app.motor_residual_Nm().to_double()) < 0.01);
}

TEST_CASE("joint app: a torque sensor at full scale is a safe stop (kTorqueSensor)", "[joint-app]") {
  Bench b(2, false, supervised());
  b.to_enabled();
  for (int k = 0; k < 8; ++k) b.tick({b.command(30.0)}, at_torque(30.0));
  const int ticks = ticks_to_stop(b, at_torque(80.0), 10);
  CHECK(ticks >= 1);
  CHECK(ticks <= static_cast<int>(JointApp::kCheckTicks));
  CHECK(b.app.fault() == FaultCode::kTorqueSensor);
  CHECK(b.last.brake);
}

TEST_CASE("joint app: an encoder jump is a safe stop (kEncoder)", "[joint-app]") {
  Bench b(2, false, supervised());
  b.to_enabled();
  JointInputs in;
  for (int k = 0; k < 8; ++k) b.tick({b.command(0.0)}, in);
  in.theta = ThetaWire::from_double(0.05);  // 50 mrad in one tick
  const int ticks = ticks_to_stop(b, in, 10);
  CHECK(ticks >= 1);
  CHECK(ticks <= static_cast<int>(JointApp::kCheckTicks));
  CHECK(b.app.fault() == FaultCode::kEncoder);
}

TEST_CASE("joint app: the motor residual catches a torque offset the motor does not feel", "[joint-app]") {
  Bench b(2, false, supervised());
  b.to_enabled();
  for (int k = 0; k < 30; ++k) b.tick({b.command(30.0)}, at_torque(30.0));
  // The reading jumps by 8 Nm, the motor does not move (theta' = 0): tau_m - tau = -a 8 Nm is
  // unexplained, r -> a 8 Nm (a = B / B_theta = 2 here) with bandwidth K_O = 50 1/s, past 5 Nm
  // after -ln(1 - 5 / 16) / 50 = 7.5 ms (23 ticks at 3 kHz), within a check period of that.
  const double a = b.app.params().motor_inertia_kgm2 / b.app.params().desired_motor_inertia_kgm2;
  const double expected_s = -std::log(1.0 - 5.0 / (a * 8.0)) / 50.0;
  JointInputs jumped = at_torque(38.0);
  int ticks = 0;
  for (ticks = 1; ticks <= 300 && b.app.state() == JointState::kEnabled; ++ticks) b.tick({b.command(30.0)}, jumped);
  INFO("expected after " << expected_s * 3000.0 << " ticks");
  CHECK(b.app.fault() == FaultCode::kTorqueSensor);
  CHECK(std::abs(ticks - expected_s * 3000.0) <= 2.0 * JointApp::kCheckTicks);
}

TEST_CASE("joint app: bus-off is a safe stop (kBusOff) and each episode is counted once", "[joint-app]") {
  Bench b(2, false, supervised());
  b.to_enabled();
  JointInputs off;
  off.bus_off = true;
  const int ticks = ticks_to_stop(b, off, 10);
  CHECK(ticks >= 1);
  CHECK(ticks <= static_cast<int>(JointApp::kCheckTicks));
  CHECK(b.app.fault() == FaultCode::kBusOff);
  for (int k = 0; k < 20; ++k) b.tick({}, off);
  CHECK(b.app.bus_off_count() == 1);
  for (int k = 0; k < 20; ++k) b.tick({}, JointInputs{});
  for (int k = 0; k < 20; ++k) b.tick({}, off);
  CHECK(b.app.bus_off_count() == 2);
  CHECK(b.app.state() == JointState::kFault);  // latched until a reset
}

TEST_CASE("joint app: u is clamped and rate limited", "[joint-app]") {
  Bench b;
  b.to_enabled();
  b.tick({b.command(500.0)}, at_torque(0.0));
  // First tick after enable: u moves at most one step (33 Nm) from zero; with tau = 0 the loop
  // gives tau_m = a u, a = B / B_theta.
  const double a = b.app.params().motor_inertia_kgm2 / b.app.params().desired_motor_inertia_kgm2;
  CHECK(b.last.motor_torque_Nm.to_double() == Approx(a * 33.0).margin(1e-3));
  for (int i = 0; i < 30; ++i) b.tick({b.command(500.0)}, at_torque(176.0));
  CHECK(b.last.motor_torque_Nm.to_double() == Approx(176.0).margin(1e-3));  // the clamp, with tau = u
}

TEST_CASE("joint app: parameter sets are staged, validated whole and applied at once", "[joint-app]") {
  Bench b;
  b.tick({b.heartbeat()});
  const double before = b.app.params().desired_motor_inertia_kgm2;
  b.tick({b.param(TorqueLoopField::kDesiredMotorInertia, ParamOp::kStage, 0.2f)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kStaged));
  CHECK(b.app.params().desired_motor_inertia_kgm2 == before);  // nothing applied yet
  b.tick({b.param(TorqueLoopField::kDesiredMotorInertia, ParamOp::kCommit)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kApplied));
  CHECK(b.app.params().desired_motor_inertia_kgm2 == Approx(0.2));

  // A set that fails validation is refused whole, with the reason; nothing changes.
  b.tick({b.param(TorqueLoopField::kStiffness, ParamOp::kStage, 20000.0f)});
  b.tick({b.param(TorqueLoopField::kDesiredMotorInertia, ParamOp::kStage, -1.0f)});
  b.tick({b.param(TorqueLoopField::kDesiredMotorInertia, ParamOp::kCommit)});
  CHECK(b.last_ack().status ==
        static_cast<std::uint8_t>(static_cast<int>(AckStatus::kInvalidBase) + static_cast<int>(ParamStatus::kDesiredMotorInertiaNotPositive)));
  CHECK(b.app.params().stiffness_Nm_per_rad == 10000.0);
  CHECK(b.app.params().desired_motor_inertia_kgm2 == Approx(0.2));

  b.tick({b.param(TorqueLoopField::kNone, ParamOp::kStage, 1.0f)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kUnknownParam));
  b.tick({b.param(TorqueLoopField::kStiffness, ParamOp::kAbort)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kAborted));
  b.tick({b.param(TorqueLoopField::kStiffness, ParamOp::kCommit)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kNothingStaged));

  b.tick({b.command(0.0), b.control(ControlCommand::kEnable)});
  REQUIRE(b.app.state() == JointState::kEnabled);
  b.tick({b.param(TorqueLoopField::kStiffness, ParamOp::kStage, 20000.0f)});
  CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kNotWhileEnabled));
}

TEST_CASE("joint app: every rule of a parameter set over CAN is checked, a refused set leaves the loop as it was",
          "[joint-app]") {
  struct Rule {
    TorqueLoopField field;
    float value;
    ParamStatus status;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Rule rules[] = {
      {TorqueLoopField::kStiffness, nan, ParamStatus::kNotFinite},
      {TorqueLoopField::kRate, 500.0f, ParamStatus::kRateOutOfRange},
      {TorqueLoopField::kMotorInertia, 0.0f, ParamStatus::kMotorInertiaNotPositive},
      {TorqueLoopField::kDesiredMotorInertia, -0.1f, ParamStatus::kDesiredMotorInertiaNotPositive},
      {TorqueLoopField::kStiffness, -1.0f, ParamStatus::kStiffnessNotPositive},
      {TorqueLoopField::kDamping, -1.0f, ParamStatus::kDampingNegative},
      {TorqueLoopField::kTorqueDerivativeGain, -1.0f, ParamStatus::kTorqueDerivativeGainNegative},
      {TorqueLoopField::kCutoff, 0.0f, ParamStatus::kCutoffNotPositive},
      {TorqueLoopField::kCutoff, 2000.0f, ParamStatus::kCutoffTooHigh},
      {TorqueLoopField::kMotorTorqueLimit, 5000.0f, ParamStatus::kTorqueLimitOutOfRange},
  };
  for (const Rule& r : rules) {
    INFO("field " << static_cast<int>(r.field) << " = " << r.value);
    Bench b, untouched;
    b.tick({b.heartbeat()});
    untouched.tick({untouched.heartbeat()});
    const auto before = b.app.params();
    b.tick({b.param(r.field, ParamOp::kStage, r.value)});
    b.tick({b.param(r.field, ParamOp::kCommit)});
    if (r.status == ParamStatus::kNotFinite) {
      // A NaN never reaches the set: the frame's decoder refuses it (layout: kNotFinite), and the
      // commit finds nothing staged.
      CHECK(b.app.counts().total_rejected() == 1);
      CHECK(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kNothingStaged));
    } else {
      CHECK(b.last_ack().status == static_cast<std::uint8_t>(static_cast<int>(AckStatus::kInvalidBase) + static_cast<int>(r.status)));
    }
    const auto after = b.app.params();
    CHECK(std::memcmp(&before, &after, sizeof before) == 0);  // the previous set, bit for bit
    // And the loop runs on it: the same torques as a board that never saw the set.
    b.tick({b.command(0.0), b.control(ControlCommand::kEnable)});
    untouched.tick({untouched.command(0.0), untouched.control(ControlCommand::kEnable)});
    for (int k = 0; k < 30; ++k) {
      const JointInputs in = at_torque(5.0 + 0.1 * k);
      b.tick({b.command(10.0)}, in);
      untouched.tick({untouched.command(10.0)}, in);
      CHECK(b.last.motor_torque_Nm == untouched.last.motor_torque_Nm);
    }
  }
}

TEST_CASE("joint app: one state frame per node cycle, classic as two halves", "[joint-app]") {
  for (const bool classic : {false, true}) {
    Bench b(2, classic);
    b.tick({b.heartbeat()});
    b.sent.clear();
    for (int i = 0; i < 30; ++i) b.tick();
    int states = 0;
    for (const auto& f : b.sent) {
      StateMsg s;
      if (classic ? decode_state_b(f, 2, s) == DecodeStatus::kOk : decode_state(f, 2, s) == DecodeStatus::kOk) {
        ++states;
        CHECK(s.state == JointState::kReady);
      }
    }
    CHECK(states == 10);
  }
}

TEST_CASE("joint app: a bad configuration is refused", "[joint-app]") {
  fw::JointAppConfig c;
  JointApp app;
  c.joint = 0;
  CHECK_FALSE(JointApp::create(c, app));
  c.joint = 2;
  c.params.desired_motor_inertia_kgm2 = -1;
  CHECK_FALSE(JointApp::create(c, app));
}

TEST_CASE("joint app: enable is bumpless: u starts from the torque the joint carries", "[joint-app]") {
  Bench b;
  b.tick({b.heartbeat()});
  b.tick({b.command(40.0)}, at_torque(40.0));
  b.tick({b.control(ControlCommand::kEnable)}, at_torque(40.0));
  REQUIRE(b.app.state() == JointState::kEnabled);
  CHECK(b.app.command_Nm().to_double() == Approx(40.0).margin(0.02));  // not stepping up from 0
}
