#include "flex/trace/scope_session.hpp"

namespace flex::trace {

ScopeSession::ScopeSession(int joint, int ticks, protocol::ScopeTrigger trigger)
    : joint_(joint), ticks_(ticks), trigger_(trigger), inbox_(protocol::kMaxJoints, false), assembler_(joint) {}

protocol::CanFrame ScopeSession::request(protocol::ScopeOp op) {
  const protocol::ScopeRequestMsg r{op, static_cast<std::uint16_t>(ticks_), trigger_, counter_++};
  return protocol::encode_scope_request(r, joint_);
}

int ScopeSession::requests(double now_s, protocol::CanFrame* out) {
  if (!armed_) {
    armed_ = true;
    out[0] = request(protocol::ScopeOp::kAbort);
    out[1] = request(protocol::ScopeOp::kArm);
    return 2;
  }
  if (complete()) return 0;
  const bool first = phase_ == protocol::ScopePhase::kComplete && !uploading_;
  const bool stalled = uploading_ && now_s - last_progress_s_ > kUploadRetry_s;
  if (!first && !stalled) return 0;
  uploading_ = true;
  ++upload_requests_;
  last_progress_s_ = now_s;
  out[0] = request(protocol::ScopeOp::kUpload);
  return 1;
}

void ScopeSession::take(const protocol::CanFrame& f, double now_s) {
  const auto m = inbox_.receive(f);
  if (m.joint != joint_) return;
  if (m.kind == protocol::NodeInbox::Kind::kScopeStatus) {
    if (m.scope_status.phase == protocol::ScopePhase::kRefusedEnabled) {
      ++refused_;
    } else {
      phase_ = m.scope_status.phase;
    }
  }
  if (m.kind == protocol::NodeInbox::Kind::kScopeData) last_progress_s_ = now_s;  // progressing
  assembler_.feed(m);
}

}  // namespace flex::trace
