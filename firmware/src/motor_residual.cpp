#include "flex/firmware/motor_residual.hpp"

namespace flex::fw {

bool design_motor_residual(double bandwidth_rad_per_s, double motor_inertia_kgm2, double rate_hz,
                           MotorResidualCoefficients& out) {
  if (!(bandwidth_rad_per_s > 0.0) || !(motor_inertia_kgm2 > 0.0) || !(rate_hz > 0.0)) return false;
  const double gain_dt = bandwidth_rad_per_s / rate_hz;
  const double gain_inertia = bandwidth_rad_per_s * motor_inertia_kgm2;
  if (!(gain_dt < 1.0) || !MomentumGainQ::representable(gain_inertia)) return false;
  out.gain_dt = PoleQ::from_double(gain_dt);
  out.gain_inertia = MomentumGainQ::from_double(gain_inertia);
  return true;
}

}  // namespace flex::fw
