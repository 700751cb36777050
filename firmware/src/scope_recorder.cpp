#include "flex/firmware/scope_recorder.hpp"

namespace flex::fw {

using protocol::JointState;
using protocol::ScopeTrigger;

void ScopeRecorder::reset() {
  phase_ = Phase::kIdle;
  trigger_ = ScopeTrigger::kNow;
  start_ = TauDotState{};
  ticks_ = count_ = 0;
}

void ScopeRecorder::arm(ScopeTrigger trigger, std::uint16_t ticks) {
  phase_ = Phase::kArmed;
  trigger_ = trigger;
  // 1 ... kScopeCapacity (the request's layout already bounds it; the buffer must never depend on that)
  ticks_ = ticks < 1 ? 1 : ticks > protocol::kScopeCapacity ? static_cast<std::uint16_t>(protocol::kScopeCapacity) : ticks;
  count_ = 0;
  start_ = TauDotState{};
}

void ScopeRecorder::abort() {
  phase_ = Phase::kIdle;
  count_ = 0;
}


void ScopeRecorder::start(const TauDotState& estimator) {
  phase_ = Phase::kCapturing;
  start_ = estimator;
}



ControlEvent ScopeRecorder::status() const {
  ControlEvent e;
  e.kind = ControlEvent::Kind::kScopeStatus;
  e.phase = phase_;
  e.captured = count_;
  e.start = start_;
  return e;
}

}  // namespace flex::fw
