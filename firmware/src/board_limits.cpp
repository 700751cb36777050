#include "flex/firmware/board_limits.hpp"

#include "flex/firmware/supervisor.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::fw {

namespace {

// |raw| above limit is outside.
RawBounds within(std::int32_t limit) { return {static_cast<std::int32_t>(-std::int64_t{limit}), limit}; }

// |raw| at or above limit is outside; a limit of 0 is off.
RawBounds below(std::int32_t limit) {
  if (limit <= 0) return {};
  return {static_cast<std::int32_t>(1 - std::int64_t{limit}), limit - 1};
}

// |raw| above limit is outside; a limit of 0 is off.
RawBounds within_if_set(std::int32_t limit) { return limit > 0 ? within(limit) : RawBounds{}; }

}  // namespace

BoardLimits design_limits(const TorqueLoopParams& p) {
  BoardLimits l;
  l.torque_limit_Nm = TorqueQ::from_double(p.joint_torque_limit_Nm);
  l.torque_step_limit_Nm = TorqueQ::from_double(p.torque_rate_limit_Nm_per_s / p.rate_hz);
  l.safe_stop_damping_Nms_per_rad = DampingQ::from_double(p.safe_stop_damping_Nms_per_rad);
  l.checks.speed = within(protocol::ThetaDotWire::from_double(p.speed_limit_rad_per_s).raw());
  l.checks.tau = below(TorqueQ::from_double(p.torque_sensor_limit_Nm).raw());
  l.checks.residual = within_if_set(TorqueQ::from_double(p.residual_limit_Nm).raw());
  l.checks.window_step = static_cast<std::int64_t>(protocol::ThetaWire::from_double(p.encoder_step_limit_rad).raw()) * Supervisor::kCheckTicks;  // exact
  return l;
}

}  // namespace flex::fw
