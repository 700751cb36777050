// The control interrupt's tick from TIM6 (RM0440 section 32, basic timers; its update interrupt
// is TIM6_DACUNDER, IRQ 54, 14.3 Table 100): the counter clock is the APB1 timer clock (7.2.13:
// PCLK1, twice it when the APB1 prescaler is not 1) divided by PSC + 1, an update every ARR + 1
// counts. The rate is met exactly where the clock allows it; otherwise (3 kHz from 170 MHz is
// 56,666.67 counts) the nearest period, and the board's rate_hz is what the timer really gives.
#pragma once

#include <cstdint>
#include <initializer_list>

#include "flex/hal/stm32g474/interrupts.hpp"
#include "flex/hal/stm32g474/register_bus.hpp"

namespace flex::hal::stm32g474 {

namespace tim6 {
inline constexpr std::uint32_t kBase = 0x4000'1000;  // RM0440 2.2.2 Table 3
inline constexpr std::uint32_t kCr1 = 0x00, kDier = 0x0C, kSr = 0x10, kEgr = 0x14, kPsc = 0x28, kArr = 0x2C;  // 32.4
inline constexpr std::uint32_t kCen = 1u << 0, kUrs = 1u << 2, kArpe = 1u << 7, kUie = 1u << 0, kUif = 1u << 0, kUg = 1u << 0;
inline constexpr int kIrq = irq::kTim6Dacunder;
}  // namespace tim6

struct TickTimerConfig {
  bool ok = false;
  std::uint32_t psc = 0, arr = 0;
  constexpr std::uint64_t counts_per_tick() const { return std::uint64_t{psc + 1} * (arr + 1); }
  // The rate the timer gives, in millihertz (integer arithmetic on the board).
  constexpr std::uint64_t rate_mhz(std::uint32_t timer_clock_hz) const { return std::uint64_t{timer_clock_hz} * 1000 / counts_per_tick(); }
};

// The smallest prescaler that gives the rate exactly with a 16-bit ARR; if none does, the smallest
// whose ARR reaches the period (the finest resolution), rounded to the nearest count. ok false for
// a rate above half the clock or below what 2^32 counts give. Fast enough for the background at a
// new parameter set's rate: the exact case searches only the divisors of the period from its
// smallest fitting one up, the nearest case starts at the smallest prescaler that can fit.
constexpr TickTimerConfig compute_tick_timer(std::uint32_t timer_clock_hz, std::uint32_t rate_hz) {
  if (rate_hz == 0 || timer_clock_hz / 2 < rate_hz) return {};
  const std::uint64_t f = timer_clock_hz;
  if (f % rate_hz == 0) {  // an exact period exists only in whole clocks
    const std::uint64_t period = f / rate_hz;
    for (std::uint64_t d = (period + 0xFFFF) / 0x10000; d <= 0x10000 && period / d >= 2; ++d) {
      if (period % d == 0) return {true, static_cast<std::uint32_t>(d - 1), static_cast<std::uint32_t>(period / d - 1)};
    }
  }
  const std::uint64_t first = f / (std::uint64_t{rate_hz} * 0x10000);
  for (std::uint64_t d = first > 0 ? first : 1; d <= 0x10000; ++d) {
    const std::uint64_t per = d * rate_hz;
    const std::uint64_t counts = (f + per / 2) / per;  // ARR + 1, to the nearest
    if (counts >= 2 && counts <= 0x10000) return {true, static_cast<std::uint32_t>(d - 1), static_cast<std::uint32_t>(counts - 1)};
  }
  return {};
}

// The period of a running timer changed: PSC and ARR are preloaded (ARPE set at the start, the
// prescaler always buffered: 32.3.1, 32.3.2), so the new period begins at the next update, and no
// tick is cut short.
template <RegisterBus Bus>
void retune_tick_timer(Bus& bus, const TickTimerConfig& c) {
  bus.write32(tim6::kBase + tim6::kPsc, c.psc);
  bus.write32(tim6::kBase + tim6::kArr, c.arr);
}

// The timer configured and started: PSC and ARR loaded by an update event without an interrupt
// (URS, 32.3.5), then the update interrupt enabled. The platform's TIM6 handler clears UIF (rc_w0)
// and runs the control tick.
template <RegisterBus Bus>
void start_tick_timer(Bus& bus, const TickTimerConfig& c) {
  bus.write32(tim6::kBase + tim6::kCr1, tim6::kUrs | tim6::kArpe);
  bus.write32(tim6::kBase + tim6::kPsc, c.psc);
  bus.write32(tim6::kBase + tim6::kArr, c.arr);
  bus.write32(tim6::kBase + tim6::kEgr, tim6::kUg);
  bus.write32(tim6::kBase + tim6::kSr, 0);
  bus.write32(tim6::kBase + tim6::kDier, tim6::kUie);
  bus.write32(tim6::kBase + tim6::kCr1, tim6::kUrs | tim6::kArpe | tim6::kCen);
}
// The handler's acknowledge: UIF cleared (written 0; the other flags are written 1, left as they are).
template <RegisterBus Bus>
void acknowledge_tick(Bus& bus) {
  bus.write32(tim6::kBase + tim6::kSr, ~tim6::kUif);
}

}  // namespace flex::hal::stm32g474
