#include "flex/closedloop/plant_side.hpp"

#include <stdexcept>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/model/equilibrium.hpp"
#include "flex/robot/controller_setup.hpp"

namespace flex::closedloop {

namespace {

sim::PlantParams plant_params(const io::RobotConfig& config, bool friction) {
  sim::PlantParams p = robot::plant_params(config);
  if (!friction) {
    for (auto& j : p.joints) j.viscous_friction_Nms_per_rad = j.coulomb_friction_Nm = 0.0;
  }
  return p;
}

}  // namespace

PlantSide::PlantSide(const robot::Robot& robot, const ClosedLoopOptions& options)
    : steps_per_tick_(options.plant_steps_per_tick),
      ideal_sensors_(options.ideal_sensors),
      brake_engage_s_(options.brake_engage_s),
      encoder_fault_(options.faults.encoder),
      torque_fault_(options.faults.torque),
      plant_(robot.model, plant_params(robot.config, options.motor_friction)),
      tick_s_(1.0 / robot.config.joint_rate_hz) {
  const int n = robot.model.n;
  if (options.plant_steps_per_tick < 1) throw std::invalid_argument("closed loop: plant_steps_per_tick >= 1");
  if (!(options.velocity_cutoff_hz > 0.0 && options.velocity_cutoff_hz < 0.5 * robot.config.joint_rate_hz)) {
    throw std::invalid_argument("closed loop: velocity_cutoff_hz must be > 0 and below half the joint rate");
  }
  for (int i = 0; i < n; ++i) {
    sensors_.emplace_back(robot::sensor_params(robot.config.joints[static_cast<std::size_t>(i)]),
                          options.seed * 1000003ULL + static_cast<std::uint64_t>(i));
  }
  velocity_filter_ = fw::design_tau_dot(robot.config.joint_rate_hz, options.velocity_cutoff_hz);
  for (model::VectorJ* v : {&theta_measured_, &theta_dot_estimate_, &theta_previous_, &tau_m_, &tau_true_}) v->setZero(n);
  brake_request_.assign(static_cast<std::size_t>(n), false);
  brake_since_s_.assign(static_cast<std::size_t>(n), 0.0);
}

void PlantSide::reset_at_rest(const model::VectorJ& theta, const model::VectorJ& spring_stiffness_Nm_per_rad) {
  const model::Model& model = plant_.model();
  const int n = model.n;
  model::Data data(model);
  model::VectorJ q = theta;
  const auto eq = model::link_equilibrium(model, data, spring_stiffness_Nm_per_rad, theta, q);
  if (!eq.converged) throw std::runtime_error("closed loop: no static equilibrium for the initial motor position");
  sim::PlantState s;
  s.q = q;
  s.theta = theta;
  s.qd.setZero(n);
  s.theta_d.setZero(n);
  plant_.reset(s);
  sample_encoders();
  theta_previous_ = theta_measured_;
  theta_dot_estimate_.setZero(n);
  brake_request_.assign(brake_request_.size(), false);
  brake_since_s_.assign(brake_since_s_.size(), 0.0);
}

fw::JointInputs PlantSide::inputs(int j, double t_s) {
  fw::JointInputs in;
  in.theta = protocol::ThetaWire::from_double(theta_measured_[j]);
  in.theta_dot = protocol::ThetaDotWire::from_double(theta_dot_estimate_[j]);
  in.tau_Nm = fw::TorqueQ::from_double(torque_reading(j, tau_true_[j], t_s));
  return in;
}

fw::JointInputs PlantSide::inputs_at_rest(int j) const {
  fw::JointInputs in;
  in.theta = protocol::ThetaWire::from_double(theta_measured_[j]);
  in.tau_Nm = fw::TorqueQ::from_double(tau_true_[j]);
  return in;
}

void PlantSide::drive(int j, double motor_torque_Nm, bool brake, double t_s) {
  const auto js = static_cast<std::size_t>(j);
  tau_m_[j] = motor_torque_Nm;
  if (brake && !brake_request_[js]) brake_since_s_[js] = t_s;
  brake_request_[js] = brake;
  plant_.set_brake(j, brake && t_s - brake_since_s_[js] >= brake_engage_s_ - 1e-12);
}

void PlantSide::engage_brakes(double t_s) {
  for (std::size_t j = 0; j < brake_request_.size(); ++j) {
    brake_request_[j] = true;
    brake_since_s_[j] = t_s - brake_engage_s_;
    plant_.set_brake(static_cast<int>(j), true);
  }
}

void PlantSide::release_brakes() {
  for (std::size_t j = 0; j < brake_request_.size(); ++j) plant_.set_brake(static_cast<int>(j), false);
}

void PlantSide::advance() {
  plant_.set_motor_torque(tau_m_);
  const double h = tick_s_ / steps_per_tick_;
  for (int k = 0; k < steps_per_tick_; ++k) plant_.step(h);
  sample_encoders();
  for (int i = 0; i < plant_.model().n; ++i) {
    theta_dot_estimate_[i] = velocity_filter_.pole * theta_dot_estimate_[i] +
                             velocity_filter_.gain_per_s * (theta_measured_[i] - theta_previous_[i]);
  }
  theta_previous_ = theta_measured_;
}

void PlantSide::sample_encoders() {
  const auto& s = plant_.state();
  for (int i = 0; i < plant_.model().n; ++i) {
    theta_measured_[i] = ideal_sensors_ ? s.theta[i] : sensors_[static_cast<std::size_t>(i)].encoder_rad(s.theta[i]);
    if (encoder_fault_) theta_measured_[i] = encoder_fault_(i + 1, s.t_s, theta_measured_[i]);
  }
}

double PlantSide::torque_reading(int j, double true_torque_Nm, double t_s) {
  auto& sensor = sensors_[static_cast<std::size_t>(j)];
  const auto& fault = torque_fault_;
  if (ideal_sensors_) return fault ? fault(j + 1, t_s, true_torque_Nm) : true_torque_Nm;
  const double analog = sensor.analog_Nm(true_torque_Nm);
  return sensor.adc_Nm(fault ? fault(j + 1, t_s, analog) : analog);
}

}  // namespace flex::closedloop
