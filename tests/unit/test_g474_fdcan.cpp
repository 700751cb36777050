// FDCAN1 of the STM32G474 (hal/stm32g474/fdcan.hpp) against the register-level model of RM0440's
// FDCAN (tests/support/g474_fdcan_model.hpp): the configuration (bit timing registers, the board's
// filters, classic CAN), the receive and transmit paths of the joint-board runtime through it
// (frames into JointApp's receive interrupt, its answers out of its transmit queue), Rx FIFO
// overflow, a full Tx FIFO, and bus-off with its recovery.
#include <catch2/catch.hpp>
#include <cstdint>
#include <vector>

#include "flex/firmware/joint_app.hpp"
#include "flex/hal/stm32g474/fdcan.hpp"
#include "flex/protocol/codec.hpp"
#include "flex/protocol/messages.hpp"
#include "g474_fdcan_model.hpp"

using namespace flex;
namespace c = hal::stm32g474::fdcan;
using Fdcan = hal::stm32g474::G474Fdcan<test::G474FdcanModel>;

namespace {

constexpr int kJoint = 2;

// The identifiers from the node to joint 2 (the acceptance list the board file builds).
std::vector<std::uint16_t> joint_ids() {
  using namespace protocol;
  return {static_cast<std::uint16_t>(frame_id(kCommandLayout, kJoint)), static_cast<std::uint16_t>(frame_id(kControlLayout, kJoint)),
          static_cast<std::uint16_t>(frame_id(kParamWriteLayout, kJoint)), static_cast<std::uint16_t>(frame_id(kNodeHeartbeatLayout, kJoint)),
          static_cast<std::uint16_t>(frame_id(kBoardQueryLayout, kJoint)), static_cast<std::uint16_t>(frame_id(kBootCommandLayout, kJoint))};
}

hal::stm32g474::FdcanSettings settings(const std::vector<std::uint16_t>& ids, bool fd = true) {
  hal::stm32g474::FdcanSettings s;
  s.timing = hal::stm32g474::compute_fdcan_timing(160'000'000, 1'000'000, 5'000'000);
  s.fd = fd;
  s.accept_ids = ids.data();
  s.accept_count = static_cast<int>(ids.size());
  return s;
}

protocol::CanFrame frame(std::uint32_t id, std::uint8_t len, bool fd, std::uint8_t seed) {
  protocol::CanFrame f;
  f.id = id;
  f.len = len;
  f.fd = fd;
  f.brs = fd;
  for (int i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(seed + 7 * i);
  return f;
}

bool same(const protocol::CanFrame& a, const protocol::CanFrame& b) {
  if (a.id != b.id || a.len != b.len || a.fd != b.fd || a.brs != b.brs) return false;
  for (int i = 0; i < a.len; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("g474 fdcan: configured in INIT and CCE: the bit timing, the board's identifiers only, FD with bit-rate switching", "[g474]") {
  test::G474FdcanModel m;
  Fdcan can(m);
  const auto ids = joint_ids();
  REQUIRE(can.configure(settings(ids)));
  const auto t = hal::stm32g474::compute_fdcan_timing(160'000'000, 1'000'000, 5'000'000);
  CHECK(m.read32(c::kFdcan1Base + c::kNbtp) == hal::stm32g474::nbtp(t.nominal));
  CHECK(m.read32(c::kFdcan1Base + c::kDbtp) == hal::stm32g474::dbtp(t.data, true));
  CHECK(m.read32(c::kFdcan1Base + c::kTdcr) == hal::stm32g474::tdcr(t.data));
  const std::uint32_t cccr = m.read32(c::kFdcan1Base + c::kCccr);
  CHECK((cccr & c::cccr::kInit) == 0);
  CHECK((cccr & (c::cccr::kFdoe | c::cccr::kBrse)) == (c::cccr::kFdoe | c::cccr::kBrse));
  // Only the board's own frames reach its FIFO.
  protocol::CanFrame out;
  for (const std::uint16_t id : ids) {
    CHECK(m.deliver(frame(id, 8, false, 1)));
    CHECK(can.receive(out));
  }
  CHECK_FALSE(m.deliver(frame(protocol::frame_id(protocol::kParamWriteLayout, 3), 8, false, 1)));  // another joint's
  CHECK_FALSE(m.deliver(frame(protocol::frame_id(protocol::kParamWriteLayout, 1), 8, false, 1)));
  CHECK_FALSE(m.deliver(frame(ids[0], 8, false, 1), true));  // a remote frame
  CHECK(m.fifo1_frames() == 0u);
  // Classic CAN as a configuration: no FD frames taken, no delay compensation.
  test::G474FdcanModel classic;
  Fdcan can2(classic);
  REQUIRE(can2.configure(settings(ids, false)));
  CHECK((classic.read32(c::kFdcan1Base + c::kCccr) & c::cccr::kFdoe) == 0);
  CHECK(classic.read32(c::kFdcan1Base + c::kTdcr) == 0u);
  CHECK_FALSE(classic.deliver(frame(ids[0], 64, true, 1)));
  CHECK(classic.deliver(frame(ids[0], 8, false, 1)));
}

TEST_CASE("g474 fdcan: a configuration that cannot be made is refused", "[g474]") {
  const auto ids = joint_ids();
  test::G474FdcanModel m;
  Fdcan can(m);
  auto bad = settings(ids);
  bad.timing = hal::stm32g474::compute_fdcan_timing(170'000'000, 1'000'000, 8'000'000);  // no exact data rate
  CHECK_FALSE(can.configure(bad));
  std::vector<std::uint16_t> many(Fdcan::kMaxAcceptIds + 1, 0x100);
  CHECK_FALSE(can.configure(settings(many)));
  test::G474FdcanModel stuck;
  stuck.stick_init(true);
  Fdcan can3(stuck);
  CHECK_FALSE(can3.configure(settings(ids)));  // INIT never clears: bounded, refused
}

TEST_CASE("g474 fdcan: frames in one per call, FD and classic lengths intact, a full FIFO's next frame lost and counted", "[g474]") {
  test::G474FdcanModel m;
  Fdcan can(m);
  const auto ids = joint_ids();
  REQUIRE(can.configure(settings(ids)));
  const protocol::CanFrame a = frame(ids[0], 64, true, 3), b = frame(ids[1], 5, false, 9), d = frame(ids[2], 12, true, 11);
  REQUIRE(m.deliver(a));
  REQUIRE(m.deliver(b));
  REQUIRE(m.deliver(d));
  CHECK_FALSE(m.deliver(frame(ids[3], 8, false, 1)));  // the fourth: lost in the controller (blocking mode)
  CHECK(m.lost() == 1u);
  protocol::CanFrame out;
  REQUIRE(can.receive(out));
  CHECK(same(out, a));
  CHECK(can.lost_events() == 1u);
  CHECK(can.pending());
  REQUIRE(can.receive(out));
  CHECK(same(out, b));
  REQUIRE(m.deliver(frame(ids[4], 3, false, 2)));  // room again: the FIFO wraps
  REQUIRE(can.receive(out));
  CHECK(same(out, d));
  REQUIRE(can.receive(out));
  CHECK(out.id == ids[4]);
  CHECK_FALSE(can.receive(out));
  CHECK_FALSE(can.pending());
  CHECK(can.lost_events() == 1u);
}

TEST_CASE("g474 fdcan: the joint board's runtime through the controller: a query in, its answer out, and a full Tx FIFO keeps the rest", "[g474]") {
  test::G474FdcanModel m;
  Fdcan can(m);
  const auto ids = joint_ids();
  REQUIRE(can.configure(settings(ids)));
  fw::JointAppConfig config;
  config.joint = kJoint;
  fw::JointApp app;
  REQUIRE(fw::JointApp::create(config, app));
  protocol::BoardQueryMsg q;
  q.target = kJoint;
  q.page = static_cast<std::uint8_t>(protocol::InfoPage::kConfigCrc);
  q.counter = 5;
  REQUIRE(m.deliver(protocol::encode_board_query(q)));
  // The receive interrupt: one frame a call into the runtime's ring, while frames are pending.
  protocol::CanFrame f;
  int taken = 0;
  while (can.receive(f)) taken += app.receive(f) ? 1 : 0;
  CHECK(taken == 1);
  app.transmit_queue().count_dropped(can.lost_events());
  app.background_receive();
  fw::JointInputs in;
  (void)app.control_tick(in);
  app.background_after_tick();
  fw::TxQueue& tx = app.transmit_queue();
  REQUIRE(tx.size() >= 1);
  for (int i = 0; i < tx.size(); ++i) CHECK(can.transmit(tx.at(i)));
  tx.clear();
  bool answered = false;
  while (m.take(f)) {
    protocol::BoardInfoMsg info;
    if (protocol::decode_board_info(f, kJoint, info) == protocol::DecodeStatus::kOk) {
      answered = true;
      CHECK(info.counter == 5);
      CHECK(info.known);
      CHECK(info.value == app.config_crc());
    }
  }
  CHECK(answered);
  // Three buffers: a fourth frame waits for one to be sent.
  const protocol::CanFrame s = frame(0x701, 8, false, 4);
  CHECK(can.transmit(s));
  CHECK(can.transmit(s));
  CHECK(can.transmit(s));
  CHECK_FALSE(can.transmit(s));
  REQUIRE(m.take(f));
  CHECK(same(f, s));
  CHECK(can.transmit(s));
}

TEST_CASE("g474 fdcan: bus-off stops the controller, recovery after INIT is cleared and 129 idle sequences", "[g474]") {
  test::G474FdcanModel m;
  Fdcan can(m);
  const auto ids = joint_ids();
  REQUIRE(can.configure(settings(ids)));
  CHECK_FALSE(can.recover());  // not in bus-off: nothing to do
  m.set_error_counters(100, 0);
  CHECK(can.errors().warning);
  CHECK_FALSE(can.errors().passive);
  m.set_error_counters(130, 0);
  CHECK(can.errors().passive);
  m.set_error_counters(256, 0);
  const hal::stm32g474::FdcanErrors e = can.errors();
  CHECK(e.bus_off);
  CHECK(e.tec == 255u);
  CHECK((m.read32(c::kFdcan1Base + c::kCccr) & c::cccr::kInit) != 0);  // the controller stopped itself
  CHECK((m.read32(c::kFdcan1Base + c::kIr) & c::ir::kBo) != 0);
  CHECK_FALSE(m.deliver(frame(ids[0], 8, false, 1)));
  CHECK(can.transmit(frame(0x701, 8, false, 1)));  // queued, not sent while off the bus
  protocol::CanFrame f;
  CHECK_FALSE(m.take(f));
  m.bus_idle(200);  // INIT still set: the recovery has not begun
  CHECK(can.errors().bus_off);
  REQUIRE(can.recover());
  CHECK_FALSE(can.recover());  // begun already: INIT clear, BO until the 129 sequences
  m.bus_idle(128);
  CHECK(can.errors().bus_off);
  m.bus_idle(1);
  CHECK_FALSE(can.errors().bus_off);
  CHECK(can.errors().tec == 0u);
  CHECK(m.take(f));  // the queued frame goes out
  CHECK(m.deliver(frame(ids[0], 8, false, 1)));
}
