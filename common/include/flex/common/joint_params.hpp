// Parameters of one joint board: its torque inner loop (eq. 17) and its supervision limits, in SI
// units, and their validation. One set, one field list: the node writes all of it from ROBOT.yaml
// over the bus, the board keeps it in flash and reports the CRC of all of it.
//
// This lives in common/ because both tiers check the same rules: the central node before it sends
// a parameter frame, the joint board before it applies one. Validation never throws: it returns a
// status that names the offending field and the rule.
#pragma once

#include <cstdint>

namespace flex {

struct TorqueLoopParams {
  double rate_hz = 3000.0;                           // torque-loop rate (DLR LWR: 3 kHz)
  double motor_inertia_kgm2 = 0.5;                   // B, reflected to the link side
  double desired_motor_inertia_kgm2 = 0.1;           // B_theta, apparent inertia after feedback
  double stiffness_Nm_per_rad = 10000.0;             // K, joint spring
  double damping_Nms_per_rad = 20.0;                 // D, joint damper in parallel with K
  double torque_derivative_gain_Nms_per_rad = 10.0;  // K_s; K_s = D gives controller (13)
  double tau_dot_cutoff_hz = 300.0;                  // tau' low-pass (paper, section V)
  double motor_torque_limit_Nm = 500.0;              // clamp on tau_m
  // Supervision (the node derives these from ROBOT.yaml: robot::board_params). The defaults
  // are a board's own until a node configures it: an LWR joint 1's rating, checks off.
  double joint_torque_limit_Nm = 176.0;             // |u| clamp (KUKA LWR 4 joint 1 rated torque)
  double torque_rate_limit_Nm_per_s = 99000.0;      // |du/dt| clamp (33 Nm per tick at 3 kHz)
  double speed_limit_rad_per_s = 4.0;               // |theta'| above: over-speed safe stop
  double safe_stop_damping_Nms_per_rad = 20.0;      // the local damping of a safe stop
  double torque_sensor_limit_Nm = 0.0;              // |tau| at or above: saturated sensor; 0: off
  double encoder_step_limit_rad = 0.0;              // |theta_k - theta_k-1| above, per tick: a jump; 0: off
  double residual_limit_Nm = 0.0;                   // |r| of the motor residual above: tau is wrong; 0: off
  double residual_bandwidth_rad_per_s = 50.0;       // K_O of that residual (firmware/motor_residual.hpp)
};

enum class ParamStatus : std::uint8_t {
  kOk = 0,
  kNotFinite,
  kRateOutOfRange,
  kMotorInertiaNotPositive,
  kDesiredMotorInertiaNotPositive,
  kStiffnessNotPositive,
  kDampingNegative,
  kTorqueDerivativeGainNegative,
  kCutoffNotPositive,
  kCutoffTooHigh,
  kInertiaRatioOutOfRange,
  kTauDotCoefficientOutOfRange,
  kTorqueLimitOutOfRange,
  kResidualGainOutOfRange,  // the board's motor residual (firmware/motor_residual.hpp)
  kJointTorqueLimitOutOfRange,
  kTorqueRateLimitOutOfRange,
  kSpeedLimitOutOfRange,
  kSafeStopDampingOutOfRange,
  kCheckLimitOutOfRange,  // a sensor check's limit (torque sensor, encoder step, residual)
};

// Ranges the joint board supports, each with its reason.
struct TorqueLoopLimits {
  // The requirement: any loop rate from 1 to 20 kHz.
  static constexpr double kMinRate_hz = 1000.0;
  static constexpr double kMaxRate_hz = 20000.0;
  // a = B / B_theta is held in Q7.24; |a| <= 64 keeps a * (u - tau) inside int64 (see torque_loop).
  static constexpr double kMinInertiaRatio = 1.0 / 64.0;
  static constexpr double kMaxInertiaRatio = 64.0;
  // (D - a K_s) / K is held in Q3.28: |c| < 8 s.
  static constexpr double kMaxTauDotCoefficient_s = 8.0;
  // tau_m is held in Q10.21 (+-1024 Nm); the clamp must be inside that.
  static constexpr double kMaxMotorTorqueLimit_Nm = 1000.0;
  // The supervision's torques (|u|, |du| per tick, |tau|, |r|) are held in Q10.21 too.
  static constexpr double kMaxTorque_Nm = 1000.0;
  // The safe stop's damping is held in Q10.21 (DampingQ).
  static constexpr double kMaxDamping_Nms_per_rad = 1000.0;
  // theta' on the wire is Q8.15 (protocol/codec.hpp): a limit at or above 256 rad/s never trips.
  static constexpr double kMaxSpeed_rad_per_s = 256.0;
  // theta on the wire is Q3.20: a step of 8 rad or more cannot be seen.
  static constexpr double kMaxEncoderStep_rad = 8.0;
  // The residual's gains: K_O dt in Q0.31 (below 1), K_O B in MomentumGainQ (motor_residual.hpp).
  static constexpr double kMaxResidualGainInertia_Nms_per_rad = 4096.0;
};

enum class TorqueLoopField : std::uint8_t {
  kNone = 0,
  kRate,
  kMotorInertia,
  kDesiredMotorInertia,
  kStiffness,
  kDamping,
  kTorqueDerivativeGain,
  kCutoff,
  kMotorTorqueLimit,
  kJointTorqueLimit,
  kTorqueRateLimit,
  kSpeedLimit,
  kSafeStopDamping,
  kTorqueSensorLimit,
  kEncoderStepLimit,
  kResidualLimit,
  kResidualBandwidth,
};

// Every field of TorqueLoopParams, once: its number on the wire (TorqueLoopField), its member, its
// key (JOINT.yaml, flexctl params) and whether a YAML file gives it (the supervision limits are
// derived from the robot's ratings instead). The parameter frames, the YAML reader, the persistent
// record and the configuration CRC iterate this list (a new field is added here and nowhere else).
struct TorqueLoopFieldInfo {
  TorqueLoopField field;
  double TorqueLoopParams::*member;
  const char* key;
  bool in_yaml = true;
};
inline constexpr TorqueLoopFieldInfo kTorqueLoopFields[] = {
    {TorqueLoopField::kRate, &TorqueLoopParams::rate_hz, "rate_hz"},
    {TorqueLoopField::kMotorInertia, &TorqueLoopParams::motor_inertia_kgm2, "motor_inertia_kgm2"},
    {TorqueLoopField::kDesiredMotorInertia, &TorqueLoopParams::desired_motor_inertia_kgm2, "desired_motor_inertia_kgm2"},
    {TorqueLoopField::kStiffness, &TorqueLoopParams::stiffness_Nm_per_rad, "stiffness_Nm_per_rad"},
    {TorqueLoopField::kDamping, &TorqueLoopParams::damping_Nms_per_rad, "damping_Nms_per_rad"},
    {TorqueLoopField::kTorqueDerivativeGain, &TorqueLoopParams::torque_derivative_gain_Nms_per_rad,
     "torque_derivative_gain_Nms_per_rad"},
    {TorqueLoopField::kCutoff, &TorqueLoopParams::tau_dot_cutoff_hz, "tau_dot_cutoff_hz"},
    {TorqueLoopField::kMotorTorqueLimit, &TorqueLoopParams::motor_torque_limit_Nm, "motor_torque_limit_Nm"},
    {TorqueLoopField::kJointTorqueLimit, &TorqueLoopParams::joint_torque_limit_Nm, "joint_torque_limit_Nm", false},
    {TorqueLoopField::kTorqueRateLimit, &TorqueLoopParams::torque_rate_limit_Nm_per_s, "torque_rate_limit_Nm_per_s", false},
    {TorqueLoopField::kSpeedLimit, &TorqueLoopParams::speed_limit_rad_per_s, "speed_limit_rad_per_s", false},
    {TorqueLoopField::kSafeStopDamping, &TorqueLoopParams::safe_stop_damping_Nms_per_rad, "safe_stop_damping_Nms_per_rad", false},
    {TorqueLoopField::kTorqueSensorLimit, &TorqueLoopParams::torque_sensor_limit_Nm, "torque_sensor_limit_Nm", false},
    {TorqueLoopField::kEncoderStepLimit, &TorqueLoopParams::encoder_step_limit_rad, "encoder_step_limit_rad", false},
    {TorqueLoopField::kResidualLimit, &TorqueLoopParams::residual_limit_Nm, "residual_limit_Nm", false},
    {TorqueLoopField::kResidualBandwidth, &TorqueLoopParams::residual_bandwidth_rad_per_s, "residual_bandwidth_rad_per_s", false},
};
inline constexpr int kTorqueLoopFieldCount = static_cast<int>(sizeof kTorqueLoopFields / sizeof kTorqueLoopFields[0]);
static_assert(sizeof(TorqueLoopParams) == kTorqueLoopFieldCount * sizeof(double), "every field of TorqueLoopParams is in the list");

// The list's entry for a field number from the wire (nullptr: no such field).
constexpr const TorqueLoopFieldInfo* field_info(TorqueLoopField f) {
  for (const TorqueLoopFieldInfo& i : kTorqueLoopFields) {
    if (i.field == f) return &i;
  }
  return nullptr;
}

struct ParamCheck {
  ParamStatus status = ParamStatus::kOk;
  TorqueLoopField field = TorqueLoopField::kNone;
  constexpr bool ok() const { return status == ParamStatus::kOk; }
};

// kOk, or the first rule the parameters break (fields are checked in declaration order, then
// the derived quantities) and the field to blame.
ParamCheck validate(const TorqueLoopParams& params);

// A fixed English sentence for the status (static storage, no allocation).
const char* describe(ParamStatus status);

// The key of the field as spelled in JOINT.yaml ("" for kNone).
const char* key_name(TorqueLoopField field);

// True if v is neither NaN nor infinite (no <cmath> on the firmware side).
constexpr bool is_finite(double v) { return v == v && (v - v) == 0.0; }

}  // namespace flex
