// The joint board's runtime on the STM32G474 (hal/stm32g474/runtime.hpp) through register models
// of the chip (tests/support/g474_chip_model.hpp: FDCAN1, the IWDG, TIM6, the NVIC): what start()
// configures (the board's identifiers in the filters, the priorities, the interrupts, the tick,
// the watchdog), the receive path (one frame per interrupt, the interrupt pending itself again
// while frames wait, Rx FIFO overflow counted into the heartbeat's dropped frames), the transmit
// path (the outbox in front of the 3-buffer Tx FIFO, in order), the control tick (the board
// file's sample in, the outputs out, bus-off from PSR.BO), bus-off and its recovery, and the
// watchdog, fed only while the tick runs.
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <vector>

#include "flex/firmware/accept_ids.hpp"
#include "flex/hal/stm32g474/runtime.hpp"
#include "flex/protocol/codec.hpp"
#include "flex/protocol/joint_heartbeat.hpp"
#include "g474_chip_model.hpp"

using namespace flex;
namespace s = flex::hal::stm32g474;
namespace c = flex::hal::stm32g474::fdcan;

namespace {

constexpr int kJoint = 3;

struct FakeBoard {  // the board file's side: a sample given, the outputs kept
  fw::JointInputs next{};
  fw::MotorOutputs last{};
  int samples = 0, applies = 0, safes = 0;
  fw::JointInputs sample() {
    ++samples;
    return next;
  }
  test::Tim6Model* late_tick = nullptr;  // set: TIM6's next update comes during this apply
  void apply(const fw::MotorOutputs& o) {
    last = o;
    ++applies;
    if (late_tick != nullptr) late_tick->update();
    late_tick = nullptr;
  }
  void make_safe() { ++safes; }
  double rate_hz = 0.0;
  void set_tick_rate(double r) { rate_hz = r; }
};
static_assert(s::BoardIo<FakeBoard>);

using Runtime = s::G474Runtime<test::G474ChipModel, FakeBoard>;

struct Rig {
  test::G474ChipModel chip;
  FakeBoard board;
  fw::JointApp app;
  Runtime runtime{chip, app, board};
  std::uint8_t heartbeat_counter = 0, query_counter = 0;

