// The channels between the board's contexts, and the contexts called in orders other than the
// fixed one (JointApp::tick): a torn command is impossible, a torn telemetry read is detected, a
// full ring counts what it refuses, and a stalled background still trips the watchdog.
#include <catch2/catch.hpp>

#include "flex/firmware/board_channels.hpp"
#include "flex/firmware/joint_app.hpp"
#include "joint_bench.hpp"

using namespace flex;
using namespace flex::fw;
using joint_bench::Bench;

namespace {
struct Wide {
  std::int32_t a = 0, b = 0, c = 0, d = 0;  // written one field at a time: a torn value would mix two commands
};
}  // namespace

TEST_CASE("board channels: the command slot never hands the reader a half-written command", "[channels]") {
  CommandSlot<Wide> slot;
  REQUIRE(slot.sequence() == 0);
  for (std::int32_t v = 1; v <= 50; ++v) {
    const std::uint32_t before = slot.sequence();
    const Wide old = slot.at(before);
    Wide& w = slot.next();
    // The control interrupt preempts the writer after every field: it sees the old command whole.
    std::int32_t* fields[] = {&w.a, &w.b, &w.c, &w.d};
    for (std::int32_t* f : fields) {
      *f = v;
      const std::uint32_t s = slot.sequence();
      CHECK(s == before);
      const Wide& r = slot.at(s);
      CHECK((r.a == old.a && r.b == old.b && r.c == old.c && r.d == old.d));
    }
    slot.publish();
    const Wide& r = slot.at(slot.sequence());
    CHECK(slot.sequence() == before + 1);
    CHECK((r.a == v && r.b == v && r.c == v && r.d == v));
  }
}

TEST_CASE("board channels: a telemetry read that a write lands in is detected and retried", "[channels]") {
  Seqlock<Wide> lock;
  lock.write({1, 1, 1, 1});
  const std::uint32_t s = lock.begin();
  const Wide copy = lock.unchecked();
  CHECK_FALSE(lock.changed_since(s));
  CHECK(copy.d == 1);
  const std::uint32_t s2 = lock.begin();
  lock.update([](Wide& w) { w.a = 2; });  // the control interrupt preempts the reader here
  CHECK(lock.changed_since(s2));          // the reader's copy may be torn: it retries
  const Wide fresh = lock.read();
  CHECK((fresh.a == 2 && fresh.b == 1));
}

TEST_CASE("board channels: a full queue refuses and counts, and keeps its order", "[channels]") {
  SpscQueue<int, 4> q;
  for (int i = 0; i < 4; ++i) CHECK(q.push(i));
  CHECK(q.full());
  CHECK_FALSE(q.push(99));
  CHECK_FALSE(q.push(98));
  CHECK(q.overflows() == 2);
  for (int i = 0; i < 4; ++i) {
    REQUIRE(q.front() != nullptr);
    CHECK(*q.front() == i);
    q.pop();
  }
  CHECK(q.front() == nullptr);
  // The indices run on past the capacity many times.
  for (int i = 0; i < 1000; ++i) {
    CHECK(q.push(i));
    CHECK(*q.front() == i);
    q.pop();
  }
}

TEST_CASE("board contexts: a stalled background still trips the watchdog in the control interrupt", "[channels]") {
  Bench b(2);
  b.tick({b.heartbeat()});
  b.tick({b.control(protocol::ControlCommand::kEnable)});
  b.tick({b.command(1.0)});
  REQUIRE(b.app.state() == protocol::JointState::kEnabled);
  // From here only the control interrupt runs: commands arrive in the ring but nobody decodes them.
  JointInputs in;
  fw::JointAppConfig c;
  int ticks = 0;
  while (b.app.state() == protocol::JointState::kEnabled && ticks < 100) {
    b.app.receive(b.command(1.0));
    (void)b.app.control_tick(in);
    ++ticks;
  }
  CHECK(b.app.state() == protocol::JointState::kSafeStop);
  CHECK(b.app.fault() == protocol::FaultCode::kCommandTimeout);
  CHECK(ticks <= static_cast<int>(c.watchdog_ticks) + 1);
  CHECK(b.app.channels().rx.overflows() > 0);  // the ring filled, and every refused frame is counted
  b.app.background_receive();
  b.app.background_after_tick();
  CHECK(b.app.frames_dropped() == b.app.channels().rx.overflows());  // and in the heartbeat's count
}

TEST_CASE("board contexts: frames landing before or after the control tick change only when they take effect", "[channels]") {
  // The same frames, decoded before the tick (the fixed order) or after it (a frame that arrived
  // late in the tick): the late one takes effect one tick later, nothing else differs.
  for (const bool late : {false, true}) {
    INFO((late ? "after" : "before") << " the control tick");
    Bench b(2);
    b.tick({b.heartbeat()});
    b.tick({b.control(protocol::ControlCommand::kEnable)});
    REQUIRE(b.app.state() == protocol::JointState::kEnabled);
    const std::uint32_t t0 = b.app.now_ticks();
    JointInputs in;
    b.app.receive(b.control(protocol::ControlCommand::kDisable));
    if (!late) b.app.background_receive();
    (void)b.app.control_tick(in);
    CHECK(b.app.state() == (late ? protocol::JointState::kEnabled : protocol::JointState::kReady));
    b.app.background_receive();
    b.app.background_after_tick();
    (void)b.app.control_tick(in);
    b.app.background_after_tick();
    CHECK(b.app.state() == protocol::JointState::kReady);
    CHECK(b.app.now_ticks() == t0 + 2);
    CHECK(b.app.control().coefficients_refused() == 0);
  }
}

TEST_CASE("board contexts: a tick with more frames than the receive ring loses none (the background drains as they come)", "[channels]") {
  // Every frame on the bus reaches every board: the other joints' states, the node's frames. Three
  // rings' worth in one tick, the scope's abort and arm among the last.
  Bench b(2);
  b.tick({b.heartbeat()});
  b.tick({b.control(protocol::ControlCommand::kEnable)});
  REQUIRE(b.app.state() == protocol::JointState::kEnabled);
  std::vector<protocol::CanFrame> rx;
  for (int k = 0; k < 3 * static_cast<int>(BoardChannels::kRxFrames); ++k) {
    protocol::StateMsg other;
    other.counter = static_cast<std::uint8_t>(k);
    rx.push_back(protocol::encode_state(other, 1 + k % 7 == 2 ? 3 : 1 + k % 7));  // never joint 2's own
  }
  rx.push_back(b.command(1.0));
  protocol::ScopeRequestMsg abort{protocol::ScopeOp::kAbort, 8, protocol::ScopeTrigger::kNow, 0};
  protocol::ScopeRequestMsg arm{protocol::ScopeOp::kArm, 8, protocol::ScopeTrigger::kNow, 1};
  rx.push_back(protocol::encode_scope_request(abort, 2));
  rx.push_back(protocol::encode_scope_request(arm, 2));
  b.tick(rx);
  CHECK(b.app.channels().rx.overflows() == 0);
  CHECK(b.app.frames_dropped() == 0);
  for (int k = 0; k < 3; ++k) b.tick({});  // one request a tick: the abort, then the arm
  CHECK(b.app.scope_phase() != protocol::ScopePhase::kIdle);
}
