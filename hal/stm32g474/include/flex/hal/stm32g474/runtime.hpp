// The joint board's three contexts on the STM32G474 (firmware/README.md), over a RegisterBus so
// that the same code runs on the board (the registers) and in the tests (register models):
//   control interrupt  TIM6's update (IRQ 54) at the tick rate, priority 0 (highest): the board
//                      file's sample in, JointApp::control_tick, the outputs out; bus-off read
//                      from FDCAN's PSR.BO for the supervisor;
//   receive interrupt  FDCAN1 line 0 (IRQ 21), priority 1: one frame from Rx FIFO 0 into the
//                      runtime's receive ring, acknowledged at once; with more waiting, the
//                      interrupt pends itself again (no loop over frames in an interrupt);
//   error interrupt    FDCAN1 line 1 (IRQ 22), priority 1: the error states' flags counted, cleared;
//   background         thread mode: the frames received, a tick's frames after every tick, the
//                      outbox into the 3-buffer Tx FIFO as it frees, bus-off recovery, the tick
//                      following a new parameter set's rate_hz, the watchdog fed (only when the
//                      tick moved, iwdg.hpp).
// One writer per datum: ticks_ and the outputs by the control interrupt; the driver's lost-frame
// count by the receive interrupt; everything else by the background. Priorities: 4 bits
// (RM0440 14.1), the byte's top nibble.
// Bus-off policy (the protocol's, as the simulator's boards): the supervisor latches kBusOff on
// its next check (every 4 ticks: the recovery's 129 x 11 bits outlast that), and the background
// starts the controller's recovery at once; the fault stays until the node resets the joint.
#pragma once

#include <cstdint>
#include <initializer_list>

#include "flex/firmware/accept_ids.hpp"
#include "flex/firmware/joint_app.hpp"
#include "flex/firmware/spsc_queue.hpp"
#include "flex/hal/armv7m.hpp"
#include "flex/hal/stm32g474/fdcan.hpp"
#include "flex/hal/stm32g474/interrupts.hpp"
#include "flex/hal/stm32g474/iwdg.hpp"
#include "flex/hal/stm32g474/tick_timer.hpp"

namespace flex::hal::stm32g474 {

// What the runtime needs of the board file's I/O (board_io.hpp): the sensors sampled at a tick's
// start (bus_off is the runtime's), the outputs applied, everything safe (motor off, brake on),
// and the tick's rate for the velocity (set by the background).
template <typename B>
concept BoardIo = requires(B& b, const fw::MotorOutputs& out, double rate_hz) {
  { b.sample() } -> std::same_as<fw::JointInputs>;
  b.apply(out);
  b.make_safe();
  b.set_tick_rate(rate_hz);
};

struct RuntimeSettings {
  FdcanSettings can{};   // timing and mode; the identifiers are the runtime's (fw::accept_ids)
  std::uint32_t timer_clock_hz = 0;  // TIM6's: the tick at the parameter set's rate_hz
  IwdgConfig watchdog{};
  std::uint32_t watchdog_max_polls = 10'000;
};

struct G474RuntimeStats {
  std::uint32_t ticks = 0;      // control interrupts run (the control interrupt's)
  std::uint32_t overruns = 0;   // ticks that ended with the next one already due (the control interrupt's)
  std::uint32_t frames_received = 0, error_interrupts = 0;  // the CAN interrupts'
  std::uint32_t frames_sent = 0, outbox_dropped = 0, recoveries = 0;  // the background's
  std::uint32_t retunes = 0, rates_refused = 0;  // the tick following a new rate_hz, or not able to
};

enum class RuntimeStart : std::uint8_t { kOk, kBadCan, kWatchdogNotUpdated, kBadTick };

template <RegisterBus Bus, BoardIo Board>
class G474Runtime {
 public:
  static constexpr std::uint32_t kOutboxFrames = 8;  // a tick's TxQueue (6) and room for a late pass

  G474Runtime(Bus& bus, fw::JointApp& app, Board& board) : bus_(bus), app_(app), board_(board), can_(bus), watchdog_(bus) {}

  // The controller with the board's identifiers, the priorities, the watchdog, then the tick at
  // the parameter set's rate.
  RuntimeStart start(const RuntimeSettings& s) {
    timer_clock_hz_ = s.timer_clock_hz;
    rate_hz_ = app_.params().rate_hz;
    const TickTimerConfig tick = tick_for(rate_hz_);
    if (!tick.ok) return RuntimeStart::kBadTick;
    board_.set_tick_rate(rate_hz_);
    std::uint16_t ids[fw::kMaxAcceptIds];
    FdcanSettings can = s.can;
    can.accept_ids = ids;
    can.accept_count = fw::accept_ids(app_.joint(), false, ids);
    if (!can_.configure(can)) return RuntimeStart::kBadCan;
    priority(irq::kTim6Dacunder, irq::kControlPriority);
    priority(irq::kFdcan1It0, irq::kCanPriority);
    priority(irq::kFdcan1It1, irq::kCanPriority);
    const bool updated = watchdog_.start(s.watchdog, s.watchdog_max_polls);
    for (const int n : {irq::kFdcan1It0, irq::kFdcan1It1, irq::kTim6Dacunder}) bus_.write32(armv7m::nvic::word(armv7m::nvic::kIser0, n), armv7m::nvic::bit(n));
    start_tick_timer(bus_, tick);
    return updated ? RuntimeStart::kOk : RuntimeStart::kWatchdogNotUpdated;
  }

