#include "flex/firmware/supervisor.hpp"

namespace flex::fw {

void Supervisor::reset(const SupervisorBounds& bounds, const MotorResidualCoefficients& residual) {
  set_limits(bounds, residual);
  window_theta_ = protocol::ThetaWire::zero();
  window_start_ = 0;
  was_bus_off_ = false;
  bus_off_count_ = 0;
}

void Supervisor::start(const JointInputs& in, std::uint32_t now) {
  residual_.reset(in.theta_dot);
  window_theta_ = in.theta;
  window_start_ = now;
}

}  // namespace flex::fw
