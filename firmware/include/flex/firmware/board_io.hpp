// The joint board's run over recorded inputs, the same code on the host and on the M4: the
// bit-exact test feeds both the same files and compares what they write.
//
// Files (little-endian), each a byte stream:
//   config   "FJB4", then the JointAppConfig (kConfigBytes; doubles as IEEE-754 bits): the joint,
//            classic, every field of kTorqueLoopFields, kTickSettings (u32), kCounterSettings (i32)
//   sensors  per tick: theta, theta_dot, tau raw (3 x i32), u8 flags (bit 0: bus-off)
//   can_rx   per tick: u8 frame count, then that many frame records (flex/protocol/frame_record.hpp)
//   motor    per tick (written): i32 motor torque raw, u8 brake, u8 state, u8 fault, u8 0
//   can_tx   per tick (written): u8 frame count, then the frame records the board sent
// A Source has `int read(std::uint8_t* out, int n)` (bytes read), a Sink `bool write(const
// std::uint8_t*, int n)`; on the M4 they are semihosting files, on the host stdio files. The CAN
// port on the can_rx and can_tx streams is hal::FileCanPort (flex/hal/file_can_port.hpp): run()
// takes any port with receive(deliver), end_tick(queue) and a protocol::FrameStreamStatus status().
#pragma once

#include <cstdint>

#include "flex/firmware/joint_app.hpp"
#include "flex/protocol/frame_record.hpp"

namespace flex::fw::board_io {

inline constexpr std::uint8_t kConfigMagic[4] = {'F', 'J', 'B', '4'};
inline constexpr int kConfigBytes = 4 + 4 + 1 + 8 * kTorqueLoopFieldCount +
                                    4 * static_cast<int>(sizeof kTickSettings / sizeof kTickSettings[0]) +
                                    4 * static_cast<int>(sizeof kCounterSettings / sizeof kCounterSettings[0]);
inline constexpr int kMaxFramesPerTick = protocol::kMaxFrameRecordsPerTick;
inline constexpr int kSensorBytes = 13;
inline constexpr int kMotorBytes = 8;

int encode_config(const JointAppConfig& c, std::uint8_t* out);  // -> kConfigBytes
bool decode_config(const std::uint8_t* in, JointAppConfig& c);    // false: not a config record

enum class RunStatus : std::uint8_t { kOk, kBadConfig, kRefusedConfig, kBadFrame, kTooManyFrames, kTruncated, kWriteFailed };

// A frame-record stream's status (the port's) as the run's.
constexpr RunStatus run_status(protocol::FrameStreamStatus s) {
  switch (s) {
    case protocol::FrameStreamStatus::kOk: return RunStatus::kOk;
    case protocol::FrameStreamStatus::kTruncated: return RunStatus::kTruncated;
    case protocol::FrameStreamStatus::kTooManyFrames: return RunStatus::kTooManyFrames;
    case protocol::FrameStreamStatus::kBadFrame: return RunStatus::kBadFrame;
    case protocol::FrameStreamStatus::kWriteFailed: return RunStatus::kWriteFailed;
  }
  return RunStatus::kBadFrame;
}

inline std::int32_t get_i32(const std::uint8_t* p) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                                   (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24));
}
inline void put_i32(std::int32_t v, std::uint8_t* p) {
  const auto u = static_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((u >> (8 * i)) & 0xFFu);
}

// One tick's sensors record (kSensorBytes).
inline void encode_inputs(const JointInputs& in, std::uint8_t* out) {
  put_i32(in.theta.raw(), out);
  put_i32(in.theta_dot.raw(), out + 4);
  put_i32(in.tau_Nm.raw(), out + 8);
  out[12] = in.bus_off ? 1 : 0;
}
// False: a flags byte this version does not know.
inline bool decode_inputs(const std::uint8_t* s, JointInputs& in) {
  if (s[12] > 1) return false;
  in.theta = protocol::ThetaWire::from_raw(get_i32(s));
  in.theta_dot = protocol::ThetaDotWire::from_raw(get_i32(s + 4));
  in.tau_Nm = TorqueQ::from_raw(get_i32(s + 8));
  in.bus_off = s[12] == 1;
  return true;
}

template <typename Sink>
bool write_frames(Sink& sink, const protocol::CanFrame* frames, int count) {
  const auto n = static_cast<std::uint8_t>(count);
  if (!sink.write(&n, 1)) return false;
  for (int i = 0; i < count; ++i) {
    std::uint8_t record[protocol::kMaxFrameRecordBytes];
    if (!sink.write(record, protocol::encode_frame_record(frames[i], record))) return false;
  }
  return true;
}

// One motor record (kMotorBytes).
inline void encode_motor(const MotorOutputs& m, const JointApp& app, std::uint8_t* out) {
  put_i32(m.motor_torque_Nm.raw(), out);
  out[4] = m.brake ? 1 : 0;
  out[5] = static_cast<std::uint8_t>(app.state());
  out[6] = static_cast<std::uint8_t>(app.fault());
  out[7] = 0;
}

// Runs the board over the streams until the sensors end, its contexts in the fixed order of a
// tick (JointApp::tick); wait() is called before the control tick. ticks_run counts the ticks.
template <typename Config, typename Sensors, typename Port, typename Motor, typename Wait>
RunStatus run(Config& config, Sensors& sensors, Port& port, Motor& motor, Wait&& wait, JointApp& app,
              std::uint32_t& ticks_run) {
  ticks_run = 0;
  std::uint8_t record[kConfigBytes];
  JointAppConfig c;
  if (config.read(record, kConfigBytes) != kConfigBytes || !decode_config(record, c)) return RunStatus::kBadConfig;
  if (!JointApp::create(c, app)) return RunStatus::kRefusedConfig;
  for (;;) {
    std::uint8_t s[kSensorBytes];
    const int got = sensors.read(s, kSensorBytes);
    if (got == 0) return RunStatus::kOk;
    if (got != kSensorBytes) return RunStatus::kTruncated;
    JointInputs in;
    if (!decode_inputs(s, in)) return RunStatus::kBadFrame;
    if (port.receive([&](const protocol::CanFrame& f) { app.receive(f); }) < 0) return run_status(port.status());  // a full ring counts a frame lost
    app.background_receive();
    wait();
    const MotorOutputs out = app.control_tick(in);
    app.background_after_tick();
    std::uint8_t m[kMotorBytes];
    encode_motor(out, app, m);
    if (!motor.write(m, kMotorBytes)) return RunStatus::kWriteFailed;
    if (!port.end_tick(app.transmit_queue())) return RunStatus::kWriteFailed;
    ++ticks_run;
  }
}

}  // namespace flex::fw::board_io