  // TIM6_DACUNDER.
  void on_tick() {
    acknowledge_tick(bus_);
    fw::JointInputs in = board_.sample();
    in.bus_off = (bus_.read32(fdcan::kFdcan1Base + fdcan::kPsr) & fdcan::psr::kBo) != 0;
    const fw::MotorOutputs out = app_.control_tick(in);
    board_.apply(out);
    ++stats_.ticks;
    if ((bus_.read32(tim6::kBase + tim6::kSr) & tim6::kUif) != 0) ++stats_.overruns;
  }

  // FDCAN1_IT0: one frame a call.
  void on_receive() {
    protocol::CanFrame f;
    if (can_.receive(f)) {
      (void)app_.receive(f);  // a full ring counts its own loss
      ++stats_.frames_received;
    }
    if (can_.pending()) bus_.write32(armv7m::nvic::word(armv7m::nvic::kIspr0, irq::kFdcan1It0), armv7m::nvic::bit(irq::kFdcan1It0));
  }

  // FDCAN1_IT1: the error states' flags (bus-off itself is read by the tick and recovered by the background).
  void on_error() {
    const std::uint32_t flags = bus_.read32(fdcan::kFdcan1Base + fdcan::kIr) & (fdcan::ir::kBo | fdcan::ir::kEp | fdcan::ir::kEw);
    bus_.write32(fdcan::kFdcan1Base + fdcan::kIr, flags);
    ++stats_.error_interrupts;
  }

  // One pass of the background loop (thread mode). Its frames go to the controller as it frees.
  void background_pass() {
    app_.background_receive();
    const std::uint32_t ticks = ticks_now();
    if (ticks != after_tick_) {
      after_tick_ = ticks;
      app_.background_after_tick();
      fw::TxQueue& tx = app_.transmit_queue();
      for (int i = 0; i < tx.size(); ++i) {
        if (!outbox_.push(tx.at(i))) ++stats_.outbox_dropped;
      }
      tx.clear();
    }
    for (const protocol::CanFrame* f = outbox_.front(); f != nullptr && can_.transmit(*f); f = outbox_.front()) {
      outbox_.pop();
      ++stats_.frames_sent;
    }
    // Frames lost elsewhere, into the heartbeat's count: the controller's full Rx FIFO, the outbox.
    const std::uint32_t lost = can_.lost_events() + stats_.outbox_dropped;
    if (lost != lost_reported_) {
      app_.transmit_queue().count_dropped(lost - lost_reported_);
      lost_reported_ = lost;
    }
    if (can_.recover()) ++stats_.recoveries;  // false unless bus-off and not yet recovering
    if (app_.params().rate_hz != rate_hz_) follow_rate(app_.params().rate_hz);
    watchdog_.feed(ticks);
  }

  std::uint32_t ticks_now() const { return *static_cast<const volatile std::uint32_t*>(&stats_.ticks); }
  const G474RuntimeStats& stats() const { return stats_; }
  const G474Fdcan<Bus>& can() const { return can_; }

 private:
  TickTimerConfig tick_for(double rate_hz) const {
    return rate_hz >= 1.0 && rate_hz < 4.0e9 ? compute_tick_timer(timer_clock_hz_, static_cast<std::uint32_t>(rate_hz + 0.5)) : TickTimerConfig{};
  }
  // A committed set's rate_hz (its rules keep it within 1-20 kHz): TIM6's next period and the
  // board's velocity scale; a rate the timer cannot make keeps the tick it has (counted).
  void follow_rate(double rate_hz) {
    rate_hz_ = rate_hz;
    const TickTimerConfig tick = tick_for(rate_hz);
    if (!tick.ok) {
      ++stats_.rates_refused;
      return;
    }
    retune_tick_timer(bus_, tick);
    board_.set_tick_rate(rate_hz);
    ++stats_.retunes;
  }

  void priority(int n, std::uint8_t p) {
    // The IPR words hold four priority bytes; a word's read, modify, write (a bus of words).
    const std::uint32_t a = armv7m::nvic::kIpr + static_cast<std::uint32_t>(n & ~3);
    const std::uint32_t shift = 8u * static_cast<std::uint32_t>(n & 3);
    bus_.write32(a, (bus_.read32(a) & ~(0xFFu << shift)) | std::uint32_t{p} << shift);
  }

  Bus& bus_;
  fw::JointApp& app_;
  Board& board_;
  G474Fdcan<Bus> can_;
  G474Watchdog<Bus> watchdog_;
  fw::SpscQueue<protocol::CanFrame, kOutboxFrames> outbox_;  // the background both sides
  G474RuntimeStats stats_;
  std::uint32_t after_tick_ = 0, lost_reported_ = 0;
  std::uint32_t timer_clock_hz_ = 0;
  double rate_hz_ = 0.0;  // the rate the tick runs at (the background's)
};

}  // namespace flex::hal::stm32g474
