#include <catch2/catch.hpp>
#include <limits>
#include <string>

#include "flex/common/joint_params.hpp"

using flex::ParamStatus;
using flex::TorqueLoopField;
using flex::TorqueLoopParams;

namespace {

flex::ParamCheck check_with(void (*edit)(TorqueLoopParams&)) {
  TorqueLoopParams p;
  edit(p);
  return flex::validate(p);
}

}  // namespace

TEST_CASE("the issue's example joint is valid", "[params]") {
  CHECK(flex::validate(TorqueLoopParams{}).ok());
  CHECK(std::string(flex::describe(ParamStatus::kOk)) == "ok");
}

TEST_CASE("each rule is reported with its field", "[params]") {
  struct Case {
    void (*edit)(TorqueLoopParams&);
    ParamStatus status;
    TorqueLoopField field;
  };
  const Case cases[] = {
      {[](TorqueLoopParams& p) { p.rate_hz = 999.0; }, ParamStatus::kRateOutOfRange, TorqueLoopField::kRate},
      {[](TorqueLoopParams& p) { p.rate_hz = 20001.0; }, ParamStatus::kRateOutOfRange, TorqueLoopField::kRate},
      {[](TorqueLoopParams& p) { p.motor_inertia_kgm2 = 0.0; }, ParamStatus::kMotorInertiaNotPositive,
       TorqueLoopField::kMotorInertia},
      {[](TorqueLoopParams& p) { p.desired_motor_inertia_kgm2 = -0.1; },
       ParamStatus::kDesiredMotorInertiaNotPositive, TorqueLoopField::kDesiredMotorInertia},
      {[](TorqueLoopParams& p) { p.stiffness_Nm_per_rad = 0.0; }, ParamStatus::kStiffnessNotPositive,
       TorqueLoopField::kStiffness},
      {[](TorqueLoopParams& p) { p.damping_Nms_per_rad = -1e-9; }, ParamStatus::kDampingNegative,
       TorqueLoopField::kDamping},
      {[](TorqueLoopParams& p) { p.torque_derivative_gain_Nms_per_rad = -1.0; },
       ParamStatus::kTorqueDerivativeGainNegative, TorqueLoopField::kTorqueDerivativeGain},
      {[](TorqueLoopParams& p) { p.tau_dot_cutoff_hz = 0.0; }, ParamStatus::kCutoffNotPositive,
       TorqueLoopField::kCutoff},
      {[](TorqueLoopParams& p) { p.tau_dot_cutoff_hz = 1500.0; }, ParamStatus::kCutoffTooHigh,
       TorqueLoopField::kCutoff},
      {[](TorqueLoopParams& p) { p.tau_dot_cutoff_hz = 0.45 * 3000.0; }, ParamStatus::kCutoffTooHigh,
       TorqueLoopField::kCutoff},
      {[](TorqueLoopParams& p) { p.tau_dot_cutoff_hz = 1e12; }, ParamStatus::kCutoffTooHigh,
       TorqueLoopField::kCutoff},
      {[](TorqueLoopParams& p) { p.desired_motor_inertia_kgm2 = 0.5 / 65.0; },
       ParamStatus::kInertiaRatioOutOfRange, TorqueLoopField::kDesiredMotorInertia},
      {[](TorqueLoopParams& p) { p.desired_motor_inertia_kgm2 = 0.5 * 65.0; },
       ParamStatus::kInertiaRatioOutOfRange, TorqueLoopField::kDesiredMotorInertia},
      {[](TorqueLoopParams& p) { p.stiffness_Nm_per_rad = 1.0; },
       ParamStatus::kTauDotCoefficientOutOfRange, TorqueLoopField::kTorqueDerivativeGain},
      {[](TorqueLoopParams& p) { p.motor_torque_limit_Nm = 0.0; }, ParamStatus::kTorqueLimitOutOfRange,
       TorqueLoopField::kMotorTorqueLimit},
      {[](TorqueLoopParams& p) { p.motor_torque_limit_Nm = 1000.5; },
       ParamStatus::kTorqueLimitOutOfRange, TorqueLoopField::kMotorTorqueLimit},
      {[](TorqueLoopParams& p) { p.damping_Nms_per_rad = std::numeric_limits<double>::quiet_NaN(); },
       ParamStatus::kNotFinite, TorqueLoopField::kDamping},
      {[](TorqueLoopParams& p) { p.rate_hz = std::numeric_limits<double>::infinity(); },
       ParamStatus::kNotFinite, TorqueLoopField::kRate},
      // The supervision limits.
      {[](TorqueLoopParams& p) { p.joint_torque_limit_Nm = 0.0; }, ParamStatus::kJointTorqueLimitOutOfRange, TorqueLoopField::kJointTorqueLimit},
      {[](TorqueLoopParams& p) { p.joint_torque_limit_Nm = 1000.5; }, ParamStatus::kJointTorqueLimitOutOfRange, TorqueLoopField::kJointTorqueLimit},
      {[](TorqueLoopParams& p) { p.torque_rate_limit_Nm_per_s = 0.0; }, ParamStatus::kTorqueRateLimitOutOfRange, TorqueLoopField::kTorqueRateLimit},
      {[](TorqueLoopParams& p) { p.torque_rate_limit_Nm_per_s = 1000.5 * 3000.0; }, ParamStatus::kTorqueRateLimitOutOfRange, TorqueLoopField::kTorqueRateLimit},
      {[](TorqueLoopParams& p) { p.speed_limit_rad_per_s = -1.0; }, ParamStatus::kSpeedLimitOutOfRange, TorqueLoopField::kSpeedLimit},
      {[](TorqueLoopParams& p) { p.speed_limit_rad_per_s = 256.0; }, ParamStatus::kSpeedLimitOutOfRange, TorqueLoopField::kSpeedLimit},
      {[](TorqueLoopParams& p) { p.safe_stop_damping_Nms_per_rad = -1e-9; }, ParamStatus::kSafeStopDampingOutOfRange, TorqueLoopField::kSafeStopDamping},
      {[](TorqueLoopParams& p) { p.safe_stop_damping_Nms_per_rad = 1000.5; }, ParamStatus::kSafeStopDampingOutOfRange, TorqueLoopField::kSafeStopDamping},
      {[](TorqueLoopParams& p) { p.torque_sensor_limit_Nm = -1.0; }, ParamStatus::kCheckLimitOutOfRange, TorqueLoopField::kTorqueSensorLimit},
      {[](TorqueLoopParams& p) { p.torque_sensor_limit_Nm = 1000.0; }, ParamStatus::kCheckLimitOutOfRange, TorqueLoopField::kTorqueSensorLimit},
      {[](TorqueLoopParams& p) { p.encoder_step_limit_rad = -1e-9; }, ParamStatus::kCheckLimitOutOfRange, TorqueLoopField::kEncoderStepLimit},
      {[](TorqueLoopParams& p) { p.encoder_step_limit_rad = 8.0; }, ParamStatus::kCheckLimitOutOfRange, TorqueLoopField::kEncoderStepLimit},
      {[](TorqueLoopParams& p) { p.residual_limit_Nm = -1.0; }, ParamStatus::kCheckLimitOutOfRange, TorqueLoopField::kResidualLimit},
      {[](TorqueLoopParams& p) { p.residual_limit_Nm = 1000.0; }, ParamStatus::kCheckLimitOutOfRange, TorqueLoopField::kResidualLimit},
      {[](TorqueLoopParams& p) { p.residual_bandwidth_rad_per_s = 0.0; }, ParamStatus::kResidualGainOutOfRange, TorqueLoopField::kResidualBandwidth},
      {[](TorqueLoopParams& p) { p.residual_bandwidth_rad_per_s = 3000.0; }, ParamStatus::kResidualGainOutOfRange, TorqueLoopField::kResidualBandwidth},
      {[](TorqueLoopParams& p) { p.residual_bandwidth_rad_per_s = 4096.0 / 0.5; }, ParamStatus::kResidualGainOutOfRange, TorqueLoopField::kResidualBandwidth},
      {[](TorqueLoopParams& p) {  // K_O B exactly 4096 with K_O below the rate: the gain's own bound
         p.motor_inertia_kgm2 = 2.0;
         p.residual_bandwidth_rad_per_s = 2048.0;
       },
       ParamStatus::kResidualGainOutOfRange, TorqueLoopField::kResidualBandwidth},
      {[](TorqueLoopParams& p) { p.residual_limit_Nm = std::numeric_limits<double>::quiet_NaN(); }, ParamStatus::kNotFinite, TorqueLoopField::kResidualLimit},
  };
  for (const auto& c : cases) {
    const auto result = check_with(c.edit);
    INFO(flex::describe(result.status) << " on " << flex::key_name(result.field));
    CHECK(result.status == c.status);
    CHECK(result.field == c.field);
    CHECK(std::string(flex::describe(result.status)).size() > 5);
  }
}

