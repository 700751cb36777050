// A register-level model of the STM32G474's independent watchdog (RM0440 section 35), for the
// tests of hal/stm32g474/iwdg.hpp and of the runtime that feeds it.
#pragma once

#include <cstdint>

#include "flex/hal/stm32g474/iwdg.hpp"

namespace flex::test {

// The IWDG as RM0440 35.3 describes it: KR keys (0xCCCC starts, 0x5555 opens PR and RL, 0xAAAA
// reloads and closes them, any other key closes them), PR and RL ignored while closed, SR's PVU
// and RVU set for a while after a write, the down-counter reset at 0.
struct IwdgModel {
  bool running = false, open = false, reset_happened = false;
  std::uint32_t pr = 0, rl = 0xFFF, counter = 0xFFF, busy_reads = 0, sr = 0;
  std::uint32_t prescaled = 0;  // LSI cycles into the current count
  std::uint32_t read32(std::uint32_t a) {
    if (a != hal::stm32g474::iwdg::kBase + hal::stm32g474::iwdg::kSr) return 0;
    if (busy_reads > 0 && --busy_reads == 0) sr = 0;
    return sr;
  }
  void write32(std::uint32_t a, std::uint32_t v) {
    if (a == hal::stm32g474::iwdg::kBase + hal::stm32g474::iwdg::kKr) {
      if (v == hal::stm32g474::iwdg::kStart) running = true;
      open = v == hal::stm32g474::iwdg::kUnlock;
      if (v == hal::stm32g474::iwdg::kReload) counter = rl;
    } else if (open && a == hal::stm32g474::iwdg::kBase + hal::stm32g474::iwdg::kPr) {
      pr = v & 7u;
      sr |= 1u;
      busy_reads = 5;
    } else if (open && a == hal::stm32g474::iwdg::kBase + hal::stm32g474::iwdg::kRlr) {
      rl = v & 0xFFFu;
      sr |= 2u;
      busy_reads = 5;
    }
  }
  void lsi_cycles(std::uint32_t n) {  // time passes
    for (std::uint32_t k = 0; k < n && running; ++k) {
      if (++prescaled < (4u << (pr > 6 ? 6 : pr))) continue;
      prescaled = 0;
      if (counter == 0) {
        reset_happened = true;
        return;
      }
      --counter;
    }
  }
};


}  // namespace flex::test
