// The STM32G474's clock tree to 170 MHz, computed at compile time (RM0440 7.2.4 "PLL", 7.4.4
// RCC_PLLCFGR; 3.3.3 Table 9, the flash wait states): the PLL's input (HSI16, or the board's HSE)
// divided by M into the VCO's input range, multiplied by N into its output range, divided by R for
// SYSCLK and by Q for the FDCAN kernel clock, each exactly (integer hertz) or refused. Above
// 150 MHz the core runs in range 1 boost mode (PWR_CR5.R1MODE = 0), with 4 wait states at 170 MHz.
#pragma once

#include <cstdint>

namespace flex::hal::stm32g474 {

// The PLL's ranges (RM0440 7.4.4: M 1-16, N 8-127, R and Q 2, 4, 6 or 8; the VCO's input and
// output ranges are the datasheet's, DS12288 "PLL characteristics": 2.66-8 MHz in, 96-344 MHz out).
inline constexpr std::uint32_t kVcoInMin_hz = 2'660'000, kVcoInMax_hz = 8'000'000;
inline constexpr std::uint32_t kVcoOutMin_hz = 96'000'000, kVcoOutMax_hz = 344'000'000;
inline constexpr std::uint32_t kSysclkMax_hz = 170'000'000;
inline constexpr std::uint32_t kHsi16_hz = 16'000'000;

struct PllConfig {
  bool ok = false;
  std::uint32_t m = 0, n = 0, r = 0, q = 0;
  std::uint32_t vco_hz = 0;
  constexpr std::uint32_t sysclk_hz() const { return vco_hz / r; }
  constexpr std::uint32_t pllq_hz() const { return vco_hz / q; }
};

// The smallest M that works (the highest VCO input: the lowest jitter), then N; pllq_hz 0: Q = 2.
constexpr PllConfig compute_pll(std::uint32_t input_hz, std::uint32_t sysclk_hz, std::uint32_t pllq_hz = 0) {
  constexpr std::uint32_t kDividers[] = {2, 4, 6, 8};
  if (input_hz == 0 || sysclk_hz == 0 || sysclk_hz > kSysclkMax_hz) return {};
  for (std::uint32_t m = 1; m <= 16; ++m) {
    if (input_hz % m != 0) continue;
    const std::uint32_t in = input_hz / m;
    if (in < kVcoInMin_hz || in > kVcoInMax_hz) continue;
    for (const std::uint32_t r : kDividers) {
      const std::uint64_t vco = std::uint64_t{sysclk_hz} * r;
      if (vco < kVcoOutMin_hz || vco > kVcoOutMax_hz || vco % in != 0) continue;
      const auto n = static_cast<std::uint32_t>(vco / in);
      if (n < 8 || n > 127) continue;
      for (const std::uint32_t q : kDividers) {
        if (pllq_hz == 0 ? q == 2 : vco == std::uint64_t{pllq_hz} * q) return {true, m, n, r, q, static_cast<std::uint32_t>(vco)};
      }
    }
  }
  return {};
}

// FLASH_ACR.LATENCY for HCLK (RM0440 3.3.3, Table 9: range 1, boost or normal mode); 0xFF: too fast.
constexpr std::uint32_t flash_wait_states(std::uint32_t hclk_hz, bool boost) {
  const std::uint32_t step_hz = boost ? 34'000'000 : 30'000'000;  // each wait state adds one step
  const std::uint32_t states = hclk_hz == 0 ? 0 : (hclk_hz - 1) / step_hz;
  return states > 4 ? 0xFFu : states;
}
// Range 1 boost mode (PWR_CR5.R1MODE = 0) above 150 MHz (RM0440 6.1.5).
constexpr bool needs_boost(std::uint32_t sysclk_hz) { return sysclk_hz > 150'000'000; }

}  // namespace flex::hal::stm32g474
