// The E2E receiver against the AUTOSAR E2E fault model: repetition, loss, delay, incorrect
// sequence, insertion, replay, masquerade, corruption; per alive counter (the shared table, also
// run on the Cortex-M4), through the inboxes, and at the board: a refused command never feeds the
// watchdog.
#include <catch2/catch.hpp>
#include <vector>

#include "e2e_fault_model.hpp"
#include "flex/firmware/joint_app.hpp"
#include "flex/protocol/codec.hpp"

using namespace flex;
using namespace flex::protocol;

namespace {

CanFrame command_frame(std::uint8_t counter, bool classic, int joint) {
  CommandMsg m;
  m.counter = counter;
  for (int j = 0; j < kMaxJoints; ++j) m.u[j] = TorqueWire::from_raw(64 * (j + 1));
  return classic ? encode_command_part(m, (joint - 1) / 3 + 1) : encode_command(m);
}

}  // namespace

TEST_CASE("e2e: every case of the fault model, per alive counter", "[e2e]") {
  for (const auto& c : e2e_cases::kCases) {
    INFO(c.fault << ": " << c.what);
    AliveCounter a(c.bits, 2, 2);
    for (int k = 0; k < c.steps; ++k) {
      INFO("frame " << k << ", counter " << int(c.step[k].counter));
      CHECK(describe(a.check(c.step[k].counter)) == std::string(describe(c.step[k].expected)));
    }
  }
}

TEST_CASE("e2e: the fault model through a board's inbox: delivered exactly when accepted, every refusal counted by reason", "[e2e]") {
  for (const auto& c : e2e_cases::kCases) {
    INFO(c.fault);
    const bool classic = c.bits == 4;
    JointInbox inbox(3, classic);
    std::uint32_t expected[static_cast<int>(DecodeStatus::kCount)] = {};
    for (int k = 0; k < c.steps; ++k) {
      const auto m = inbox.receive(command_frame(c.step[k].counter, classic, 3));
      CHECK((m.kind == JointInbox::Kind::kCommand) == (c.step[k].expected == DecodeStatus::kOk));
      ++expected[static_cast<int>(c.step[k].expected)];
    }
    CHECK(inbox.counts().accepted == expected[0]);
    for (int s = 1; s < static_cast<int>(DecodeStatus::kCount); ++s) CHECK(inbox.counts().rejected[s] == expected[s]);
  }
}

TEST_CASE("e2e: corruption and masquerade are refused by the CRC over the data ID and change no counter", "[e2e]") {
  JointInbox inbox(3, false);
  REQUIRE(inbox.receive(command_frame(10, false, 3)).kind == JointInbox::Kind::kCommand);
  // Corruption: every single-bit error of the next frame is refused.
  const CanFrame next = command_frame(11, false, 3);
  int refused = 0;
  for (int byte = 0; byte < next.len; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      CanFrame bad = next;
      bad.data[byte] = static_cast<std::uint8_t>(bad.data[byte] ^ (1u << bit));
      refused += inbox.receive(bad).kind == JointInbox::Kind::kNone ? 1 : 0;
    }
  }
  CHECK(refused == 8 * next.len);
  CHECK(inbox.counts().total_rejected() == static_cast<std::uint32_t>(8 * next.len));
  // Masquerade: joint 4's parameter write, counter in order, under joint 3's identifier.
  CanFrame masked = encode_param_write({1, ParamOp::kStage, 0, 0}, 4);
  masked.id = encode_param_write({1, ParamOp::kStage, 0, 0}, 3).id;
  CHECK(inbox.receive(masked).kind == JointInbox::Kind::kNone);
  CHECK(inbox.counts().rejected[static_cast<int>(DecodeStatus::kBadCrc)] == static_cast<std::uint32_t>(8 * next.len) + 1);
  // None of it moved the command stream: the genuine next frame is accepted.
  CHECK(inbox.receive(next).kind == JointInbox::Kind::kCommand);
}

