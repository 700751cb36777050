#include "flex/common/joint_params.hpp"

#include "flex/common/det_math.hpp"

namespace flex {

namespace {

constexpr ParamCheck fail(ParamStatus status, TorqueLoopField field) { return {status, field}; }

}  // namespace

ParamCheck validate(const TorqueLoopParams& p) {
  using F = TorqueLoopField;
  using S = ParamStatus;
  using L = TorqueLoopLimits;
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) {
    if (!is_finite(p.*f.member)) return fail(S::kNotFinite, f.field);
  }
  if (p.rate_hz < L::kMinRate_hz || p.rate_hz > L::kMaxRate_hz) {
    return fail(S::kRateOutOfRange, F::kRate);
  }
  if (!(p.motor_inertia_kgm2 > 0.0)) return fail(S::kMotorInertiaNotPositive, F::kMotorInertia);
  if (!(p.desired_motor_inertia_kgm2 > 0.0)) {
    return fail(S::kDesiredMotorInertiaNotPositive, F::kDesiredMotorInertia);
  }
  if (!(p.stiffness_Nm_per_rad > 0.0)) return fail(S::kStiffnessNotPositive, F::kStiffness);
  if (p.damping_Nms_per_rad < 0.0) return fail(S::kDampingNegative, F::kDamping);
  if (p.torque_derivative_gain_Nms_per_rad < 0.0) {
    return fail(S::kTorqueDerivativeGainNegative, F::kTorqueDerivativeGain);
  }
  if (!(p.tau_dot_cutoff_hz > 0.0)) return fail(S::kCutoffNotPositive, F::kCutoff);
  // The first-order estimator (tau_dot_estimator.hpp) reaches exactly -3 dB at the cut-off only
  // while the plain backward difference is still above -3 dB there: 2 sinc(theta/2)^2 > 1 with
  // theta = 2 pi fc / fs, i.e. fc < 0.443 fs (Nyquist is 0.5 fs).
  const double half_theta = det::kPi * p.tau_dot_cutoff_hz / p.rate_hz;
  const double s = det::sinc(half_theta);
  if (half_theta >= 0.5 * det::kPi || 2.0 * s * s - 1.0 <= 0.0) {
    return fail(S::kCutoffTooHigh, F::kCutoff);
  }
  const double a = p.motor_inertia_kgm2 / p.desired_motor_inertia_kgm2;
  if (a < L::kMinInertiaRatio || a > L::kMaxInertiaRatio) {
    return fail(S::kInertiaRatioOutOfRange, F::kDesiredMotorInertia);
  }
  const double c =
      (p.damping_Nms_per_rad - a * p.torque_derivative_gain_Nms_per_rad) / p.stiffness_Nm_per_rad;
  if (!(c > -L::kMaxTauDotCoefficient_s && c < L::kMaxTauDotCoefficient_s)) {
    return fail(S::kTauDotCoefficientOutOfRange, F::kTorqueDerivativeGain);
  }
  if (!(p.motor_torque_limit_Nm > 0.0) || p.motor_torque_limit_Nm > L::kMaxMotorTorqueLimit_Nm) {
    return fail(S::kTorqueLimitOutOfRange, F::kMotorTorqueLimit);
  }
  // Supervision.
  if (!(p.joint_torque_limit_Nm > 0.0) || p.joint_torque_limit_Nm > L::kMaxTorque_Nm) {
    return fail(S::kJointTorqueLimitOutOfRange, F::kJointTorqueLimit);
  }
  if (!(p.torque_rate_limit_Nm_per_s > 0.0) || p.torque_rate_limit_Nm_per_s > L::kMaxTorque_Nm * p.rate_hz) {
    return fail(S::kTorqueRateLimitOutOfRange, F::kTorqueRateLimit);
  }
  if (!(p.speed_limit_rad_per_s > 0.0) || !(p.speed_limit_rad_per_s < L::kMaxSpeed_rad_per_s)) {
    return fail(S::kSpeedLimitOutOfRange, F::kSpeedLimit);
  }
  if (p.safe_stop_damping_Nms_per_rad < 0.0 || p.safe_stop_damping_Nms_per_rad > L::kMaxDamping_Nms_per_rad) {
    return fail(S::kSafeStopDampingOutOfRange, F::kSafeStopDamping);
  }
  const struct {
    double value, max;
    F field;
  } checks[] = {{p.torque_sensor_limit_Nm, L::kMaxTorque_Nm, F::kTorqueSensorLimit},
                {p.encoder_step_limit_rad, L::kMaxEncoderStep_rad, F::kEncoderStepLimit},
                {p.residual_limit_Nm, L::kMaxTorque_Nm, F::kResidualLimit}};
  for (const auto& limit : checks) {
    if (limit.value < 0.0 || !(limit.value < limit.max)) return fail(S::kCheckLimitOutOfRange, limit.field);
  }
  const double k_o = p.residual_bandwidth_rad_per_s;
  if (!(k_o > 0.0) || !(k_o < p.rate_hz) || !(k_o * p.motor_inertia_kgm2 < L::kMaxResidualGainInertia_Nms_per_rad)) {
    return fail(S::kResidualGainOutOfRange, F::kResidualBandwidth);
  }
  return {};
}

