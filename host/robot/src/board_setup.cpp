#include "flex/robot/board_setup.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "flex/boot/image_header.hpp"
#include "flex/common/version.hpp"
#include "flex/firmware/joint_app.hpp"
#include "flex/firmware/torque_loop.hpp"
#include "flex/robot/controller_setup.hpp"

namespace flex::robot {

design::LoopCorrection loop_correction_for(const Robot& robot, const control::ImpedanceParams& params, const LoopDelays& delays) {
  const double pole = fw::design_tau_dot(robot.config.joint_rate_hz, delays.velocity_cutoff_hz).pole;
  return design::loop_correction(params.loop_correction_mode, params.period_s, delays.transport_delay_cycles,
                                 1.0 / robot.config.joint_rate_hz, pole);
}

control::ImpedanceParams node_params(const Robot& robot) {
  control::ImpedanceParams params = design_impedance(robot);  // condition (18) once, below, with the applied damping
  params.loop_correction = loop_correction_for(robot, params, LoopDelays{});
  check_condition18(robot, params);
  return params;
}

node::NodeCoreOptions node_core_options(const Robot& robot, bool fd, bool configure_boards) {
  node::NodeCoreOptions o;
  o.joints = robot.model.n;
  o.fd = fd;
  o.configure_boards = configure_boards;
  for (int j = 0; j < robot.model.n && j < protocol::kMaxJoints; ++j) {
    o.board_params.params[j] = board_params(robot, j, robot.config.controller.torque_rate_limit_Nm_per_s, true);
  }
  return o;
}

fw::BoardIdentity virtual_board_identity(int joint) {
  constexpr std::uint32_t kTag = 0x4C545256u;  // "VRTL"
  return fw::numbered_identity(static_cast<std::uint32_t>(boot::HardwareType::kVirtual), kProjectVersion, kTag, joint);
}

TorqueLoopParams board_params(const Robot& robot, int j, double torque_rate_limit_Nm_per_s, bool torque_feedback) {
  const auto& joint = robot.config.joints.at(static_cast<std::size_t>(j));
  const double tick_s = 1.0 / robot.config.joint_rate_hz;
  TorqueLoopParams p = joint.torque_loop;
  if (!torque_feedback) p.desired_motor_inertia_kgm2 = p.motor_inertia_kgm2;
  p.joint_torque_limit_Nm = joint.joint_torque_limit_Nm;
  p.torque_rate_limit_Nm_per_s = torque_rate_limit_Nm_per_s;
  // Safe stop: local damping ~ critical for the scaled motor on its spring, sqrt(K B_theta).
  p.safe_stop_damping_Nms_per_rad = std::sqrt(p.stiffness_Nm_per_rad * p.desired_motor_inertia_kgm2);
  p.speed_limit_rad_per_s = 1.5 * joint.speed_limit_rad_per_s;  // 1.5 x rated
  // Sensor plausibility. Saturated: the ADC's extreme codes (sensor_params' range).
  const sim::SensorParams sensor = sensor_params(joint);
  p.torque_sensor_limit_Nm = sensor.torque_range_Nm > 0 ? sensor.torque_range_Nm - sensor.torque_resolution_Nm : 0.0;
  // An encoder jump: more than twice the over-speed limit's motion in one tick plus two counts
  // (a real motion that fast is an over-speed stop already).
  const double encoder_step_rad = 2.0 * M_PI / (sensor.encoder_counts_per_rev * sensor.gear_ratio);
  p.encoder_step_limit_rad = 2.0 * p.speed_limit_rad_per_s * tick_s + 2.0 * encoder_step_rad;
  // The motor residual: 10 % of the joint's rated torque, above what the model leaves out
  // (Coulomb friction ~0.6 %, viscous at top speed ~2 %, and the residual's noise from the
  // encoder's counts, < 1 %); K_O = 50 1/s: a 50 % error crosses it in 4.5 ms.
  p.residual_limit_Nm = 0.1 * joint.joint_torque_limit_Nm;
  p.residual_bandwidth_rad_per_s = 50.0;
  return p;
}

fw::JointAppConfig board_config(const Robot& robot, int j, double torque_rate_limit_Nm_per_s, const BoardOptions& options) {
  const auto& joint = robot.config.joints.at(static_cast<std::size_t>(j));
  const double tick_s = 1.0 / robot.config.joint_rate_hz;
  const auto per_cycle = static_cast<std::uint32_t>(std::lround(robot.config.joint_rate_hz / robot.config.node_rate_hz));
  // At most a minute: the tick count stays far inside 32 bits at any joint rate a board runs.
  if (!(options.brake_engage_s >= 0.0 && options.brake_engage_s <= 60.0)) {
    throw std::invalid_argument("board set-up: brake_engage_s must be within [0, 60] s");
  }
  fw::JointAppConfig c;
  c.joint = j + 1;
  c.classic = options.classic;
  c.params = board_params(robot, j, torque_rate_limit_Nm_per_s, options.torque_feedback);
  c.state_period_ticks = per_cycle;
  c.state_phase_ticks = options.state_phase_ticks % per_cycle;
  c.watchdog_ticks = 3 * per_cycle;  // three node cycles
  c.heartbeat_ticks = 100 * per_cycle;
  c.brake_engage_ticks = static_cast<std::uint32_t>(std::ceil(options.brake_engage_s / tick_s));
  c.identity = virtual_board_identity(j + 1);
  fw::JointApp probe;
  if (!fw::JointApp::create(c, probe)) {
    throw std::invalid_argument("board set-up: joint " + joint.name + ": the board refuses its configuration");
  }
  return c;
}

}  // namespace flex::robot