TEST_CASE("e2e: a control frame for another joint is checked on the one control stream, and a broadcast after it is accepted",
          "[e2e]") {
  JointInbox inbox(3, false);
  std::uint8_t counter = 0;
  for (int k = 0; k < 3; ++k) {  // three frames for joint 5: checked, counted, not delivered
    CHECK(inbox.receive(encode_control({5, ControlCommand::kEnable, counter++})).kind == JointInbox::Kind::kNone);
  }
  CHECK(inbox.counts().accepted == 3);
  CHECK(inbox.counts().total_rejected() == 0);
  const auto stop = inbox.receive(encode_control({0, ControlCommand::kStop, counter++}));
  REQUIRE(stop.kind == JointInbox::Kind::kControl);
  CHECK(stop.control.command == ControlCommand::kStop);
  // A replay of the first frame for joint 5 is stale on this stream too.
  CHECK(inbox.receive(encode_control({5, ControlCommand::kEnable, 0})).kind == JointInbox::Kind::kNone);
  CHECK(inbox.counts().rejected[static_cast<int>(DecodeStatus::kCounterStale)] == 1);
  CHECK(inbox.receive(encode_control({3, ControlCommand::kDisable, counter++})).kind == JointInbox::Kind::kControl);
}

TEST_CASE("e2e: the node refuses replayed, delayed and repeated states", "[e2e]") {
  NodeInbox node(7, false);
  StateMsg s;
  s.state = JointState::kEnabled;
  std::vector<CanFrame> sent;
  for (int k = 0; k < 100; ++k) {
    s.counter = static_cast<std::uint8_t>(k);
    sent.push_back(encode_state(s, 4));
    REQUIRE(node.receive(sent.back()).kind == NodeInbox::Kind::kState);
  }
  for (int k = 50; k < 60; ++k) CHECK(node.receive(sent[static_cast<std::size_t>(k)]).kind == NodeInbox::Kind::kNone);
  CHECK(node.receive(sent.back()).kind == NodeInbox::Kind::kNone);
  CHECK(node.counts().rejected[static_cast<int>(DecodeStatus::kCounterStale)] == 10);
  CHECK(node.counts().rejected[static_cast<int>(DecodeStatus::kCounterRepeated)] == 1);
  s.counter = 100;
  CHECK(node.receive(encode_state(s, 4)).kind == NodeInbox::Kind::kState);
}

TEST_CASE("e2e: replayed commands do not feed the board's watchdog: the stop comes at its exact tick", "[e2e]") {
  fw::JointAppConfig config;
  config.joint = 3;
  fw::JointApp app;
  REQUIRE(fw::JointApp::create(config, app));
  std::uint8_t control = 0;
  HeartbeatMsg hb;
  hb.state = JointState::kReady;
  std::vector<CanFrame> history;
  const fw::JointInputs in{};
  auto tick = [&](std::vector<CanFrame> rx) { return app.tick(rx.data(), static_cast<int>(rx.size()), in); };
  tick({encode_node_heartbeat(hb)});
  for (int k = 0; k < 100; ++k) history.push_back(command_frame(static_cast<std::uint8_t>(k), false, 3));
  tick({history[0], encode_control({0, ControlCommand::kEnable, control++})});
  REQUIRE(app.state() == JointState::kEnabled);
  for (std::size_t k = 1; k < history.size(); ++k) tick({history[k]});  // one command a tick
  REQUIRE(app.state() == JointState::kEnabled);
  const std::uint32_t last_valid = app.now_ticks();
  // From here only replays (counters 50..99, one a tick): each refused as stale.
  std::size_t replayed = 50;
  while (app.state() == JointState::kEnabled && app.now_ticks() < last_valid + 100) tick({history[replayed++ % history.size()]});
  CHECK(app.fault() == FaultCode::kCommandTimeout);
  CHECK(app.now_ticks() == last_valid + config.watchdog_ticks + 1);  // the deadline passed: one tick after it
  CHECK(app.counts().rejected[static_cast<int>(DecodeStatus::kCounterStale)] == config.watchdog_ticks + 1);
}

namespace {

// One frame of each stream a board follows, with a given counter (joint 3).
CanFrame board_stream_frame(int stream, std::uint8_t counter) {
  switch (stream) {
    case 0: return command_frame(counter, false, 3);
    case 1: return encode_control({0, ControlCommand::kDisable, counter});
    case 2: return encode_param_write({1, ParamOp::kAbort, 0, counter}, 3);
    case 3: {
      HeartbeatMsg h;
      h.counter = counter;
      return encode_node_heartbeat(h);
    }
    default: return encode_scope_request({ScopeOp::kAbort, 1, ScopeTrigger::kNow, counter}, 3);
  }
}

// One frame of each stream the node follows, from joint 4.
CanFrame node_stream_frame(int stream, std::uint8_t counter) {
  switch (stream) {
    case 0: {
      StateMsg s;
      s.counter = counter;
      return encode_state(s, 4);
    }
    case 1: return encode_emergency({FaultCode::kEncoder, JointState::kSafeStop, counter}, 4);
    case 2: return encode_param_ack({1, ParamOp::kAbort, 0, counter}, 4);
    default: {
      HeartbeatMsg h;
      h.counter = counter;
      return encode_joint_heartbeat(h, 4);
    }
  }
}

}  // namespace

