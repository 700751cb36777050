// The STM32G474's watchdog and tick timer (hal/stm32g474/iwdg.hpp, tick_timer.hpp): the IWDG's
// prescaler and reload for the board's timeouts on the 32 kHz LSI, never shorter than asked; the
// setup sequence of RM0440 35.3.2 and the feed rule through a register-level model of the IWDG
// (a stopped tick lets it expire); TIM6's prescaler and period for the loop rates at 170 MHz.
#include <catch2/catch.hpp>
#include <cstdint>
#include <vector>

#include "flex/hal/stm32g474/iwdg.hpp"
#include "flex/hal/stm32g474/tick_timer.hpp"
#include "g474_iwdg_model.hpp"

using namespace flex::hal::stm32g474;
using flex::test::IwdgModel;

TEST_CASE("g474 iwdg: the timeouts the board needs on the 32 kHz LSI, rounded up, and the limits", "[g474]") {
  // Three node cycles at 1 kHz (the QEMU image's watchdog): 3 ms = 24 counts of /4 (125 us each).
  const IwdgConfig three_ms = compute_iwdg(3'000);
  REQUIRE(three_ms.ok);
  CHECK(three_ms.pr == 0u);
  CHECK(three_ms.rl == 23u);
  CHECK(three_ms.timeout_us() == 3'000u);
  // Not a multiple of a count: the next whole count, never shorter.
  const IwdgConfig odd = compute_iwdg(1'010);
  CHECK(odd.timeout_us() >= 1'010u);
  CHECK(odd.timeout_us() < 1'010u + 125u);
  // Past /4's 4096 counts (512 ms) a coarser prescaler; the longest: /256 x 4096 = 32.768 s.
  const IwdgConfig second = compute_iwdg(1'000'000);
  REQUIRE(second.ok);
  CHECK(second.pr == 1u);
  CHECK(second.timeout_us() == 1'000'000u);
  CHECK(compute_iwdg(32'768'000).ok);
  CHECK_FALSE(compute_iwdg(32'768'001).ok);
  CHECK_FALSE(compute_iwdg(0).ok);
}

TEST_CASE("g474 iwdg: started by RM0440's sequence, fed only when the tick moved, and a stopped tick ends in a reset", "[g474]") {
  IwdgModel m;
  G474Watchdog<IwdgModel> dog(m);
  const IwdgConfig c = compute_iwdg(3'000);
  REQUIRE(dog.start(c, 100));
  CHECK(m.running);
  CHECK(m.pr == c.pr);
  CHECK(m.rl == c.rl);
  CHECK_FALSE(m.open);  // the reload closed PR and RL again
  m.write32(iwdg::kBase + iwdg::kRlr, 0xFFF);  // a stray write: ignored
  CHECK(m.rl == c.rl);
  std::uint32_t ticks = 0;
  for (int k = 0; k < 100; ++k) {  // 100 ticks of 1 ms at 32 cycles each, fed after each
    ++ticks;
    m.lsi_cycles(32);
    dog.feed(ticks);
  }
  CHECK_FALSE(m.reset_happened);
  // The background goes on calling feed, the control interrupt has stopped: no refresh.
  for (int k = 0; k < 200 && !m.reset_happened; ++k) {
    m.lsi_cycles(32);
    dog.feed(ticks);
  }
  CHECK(m.reset_happened);
  // SR never settling: reported, the watchdog started anyway.
  IwdgModel stuck;
  stuck.busy_reads = 0;
  G474Watchdog<IwdgModel> dog2(stuck);
  stuck.sr = 3;
  REQUIRE_FALSE(dog2.start(c, 0));
  CHECK(stuck.running);
}

TEST_CASE("g474 tick timer: TIM6's period for the loop rates from a 170 MHz timer clock, exact where it divides", "[g474]") {
  for (const std::uint32_t rate : {1'000u, 2'000u, 5'000u, 10'000u, 20'000u}) {
    INFO(rate << " Hz");
    const TickTimerConfig t = compute_tick_timer(170'000'000, rate);
    REQUIRE(t.ok);
    CHECK(t.counts_per_tick() * rate == 170'000'000u);  // exact
    CHECK(t.arr <= 0xFFFFu);
    CHECK(t.psc <= 0xFFFFu);
  }
  // 3 kHz: 56,666.67 counts, no prescaler divides it; the nearest, 56,667 (3 kHz - 18 mHz, 6 ppm).
  const TickTimerConfig t3 = compute_tick_timer(170'000'000, 3'000);
  REQUIRE(t3.ok);
  CHECK(t3.psc == 0u);
  CHECK(t3.counts_per_tick() == 56'667u);
  CHECK(t3.rate_mhz(170'000'000) == 2'999'982u);
  // 1 kHz needs a prescaler (170,000 counts > 16 bits): /3 fits but is not exact, /4 is (42,500).
  CHECK(compute_tick_timer(170'000'000, 1'000).psc == 3u);
  CHECK(compute_tick_timer(170'000'000, 1'000).arr == 42'499u);
  CHECK_FALSE(compute_tick_timer(170'000'000, 0).ok);
  CHECK_FALSE(compute_tick_timer(1'000, 2'000).ok);
}
