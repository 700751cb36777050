#include "flex/firmware/tau_dot_estimator.hpp"

#include "flex/common/det_math.hpp"

namespace flex::fw {

// Derivation: with theta = wc T, the gain relative to w at w = wc is
//   (1 - p)^2 * 2 (2 - 2 cos theta) / (theta^2 (1 - 2 p cos theta + p^2)) = 1/2.
// With sigma = sin(theta/2), s = sinc(theta/2) and m = 4 sigma^2 / (2 s^2 - 1) this becomes
// (1 - p)^2 = m p, whose root in [0, 1) is 1 - p = 2 m / (sqrt(m^2 + 4 m) + m) (the form that does
// not cancel for small m). m > 0 exactly when validate() accepts the cut-off.
TauDotDesign design_tau_dot(double rate_hz, double cutoff_hz) {
  const double half_theta = det::kPi * cutoff_hz / rate_hz;
  const double sigma = det::sin(half_theta);
  const double s = det::sinc(half_theta);
  const double m = 4.0 * sigma * sigma / (2.0 * s * s - 1.0);
  const double one_minus_pole = 2.0 * m / (det::sqrt(m * m + 4.0 * m) + m);
  return {1.0 - one_minus_pole, one_minus_pole * rate_hz};
}

TauDotCoefficients quantize(const TauDotDesign& design) {
  return {PoleQ::from_double(design.pole), PerSecondQ::from_double(design.gain_per_s)};
}

TorqueRateQ TauDotEstimator::update(TorqueQ tau_Nm) {
  if (!has_previous_) {
    previous_tau_ = tau_Nm;
    has_previous_ = true;
    return tau_dot_;
  }
  // The difference saturates at +-1024 Nm per tick; tau' is then far beyond its own range anyway
  // (>= 1e6 Nm/s at 1 kHz), and the bound keeps g * delta inside int64.
  const TorqueQ delta = tau_Nm - previous_tau_;
  previous_tau_ = tau_Nm;
  constexpr int kSumFrac = PerSecondQ::kFracBits + TorqueQ::kFracBits;  // 37
  const auto drive = fx::mul_wide(c_.gain_per_s, delta);                 // |.| < 2^62
  const auto memory = fx::mul_wide(c_.pole, tau_dot_).rescale<kSumFrac>();  // |.| < 2^54
  // |drive + memory| < 2^62 + 2^54: exact in int64, no saturating add needed.
  tau_dot_ = fx::narrow<TorqueRateQ::kFracBits>(fx::Wide<kSumFrac>::from_raw(drive.raw() + memory.raw()));
  return tau_dot_;
}

}  // namespace flex::fw
