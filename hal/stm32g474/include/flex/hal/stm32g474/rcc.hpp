// The STM32G474's system clock raised to the PLL's (clock_tree.hpp) by RM0440's sequence, and the
// peripheral clocks the joint board uses: the register writes (RM0440 7.4 RCC, 6.4.22 PWR_CR5,
// 3.7.1 FLASH_ACR), over a RegisterBus, so that the sequence's rules are tested against a model
// (tests/support/g474_rcc_model.hpp):
//   1 the PWR interface's clock (APB1ENR1.PWREN) before PWR_CR5 is written (6.4);
//   2 the HSE on and ready when it is the PLL's input (7.2.1);
//   3 the PLL configured while off (7.2.4: PLLCFGR only with PLLON = 0 and PLLRDY = 0), on, ready;
//   4 above 150 MHz: AHB at SYSCLK/2 before range 1 boost mode and the switch (6.1.5, 7.2.7: a
//     switch to the PLL with HCLK above 80 MHz goes through /2 for at least 1 us);
//   5 the flash wait states written and read back before the frequency rises (3.3.3);
//   6 SW = PLL, SWS followed; 1 us; AHB /1;
//   7 FDCAN's kernel clock from PLLQ (RCC_CCIPR.FDCANSEL = 01, 7.4.26).
// An application started by its bootloader finds the PLL already SYSCLK: the same tree is kept;
// another one is reached through HSI16 (the PLL cannot be stopped while it is SYSCLK).
// Every wait is bounded (max_polls reads): a crystal that never starts ends in a status, not a hang;
// the board then runs on HSI16 and reports it.
#pragma once

#include <cstdint>

#include "flex/hal/stm32g474/clock_tree.hpp"
#include "flex/hal/stm32g474/flash_registers.hpp"
#include "flex/hal/stm32g474/register_bus.hpp"

namespace flex::hal::stm32g474 {

namespace rcc {
inline constexpr std::uint32_t kBase = 0x4002'1000;  // 2.2.2 Table 3
inline constexpr std::uint32_t kCr = 0x00, kCfgr = 0x08, kPllcfgr = 0x0C, kAhb2enr = 0x4C, kApb1enr1 = 0x58, kApb2enr = 0x60;
inline constexpr std::uint32_t kCcipr = 0x88, kCsr = 0x94;
namespace cr {  // 7.4.1
inline constexpr std::uint32_t kHsion = 1u << 8, kHsirdy = 1u << 10, kHseon = 1u << 16, kHserdy = 1u << 17, kHsebyp = 1u << 18;
inline constexpr std::uint32_t kPllon = 1u << 24, kPllrdy = 1u << 25;
}  // namespace cr
namespace cfgr {  // 7.4.3: SW and SWS 01 HSI16, 10 HSE, 11 PLL; HPRE 0xxx /1, 1000 /2
inline constexpr std::uint32_t kSwMask = 3u, kSwsShift = 2, kSwHsi16 = 1, kSwHse = 2, kSwPll = 3;
inline constexpr std::uint32_t kHpreShift = 4, kHpreMask = 0xFu << kHpreShift, kHpreDiv2 = 0x8u << kHpreShift;
}  // namespace cfgr
namespace pllcfgr {  // 7.4.4
inline constexpr std::uint32_t kSrcHsi16 = 2, kSrcHse = 3;
inline constexpr std::uint32_t kMShift = 4, kNShift = 8, kQenShift = 20, kQShift = 21, kRenShift = 24, kRShift = 25;
constexpr std::uint32_t divider_code(std::uint32_t d) { return d / 2 - 1; }  // 2, 4, 6, 8 -> 00, 01, 10, 11
}  // namespace pllcfgr
namespace enr {  // 7.4.15 AHB2ENR, 7.4.17 APB1ENR1, 7.4.19 APB2ENR
inline constexpr std::uint32_t kGpioa = 1u << 0, kGpiob = 1u << 1, kGpioc = 1u << 2;
inline constexpr std::uint32_t kTim6 = 1u << 4, kFdcan = 1u << 25, kPwr = 1u << 28;
inline constexpr std::uint32_t kSyscfg = 1u << 0;
}  // namespace enr
inline constexpr std::uint32_t kFdcanselShift = 24, kFdcanselPllq = 1;  // 7.4.26
namespace csr {  // 7.4.28: the cause of the last reset
inline constexpr std::uint32_t kIwdgrstf = 1u << 29, kSftrstf = 1u << 28, kPinrstf = 1u << 26, kBorrstf = 1u << 27, kRmvf = 1u << 23;
}  // namespace csr
}  // namespace rcc

namespace pwr {
inline constexpr std::uint32_t kCr5 = 0x4000'7080;  // 6.4.22
inline constexpr std::uint32_t kR1mode = 1u << 8;   // 1: range 1 normal (reset), 0: boost
}  // namespace pwr

struct ClockSettings {
  std::uint32_t hse_hz = 0;  // the board's crystal or clock input; 0: HSI16
  bool hse_bypass = false;   // an external clock on OSC_IN (HSEBYP), not a crystal
  std::uint32_t sysclk_hz = kSysclkMax_hz;
  std::uint32_t fdcan_hz = 0;  // PLLQ for FDCAN's kernel clock; 0: SYSCLK/2 (Q = 2)
  std::uint32_t max_polls = 100'000;
  // Reads of RCC_CFGR spent in the 1 us at AHB /2 (each read at least one AHB cycle: 85 at 85 MHz).
  std::uint32_t settle_reads = 200;
};

enum class ClockStatus : std::uint8_t { kOk, kNoPll, kHseTimeout, kPllTimeout, kLatencyNotSet, kSwitchTimeout };

template <RegisterBus Bus>
class G474Clocks {
 public:
  explicit G474Clocks(Bus& bus) : bus_(bus) {}

