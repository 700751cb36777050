// A joint board on the bench for the unit tests: frames built with running counters, every
// frame the board sent kept.
#pragma once

#include <catch2/catch.hpp>
#include <cstring>
#include <vector>

#include "flex/firmware/joint_app.hpp"

namespace joint_bench {

using namespace flex;
using namespace flex::protocol;
using fw::JointApp;
using fw::JointInputs;
using fw::TorqueQ;

struct Bench {
  JointApp app;
  std::uint8_t command_counter = 0, control_counter = 0, heartbeat_counter = 0, param_counter = 0;
  std::vector<CanFrame> sent;  // everything the board emitted
  fw::JointOutputs last;

  explicit Bench(int joint = 2, bool classic = false, const fw::JointAppConfig& base = {}) {
    fw::JointAppConfig c = base;
    c.joint = joint;
    c.classic = classic;
    REQUIRE(JointApp::create(c, app));
  }
  void tick(std::vector<CanFrame> rx = {}, JointInputs in = {}) {
    last = app.tick(rx.data(), static_cast<int>(rx.size()), in);
    for (int i = 0; i < last.frame_count; ++i) sent.push_back(last.frames[i]);
  }
  CanFrame heartbeat(std::uint8_t major = kVersionMajor) {
    HeartbeatMsg h;
    h.version_major = major;
    h.state = JointState::kReady;
    h.counter = heartbeat_counter++;
    return encode_node_heartbeat(h);
  }
  CanFrame control(ControlCommand c, std::uint8_t target = 0) { return encode_control({target, c, control_counter++}); }
  CanFrame command(double u_Nm) {
    CommandMsg m;
    m.counter = command_counter++;
    for (auto& u : m.u) u = TorqueWire::from_double(u_Nm);
    return encode_command(m);
  }
  CanFrame param(TorqueLoopField f, ParamOp op, float value = 0.0f) {
    std::uint32_t bits;
    std::memcpy(&bits, &value, 4);
    return encode_param_write({static_cast<std::uint8_t>(f), op, bits, param_counter++}, 2);
  }
  void to_enabled() {
    tick({heartbeat()});
    REQUIRE(app.state() == JointState::kReady);
    tick({command(0.0), control(ControlCommand::kEnable)});
    REQUIRE(app.state() == JointState::kEnabled);
  }
  // The last acknowledgement the board sent.
  ParamAckMsg last_ack() {
    for (auto it = sent.rbegin(); it != sent.rend(); ++it) {
      ParamAckMsg a;
      if (decode_param_ack(*it, 2, a) == DecodeStatus::kOk) return a;
    }
    FAIL("no ack");
    return {};
  }
};

inline JointInputs at_torque(double tau_Nm) {
  JointInputs in;
  in.tau_Nm = TorqueQ::from_double(tau_Nm);
  return in;
}


}  // namespace joint_bench
