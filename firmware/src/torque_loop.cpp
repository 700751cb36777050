#include "flex/firmware/torque_loop.hpp"

namespace flex::fw {

ParamCheck design_torque_loop(const TorqueLoopParams& p, TorqueLoopCoefficients& out) {
  const ParamCheck check = validate(p);
  if (!check.ok()) return check;
  const double a = p.motor_inertia_kgm2 / p.desired_motor_inertia_kgm2;
  const double c =
      (p.damping_Nms_per_rad - a * p.torque_derivative_gain_Nms_per_rad) / p.stiffness_Nm_per_rad;
  out.tau_dot = quantize(design_tau_dot(p.rate_hz, p.tau_dot_cutoff_hz));
  out.inertia_ratio = InertiaRatioQ::from_double(a);
  out.tau_dot_gain_s = SecondsQ::from_double(c);
  out.motor_torque_limit_Nm = TorqueQ::from_double(p.motor_torque_limit_Nm);
  return check;
}

TorqueLoopOutput TorqueLoop::step(TorqueQ u_Nm, TorqueQ tau_Nm) {
  const TorqueRateQ tau_dot = estimator_.update(tau_Nm);

  // Sum the three terms exactly at 42 fractional bits, then clamp once: an intermediate
  // saturation would distort a sum whose final value is inside the limit. The bounds make every
  // product and sum exact in int64 (validated a <= 64: Q7.24 raw <= 2^30), so plain integer
  // arithmetic gives the saturating operators' values at a third of the instructions.
  constexpr int kSumFrac = SecondsQ::kFracBits + TorqueRateQ::kFracBits;  // 42
  using Sum = fx::Wide<kSumFrac>;
  const std::int64_t error = std::int64_t{u_Nm.raw()} - tau_Nm.raw();  // |.| <= 2^32 (21 bits)
  const auto scaled_error = fx::Wide<TorqueQ::kFracBits + InertiaRatioQ::kFracBits>::from_raw(error * c_.inertia_ratio.raw())
                                .rescale<kSumFrac>();                                     // < 2^59
  const auto damping = fx::mul_wide(c_.tau_dot_gain_s, tau_dot);                          // < 2^62
  const std::int64_t feedthrough = std::int64_t{tau_Nm.raw()} * (std::int64_t{1} << (kSumFrac - TorqueQ::kFracBits));  // < 2^52
  const Sum sum = Sum::from_raw(scaled_error.raw() + feedthrough + damping.raw());       // < 2^63

  const auto clamped = fx::clamp(sum, Sum::from_raw(-limit_raw_), Sum::from_raw(limit_raw_));
  return {fx::narrow<TorqueQ::kFracBits>(clamped), tau_dot, !(clamped == sum)};
}

}  // namespace flex::fw
