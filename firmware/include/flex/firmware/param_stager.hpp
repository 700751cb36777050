// Parameter sets over the bus (background): stage field by field, then commit the whole set, which
// is validated and designed (software double: background only: the torque loop's coefficients, the
// residual's and the limits) and goes to the control interrupt as one request; abort drops the staged set. Only while the motor is off and nothing is latched
// (accepts_parameters), so a set never changes under a running loop. A committed set becomes the
// active one only when the control interrupt has applied it (settle()): the active set is what
// the loop runs.
#pragma once

#include <cstdint>

#include "flex/common/joint_params.hpp"
#include "flex/common/joint_params_record.hpp"
#include "flex/firmware/board_channels.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::fw {

class ParamStager {
 public:
  void reset(const TorqueLoopParams& active);

  struct Result {
    protocol::AckStatus status = protocol::AckStatus::kStaged;
    bool commit = false;  // kApplied: `request` is a kCoefficients request, `set` holds its set
  };
  // One parameter frame, in the state the board will be in when the control interrupt applies it.
  // `set` is written only by a valid commit.
  Result handle(const protocol::ParamWriteMsg& p, protocol::JointState state, ControlRequest& request, CommittedSet& set);

  // The last commit's fate (called once for each commit that returned commit = true): applied by
  // the control interrupt (it becomes the active set) or refused there (the state changed before
  // it took effect). No parameter frame is handled in between (JointBackground holds them back),
  // so the committed set waits in the staging buffer.
  void settle(bool applied);

  const TorqueLoopParams& active() const { return active_; }
  // The configuration CRC of the active set (params_record_crc, joint_params_record.hpp): what
  // the board's identity reports, and what the node computes from ROBOT.yaml.
  std::uint32_t active_crc() const { return active_crc_; }

 private:
  TorqueLoopParams active_{}, staged_{};
  std::uint32_t active_crc_ = 0;
  bool staging_ = false;
};

}  // namespace flex::fw
