// Fixed-point formats of the joint board's signals, chosen for the physical ranges.
#pragma once

#include "flex/common/fixed.hpp"

namespace flex::fw {

// Joint and motor torques: Q10.21, range +-1024 Nm (need +-500 Nm plus headroom for u - tau),
// resolution 2^-21 Nm = 0.48 uNm, far below any torque sensor (16-bit ADC over +-500 Nm: 15 mNm).
using TorqueQ = fx::Q<10, 21>;

// Torque rate tau': Q17.14, range +-131072 Nm/s (need +-1e5 Nm/s for impacts), resolution
// 2^-14 Nm/s = 61 uNm/s. It is multiplied by (D - a K_s)/K, of the order of 1e-3 s, so its LSB
// contributes ~1e-7 Nm to tau_m.
using TorqueRateQ = fx::Q<17, 14>;

// Dimensionless ratio a = B / B_theta: Q7.24, |a| < 128 (validated to [1/64, 64]).
using InertiaRatioQ = fx::Q<7, 24>;

// (D - a K_s) / K in seconds: Q3.28, |c| < 8 s, resolution 3.7 ns.
using SecondsQ = fx::Q<3, 28>;

// tau' estimator: pole in [0, 1) as Q0.31, gain (1 - pole) * rate in 1/s as Q15.16 (< 20000).
using PoleQ = fx::Q<0, 31>;
using PerSecondQ = fx::Q<15, 16>;

// Local motor damping (the safe stop's), Nms/rad: Q10.21, up to 1000 Nms/rad (validated). A type
// of its own, although TorqueQ's format: a damping becomes a torque only through a speed
// (damping_torque), never by being added to one.
class DampingQ {
 public:
  using Format = fx::Q<10, 21>;
  constexpr DampingQ() = default;
  static constexpr DampingQ from_double(double v) { return DampingQ(Format::from_double(v)); }
  static constexpr bool representable(double v) { return Format::representable(v); }
  constexpr Format value() const { return value_; }
  constexpr double to_double() const { return value_.to_double(); }
  friend constexpr bool operator==(DampingQ a, DampingQ b) { return a.value_ == b.value_; }

 private:
  constexpr explicit DampingQ(Format v) : value_(v) {}
  Format value_{};
};

// d theta': the torque of a damping at a speed (exact product, one rounding, saturation).
template <int SpeedFrac>
constexpr TorqueQ damping_torque(DampingQ d, fx::Fixed<SpeedFrac> speed) {
  return fx::mul<TorqueQ::kFracBits>(d.value(), speed);
}

}  // namespace flex::fw