const char* describe(ParamStatus status) {
  switch (status) {
    case ParamStatus::kOk:
      return "ok";
    case ParamStatus::kNotFinite:
      return "value is not a finite number";
    case ParamStatus::kRateOutOfRange:
      return "loop rate must be between 1000 and 20000 Hz";
    case ParamStatus::kMotorInertiaNotPositive:
      return "motor inertia B must be > 0";
    case ParamStatus::kDesiredMotorInertiaNotPositive:
      return "desired motor inertia B_theta must be > 0";
    case ParamStatus::kStiffnessNotPositive:
      return "joint stiffness K must be > 0";
    case ParamStatus::kDampingNegative:
      return "joint damping D must be >= 0";
    case ParamStatus::kTorqueDerivativeGainNegative:
      return "torque-derivative gain K_s must be >= 0";
    case ParamStatus::kCutoffNotPositive:
      return "tau' cut-off must be > 0 Hz";
    case ParamStatus::kCutoffTooHigh:
      return "tau' cut-off must be below 0.443 x rate_hz (a first-order estimator cannot reach "
             "-3 dB there; Nyquist is 0.5 x rate_hz)";
    case ParamStatus::kInertiaRatioOutOfRange:
      return "B / B_theta must be between 1/64 and 64 (fixed-point range)";
    case ParamStatus::kTauDotCoefficientOutOfRange:
      return "(D - B/B_theta * K_s) / K must be within +-8 s (fixed-point range)";
    case ParamStatus::kTorqueLimitOutOfRange:
      return "motor torque limit must be > 0 and <= 1000 Nm";
    case ParamStatus::kResidualGainOutOfRange:
      return "the motor residual needs K_O > 0, K_O / rate_hz < 1 and K_O x B < 4096 Nms/rad (fixed-point range)";
    case ParamStatus::kJointTorqueLimitOutOfRange:
      return "joint torque limit (the clamp on u) must be > 0 and <= 1000 Nm";
    case ParamStatus::kTorqueRateLimitOutOfRange:
      return "torque rate limit must be > 0 and at most 1000 Nm per tick (1000 x rate_hz Nm/s)";
    case ParamStatus::kSpeedLimitOutOfRange:
      return "speed limit must be > 0 and below 256 rad/s (the wire's theta' range)";
    case ParamStatus::kSafeStopDampingOutOfRange:
      return "safe-stop damping must be >= 0 and <= 1000 Nms/rad";
    case ParamStatus::kCheckLimitOutOfRange:
      return "a sensor check's limit must be >= 0 (0: off) and below its fixed-point range (1000 Nm, 8 rad)";
  }
  return "unknown status";
}

const char* key_name(TorqueLoopField field) {
  const TorqueLoopFieldInfo* info = field_info(field);
  return info == nullptr ? "" : info->key;
}

}  // namespace flex
