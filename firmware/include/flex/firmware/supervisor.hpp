// The supervision of an enabled board (control interrupt): bus-off, the encoder's motion,
// over-speed, the torque sensor's range and the motor residual (motor_residual.hpp), checked every
// kCheckTicks ticks over the window since the last check (the control interrupt's budget is per
// tick). Started at enable (the motor was off until then).
#pragma once

#include <cstdint>

#include "flex/firmware/board_channels.hpp"
#include "flex/firmware/board_limits.hpp"
#include "flex/firmware/motor_residual.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::fw {

class Supervisor {
 public:
  static constexpr std::uint32_t kCheckTicks = 4;  // supervision period (a power of two)
  static_assert(kCheckTicks <= static_cast<std::uint32_t>(MotorResidual::kMaxTicks), "the residual's sum must not overflow");

  void reset(const SupervisorBounds& bounds, const MotorResidualCoefficients& residual);
  // A committed set's checks and residual (the motor is off: nothing of the running check is kept).
  void set_limits(const SupervisorBounds& bounds, const MotorResidualCoefficients& residual) {
    bounds_ = bounds;
    residual_ = MotorResidual(residual);
  }

  static bool check_due(std::uint32_t now) { return (now & (kCheckTicks - 1)) == 0; }
  // Every check tick, in every state: counts bus-off events (rising edges).
  void track_bus_off(bool bus_off) {
    if (bus_off && !was_bus_off_) ++bus_off_count_;
    was_bus_off_ = bus_off;
  }
  void start(const JointInputs& in, std::uint32_t now);             // at enable
  void accumulate(TorqueQ motor_torque_Nm, TorqueQ tau_Nm) { residual_.accumulate(motor_torque_Nm, tau_Nm); }
  protocol::FaultCode check(const JointInputs& in, std::uint32_t now);  // on check ticks while enabled

  std::uint32_t bus_off_count() const { return bus_off_count_; }
  TorqueQ residual_Nm() const { return residual_.value(); }

 private:
  SupervisorBounds bounds_{};  // design_limits (board_limits.hpp)
  MotorResidual residual_{};
  protocol::ThetaWire window_theta_{};  // theta at the start of the window
  std::uint32_t window_start_ = 0;      // the tick of the last check (or of the enable)
  bool was_bus_off_ = false;
  std::uint32_t bus_off_count_ = 0;
};

// Every check tick of the control interrupt: inline, into its tick.
inline protocol::FaultCode Supervisor::check(const JointInputs& in, std::uint32_t now) {
  if (in.bus_off) return protocol::FaultCode::kBusOff;
  // The encoder first: a jump also shows as a huge theta' (differenced from the same encoder).
  // Exact in 64 bits (two 32-bit readings differ by less than 2^32), neither wrapped nor
  // saturated: theta is an absolute position, not a count that rolls over, so a move across the
  // range is a jump and must never wrap into a small step.
  const std::int64_t step = static_cast<std::int64_t>(in.theta.raw()) - window_theta_.raw();
  window_theta_ = in.theta;
  const std::int64_t step_limit = bounds_.window_step;
  if (step_limit > 0 && (step > step_limit || step < -step_limit)) return protocol::FaultCode::kEncoder;
  if (bounds_.speed.outside(in.theta_dot.raw())) return protocol::FaultCode::kOverSpeed;
  if (bounds_.tau.outside(in.tau_Nm.raw())) return protocol::FaultCode::kTorqueSensor;
  const auto ticks = static_cast<std::int32_t>(now - window_start_);
  window_start_ = now;
  if (bounds_.residual.outside(residual_.update(in.theta_dot, ticks).raw())) return protocol::FaultCode::kTorqueSensor;
  return protocol::FaultCode::kNone;
}

}  // namespace flex::fw
