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
