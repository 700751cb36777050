#include "flex/sim/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flex::sim {

JointSensors::JointSensors(const SensorParams& params, std::uint64_t seed)
    : params_(params),
      step_rad_(2.0 * M_PI / (params.gear_ratio * params.encoder_counts_per_rev)),
      rng_(seed),
      noise_(0.0, 1.0) {
  if (!(params.gear_ratio > 0) || !(params.encoder_counts_per_rev > 0) || params.torque_noise_Nm < 0 ||
      params.torque_resolution_Nm < 0) {
    throw std::invalid_argument("sensors: need gear ratio and encoder counts > 0, noise and resolution >= 0");
  }
}

std::int64_t JointSensors::encoder_counts(double theta_rad) const {
  return static_cast<std::int64_t>(std::llround(theta_rad / step_rad_));
}

double JointSensors::encoder_rad(double theta_rad) const {
  return static_cast<double>(encoder_counts(theta_rad)) * step_rad_;
}

double JointSensors::analog_Nm(double true_torque_Nm) {
  double v = true_torque_Nm + params_.torque_offset_Nm;
  if (params_.torque_noise_Nm > 0) v += params_.torque_noise_Nm * noise_(rng_);
  return v;
}

double JointSensors::adc_Nm(double v) const {
  if (params_.torque_resolution_Nm > 0) v = std::round(v / params_.torque_resolution_Nm) * params_.torque_resolution_Nm;
  if (params_.torque_range_Nm > 0) {
    v = std::clamp(v, -params_.torque_range_Nm, params_.torque_range_Nm - params_.torque_resolution_Nm);
  }
  return v;
}

}  // namespace flex::sim
