// One scope session with a joint board, as frames (flexctl scope drives it over a port): abort
// (it resynchronizes the board's counter of scope requests) and arm; once the board reports the
// capture complete, an upload; the upload asked for again when the board refused it (the joint
// enabled) or when no data frame came for kUploadRetry_s; the capture assembled from the status
// and data frames (ScopeAssembler). No port and no clock of its own: the caller passes the time,
// so that a test drives it frame by frame.
#pragma once

#include "flex/protocol/codec.hpp"
#include "flex/trace/scope.hpp"

namespace flex::trace {

class ScopeSession {
 public:
  static constexpr double kUploadRetry_s = 0.25;  // a board's upload of 256 ticks takes some 10 ms at 3 kHz
  static constexpr int kMaxRequests = 2;          // frames one requests() call writes at most

  // ticks: 1 ... protocol::kScopeCapacity (the board refuses others).
  ScopeSession(int joint, int ticks, protocol::ScopeTrigger trigger);

  // The request frames due at now_s, into out (room for kMaxRequests); their count.
  int requests(double now_s, protocol::CanFrame* out);
  // A frame from the bus (any: another joint's and other messages are ignored).
  void take(const protocol::CanFrame& f, double now_s);

  bool complete() const { return assembler_.complete(); }
  ScopeCapture capture() const { return assembler_.capture(); }
  protocol::ScopePhase phase() const { return phase_; }  // the board's last reported phase (refusals aside)
  int upload_requests() const { return upload_requests_; }
  int refused_while_enabled() const { return refused_; }  // uploads the board refused (the joint was enabled)
  std::uint64_t frames_rejected() const { return inbox_.counts().total_rejected(); }

 private:
  protocol::CanFrame request(protocol::ScopeOp op);
  int joint_, ticks_;
  protocol::ScopeTrigger trigger_;
  protocol::NodeInbox inbox_;
  ScopeAssembler assembler_;
  protocol::ScopePhase phase_ = protocol::ScopePhase::kIdle;
  std::uint8_t counter_ = 0;
  bool armed_ = false, uploading_ = false;
  int upload_requests_ = 0, refused_ = 0;
  double last_progress_s_ = 0.0;
};

}  // namespace flex::trace
