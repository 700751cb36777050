#include "flex/firmware/param_stager.hpp"

#include <bit>

namespace flex::fw {

namespace {

using protocol::AckStatus;
using protocol::ParamOp;

double binary32(std::uint32_t bits) { return static_cast<double>(std::bit_cast<float>(bits)); }

// The staged set's field for a parameter id (the TorqueLoopField numbering); nullptr if unknown.
double* field(TorqueLoopParams& p, std::uint8_t id) {
  const TorqueLoopFieldInfo* info = field_info(static_cast<TorqueLoopField>(id));
  return info == nullptr ? nullptr : &(p.*(info->member));
}

}  // namespace

void ParamStager::reset(const TorqueLoopParams& active) {
  active_ = active;
  active_crc_ = params_record_crc(active);
  staged_ = TorqueLoopParams{};
  staging_ = false;
}

ParamStager::Result ParamStager::handle(const protocol::ParamWriteMsg& p, protocol::JointState state, ControlRequest& request,
                                        CommittedSet& set) {
  if (!accepts_parameters(state)) return {AckStatus::kNotWhileEnabled};  // never while the loop runs, nor in a safe stop or fault
  if (p.op == ParamOp::kAbort) {
    staging_ = false;
    return {AckStatus::kAborted};
  }
  if (p.op == ParamOp::kStage) {
    if (!staging_) staged_ = active_;  // from the set in force
    double* f = field(staged_, p.param);
    if (f == nullptr) return {AckStatus::kUnknownParam};
    *f = binary32(p.value_bits);
    staging_ = true;
    return {AckStatus::kStaged};
  }
  if (!staging_) return {AckStatus::kNothingStaged};
  // Commit: the whole staged set is validated and converted, then swapped in at once.
  staging_ = false;
  CommittedSet designed;
  ParamCheck check = design_torque_loop(staged_, designed.loop);
  // validate() (in design_torque_loop) holds the residual's rule: a valid set designs.
  if (check.ok() && !design_motor_residual(staged_.residual_bandwidth_rad_per_s, staged_.motor_inertia_kgm2, staged_.rate_hz, designed.residual)) {
    check = {ParamStatus::kResidualGainOutOfRange, TorqueLoopField::kResidualBandwidth};
  }
  if (!check.ok()) {
    return {static_cast<AckStatus>(static_cast<std::uint8_t>(AckStatus::kInvalidBase) + static_cast<std::uint8_t>(check.status))};
  }
  // staged_ holds it until settle(): no parameter frame is handled in between (JointBackground).
  designed.limits = design_limits(staged_);
  set = designed;
  request.kind = RequestKind::kCoefficients;
  return {AckStatus::kApplied, true};
}

void ParamStager::settle(bool applied) {
  if (!applied) return;
  active_ = staged_;
  active_crc_ = params_record_crc(active_);
}

}  // namespace flex::fw