TEST_CASE("e2e: every stream of a board and of the node counts its own 8 bits, wraps, and resynchronizes at a reset", "[e2e]") {
  const std::uint8_t counters[] = {254, 255, 0, 128};  // in order, the wrap, then half the range ahead: a jump
  const bool delivered[] = {true, true, true, false};
  for (int stream = 0; stream < 5; ++stream) {
    INFO("board stream " << stream);
    JointInbox inbox(3, false);
    for (int k = 0; k < 4; ++k) CHECK((inbox.receive(board_stream_frame(stream, counters[k])).kind != JointInbox::Kind::kNone) == delivered[k]);
    CHECK(inbox.counts().rejected[static_cast<int>(DecodeStatus::kCounterSkipped)] == 1);
    CHECK(inbox.receive(board_stream_frame(stream, 1)).kind != JointInbox::Kind::kNone);  // the stream goes on
    inbox.reset_counters();
    CHECK(inbox.receive(board_stream_frame(stream, 77)).kind != JointInbox::Kind::kNone);  // any counter after a reset
    CanFrame bad = board_stream_frame(stream, 78);
    bad.data[0] ^= 0x01;
    CHECK(inbox.receive(bad).kind == JointInbox::Kind::kNone);  // every stream's frames decoded and checked
    CHECK(inbox.counts().rejected[static_cast<int>(DecodeStatus::kBadCrc)] == 1);
  }
  for (int stream = 0; stream < 4; ++stream) {
    INFO("node stream " << stream);
    NodeInbox inbox(7, false);
    for (int k = 0; k < 4; ++k) CHECK((inbox.receive(node_stream_frame(stream, counters[k])).kind != NodeInbox::Kind::kNone) == delivered[k]);
    CHECK(inbox.counts().rejected[static_cast<int>(DecodeStatus::kCounterSkipped)] == 1);
    inbox.reset_counters();
    CHECK(inbox.receive(node_stream_frame(stream, 77)).kind != NodeInbox::Kind::kNone);
  }
  // Scope uploads tolerate any gap (a cut upload is retried), but not a repeat.
  NodeInbox node(7, false);
  ScopeDataMsg d;
  d.counter = 3;
  CHECK(node.receive(encode_scope_data(d, 4)).kind == NodeInbox::Kind::kScopeData);
  d.counter = 200;
  CHECK(node.receive(encode_scope_data(d, 4)).kind == NodeInbox::Kind::kScopeData);
  CHECK(node.receive(encode_scope_data(d, 4)).kind == NodeInbox::Kind::kNone);
  ScopeStatusMsg st;
  st.counter = 9;
  CHECK(node.receive(encode_scope_status(st, 4)).kind == NodeInbox::Kind::kScopeStatus);
  st.counter = 100;
  CHECK(node.receive(encode_scope_status(st, 4)).kind == NodeInbox::Kind::kScopeStatus);
  CHECK(node.receive(encode_scope_status(st, 4)).kind == NodeInbox::Kind::kNone);  // a repeat
  node.reset_counters();
  d.counter = 200;
  CHECK(node.receive(encode_scope_data(d, 4)).kind == NodeInbox::Kind::kScopeData);  // synchronizes again after a reset
  st.counter = 100;
  CHECK(node.receive(encode_scope_status(st, 4)).kind == NodeInbox::Kind::kScopeStatus);
}

