// A bootloader's life after power-up, the same on every board (hal/mps2_an386's joint_boot_main,
// hal/stm32g474's): the image to start decided (Updater::decide_boot), then a tick at a time the
// frames of the board's CAN port into the updater and its answers out, until
//   - an update verified its image and asked for the start: the decision again, on the new record;
//   - the window after power-up passed without a begin (and nothing asked it to stay): the image
//     decided at power-up starts;
//   - the port ended (a recorded bus under QEMU): the same when nothing was updating;
//   - and otherwise it stays in control (an update that did not complete, no valid image).
// Port: int receive(deliver) (the tick's frames; < 0: the bus ended), bool send(frames, n) (false:
// the port failed, as its end).
#pragma once

#include <cstdint>

#include "flex/firmware/board_io.hpp"
#include "flex/firmware/updater.hpp"

namespace flex::fw {

enum class BootEnd : std::uint8_t {
  kStartVerified,     // an update's image verified and started: start.start says whether it is valid
  kWindowElapsed,     // no update within the window: start the image decided at power-up
  kBusEnded,          // the port ended with nothing updating: start it too (when there is one)
  kStayInControl,     // the port ended during an update, or with no image: the bootloader stays
};

template <typename F>
struct BootSessionResult {
  BootEnd end = BootEnd::kStayInControl;
  typename Updater<F>::Boot start{};  // what to start (start.start false: nothing)
  bool updating = false;
};

template <typename F, typename Port>
BootSessionResult<F> run_boot_session(Updater<F>& updater, typename Updater<F>::Boot decided, Port& port, bool stay,
                                      std::uint32_t window_ticks) {
  BootSessionResult<F> r;
  r.start = decided;
  // Static: a tick's answers (650 bytes) and the frame being answered off the bootloader's stack
  // (its static worst case, tools/firmware/stack_static.py); one session runs at a time.
  static protocol::CanFrame answers[board_io::kMaxFramesPerTick + 1];
  static protocol::CanFrame out;
  for (std::uint32_t tick = 0;; ++tick) {
    int n = 0;
    const int got = port.receive([&](const protocol::CanFrame& f) {
      if (updater.receive(f, out) && n < board_io::kMaxFramesPerTick) answers[n++] = out;
    });
    if (got < 0) break;
    if (updater.step(out)) answers[n++] = out;
    if (!port.send(answers, n)) break;  // as the port's end
    r.updating = r.updating || updater.phase() != protocol::BootPhase::kIdle;
    if (updater.start_requested()) {
      r.start = updater.decide_boot();
      r.end = BootEnd::kStartVerified;
      return r;
    }
    if (!r.updating && !stay && tick >= window_ticks && decided.start) {
      r.end = BootEnd::kWindowElapsed;
      return r;
    }
  }
  r.end = !r.updating && !stay && decided.start ? BootEnd::kBusEnded : BootEnd::kStayInControl;
  return r;
}

}  // namespace flex::fw
