// The scope's capture (control interrupt): armed by a request, triggered now, at the next enable
// or at the next safe stop, then one record a tick of the torque loop's inputs (tau, the u it
// tracked) and output (tau_m) as raw fixed point, with the tau' estimator's state at the start,
// so that a capture can be recomputed bit for bit (flexctl replay-scope). It ends after its K
// ticks or early when the loop stops. The background uploads a complete capture (ScopeUpload);
// the buffer has one writer, this, and is read only while the capture is complete.
#pragma once

#include <cstdint>

#include "flex/firmware/board_channels.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::fw {

class ScopeRecorder {
 public:
  using Phase = protocol::ScopePhase;
  void reset();  // idle, nothing captured (the buffer's content is unused until a capture writes it)

  void arm(protocol::ScopeTrigger trigger, std::uint16_t ticks);
  void abort();
  // Whether a capture starts on this tick of the loop (entering: the first tick of enabled or of
  // safe stop, in that state); then start() with the estimator's state.
  bool triggers(bool entering, protocol::JointState state) const;
  void start(const TauDotState& estimator);
  // One tick's record while capturing; true when this completes the capture.
  bool record(TorqueQ tau, TorqueQ u, TorqueQ tau_m);
  // The loop stopped: a capture in progress ends here (true if one did).
  bool stop();

  Phase phase() const { return phase_; }
  std::uint16_t captured() const { return count_; }
  const TauDotState& start_state() const { return start_; }
  const protocol::ScopeRecord& at(int k) const { return records_[k]; }
  ControlEvent status() const;  // the scope-status event of the current phase

 private:
  protocol::ScopeRecord records_[protocol::kScopeCapacity] = {};
  Phase phase_ = Phase::kIdle;
  protocol::ScopeTrigger trigger_ = protocol::ScopeTrigger::kNow;
  TauDotState start_{};
  std::uint16_t ticks_ = 0, count_ = 0;
};

// Called every tick of the control interrupt: inline.
inline bool ScopeRecorder::triggers(bool entering, protocol::JointState state) const {
  using protocol::JointState;
  using protocol::ScopeTrigger;
  if (phase_ != Phase::kArmed) return false;
  return trigger_ == ScopeTrigger::kNow || (entering && trigger_ == ScopeTrigger::kEnable && state == JointState::kEnabled) ||
         (entering && trigger_ == ScopeTrigger::kSafeStop && state == JointState::kSafeStop);
}

inline bool ScopeRecorder::record(TorqueQ tau, TorqueQ u, TorqueQ tau_m) {
  if (phase_ != Phase::kCapturing) return false;
  // ticks_ <= kScopeCapacity (arm), so count_ stays inside.
  records_[count_++] = {tau.raw(), u.raw(), tau_m.raw()};
  if (count_ < ticks_) return false;
  phase_ = Phase::kComplete;
  return true;
}

inline bool ScopeRecorder::stop() {
  if (phase_ != Phase::kCapturing) return false;
  phase_ = Phase::kComplete;
  return true;
}

}  // namespace flex::fw
