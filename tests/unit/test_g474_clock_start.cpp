// The STM32G474's clock start (hal/stm32g474/rcc.hpp) against a register-level model of RCC, PWR
// and FLASH_ACR that holds RM0440's rules and records every break of them: PWR written only with
// its clock on (6.4); PLLCFGR written only with the PLL off and not ready (7.2.4); SW set to a
// source only when it is ready (7.2.7); HCLK never above what the flash wait states and the
// voltage range allow at any moment (3.3.3 Table 9, 6.1.5 Table 38); a switch to the PLL with HCLK
// above 80 MHz only through AHB /2, held at least 1 us (85 AHB cycles at 85 MHz) before /1 (7.2.7).
#include <catch2/catch.hpp>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "flex/hal/stm32g474/rcc.hpp"

using namespace flex::hal::stm32g474;

namespace {

struct RccModel {
  std::map<std::uint32_t, std::uint32_t> regs{{rcc::kBase + rcc::kCr, rcc::cr::kHsion | rcc::cr::kHsirdy},
                                              {rcc::kBase + rcc::kCfgr, 0x5},  // SW = SWS = HSI16 (7.4.3)
                                              {rcc::kBase + rcc::kPllcfgr, 0x1000},
                                              {pwr::kCr5, pwr::kR1mode},
                                              {flash::kRegistersBase + flash::kAcr, 0x0004'0601}};
  std::vector<std::string> violations;
  std::uint32_t hse_hz = 24'000'000;
  bool hse_starts = true, pll_locks = true, latency_sticks = true;
  int ready_after_reads = 3;    // HSERDY and PLLRDY follow their ON bits after this many reads of CR
  int pll_reads = 0, hse_reads = 0;
  int cfgr_reads_since_switch = -1;  // -1: no switch at /2 pending

  std::uint32_t& r(std::uint32_t a) { return regs[a]; }

  std::uint32_t read32(std::uint32_t a) {
    if (a == rcc::kBase + rcc::kCr) {
      std::uint32_t& cr = r(a);
      if ((cr & rcc::cr::kHseon) != 0 && hse_starts && ++hse_reads >= ready_after_reads) cr |= rcc::cr::kHserdy;
      if ((cr & rcc::cr::kPllon) != 0 && pll_locks && ++pll_reads >= ready_after_reads) cr |= rcc::cr::kPllrdy;
      if ((cr & rcc::cr::kPllon) == 0) cr &= ~rcc::cr::kPllrdy;
      return cr;
    }
    if (a == rcc::kBase + rcc::kCfgr && cfgr_reads_since_switch >= 0) ++cfgr_reads_since_switch;
    return r(a);
  }

  void write32(std::uint32_t a, std::uint32_t v) {
    if (a == pwr::kCr5 && (r(rcc::kBase + rcc::kApb1enr1) & rcc::enr::kPwr) == 0) {
      violations.push_back("PWR written with its clock off");
      return;
    }
    if (a == rcc::kBase + rcc::kPllcfgr && (r(rcc::kBase + rcc::kCr) & (rcc::cr::kPllon | rcc::cr::kPllrdy)) != 0) {
      violations.push_back("PLLCFGR written while the PLL runs");
      return;
    }
    if (a == flash::kRegistersBase + flash::kAcr && !latency_sticks) return;
    if (a == rcc::kBase + rcc::kCr && (r(a) & rcc::cr::kPllon) != 0 && (v & rcc::cr::kPllon) == 0 &&
        ((r(rcc::kBase + rcc::kCfgr) >> rcc::cfgr::kSwsShift) & 3u) == rcc::cfgr::kSwPll) {
      violations.push_back("PLLON cleared while the PLL is SYSCLK (7.4.1: ignored)");
      v |= rcc::cr::kPllon;
    }
    if (a == rcc::kBase + rcc::kCfgr) {
      const std::uint32_t before = r(a);
      std::uint32_t sw = v & rcc::cfgr::kSwMask;
      const std::uint32_t cr = r(rcc::kBase + rcc::kCr);
      if (sw == rcc::cfgr::kSwPll && (cr & rcc::cr::kPllrdy) == 0) {
        violations.push_back("SW = PLL before the PLL is ready");
        sw = before & rcc::cfgr::kSwMask;
      }
      if (sw == rcc::cfgr::kSwHse && (cr & rcc::cr::kHserdy) == 0) {
        violations.push_back("SW = HSE before the HSE is ready");
        sw = before & rcc::cfgr::kSwMask;
      }
      const bool to_pll = sw == rcc::cfgr::kSwPll && (before & rcc::cfgr::kSwMask) != rcc::cfgr::kSwPll;
      const bool half = (v & rcc::cfgr::kHpreMask) == rcc::cfgr::kHpreDiv2;
      if (to_pll && pll_hz() > 80'000'000 && !half) violations.push_back("switched to the PLL above 80 MHz without AHB /2");
      if (to_pll && half) cfgr_reads_since_switch = 0;
      const bool back_to_one = (before & rcc::cfgr::kHpreMask) == rcc::cfgr::kHpreDiv2 && (v & rcc::cfgr::kHpreMask) == 0;
      if (back_to_one && cfgr_reads_since_switch >= 0 && cfgr_reads_since_switch < 85) violations.push_back("AHB /1 sooner than 1 us after the switch");
      if (back_to_one) cfgr_reads_since_switch = -1;
      r(a) = (v & ~(3u << rcc::cfgr::kSwsShift)) | sw | sw << rcc::cfgr::kSwsShift;
    } else {
      r(a) = v;
    }
    check_hclk();
  }

  std::uint32_t pll_hz() {
    const std::uint32_t c = r(rcc::kBase + rcc::kPllcfgr);
    const std::uint32_t in = (c & 3u) == rcc::pllcfgr::kSrcHse ? hse_hz : kHsi16_hz;
    const std::uint32_t m = ((c >> rcc::pllcfgr::kMShift) & 0xFu) + 1, n = (c >> rcc::pllcfgr::kNShift) & 0x7Fu;
    const std::uint32_t rdiv = 2 * (((c >> rcc::pllcfgr::kRShift) & 3u) + 1);
    return static_cast<std::uint32_t>(std::uint64_t{in} / m * n / rdiv);
  }
  std::uint32_t hclk_hz() {
    const std::uint32_t cfgr = r(rcc::kBase + rcc::kCfgr);
    const std::uint32_t sws = (cfgr >> rcc::cfgr::kSwsShift) & 3u;
    const std::uint32_t sys = sws == rcc::cfgr::kSwPll ? pll_hz() : sws == rcc::cfgr::kSwHse ? hse_hz : kHsi16_hz;
    return (cfgr & rcc::cfgr::kHpreMask) == rcc::cfgr::kHpreDiv2 ? sys / 2 : sys;
  }
  void check_hclk() {  // Table 9 and Table 38 at every write
    const bool boost = (r(pwr::kCr5) & pwr::kR1mode) == 0;
    const std::uint32_t latency = r(flash::kRegistersBase + flash::kAcr) & 0xFu;
    const std::uint32_t step = boost ? 34'000'000 : 30'000'000;
    const std::uint32_t hclk = hclk_hz();
    if (hclk > (latency + 1) * step) violations.push_back("HCLK " + std::to_string(hclk) + " Hz above its wait states");
    if (hclk > (boost ? 170'000'000u : 150'000'000u)) violations.push_back("HCLK above the voltage range's");
  }
};

}  // namespace

TEST_CASE("g474 clock start: HSI16 and a 24 MHz HSE to 170 MHz by RM0440's sequence, every rule of the model kept", "[g474]") {
  for (const std::uint32_t hse : {0u, 24'000'000u}) {
    RccModel m;
    G474Clocks<RccModel> clocks(m);
    ClockSettings s;
    s.hse_hz = hse;
    REQUIRE(clocks.start(s) == ClockStatus::kOk);
    CHECK(m.violations.empty());
    for (const auto& v : m.violations) UNSCOPED_INFO(v);
    CHECK(m.hclk_hz() == 170'000'000u);
    CHECK(clocks.sysclk_hz() == 170'000'000u);
    CHECK(clocks.fdcan_hz() == 170'000'000u);
    const std::uint32_t cfgr = m.r(rcc::kBase + rcc::kCfgr);
    CHECK(((cfgr >> rcc::cfgr::kSwsShift) & 3u) == rcc::cfgr::kSwPll);
    CHECK((cfgr & rcc::cfgr::kHpreMask) == 0u);
    CHECK((m.r(pwr::kCr5) & pwr::kR1mode) == 0u);  // boost
    CHECK((m.r(flash::kRegistersBase + flash::kAcr) & 0xFu) == 4u);
    CHECK(((m.r(rcc::kBase + rcc::kCcipr) >> rcc::kFdcanselShift) & 3u) == rcc::kFdcanselPllq);
    const std::uint32_t pll = m.r(rcc::kBase + rcc::kPllcfgr);
    CHECK((pll & 3u) == (hse != 0 ? rcc::pllcfgr::kSrcHse : rcc::pllcfgr::kSrcHsi16));
    CHECK(((pll >> rcc::pllcfgr::kMShift) & 0xFu) + 1 == (hse != 0 ? 6u : 4u));  // 4 MHz into the VCO
    CHECK(((pll >> rcc::pllcfgr::kNShift) & 0x7Fu) == 85u);                     // 340 MHz
    CHECK((pll & (1u << rcc::pllcfgr::kRenShift)) != 0);
    CHECK((pll & (1u << rcc::pllcfgr::kQenShift)) != 0);
  }
}

TEST_CASE("g474 clock start: a crystal that never starts, a PLL that never locks, wait states the flash refuses: a status, still on HSI16", "[g474]") {
  const auto on_hsi16 = [](RccModel& m) { return ((m.r(rcc::kBase + rcc::kCfgr) >> rcc::cfgr::kSwsShift) & 3u) == rcc::cfgr::kSwHsi16; };
  ClockSettings s;
  s.max_polls = 50;
  {
    RccModel m;
    m.hse_starts = false;
    s.hse_hz = 24'000'000;
    G474Clocks<RccModel> clocks(m);
    CHECK(clocks.start(s) == ClockStatus::kHseTimeout);
    CHECK(on_hsi16(m));
    CHECK(clocks.fdcan_hz() == 0u);
  }
  s.hse_hz = 0;
  {
    RccModel m;
    m.pll_locks = false;
    G474Clocks<RccModel> clocks(m);
    CHECK(clocks.start(s) == ClockStatus::kPllTimeout);
    CHECK(on_hsi16(m));
  }
  {
    RccModel m;
    m.latency_sticks = false;
    G474Clocks<RccModel> clocks(m);
    CHECK(clocks.start(s) == ClockStatus::kLatencyNotSet);
    CHECK(on_hsi16(m));
    CHECK(m.violations.empty());  // never switched above the flash's wait states
  }
  {
    RccModel m;
    G474Clocks<RccModel> clocks(m);
    ClockSettings fast;
    fast.sysclk_hz = 180'000'000;  // above the part's maximum
    CHECK(clocks.start(fast) == ClockStatus::kNoPll);
  }
}

TEST_CASE("g474 clock start: an application after its bootloader finds the PLL running and keeps it, another tree goes through HSI16", "[g474]") {
  RccModel m;
  ClockSettings s;
  REQUIRE(G474Clocks<RccModel>(m).start(s) == ClockStatus::kOk);  // the bootloader
  G474Clocks<RccModel> app(m);
  REQUIRE(app.start(s) == ClockStatus::kOk);  // the application, on the same board file
  CHECK(m.violations.empty());
  for (const auto& v : m.violations) UNSCOPED_INFO(v);
  CHECK(m.hclk_hz() == 170'000'000u);
  CHECK(app.fdcan_hz() == 170'000'000u);
  // A board file with another input (a 24 MHz HSE): down to HSI16, the PLL reconfigured, up again.
  ClockSettings hse = s;
  hse.hse_hz = 24'000'000;
  G474Clocks<RccModel> other(m);
  REQUIRE(other.start(hse) == ClockStatus::kOk);
  CHECK(m.violations.empty());
  for (const auto& v : m.violations) UNSCOPED_INFO(v);
  CHECK((m.r(rcc::kBase + rcc::kPllcfgr) & 3u) == rcc::pllcfgr::kSrcHse);
  CHECK(m.hclk_hz() == 170'000'000u);
}