  ClockStatus start(const ClockSettings& s) {
    const std::uint32_t input = s.hse_hz != 0 ? s.hse_hz : kHsi16_hz;
    const PllConfig pll = compute_pll(input, s.sysclk_hz, s.fdcan_hz);
    if (!pll.ok) return ClockStatus::kNoPll;
    set(rcc::kBase + rcc::kApb1enr1, rcc::enr::kPwr);
    (void)bus_.read32(rcc::kBase + rcc::kApb1enr1);  // 7.2.17: the enable takes two cycles
    if (s.hse_hz != 0) {
      set(rcc::kBase + rcc::kCr, s.hse_bypass ? rcc::cr::kHsebyp : 0u);
      set(rcc::kBase + rcc::kCr, rcc::cr::kHseon);
      if (!wait(rcc::kBase + rcc::kCr, rcc::cr::kHserdy, rcc::cr::kHserdy, s.max_polls)) return ClockStatus::kHseTimeout;
    }
    using namespace rcc::pllcfgr;
    const std::uint32_t pllcfgr = (s.hse_hz != 0 ? kSrcHse : kSrcHsi16) | (pll.m - 1) << kMShift | pll.n << kNShift | 1u << kQenShift |
                                  divider_code(pll.q) << kQShift | 1u << kRenShift | divider_code(pll.r) << kRShift;
    const bool boost = needs_boost(pll.sysclk_hz());
    const std::uint32_t latency = flash_wait_states(pll.sysclk_hz(), boost);
    if (on_pll()) {
      // Started by the bootloader, which ran this on the same board file: the clock tree is this one.
      if (bus_.read32(rcc::kBase + rcc::kPllcfgr) == pllcfgr && (bus_.read32(flash::kRegistersBase + flash::kAcr) & 0xFu) == latency) {
        return finish(pll);
      }
      // Another one: back to HSI16 first, since the PLL cannot be stopped while it is SYSCLK (7.4.1),
      // through AHB /2 when coming down from above 80 MHz (7.2.7).
      modify(rcc::kBase + rcc::kCfgr, rcc::cfgr::kHpreMask, rcc::cfgr::kHpreDiv2);
      for (std::uint32_t k = 0; k < s.settle_reads; ++k) (void)bus_.read32(rcc::kBase + rcc::kCfgr);
      modify(rcc::kBase + rcc::kCfgr, rcc::cfgr::kSwMask, rcc::cfgr::kSwHsi16);
      if (!wait(rcc::kBase + rcc::kCfgr, rcc::cfgr::kSwMask << rcc::cfgr::kSwsShift, rcc::cfgr::kSwHsi16 << rcc::cfgr::kSwsShift,
                s.max_polls)) {
        return ClockStatus::kSwitchTimeout;
      }
    }
    clear(rcc::kBase + rcc::kCr, rcc::cr::kPllon);
    if (!wait(rcc::kBase + rcc::kCr, rcc::cr::kPllrdy, 0, s.max_polls)) return ClockStatus::kPllTimeout;
    bus_.write32(rcc::kBase + rcc::kPllcfgr, pllcfgr);
    set(rcc::kBase + rcc::kCr, rcc::cr::kPllon);
    if (!wait(rcc::kBase + rcc::kCr, rcc::cr::kPllrdy, rcc::cr::kPllrdy, s.max_polls)) return ClockStatus::kPllTimeout;
    const bool via_half = pll.sysclk_hz() > 80'000'000;
    if (via_half) modify(rcc::kBase + rcc::kCfgr, rcc::cfgr::kHpreMask, rcc::cfgr::kHpreDiv2);
    if (boost) clear(pwr::kCr5, pwr::kR1mode);
    modify(flash::kRegistersBase + flash::kAcr, 0xFu, latency);
    if ((bus_.read32(flash::kRegistersBase + flash::kAcr) & 0xFu) != latency) return ClockStatus::kLatencyNotSet;
    modify(rcc::kBase + rcc::kCfgr, rcc::cfgr::kSwMask, rcc::cfgr::kSwPll);
    if (!wait(rcc::kBase + rcc::kCfgr, rcc::cfgr::kSwMask << rcc::cfgr::kSwsShift, rcc::cfgr::kSwPll << rcc::cfgr::kSwsShift,
              s.max_polls)) {
      return ClockStatus::kSwitchTimeout;
    }
    if (via_half) {
      for (std::uint32_t k = 0; k < s.settle_reads; ++k) (void)bus_.read32(rcc::kBase + rcc::kCfgr);
      modify(rcc::kBase + rcc::kCfgr, rcc::cfgr::kHpreMask, 0);
    }
    return finish(pll);
  }

