#include "flex/firmware/joint_app.hpp"

#include <cstddef>

namespace flex::fw {

bool JointApp::create(const JointAppConfig& config, JointApp& app) {
  if (config.joint < 1 || config.joint > protocol::kMaxJoints) return false;
  for (const TickSetting& t : kTickSettings) {
    if (config.*t.member < t.least) return false;
  }
  for (const CounterSetting& t : kCounterSettings) {
    if (config.*t.member < t.least) return false;
  }
  TorqueLoopCoefficients c;
  if (!design_torque_loop(config.params, c).ok()) return false;
  MotorResidualCoefficients rc;
  if (!design_motor_residual(config.params.residual_bandwidth_rad_per_s, config.params.motor_inertia_kgm2, config.params.rate_hz, rc)) {
    return false;
  }
  const BoardLimits limits = design_limits(config.params);
  // In place, part by part: a JointApp holds the scope's buffer (3 KiB), too large for a
  // temporary on the board's 2 KiB stack budget.
  app.channels_.clear();
  app.control_.reset(config, c, rc, limits);
  app.background_.reset(config, limits.torque_limit_Nm);
  return true;
}

// The header and the payload, as whole words from the frame's start, nothing past len (a command:
// 7 words of 18): the decoders read no byte past len.
bool JointApp::receive(const protocol::CanFrame& f) {
  constexpr int kHeaderBytes = static_cast<int>(sizeof(protocol::CanFrame) - sizeof(protocol::CanFrame::data)) - 1;  // id, len, fd, brs
  static_assert(sizeof(protocol::CanFrame) % 4 == 0 && alignof(protocol::CanFrame) == 4, "copied as words");
  static_assert(offsetof(protocol::CanFrame, data) == kHeaderBytes, "the payload right after the header");
  return channels_.rx.push_with([&](protocol::CanFrame& d) {
    const int len = f.len <= protocol::kMaxPayload ? f.len : protocol::kMaxPayload;
    const int words = (kHeaderBytes + len + 3) / 4;  // <= sizeof(CanFrame) / 4
    const auto* from = reinterpret_cast<const unsigned char*>(&f);
    auto* to = reinterpret_cast<unsigned char*>(&d);
    for (int i = 0; i < words; ++i) __builtin_memcpy(to + 4 * i, from + 4 * i, 4);
  });
}

JointOutputs JointApp::tick(const protocol::CanFrame* received, int count, const JointInputs& in) {
  JointOutputs out;
  tick(received, count, in, out);
  return out;
}

void JointApp::tick(const protocol::CanFrame* received, int count, const JointInputs& in, JointOutputs& out) {
  // The frames as they arrive on a board: the background drains the ring whenever it fills (a
  // tick's frames may outnumber the ring: every frame on the bus reaches every board). A ring it
  // cannot drain (its request queue full) counts the frame lost.
  for (int i = 0; i < count; ++i) {
    if (channels_.rx.full()) background_receive();
    receive(received[i]);
  }
  background_receive();
  const MotorOutputs m = control_tick(in);
  background_after_tick();
  out.motor_torque_Nm = m.motor_torque_Nm;
  out.brake = m.brake;
  TxQueue& tx = transmit_queue();
  out.frame_count = tx.size();  // the frames beyond the count are stale: not cleared (the tick's budget)
  for (int i = 0; i < out.frame_count; ++i) out.frames[i] = tx.at(i);
  tx.clear();
}

}  // namespace flex::fw