  Rig() {
    fw::JointAppConfig config;
    config.joint = kJoint;
    REQUIRE(fw::JointApp::create(config, app));
  }
  s::RuntimeSettings settings() const {
    s::RuntimeSettings r;
    r.can.timing = s::compute_fdcan_timing(170'000'000, 1'000'000, 5'000'000);
    r.timer_clock_hz = 170'000'000;
    r.watchdog = s::compute_iwdg(50'000);
    return r;
  }
  int service() {
    return chip.service([this] { runtime.on_tick(); }, [this] { runtime.on_receive(); }, [this] { runtime.on_error(); });
  }
  // One tick: TIM6's update, the interrupts, then the background's passes (three, as between ticks).
  void tick() {
    chip.tim6.update();
    service();
    for (int k = 0; k < 3; ++k) {
      runtime.background_pass();
      service();
    }
  }
  protocol::CanFrame heartbeat() {
    protocol::HeartbeatMsg h;
    h.version_major = protocol::kVersionMajor;
    h.state = protocol::JointState::kReady;
    h.counter = heartbeat_counter++;
    return protocol::encode_node_heartbeat(h);
  }
  protocol::CanFrame query(protocol::InfoPage page) {
    protocol::BoardQueryMsg q;
    q.target = kJoint;
    q.page = static_cast<std::uint8_t>(page);
    q.counter = query_counter++;
    return protocol::encode_board_query(q);
  }
  std::vector<protocol::CanFrame> sent() {
    std::vector<protocol::CanFrame> out;
    protocol::CanFrame f;
    while (chip.can.take(f)) out.push_back(f);
    return out;
  }
};

int count_answers(const std::vector<protocol::CanFrame>& frames) {
  int n = 0;
  for (const auto& f : frames) {
    protocol::BoardInfoMsg info;
    if (protocol::decode_board_info(f, kJoint, info) == protocol::DecodeStatus::kOk) ++n;
  }
  return n;
}

}  // namespace

TEST_CASE("g474 runtime: start configures the board's filters, the priorities, the three interrupts, TIM6 at 3 kHz and the watchdog", "[g474]") {
  Rig r;
  REQUIRE(r.runtime.start(r.settings()) == s::RuntimeStart::kOk);
  namespace irq = s::irq;
  CHECK(r.chip.enabled(irq::kTim6Dacunder));
  CHECK(r.chip.enabled(irq::kFdcan1It0));
  CHECK(r.chip.enabled(irq::kFdcan1It1));
  CHECK(r.chip.priority(irq::kTim6Dacunder) < r.chip.priority(irq::kFdcan1It0));  // control above CAN
  CHECK(r.chip.priority(irq::kFdcan1It0) == r.chip.priority(irq::kFdcan1It1));
  const s::TickTimerConfig tick = s::compute_tick_timer(170'000'000, 3000);  // the parameter set's rate_hz
  CHECK(r.chip.tim6.psc == tick.psc);
  CHECK(r.chip.tim6.arr == tick.arr);
  CHECK(r.board.rate_hz == 3000.0);
  CHECK((r.chip.tim6.cr1 & s::tim6::kCen) != 0);
  CHECK(r.chip.watchdog.running);
  CHECK(r.chip.watchdog.rl == r.settings().watchdog.rl);
  // Every identifier of the accept list reaches the FIFO, for this joint; another joint's do not.
  std::uint16_t ids[fw::kMaxAcceptIds];
  const int n = fw::accept_ids(kJoint, false, ids);
  CHECK(n >= 8);
  for (int i = 0; i < n; ++i) {
    protocol::CanFrame f;
    f.id = ids[i];
    f.len = 8;
    CHECK(r.chip.can.deliver(f));
    r.runtime.on_receive();  // taken (the ring keeps it: the background decides what it is)
  }
  protocol::CanFrame other = r.query(protocol::InfoPage::kHardware);
  other.id = protocol::frame_id(protocol::kParamWriteLayout, kJoint + 1);
  CHECK_FALSE(r.chip.can.deliver(other));
  protocol::CanFrame boot_data;
  boot_data.id = protocol::kBootDataLayout.base_id;  // the bootloader's only
  boot_data.len = 64;
  boot_data.fd = true;
  CHECK_FALSE(r.chip.can.deliver(boot_data));
  // A tick without a controller: the clock's timing refused before anything is touched.
  Rig bad;
  s::RuntimeSettings none = bad.settings();
  none.can.timing = {};
  CHECK(bad.runtime.start(none) == s::RuntimeStart::kBadCan);
  none = bad.settings();
  none.timer_clock_hz = 4'000;  // too slow a clock for 3 kHz
  CHECK(bad.runtime.start(none) == s::RuntimeStart::kBadTick);
}

TEST_CASE("g474 runtime: one frame per receive interrupt, pending itself again while frames wait, answers out through the Tx FIFO", "[g474]") {
  Rig r;
  REQUIRE(r.runtime.start(r.settings()) == s::RuntimeStart::kOk);
  r.tick();
  REQUIRE(r.chip.can.deliver(r.heartbeat()));
  REQUIRE(r.chip.can.deliver(r.query(protocol::InfoPage::kHardware)));
  REQUIRE(r.chip.can.deliver(r.query(protocol::InfoPage::kConfigCrc)));
  // The first call takes one frame and pends the interrupt for the two others: three calls in all.
  r.runtime.on_receive();
  CHECK(r.runtime.stats().frames_received == 1);
  CHECK(r.service() == 2);
  CHECK(r.runtime.stats().frames_received == 3);
  CHECK(r.service() == 0);  // nothing pending any more
  for (int k = 0; k < 3; ++k) r.tick();
  CHECK(r.app.state() == protocol::JointState::kReady);  // the heartbeat reached the application
  const auto out = r.sent();
  CHECK(count_answers(out) == 2);
}

TEST_CASE("g474 runtime: a full Rx FIFO loses the next frame, counted into the heartbeat's frames dropped", "[g474]") {
  Rig r;
  REQUIRE(r.runtime.start(r.settings()) == s::RuntimeStart::kOk);
  // Four frames before the interrupt runs (the CPU busy at a higher priority): the fourth is lost.
  for (int k = 0; k < 4; ++k) r.chip.can.deliver(r.query(protocol::InfoPage::kHardware));
  CHECK(r.chip.can.lost() == 1);
  r.service();
  CHECK(r.runtime.stats().frames_received == 3);
  CHECK(r.runtime.can().lost_events() == 1);
  r.chip.can.deliver(r.heartbeat());
  int heartbeats = 0;
  for (int k = 0; k < 310; ++k) {  // the heartbeat: every 100 ms (300 ticks), once
    r.tick();
    for (const auto& f : r.sent()) {
      protocol::HeartbeatMsg h;
      protocol::JointHealth health;
      if (protocol::decode_joint_heartbeat(f, kJoint, h, health) == protocol::DecodeStatus::kOk) {
        ++heartbeats;
        CHECK(health.frames_dropped >= 1);
      }
    }
  }
  CHECK(heartbeats == 1);  // a tick's frames taken once, whatever the background's passes in it
}

TEST_CASE("g474 runtime: the outbox keeps what the 3-buffer Tx FIFO cannot take yet, and sends it in order", "[g474]") {
  Rig r;
  REQUIRE(r.runtime.start(r.settings()) == s::RuntimeStart::kOk);
  r.tick();
  for (int k = 0; k < 5; ++k) {
    REQUIRE(r.chip.can.deliver(r.query(protocol::InfoPage::kHardware)));
    r.service();
  }
  r.chip.tim6.update();
  r.service();
  r.runtime.background_pass();  // the tick's five answers: three into the FIFO, two kept
  CHECK(r.runtime.stats().frames_sent == 3);
  const std::vector<protocol::CanFrame> first = r.sent();  // the bus takes the three
  CHECK(first.size() == 3);
  r.runtime.background_pass();
  const std::vector<protocol::CanFrame> second = r.sent();
  CHECK(second.size() == 2);
  CHECK(r.runtime.stats().frames_sent == 5);
  CHECK(r.runtime.stats().outbox_dropped == 0);
  std::vector<std::uint8_t> counters;
  for (const auto* list : {&first, &second}) {
    for (const auto& f : *list) {
      protocol::BoardInfoMsg info;
      if (protocol::decode_board_info(f, kJoint, info) == protocol::DecodeStatus::kOk) counters.push_back(info.counter);
    }
  }
  REQUIRE(counters.size() == 5);
  for (std::size_t i = 1; i < counters.size(); ++i) CHECK(counters[i] == counters[i - 1] + 1);
}

TEST_CASE("g474 runtime: the control tick samples the board, applies the outputs, and sees bus-off, which the background recovers", "[g474]") {
  Rig r;
  REQUIRE(r.runtime.start(r.settings()) == s::RuntimeStart::kOk);
  r.board.next.tau_Nm = fw::TorqueQ::from_double(1.5);
  r.tick();
  CHECK(r.board.samples == 1);
  CHECK(r.board.applies == 1);
  CHECK(r.board.last.brake);  // not enabled: the brake holds
  CHECK(r.runtime.ticks_now() == 1);
  CHECK(r.runtime.stats().overruns == 0);
  // A tick that ends with the next already due is an overrun.
  r.board.late_tick = &r.chip.tim6;  // the next period ends inside this tick's work
  r.tick();
  CHECK(r.runtime.stats().overruns == 1);
  CHECK(r.runtime.ticks_now() == 3);  // the late tick ran right after
  // Bus-off: the controller stops itself; the tick reports it; the background starts the recovery.
  for (int k = 0; k < 2 * static_cast<int>(fw::JointApp::kCheckTicks); ++k) r.tick();
  CHECK(r.app.bus_off_count() == 0u);  // on the bus: the tick reads PSR.BO clear
  r.chip.can.set_error_counters(256, 0);
  const std::uint32_t errors_before = r.runtime.stats().error_interrupts;
  CHECK(r.service() < 10);  // the error interrupt clears its flags: line 1 does not stay pending
  CHECK_FALSE(r.chip.can.line_pending(1));
  CHECK((r.chip.can.read32(c::kFdcan1Base + c::kIr) & c::ir::kBo) == 0u);
  for (int k = 0; k < 2 * static_cast<int>(fw::JointApp::kCheckTicks); ++k) r.tick();
  CHECK(r.runtime.stats().error_interrupts > errors_before);  // line 1: the error state's flag
  CHECK(r.app.bus_off_count() == 1);
  CHECK(r.runtime.stats().recoveries == 1);
  CHECK((r.chip.can.read32(c::kFdcan1Base + c::kCccr) & c::cccr::kInit) == 0);  // INIT cleared: rejoining
  r.chip.can.bus_idle(129);
  CHECK_FALSE(r.runtime.can().errors().bus_off);
  for (int k = 0; k < 4; ++k) r.tick();
  CHECK(r.app.bus_off_count() == 1);  // one episode
  CHECK(r.runtime.stats().recoveries == 1);
  CHECK(r.chip.can.deliver(r.query(protocol::InfoPage::kHardware)));  // back on the bus
}

TEST_CASE("g474 runtime: the watchdog is fed while the tick runs, and expires once the tick stops", "[g474]") {
  Rig r;
  REQUIRE(r.runtime.start(r.settings()) == s::RuntimeStart::kOk);
  // 50 ms at 32 kHz: 1600 LSI cycles; a tick is 1/3 ms (about 11 LSI cycles).
  for (int k = 0; k < 600; ++k) {
    r.tick();
    r.chip.watchdog.lsi_cycles(11);
  }
  CHECK_FALSE(r.chip.watchdog.reset_happened);
  r.chip.tim6.cr1 = 0;  // the tick stops; the background goes on passing
  for (int k = 0; k < 600 && !r.chip.watchdog.reset_happened; ++k) {
    r.tick();
    r.chip.watchdog.lsi_cycles(11);
  }
  CHECK(r.chip.watchdog.reset_happened);
}

TEST_CASE("g474 runtime: a committed parameter set's rate_hz retunes the tick from its next period and the board's velocity scale", "[g474]") {
  Rig r;
  REQUIRE(r.runtime.start(r.settings()) == s::RuntimeStart::kOk);
  const auto param = [&](TorqueLoopField f, protocol::ParamOp op, float value, std::uint8_t counter) {
    std::uint32_t bits;
    std::memcpy(&bits, &value, 4);
    return protocol::encode_param_write({static_cast<std::uint8_t>(f), op, bits, counter}, kJoint);
  };
  REQUIRE(r.chip.can.deliver(r.heartbeat()));
  for (int k = 0; k < 3; ++k) r.tick();  // taken by the background, applied by the next tick
  REQUIRE(r.app.state() == protocol::JointState::kReady);
  std::uint8_t counter = 0;
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) {  // the set again, with 2 kHz
    const double v = f.field == TorqueLoopField::kRate ? 2000.0 : r.app.params().*(f.member);
    REQUIRE(r.chip.can.deliver(param(f.field, protocol::ParamOp::kStage, static_cast<float>(v), counter++)));
    r.tick();
  }
  REQUIRE(r.chip.can.deliver(param(TorqueLoopField::kNone, protocol::ParamOp::kCommit, 0.0f, counter++)));
  for (int k = 0; k < 5; ++k) r.tick();
  REQUIRE(r.app.params().rate_hz == 2000.0);
  const s::TickTimerConfig two = s::compute_tick_timer(170'000'000, 2000);
  CHECK(r.chip.tim6.psc == two.psc);  // preloaded: the period after the next update
  CHECK(r.chip.tim6.arr == two.arr);
  CHECK(two.counts_per_tick() * 2000 == 170'000'000u);
  CHECK(r.board.rate_hz == 2000.0);
  CHECK(r.runtime.stats().retunes == 1u);
  for (int k = 0; k < 5; ++k) r.tick();
  CHECK(r.runtime.stats().retunes == 1u);  // once per new rate
}