  // The peripherals' clocks on (the enable's two cycles waited by a read back).
  void enable(std::uint32_t enr_offset, std::uint32_t bits) {
    set(rcc::kBase + enr_offset, bits);
    (void)bus_.read32(rcc::kBase + enr_offset);
  }

  std::uint32_t sysclk_hz() const { return sysclk_hz_; }  // kHsi16_hz until start() succeeded
  std::uint32_t fdcan_hz() const { return fdcan_hz_; }    // 0 until then (FDCANSEL's reset value: the HSE)

 private:
  bool on_pll() {
    return ((bus_.read32(rcc::kBase + rcc::kCfgr) >> rcc::cfgr::kSwsShift) & rcc::cfgr::kSwMask) == rcc::cfgr::kSwPll;
  }
  ClockStatus finish(const PllConfig& pll) {  // FDCAN's kernel clock from PLLQ
    modify(rcc::kBase + rcc::kCcipr, 3u << rcc::kFdcanselShift, rcc::kFdcanselPllq << rcc::kFdcanselShift);
    sysclk_hz_ = pll.sysclk_hz();
    fdcan_hz_ = pll.pllq_hz();
    return ClockStatus::kOk;
  }
  void set(std::uint32_t a, std::uint32_t bits) { bus_.write32(a, bus_.read32(a) | bits); }
  void clear(std::uint32_t a, std::uint32_t bits) { bus_.write32(a, bus_.read32(a) & ~bits); }
  void modify(std::uint32_t a, std::uint32_t mask, std::uint32_t value) { bus_.write32(a, (bus_.read32(a) & ~mask) | value); }
  bool wait(std::uint32_t a, std::uint32_t mask, std::uint32_t value, std::uint32_t polls) {
    for (std::uint32_t k = 0; k < polls; ++k) {
      if ((bus_.read32(a) & mask) == value) return true;
    }
    return false;
  }

  Bus& bus_;
  std::uint32_t sysclk_hz_ = kHsi16_hz, fdcan_hz_ = 0;
};

}  // namespace flex::hal::stm32g474
