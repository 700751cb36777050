// Sensor models of one joint board: the motor encoder and the link-side torque sensor.
//
// Encoder: counts per motor revolution, the motor turning gear_ratio times the (link-side
// reflected) motor angle theta: theta_measured = round(theta N c / 2 pi) 2 pi / (N c).
// Torque sensor: K (theta - q) + offset + Gaussian noise (the analog reading), quantized to the
// ADC step and limited to its range (a saturated ADC reads its extreme code).
// Noise comes from a seeded std::mt19937_64 per joint: the same seed gives the same samples.
#pragma once

#include <cstdint>
#include <random>

namespace flex::sim {

struct SensorParams {
  double gear_ratio = 160.0;
  double encoder_counts_per_rev = 4096.0;
  double torque_noise_Nm = 0.0;       // standard deviation
  double torque_resolution_Nm = 0.0;  // ADC step; 0: no quantization
  double torque_offset_Nm = 0.0;
  double torque_range_Nm = 0.0;  // the ADC reads within [-range, range - step]; 0: unbounded
};

class JointSensors {
 public:
  JointSensors(const SensorParams& params, std::uint64_t seed);

  // Link-side motor angle as the encoder reports it (a whole number of counts).
  double encoder_rad(double theta_rad) const;
  std::int64_t encoder_counts(double theta_rad) const;
  // One torque-sensor sample of the true spring torque: adc_Nm(analog_Nm(true)).
  double torque_Nm(double true_torque_Nm) { return adc_Nm(analog_Nm(true_torque_Nm)); }
  double analog_Nm(double true_torque_Nm);  // + offset + noise
  double adc_Nm(double analog_Nm) const;    // quantized, within the range

  double encoder_step_rad() const { return step_rad_; }
  const SensorParams& params() const { return params_; }

 private:
  SensorParams params_;
  double step_rad_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
};

}  // namespace flex::sim
