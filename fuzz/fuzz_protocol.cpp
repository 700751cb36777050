// Fuzz target: the protocol's decoders and the joint board's frame handling. The input is a
// stream of frames (identifier, length, flags, payload bytes taken from the input as they come),
// fed to every decoder, to the node's and a board's inbox, and tick by tick to a joint-board
// application that is first brought to enabled (so that commands, controls, parameter and scope
// frames all reach a live state machine). Properties checked besides "no crash": an accepted
// command or state re-encodes to the same bytes; the cyclic frames' fast path and the table path
// agree (codec_paths.hpp); the motor torque never exceeds its limit; every safe stop sends its
// emergency and the heartbeat carries the dropped-frame count. The sensor readings come from the
// input too, theta over its whole 32 bits.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "codec_paths.hpp"
#include "flex/firmware/joint_app.hpp"
#include "flex/protocol/codec.hpp"
#include "flex/protocol/joint_heartbeat.hpp"
#include "flex/protocol/messages.hpp"

using namespace flex;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

bool same(const protocol::CanFrame& a, const protocol::CanFrame& b) {
  if (a.id != b.id || a.len != b.len || a.fd != b.fd) return false;
  for (int i = 0; i < a.len; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

constexpr int kLengths[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};

// Four payload bytes as a 32-bit reading, little-endian: any value, both ends of the range included.
std::int32_t reading(const std::uint8_t* p) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                                   (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24));
}

bool sent(const fw::JointOutputs& out, bool (*is)(const protocol::CanFrame&)) {
  for (int i = 0; i < out.frame_count; ++i) {
    if (is(out.frames[i])) return true;
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fw::JointAppConfig config;
  config.joint = 3;
  // The sensor and bus supervision on, as on the robot (robot::board_config's order).
  config.params.torque_sensor_limit_Nm = 300.0;
  config.params.encoder_step_limit_rad = 0.002;
  config.params.residual_limit_Nm = 17.6;
  fw::JointApp app;
  require(fw::JointApp::create(config, app));
  // Enable the board first (heartbeat, command, enable): the fuzzed frames then meet every state.
  protocol::HeartbeatMsg hb;
  protocol::CommandMsg cmd;
  const protocol::CanFrame start[3] = {protocol::encode_node_heartbeat(hb), protocol::encode_command(cmd),
                                       protocol::encode_control({0, protocol::ControlCommand::kEnable, 0})};
  fw::JointInputs in;
  fw::JointOutputs out;
  app.tick(start, 3, in, out);
  protocol::JointInbox joint_inbox(3, false);
  protocol::NodeInbox node_inbox(7, false), classic_inbox(7, true);
  std::size_t pos = 0;
  protocol::CanFrame frames[4];
  int pending = 0;
  while (pos + 4 <= size) {
    protocol::CanFrame f;
    f.id = (static_cast<std::uint32_t>(data[pos]) | (static_cast<std::uint32_t>(data[pos + 1]) << 8)) & 0x7FFu;
    f.fd = (data[pos + 3] & 1u) != 0;
    f.brs = f.fd && (data[pos + 3] & 2u) != 0;
    const int len = kLengths[data[pos + 2] & 15u];
    f.len = static_cast<std::uint8_t>(f.fd ? len : (len > 8 ? 8 : len));
    pos += 4;
    for (int i = 0; i < f.len && pos < size; ++i) f.data[i] = data[pos++];
    fuzz_paths::compare_codec_paths(f);  // every frame's compiled-in path against the table path
    // Every decoder, for every joint.
    for (int j = 1; j <= protocol::kMaxJoints; ++j) {
      protocol::StateMsg s;
      if (protocol::decode_state(f, j, s) == protocol::DecodeStatus::kOk) require(same(protocol::encode_state(s, j), f));
      protocol::EmergencyMsg e;
      protocol::decode_emergency(f, j, e);
      protocol::ParamWriteMsg p;
      protocol::decode_param_write(f, j, p);
      protocol::ParamAckMsg a;
      protocol::decode_param_ack(f, j, a);
      protocol::HeartbeatMsg h;
      protocol::decode_joint_heartbeat(f, j, h);
      protocol::decode_state_a(f, j, s);
      protocol::decode_state_b(f, j, s);
      protocol::ScopeRequestMsg sr;
      protocol::decode_scope_request(f, j, sr);
      protocol::ScopeStatusMsg ss;
      protocol::decode_scope_status(f, j, ss);
      protocol::ScopeDataMsg sd;
      protocol::decode_scope_data(f, j, sd);
    }
    protocol::CommandMsg c;
    if (protocol::decode_command(f, c) == protocol::DecodeStatus::kOk) require(same(protocol::encode_command(c), f));
    for (int g = 1; g <= 3; ++g) protocol::decode_command_part(f, g, c);
    protocol::ControlMsg ctl;
    protocol::decode_control(f, ctl);
    protocol::HeartbeatMsg nh;
    protocol::decode_node_heartbeat(f, nh);
    joint_inbox.receive(f);
    node_inbox.receive(f);
    classic_inbox.receive(f);
    // The board: up to 4 frames per tick, the sensor values from the input too.
    frames[pending++] = f;
    if (pending == 4 || pos + 4 > size) {
      in.tau_Nm = fw::TorqueQ::from_raw(static_cast<std::int32_t>(f.data[0]) << 14);
      in.theta_dot = protocol::ThetaDotWire::from_raw(static_cast<std::int32_t>(f.data[1]) - 128);
      // theta near 0 (the encoder check mostly passes, the rest of the board runs on), or with bit
      // 6 of byte 3 anywhere in its 32 bits (the check's difference at the range's ends).
      in.theta = protocol::ThetaWire::from_raw((f.data[3] & 0x40u) != 0 ? reading(f.data + 4) : static_cast<std::int32_t>(f.data[2]) << 8);
      in.bus_off = (f.data[3] & 0x80u) != 0;
      const protocol::JointState before = app.state();
      const std::uint32_t dropped = app.frames_dropped();
      app.tick(frames, pending, in, out);
      pending = 0;
      const std::int32_t limit = fw::TorqueQ::from_double(config.params.motor_torque_limit_Nm).raw();
      require(out.motor_torque_Nm.raw() <= limit && out.motor_torque_Nm.raw() >= -limit);
      require(out.frame_count >= 0 && out.frame_count <= fw::JointOutputs::kFrameSlots);
      // Every safe stop entered sends its emergency, however many replies the tick had; drops are
      // counted, saturated, never lost from the count, and the heartbeat carries that count.
      if (before != protocol::JointState::kSafeStop && app.state() == protocol::JointState::kSafeStop) {
        require(sent(out, [](const protocol::CanFrame& x) {
          protocol::EmergencyMsg e;
          return protocol::decode_emergency(x, 3, e) == protocol::DecodeStatus::kOk;
        }));
      }
      require(app.frames_dropped() >= dropped && app.frames_dropped() <= protocol::kMaxFramesDropped);
      for (int i = 0; i < out.frame_count; ++i) {
        protocol::HeartbeatMsg h;
        protocol::JointHealth health;
        if (protocol::decode_joint_heartbeat(out.frames[i], 3, h, health) == protocol::DecodeStatus::kOk) {
          require(health.frames_dropped == app.frames_dropped());
        }
      }
    }
  }
  return 0;
}