TEST_CASE("boundary values that are allowed", "[params]") {
  CHECK(check_with([](TorqueLoopParams& p) { p.rate_hz = 1000.0; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.rate_hz = 20000.0; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.damping_Nms_per_rad = 0.0; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.torque_derivative_gain_Nms_per_rad = 0.0; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.tau_dot_cutoff_hz = 0.44 * 3000.0; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.motor_torque_limit_Nm = 1000.0; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.desired_motor_inertia_kgm2 = 0.5 / 64.0; }).ok());
  // The supervision limits at their edges; a check at 0 is off.
  CHECK(check_with([](TorqueLoopParams& p) { p.joint_torque_limit_Nm = 1000.0; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.torque_rate_limit_Nm_per_s = 1000.0 * 3000.0; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.speed_limit_rad_per_s = 255.99; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.safe_stop_damping_Nms_per_rad = 0.0; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.safe_stop_damping_Nms_per_rad = 1000.0; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.torque_sensor_limit_Nm = 0.0; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.encoder_step_limit_rad = 7.999; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.residual_limit_Nm = 999.9; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) { p.residual_bandwidth_rad_per_s = 2999.0; }).ok());
  CHECK(check_with([](TorqueLoopParams& p) {
          p.motor_inertia_kgm2 = 2.0;
          p.residual_bandwidth_rad_per_s = 2047.0;  // K_O B = 4094
        }).ok());
}

TEST_CASE("the supervision limits are fields of the set: on the wire, in the record, not in JOINT.yaml", "[params]") {
  int supervision = 0;
  for (const flex::TorqueLoopFieldInfo& f : flex::kTorqueLoopFields) {
    INFO(f.key);
    CHECK(flex::field_info(f.field) == &f);
    CHECK(std::string(flex::key_name(f.field)) == f.key);
    if (!f.in_yaml) ++supervision;
  }
  CHECK(supervision == 8);
  CHECK(flex::kTorqueLoopFieldCount == 16);
  CHECK(flex::field_info(TorqueLoopField::kResidualBandwidth)->member == &TorqueLoopParams::residual_bandwidth_rad_per_s);
  CHECK(flex::validate(TorqueLoopParams{}).ok());  // a board's defaults pass its own rules
}
