// The STM32G474's clock tree (hal/stm32g474/clock_tree.hpp): 170 MHz from HSI16 and from the
// NUCLEO-G474RE's 24 MHz HSE within the PLL's ranges, the FDCAN kernel clock from PLLQ (and its
// bit timing there), the flash wait states of RM0440 Table 9, and the requests it must refuse.
#include <catch2/catch.hpp>

#include "flex/hal/stm32g474/clock_tree.hpp"
#include "flex/hal/stm32g474/fdcan_bit_timing.hpp"

using namespace flex::hal::stm32g474;

TEST_CASE("g474 clock tree: 170 MHz from HSI16 or a 24 MHz HSE, inside the PLL's ranges, FDCAN from PLLQ", "[g474]") {
  for (const std::uint32_t input : {kHsi16_hz, std::uint32_t{24'000'000}, std::uint32_t{8'000'000}}) {
    INFO("PLL input " << input << " Hz");
    const PllConfig p = compute_pll(input, 170'000'000);
    REQUIRE(p.ok);
    CHECK(std::uint64_t{input} * p.n == std::uint64_t{p.vco_hz} * p.m);  // exact
    CHECK(p.sysclk_hz() == 170'000'000u);
    CHECK(p.vco_hz % p.r == 0u);
    CHECK(input / p.m >= kVcoInMin_hz);
    CHECK(input / p.m <= kVcoInMax_hz);
    CHECK(p.vco_hz >= kVcoOutMin_hz);
    CHECK(p.vco_hz <= kVcoOutMax_hz);
    CHECK(p.m >= 1u);
    CHECK(p.m <= 16u);
    CHECK(p.n >= 8u);
    CHECK(p.n <= 127u);
    CHECK(p.pllq_hz() == 170'000'000u);  // Q = 2: FDCAN at 170 MHz
    CHECK(compute_fdcan_timing(p.pllq_hz(), 1'000'000, 5'000'000).ok);
  }
  const PllConfig hsi = compute_pll(kHsi16_hz, 170'000'000);
  CHECK(hsi.m == 4u);  // 4 MHz into the VCO, x 85 = 340 MHz, / 2
  CHECK(hsi.n == 85u);
  CHECK(hsi.r == 2u);
  // FDCAN at 85 MHz (Q = 4) from the same VCO.
  const PllConfig q4 = compute_pll(kHsi16_hz, 170'000'000, 85'000'000);
  REQUIRE(q4.ok);
  CHECK(q4.q == 4u);
  // 80 or 160 MHz for FDCAN (exact 75 % data sample points) needs another VCO than 170 MHz's 340.
  CHECK_FALSE(compute_pll(kHsi16_hz, 170'000'000, 160'000'000).ok);
  CHECK(compute_pll(kHsi16_hz, 160'000'000, 160'000'000).ok);
}

TEST_CASE("g474 clock tree: refused above 170 MHz or without an exact divider, and RM0440 Table 9's wait states", "[g474]") {
  CHECK_FALSE(compute_pll(kHsi16_hz, 171'000'000).ok);
  CHECK_FALSE(compute_pll(kHsi16_hz, 180'000'000).ok);
  CHECK_FALSE(compute_pll(0, 170'000'000).ok);
  CHECK_FALSE(compute_pll(kHsi16_hz, 169'999'999).ok);  // no exact N
  CHECK_FALSE(compute_pll(1'000'000, 170'000'000).ok);  // 1 MHz: below the VCO's input range even at M = 1
  // Table 9, range 1 boost: up to 34, 68, 102, 136, 170 MHz: 0 to 4 wait states; normal: 30 MHz steps.
  CHECK(flash_wait_states(170'000'000, true) == 4u);
  CHECK(flash_wait_states(136'000'000, true) == 3u);
  CHECK(flash_wait_states(136'000'001, true) == 4u);
  CHECK(flash_wait_states(34'000'000, true) == 0u);
  CHECK(flash_wait_states(16'000'000, true) == 0u);
  CHECK(flash_wait_states(150'000'000, false) == 4u);
  CHECK(flash_wait_states(150'000'001, false) == 0xFFu);  // normal mode tops out at 150 MHz
  CHECK(flash_wait_states(171'000'000, true) == 0xFFu);
  CHECK(needs_boost(170'000'000));
  CHECK_FALSE(needs_boost(150'000'000));
}
