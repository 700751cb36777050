#include "flex/firmware/supervisor.hpp"

namespace flex::fw {

using protocol::FaultCode;

void Supervisor::reset(const SupervisorLimits& limits, const MotorResidualCoefficients& residual) {
  limits_ = limits;
  window_step_limit_ = static_cast<std::int64_t>(limits.encoder_step_limit_rad.raw()) * kCheckTicks;  // exact
  residual_ = MotorResidual(residual);
  window_theta_ = protocol::ThetaWire::zero();
  window_start_ = 0;
  was_bus_off_ = false;
  bus_off_count_ = 0;
}

void Supervisor::start(const JointInputs& in, std::uint32_t now) {
  residual_.reset(in.theta_dot);
  window_theta_ = in.theta;
  window_start_ = now;
}

FaultCode Supervisor::check(const JointInputs& in, std::uint32_t now) {
  if (in.bus_off) return FaultCode::kBusOff;
  // The encoder first: a jump also shows as a huge theta' (differenced from the same encoder).
  // Exact in 64 bits (two 32-bit readings differ by less than 2^32), neither wrapped nor
  // saturated: theta is an absolute position, not a count that rolls over, so a move across the
  // range is a jump and must never wrap into a small step.
  const std::int64_t step = static_cast<std::int64_t>(in.theta.raw()) - window_theta_.raw();
  window_theta_ = in.theta;
  if (window_step_limit_ > 0 && (step > window_step_limit_ || step < -window_step_limit_)) return FaultCode::kEncoder;
  // In 64 bits: the limit's negation must not overflow whatever the config holds.
  const std::int64_t speed_limit = limits_.speed_limit_rad_per_s.raw();
  if (in.theta_dot.raw() > speed_limit || in.theta_dot.raw() < -speed_limit) return FaultCode::kOverSpeed;
  const std::int64_t tau_limit = limits_.torque_sensor_limit_Nm.raw();
  if (tau_limit > 0 && (in.tau_Nm.raw() >= tau_limit || in.tau_Nm.raw() <= -tau_limit)) return FaultCode::kTorqueSensor;
  const auto ticks = static_cast<std::int32_t>(now - window_start_);
  window_start_ = now;
  const std::int64_t r = residual_.update(in.theta_dot, ticks).raw();
  const std::int64_t r_limit = limits_.residual_limit_Nm.raw();
  if (r_limit > 0 && (r > r_limit || r < -r_limit)) return FaultCode::kTorqueSensor;
  return FaultCode::kNone;
}

}  // namespace flex::fw
