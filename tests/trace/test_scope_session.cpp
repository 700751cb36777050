// The scope session's frames (trace/scope_session.hpp), driven frame by frame with a clock the
// test holds: abort and arm first, the upload once the board reports the capture complete, again
// after a refusal or a stall, the capture assembled from the board's frames; another joint's
// frames ignored.
#include <catch2/catch.hpp>

#include "flex/trace/scope_session.hpp"

using namespace flex;

namespace {

protocol::ScopeRequestMsg decoded(const protocol::CanFrame& f, int joint) {
  protocol::ScopeRequestMsg m;
  REQUIRE(protocol::decode_scope_request(f, joint, m) == protocol::DecodeStatus::kOk);
  return m;
}

protocol::CanFrame status(protocol::ScopePhase phase, int captured, int joint, std::uint8_t counter) {
  protocol::ScopeStatusMsg m;
  m.phase = phase;
  m.captured = static_cast<std::uint16_t>(captured);
  m.counter = counter;
  m.previous_tau_raw = 1234;
  return protocol::encode_scope_status(m, joint);
}

protocol::CanFrame data(int index, int joint, std::uint8_t counter) {
  protocol::ScopeDataMsg m;
  m.index = static_cast<std::uint16_t>(index);
  m.counter = counter;
  for (int r = 0; r < protocol::kScopeRecordsPerFrame; ++r) m.records[r] = {index + r, -(index + r), 7 * (index + r)};
  return protocol::encode_scope_data(m, joint);
}

}  // namespace

TEST_CASE("scope session: abort and arm, the upload once captured, the capture whole and in order", "[trace]") {
  trace::ScopeSession s(3, 2 * protocol::kScopeRecordsPerFrame, protocol::ScopeTrigger::kEnable);
  protocol::CanFrame tx[trace::ScopeSession::kMaxRequests];
  REQUIRE(s.requests(0.0, tx) == 2);
  CHECK(decoded(tx[0], 3).op == protocol::ScopeOp::kAbort);
  const auto arm = decoded(tx[1], 3);
  CHECK(arm.op == protocol::ScopeOp::kArm);
  CHECK(arm.ticks == 2 * protocol::kScopeRecordsPerFrame);
  CHECK(arm.trigger == protocol::ScopeTrigger::kEnable);
  CHECK(s.requests(0.1, tx) == 0);  // armed: nothing until the board reports
  s.take(status(protocol::ScopePhase::kArmed, 0, 3, 0), 0.2);
  s.take(status(protocol::ScopePhase::kCapturing, 0, 3, 1), 0.3);
  CHECK(s.requests(0.3, tx) == 0);
  const int n = 2 * protocol::kScopeRecordsPerFrame;
  s.take(status(protocol::ScopePhase::kComplete, n, 3, 2), 0.4);
  REQUIRE(s.requests(0.4, tx) == 1);
  CHECK(decoded(tx[0], 3).op == protocol::ScopeOp::kUpload);
  CHECK(s.upload_requests() == 1);
  s.take(data(0, 4, 0), 0.41);  // another joint's: ignored
  CHECK_FALSE(s.complete());
  s.take(data(0, 3, 0), 0.41);
  CHECK_FALSE(s.complete());
  s.take(data(protocol::kScopeRecordsPerFrame, 3, 1), 0.42);
  REQUIRE(s.complete());
  CHECK(s.requests(1.0, tx) == 0);
  const trace::ScopeCapture c = s.capture();
  CHECK(c.joint == 3);
  CHECK(c.header.previous_tau_raw == 1234);
  REQUIRE(static_cast<int>(c.records.size()) == n);
  for (int k = 0; k < n; ++k) CHECK(c.records[static_cast<std::size_t>(k)].tau_m_raw == 7 * k);
  CHECK(s.frames_rejected() == 0);
}

TEST_CASE("scope session: an upload refused (the joint enabled) or stalled is asked for again after 0.25 s", "[trace]") {
  trace::ScopeSession s(1, protocol::kScopeRecordsPerFrame, protocol::ScopeTrigger::kNow);
  protocol::CanFrame tx[trace::ScopeSession::kMaxRequests];
  REQUIRE(s.requests(0.0, tx) == 2);
  s.take(status(protocol::ScopePhase::kComplete, protocol::kScopeRecordsPerFrame, 1, 0), 0.1);
  REQUIRE(s.requests(0.1, tx) == 1);
  s.take(status(protocol::ScopePhase::kRefusedEnabled, 0, 1, 1), 0.11);
  CHECK(s.refused_while_enabled() == 1);
  CHECK(s.phase() == protocol::ScopePhase::kComplete);  // a refusal is not the capture's phase
  CHECK(s.requests(0.3, tx) == 0);                        // within 0.25 s of the request
  REQUIRE(s.requests(0.36, tx) == 1);                     // past it: again
  CHECK(decoded(tx[0], 1).op == protocol::ScopeOp::kUpload);
  CHECK(s.upload_requests() == 2);
  s.take(data(0, 1, 0), 0.4);
  CHECK(s.complete());
}

TEST_CASE("scope session: a lost data frame restarts the capture's assembly at the next upload", "[trace]") {
  const int n = 2 * protocol::kScopeRecordsPerFrame;
  trace::ScopeSession s(2, n, protocol::ScopeTrigger::kNow);
  protocol::CanFrame tx[trace::ScopeSession::kMaxRequests];
  s.requests(0.0, tx);
  s.take(status(protocol::ScopePhase::kComplete, n, 2, 0), 0.1);
  REQUIRE(s.requests(0.1, tx) == 1);
  s.take(data(protocol::kScopeRecordsPerFrame, 2, 1), 0.12);  // the first frame was lost
  CHECK_FALSE(s.complete());
  REQUIRE(s.requests(0.5, tx) == 1);  // stalled: the upload again, status first
  s.take(status(protocol::ScopePhase::kComplete, n, 2, 2), 0.51);
  s.take(data(0, 2, 3), 0.52);
  s.take(data(protocol::kScopeRecordsPerFrame, 2, 4), 0.53);
  CHECK(s.complete());
}