TEST_CASE("g474 runtime: frames lost in the controller and in a full outbox counted once each into the board's dropped frames", "[g474]") {
  Rig r;
  REQUIRE(r.runtime.start(r.settings()) == s::RuntimeStart::kOk);
  r.tick();
  // Two Rx FIFO overflows (four frames each before the interrupt runs): two frames lost.
  for (int episode = 0; episode < 2; ++episode) {
    for (int k = 0; k < 4; ++k) r.chip.can.deliver(r.query(protocol::InfoPage::kHardware));
    r.service();
    r.tick();
  }
  CHECK(r.runtime.can().lost_events() == 2u);
  // Nothing taken off the bus: the Tx FIFO stays full and the outbox (8) overflows.
  for (int t = 0; t < 4; ++t) {
    for (int k = 0; k < 3; ++k) {
      REQUIRE(r.chip.can.deliver(r.query(protocol::InfoPage::kHardware)));
      r.service();
    }
    r.tick();
  }
  const std::uint32_t outbox = r.runtime.stats().outbox_dropped;
  CHECK(outbox > 0u);
  for (int k = 0; k < 5; ++k) r.runtime.background_pass();  // counted once, not again every pass
  CHECK(r.app.frames_dropped() == r.runtime.can().lost_events() + outbox);
}