TEST_CASE("e2e: the node pairs classic state halves of one counter only, each B once, and a reset drops a waiting A", "[e2e]") {
  NodeInbox node(7, true);
  StateMsg s;
  s.theta = ThetaWire::from_raw(4242);
  s.tau = TorqueWire::from_raw(-77);
  s.state = JointState::kSafeStop;
  s.fault = FaultCode::kEncoder;
  s.counter = 10;
  CHECK(node.receive(encode_state_b(s, 2)).kind == NodeInbox::Kind::kNone);  // a B with no A
  CHECK(node.counts().rejected[static_cast<int>(DecodeStatus::kCounterSkipped)] == 1);
  CHECK(node.receive(encode_state_a(s, 2)).kind == NodeInbox::Kind::kNone);  // waits
  const auto m = node.receive(encode_state_b(s, 2));
  REQUIRE(m.kind == NodeInbox::Kind::kState);
  CHECK(m.joint == 2);
  CHECK(m.state.theta == s.theta);
  CHECK(m.state.tau == s.tau);
  CHECK(m.state.state == s.state);
  CHECK(m.state.counter == 10);
  CHECK(m.state.fault == s.fault);
  CHECK(node.receive(encode_emergency({FaultCode::kEncoder, JointState::kSafeStop, 0}, 2)).kind == NodeInbox::Kind::kEmergency);
  CHECK(node.receive(encode_state_b(s, 2)).kind == NodeInbox::Kind::kNone);  // its A was used
  s.counter = 11;
  node.receive(encode_state_a(s, 2));
  node.reset_counters();
  CHECK(node.receive(encode_state_b(s, 2)).kind == NodeInbox::Kind::kNone);  // the A before the reset is gone
  node.receive(encode_state_a(s, 2));
  CHECK(node.receive(encode_state_b(s, 2)).kind == NodeInbox::Kind::kState);  // first after the reset: synchronizes
  // An FD state on a classic node (the other bus's variant), a joint this robot lacks, and the node's own frames.
  CHECK(node.receive(encode_state(s, 2)).kind == NodeInbox::Kind::kNone);
  CHECK(node.counts().rejected[static_cast<int>(DecodeStatus::kWrongLength)] == 1);
  NodeInbox fd(7, false);
  CHECK(fd.receive(encode_state_a(s, 2)).kind == NodeInbox::Kind::kNone);
  CHECK(fd.counts().rejected[static_cast<int>(DecodeStatus::kWrongLength)] == 1);
  // Each joint its own streams, joint 1 and 7 included: the same counter from every joint is accepted.
  for (const std::uint8_t counter : {5, 6}) {
    for (int j = 1; j <= kMaxJoints; ++j) {
      INFO("joint " << j << ", counter " << int(counter));
      s.counter = counter;
      const auto got = fd.receive(encode_state(s, j));
      CHECK(got.kind == NodeInbox::Kind::kState);
      CHECK(got.joint == j);
    }
  }
  // Exactly those 14 accepted and the one refusal above: no stream wrote outside its own.
  CHECK(fd.counts().accepted == 2 * kMaxJoints);
  CHECK(fd.counts().total_rejected() == 1);
  for (int j = 1; j <= kMaxJoints; ++j) {  // and every joint's stream is at counter 6
    s.counter = 6;
    CHECK(fd.receive(encode_state(s, j)).kind == NodeInbox::Kind::kNone);
  }
  CHECK(fd.counts().rejected[static_cast<int>(DecodeStatus::kCounterRepeated)] == static_cast<std::uint32_t>(kMaxJoints));
  NodeInbox five(5, false);
  CHECK(five.receive(encode_state(s, 6)).kind == NodeInbox::Kind::kNone);
  CHECK(five.receive(encode_command(CommandMsg{})).kind == NodeInbox::Kind::kNone);
  CHECK(five.counts().total_rejected() == 0);
  CHECK(five.counts().accepted == 0);
  CHECK(five.receive(encode_state(s, 5)).kind == NodeInbox::Kind::kState);
}

