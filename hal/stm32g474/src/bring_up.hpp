// What both images do first, and where both end when they cannot go on: the pins' clocks and the
// outputs safe, the flash map checked (memory_map.hpp holds only in dual-bank mode), the clock
// tree to 170 MHz from the board file's input, FDCAN's kernel clock on; and the FDCAN timing that
// kernel clock gives, at compile time.
#pragma once

#include <cstdint>

#include "flex/hal/stm32g474/clock_tree.hpp"
#include "flex/hal/stm32g474/fdcan_bit_timing.hpp"
#include "flex/hal/stm32g474/memory_map.hpp"
#include "flex/hal/stm32g474/mmio.hpp"
#include "flex/hal/stm32g474/rcc.hpp"
#include "flex/hal/stm32g474/startup.hpp"
#include FLEX_G474_BOARD_FILE

namespace flex::hal::stm32g474 {

inline constexpr std::uint32_t kSysclk_hz = kSysclkMax_hz;  // HCLK and PCLK1 too (APB1 /1): the timers' clock (7.2.13)
inline constexpr PllConfig kPll = compute_pll(kBoard.hse_hz != 0 ? kBoard.hse_hz : kHsi16_hz, kSysclk_hz);
static_assert(kPll.ok, "the board file's clock input gives no 170 MHz PLL");
inline constexpr FdcanTiming kFdcanTiming = compute_fdcan_timing(kPll.pllq_hz(), 1'000'000, 5'000'000);
static_assert(kFdcanTiming.ok, "FDCAN's kernel clock gives no exact 1 and 5 Mbit/s");

// The outputs kept safe for good (the board waits for a power cycle or a debugger).
[[noreturn]] inline void stay_safe() {
  for (;;) {
    board_make_safe();
    __asm__ volatile("wfi");
  }
}

// False: the board cannot run (a single-bank flash, a clock that did not start): stay_safe().
inline bool bring_up(const Mmio& bus) {
  G474Clocks<const Mmio> clocks(bus);
  clocks.enable(rcc::kAhb2enr, rcc::enr::kGpioa | rcc::enr::kGpiob | rcc::enr::kGpioc);
  board_make_safe();
  if (!flash_map_holds(bus)) return false;
  ClockSettings cs;
  cs.hse_hz = kBoard.hse_hz;
  cs.hse_bypass = kBoard.hse_bypass;
  cs.sysclk_hz = kSysclk_hz;
  if (clocks.start(cs) != ClockStatus::kOk) return false;
  clocks.enable(rcc::kApb1enr1, rcc::enr::kFdcan);
  return true;
}

}  // namespace flex::hal::stm32g474