TEST_CASE("g474 runtime: a committed rate the timer cannot make keeps the tick it has, counted", "[g474]") {
  Rig r;
  s::RuntimeSettings slow = r.settings();
  slow.timer_clock_hz = 6'000;  // 3 kHz is its half: the fastest tick it makes
  REQUIRE(r.runtime.start(slow) == s::RuntimeStart::kOk);
  const std::uint32_t psc = r.chip.tim6.psc, arr = r.chip.tim6.arr;
  REQUIRE(r.chip.can.deliver(r.heartbeat()));
  for (int k = 0; k < 3; ++k) r.tick();
  std::uint8_t counter = 0;
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) {
    const double v = f.field == TorqueLoopField::kRate ? 5000.0 : r.app.params().*(f.member);
    std::uint32_t bits;
    const float value = static_cast<float>(v);
    std::memcpy(&bits, &value, 4);
    REQUIRE(r.chip.can.deliver(protocol::encode_param_write({static_cast<std::uint8_t>(f.field), protocol::ParamOp::kStage, bits, counter++}, kJoint)));
    r.tick();
  }
  REQUIRE(r.chip.can.deliver(protocol::encode_param_write({0, protocol::ParamOp::kCommit, 0, counter++}, kJoint)));
  for (int k = 0; k < 5; ++k) r.tick();
  REQUIRE(r.app.params().rate_hz == 5000.0);
  CHECK(r.runtime.stats().rates_refused == 1u);
  CHECK(r.runtime.stats().retunes == 0u);
  CHECK(r.chip.tim6.psc == psc);
  CHECK(r.chip.tim6.arr == arr);
  CHECK(r.board.rate_hz == 3000.0);
}
