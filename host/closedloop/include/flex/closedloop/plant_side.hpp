// The robot's physical side in the simulator: the plant (12) and its contacts, the joints' sensors
// (encoder, torque sensor and its ADC: the config's models, seeded, or ideal), the sensor faults of
// the run's plan, the spring-applied brakes' engage time, and each board's velocity estimate from
// its encoder (a difference over one tick and a first-order low-pass, velocity_cutoff_hz: the
// estimator design of the torque loop). What a board reads each tick, and what it drives.
#pragma once

#include <functional>
#include <vector>

#include "flex/firmware/joint_app.hpp"
#include "flex/firmware/torque_loop.hpp"
#include "flex/robot/robot.hpp"
#include "flex/sim/plant.hpp"
#include "flex/sim/sensors.hpp"

namespace flex::closedloop {

struct ClosedLoopOptions;

class PlantSide {
 public:
  PlantSide(const robot::Robot& robot, const ClosedLoopOptions& options);

  // At rest in the static equilibrium of motor position theta on springs K: q = qbar(theta), the
  // encoders sampled, the velocity estimates zero, no brake commanded (release_brakes releases
  // the plant's). Throws
  // std::runtime_error if there is none.
  void reset_at_rest(const model::VectorJ& theta, const model::VectorJ& spring_stiffness_Nm_per_rad);

  // Once a tick, before the boards read: the torque the springs carry now.
  void begin_tick() { tau_true_ = plant_.joint_torque(); }
  // What joint index j's board reads at t_s: its encoder (sampled after the last step), its
  // velocity estimate and its torque sensor now (sensor model, fault, ADC).
  fw::JointInputs inputs(int j, double t_s);
  // What it reads outside the clock (the start-up): its encoder and the springs' torque as they are.
  fw::JointInputs inputs_at_rest(int j) const;
  // Joint index j's motor torque for this tick and its brake as the board commands it at t_s: the
  // brake engages brake_engage_s after it was commanded (spring-applied: released by power).
  void drive(int j, double motor_torque_Nm, bool brake, double t_s);
  // Every brake commanded and engaged (a board waiting in boot from power-on), or released.
  void engage_brakes(double t_s);
  void release_brakes();
  // One joint tick: the plant stepped with the motor torques, the encoders sampled, the velocity
  // estimates updated.
  void advance();

  const sim::Plant& plant() const { return plant_; }
  sim::Plant& plant() { return plant_; }
  const model::VectorJ& motor_torque() const { return tau_m_; }
  double time_s() const { return plant_.state().t_s; }

 private:
  void sample_encoders();
  double torque_reading(int j, double true_torque_Nm, double t_s);

  // What it keeps of the loop's options (copies: the loop may move).
  int steps_per_tick_;
  bool ideal_sensors_;
  double brake_engage_s_;
  std::function<double(int, double, double)> encoder_fault_, torque_fault_;
  sim::Plant plant_;
  std::vector<sim::JointSensors> sensors_;
  fw::TauDotDesign velocity_filter_{};
  double tick_s_;
  model::VectorJ theta_measured_, theta_dot_estimate_, theta_previous_, tau_m_, tau_true_;
  std::vector<bool> brake_request_;
  std::vector<double> brake_since_s_;
};

}  // namespace flex::closedloop