namespace {

// A CRC computed bit by bit from its parameters (the Rocksoft model), independent of crc.hpp.
std::uint32_t reference_crc(const std::vector<std::uint8_t>& bytes, int width, std::uint32_t poly, std::uint32_t init, bool reflected,
                            std::uint32_t xorout) {
  const std::uint32_t top = 1u << (width - 1), mask = width == 32 ? 0xFFFFFFFFu : (1u << width) - 1u;
  std::uint32_t reg = init;
  for (std::uint8_t byte : bytes) {
    for (int i = 0; i < 8; ++i) {
      const int bit = reflected ? (byte >> i) & 1 : (byte >> (7 - i)) & 1;
      const bool feedback = ((reg & top) != 0) != (bit != 0);
      reg = (reg << 1) & mask;
      if (feedback) reg ^= poly;
    }
  }
  if (reflected) {
    std::uint32_t r = 0;
    for (int i = 0; i < width; ++i) r |= ((reg >> i) & 1u) << (width - 1 - i);
    reg = r;
  }
  return (reg ^ xorout) & mask;
}

// The frame's E2E CRC as the DBC describes it: over the identifier (2 bytes, little-endian) and
// every payload byte outside the CRC's own.
std::uint32_t reference_e2e_crc(const Layout& l, const CanFrame& f) {
  std::vector<std::uint8_t> bytes = {static_cast<std::uint8_t>(f.id & 0xFF), static_cast<std::uint8_t>(f.id >> 8)};
  const int width = l.crc == CrcKind::kCrc32P4 ? 32 : l.crc == CrcKind::kCrc16Ccitt ? 16 : 8;
  for (int k = 0; k < l.length; ++k) {
    if (k < l.crc_byte || k >= l.crc_byte + width / 8) bytes.push_back(f.data[k]);
  }
  switch (l.crc) {
    case CrcKind::kCrc32P4: return reference_crc(bytes, 32, 0xF4ACFB13u, 0xFFFFFFFFu, true, 0xFFFFFFFFu);
    case CrcKind::kCrc16Ccitt: return reference_crc(bytes, 16, 0x1021u, 0xFFFFu, false, 0);
    default: return reference_crc(bytes, 8, 0x1Du, 0xFFu, false, 0xFFu);
  }
}

void sign(const Layout& l, CanFrame& f) {
  const std::uint32_t crc = reference_e2e_crc(l, f);
  const int n = l.crc == CrcKind::kCrc32P4 ? 4 : l.crc == CrcKind::kCrc16Ccitt ? 2 : 1;
  for (int k = 0; k < n; ++k) f.data[l.crc_byte + k] = static_cast<std::uint8_t>(crc >> (8 * k));
}

bool used(const Layout& l, int b) {
  const int n = l.crc == CrcKind::kCrc32P4 ? 4 : l.crc == CrcKind::kCrc16Ccitt ? 2 : 1;
  if (b >= 8 * l.crc_byte && b < 8 * (l.crc_byte + n)) return true;
  for (int i = 0; i < l.signal_count; ++i) {
    if (b >= l.signals[i].start_bit && b < l.signals[i].start_bit + l.signals[i].length) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("e2e: every frame's CRC is the one an independent implementation computes, every padding bit is refused", "[e2e]") {
  const std::vector<std::uint8_t> check = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  REQUIRE(reference_crc(check, 32, 0xF4ACFB13u, 0xFFFFFFFFu, true, 0xFFFFFFFFu) == 0x1697D06Au);  // CRC-32/AUTOSAR
  REQUIRE(reference_crc(check, 16, 0x1021u, 0xFFFFu, false, 0) == 0x29B1u);                      // CRC-16/CCITT-FALSE
  REQUIRE(reference_crc(check, 8, 0x1Du, 0xFFu, false, 0xFFu) == 0x4Bu);                        // CRC-8/SAE-J1850
  for (const Layout* l : kAllLayouts) {
    INFO(l->name);
    CHECK(l->signal_count < kMaxSignals);  // the decoder's arrays have a spare, zero element (tools/mutate/equivalent.txt)
    CHECK(used(*l, 0));                     // bit 0 is a signal's (the padding check may start anywhere before it)
    std::int32_t raw[kMaxSignals] = {};
    for (int i = 0; i < l->signal_count; ++i) raw[i] = l->signals[i].min_raw < 0 ? -1 : l->signals[i].max_raw;  // bits set
    CanFrame f;
    REQUIRE(encode_raw(*l, 2, raw, f));
    const std::uint32_t crc = reference_e2e_crc(*l, f);
    std::uint32_t carried = 0;
    const int n = l->crc == CrcKind::kCrc32P4 ? 4 : l->crc == CrcKind::kCrc16Ccitt ? 2 : 1;
    for (int k = 0; k < n; ++k) carried |= static_cast<std::uint32_t>(f.data[l->crc_byte + k]) << (8 * k);
    CHECK(carried == crc);
    std::int32_t out[kMaxSignals];
    CanFrame beyond = f;  // bytes past the frame's length are not the frame's: ignored
    for (int k = l->length; k < static_cast<int>(sizeof beyond.data); ++k) beyond.data[k] = 0xFF;
    CHECK(decode_raw(*l, 2, beyond, out) == DecodeStatus::kOk);
    int padding = 0;
    for (int b = 0; b < 8 * l->length; ++b) {
      if (used(*l, b)) continue;
      ++padding;
      CanFrame p = f;
      p.data[b / 8] = static_cast<std::uint8_t>(p.data[b / 8] | (1u << (b % 8)));
      sign(*l, p);  // a correct CRC over the wrong padding: the padding check must refuse it
      INFO("padding bit " << b);
      CHECK(decode_raw(*l, 2, p, out) == DecodeStatus::kBadPadding);
    }
    INFO(padding << " padding bits");
  }
}
