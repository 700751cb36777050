// A parameter set's supervision limits (TorqueLoopParams: the clamps on u, the safe stop's
// damping, the sensor checks) in the control interrupt's fixed point. Converted in the background
// (software double) when the board starts and when a set is committed, and carried to the control
// interrupt in the same request as the torque loop's coefficients: a set is applied whole.
#pragma once

#include <climits>
#include <cstdint>

#include "flex/common/joint_params.hpp"
#include "flex/firmware/torque_formats.hpp"

namespace flex::fw {

// A range a raw value must stay inside, [lo, hi]: the limits turned into 32-bit bounds once, in
// the background, so that the check tick compares in 32 bits (the control interrupt's worst case).
struct RawBounds {
  std::int32_t lo = INT32_MIN, hi = INT32_MAX;  // the default: nothing is outside
  bool outside(std::int32_t raw) const { return raw < lo || raw > hi; }
};

// The supervisor's checks as it compares them (supervisor.hpp).
struct SupervisorBounds {
  RawBounds speed{};             // theta' (ThetaDotWire raw): over-speed
  RawBounds tau{};               // tau (TorqueQ raw): at full scale; off: nothing outside
  RawBounds residual{};          // the motor residual (TorqueQ raw); off: nothing outside
  std::int64_t window_step = 0;  // the encoder's step limit (ThetaWire raw) over a check window; 0: off
};

struct BoardLimits {
  TorqueQ torque_limit_Nm{};        // |u|
  TorqueQ torque_step_limit_Nm{};   // |u[k] - u[k-1]| per tick
  DampingQ safe_stop_damping_Nms_per_rad{};
  SupervisorBounds checks{};
};

// The limits of a set that passed validate() (its ranges keep every conversion inside its format).
BoardLimits design_limits(const TorqueLoopParams& p);

}  // namespace flex::fw
