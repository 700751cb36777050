// Parameter sets over the bus (background): stage field by field, then commit the whole set, which
// is validated and designed (software double: background only) and goes to the control interrupt
// as one request; abort drops the staged set. Only while the motor is off and nothing is latched
// (accepts_parameters), so a set never changes under a running loop.
#pragma once

#include <cstdint>

#include "flex/common/joint_params.hpp"
#include "flex/firmware/board_channels.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::fw {

class ParamStager {
 public:
  void reset(const TorqueLoopParams& active, double residual_bandwidth_rad_per_s);

  struct Result {
    protocol::AckStatus status = protocol::AckStatus::kStaged;
    bool commit = false;  // kApplied: `request` holds the new coefficients for the control interrupt
  };
  // One parameter frame, in the state the board will be in when the control interrupt applies it.
  Result handle(const protocol::ParamWriteMsg& p, protocol::JointState state, ControlRequest& request);

  const TorqueLoopParams& active() const { return active_; }

 private:
  TorqueLoopParams active_{}, staged_{};
  bool staging_ = false;
  double residual_bandwidth_rad_per_s_ = 0.0;
};

}  // namespace flex::fw
