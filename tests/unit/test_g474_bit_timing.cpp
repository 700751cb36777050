// The STM32G474's FDCAN bit timing (hal/stm32g474/fdcan_bit_timing.hpp) at the kernel clocks 80,
// 160 and 170 MHz: 1 Mbit/s nominal at 80 % and 5 Mbit/s data at 75 %, checked by RM0440's
// formulas (44.3.3) from the register values back, within the fields' widths (44.4.3, 44.4.7,
// 44.4.14).
#include <catch2/catch.hpp>
#include <cstdint>

#include "flex/hal/stm32g474/fdcan_bit_timing.hpp"

using namespace flex::hal::stm32g474;

namespace {

// RM0440 44.3.3 from the register fields: the bit rate, and the sample point as quanta.
struct Decoded {
  std::uint32_t brp, tseg1, tseg2, sjw;
  std::uint32_t quanta() const { return 1 + tseg1 + tseg2; }
};
Decoded from_nbtp(std::uint32_t r) { return {(r >> 16 & 0x1FF) + 1, (r >> 8 & 0xFF) + 1, (r & 0x7F) + 1, (r >> 25 & 0x7F) + 1}; }
Decoded from_dbtp(std::uint32_t r) { return {(r >> 16 & 0x1F) + 1, (r >> 8 & 0x1F) + 1, (r >> 4 & 0xF) + 1, (r & 0xF) + 1}; }

}  // namespace

TEST_CASE("g474 FDCAN bit timing: 1 Mbit/s at 80 %, 5 Mbit/s at 75 %, for kernel clocks of 80, 160 and 170 MHz", "[g474]") {
  struct Row {
    std::uint32_t kernel_hz;
    std::uint32_t nominal_quanta, nominal_sample;  // quanta per bit, quanta up to the sample point
    std::uint32_t data_quanta, data_sample;
  };
  // At 170 MHz a 5 Mbit/s bit is 34 (or 17) quanta: 75 % falls between two, 25.5 of 34; the
  // nearer is 26 of 34 (76.5 %; 25 of 34 is as near, the later one is taken: it rounds half up).
  const Row rows[] = {
      {80'000'000, 80, 64, 16, 12},
      {160'000'000, 160, 128, 32, 24},
      {170'000'000, 170, 136, 34, 26},
  };
  for (const Row& row : rows) {
    INFO("kernel clock " << row.kernel_hz << " Hz");
    const FdcanTiming t = compute_fdcan_timing(row.kernel_hz, 1'000'000, 5'000'000);
    REQUIRE(t.ok);
    const Decoded n = from_nbtp(nbtp(t.nominal)), d = from_dbtp(dbtp(t.data, true));
    // The register values read back as computed (no field overflowed into its neighbour).
    CHECK(n.brp == t.nominal.brp);
    CHECK(n.tseg1 == t.nominal.tseg1);
    CHECK(n.tseg2 == t.nominal.tseg2);
    CHECK(n.sjw == t.nominal.sjw);
    CHECK(d.brp == t.data.brp);
    CHECK(d.tseg1 == t.data.tseg1);
    CHECK(d.tseg2 == t.data.tseg2);
    CHECK(d.sjw == t.data.sjw);
    CHECK((dbtp(t.data, true) >> 23 & 1u) == 1u);
    // Exact bit rates: the kernel clock is a whole number of quanta a bit.
    CHECK(std::uint64_t{n.brp} * n.quanta() * 1'000'000 == row.kernel_hz);
    CHECK(std::uint64_t{d.brp} * d.quanta() * 5'000'000 == row.kernel_hz);
    CHECK(n.brp * n.quanta() == row.nominal_quanta);
    CHECK(1 + n.tseg1 == row.nominal_sample);
    CHECK(d.brp * d.quanta() == row.data_quanta);
    CHECK(1 + d.tseg1 == row.data_sample);
    // The sample points: exact where the quanta allow it, else within half a quantum.
    CHECK(2 * (1000 * (1 + n.tseg1)) <= 2 * 800 * n.quanta() + 1000);
    CHECK(2 * 800 * n.quanta() <= 2 * (1000 * (1 + n.tseg1)) + 1000);
    CHECK(2 * 1000 * (1 + d.tseg1) <= 2 * 750 * d.quanta() + 1000);
    CHECK(2 * 750 * d.quanta() <= 2 * 1000 * (1 + d.tseg1) + 1000);
    if (row.kernel_hz != 170'000'000) {
      CHECK(1000 * (1 + n.tseg1) == 800 * n.quanta());
      CHECK(1000 * (1 + d.tseg1) == 750 * d.quanta());
    }
    // SJW: the whole phase segment 2.
    CHECK(n.sjw == n.tseg2);
    CHECK(d.sjw == d.tseg2);
    // The secondary sample point at the data sample point, within TDCO's 7 bits.
    const std::uint32_t tdco = tdcr(t.data) >> 8 & 0x7F;
    CHECK(tdco == d.brp * (1 + d.tseg1));
    CHECK((tdcr(t.data) & 0x7F) == 0u);
    CHECK(tdco <= 127u);
  }
}

TEST_CASE("g474 FDCAN bit timing: a rate the kernel clock cannot divide exactly, or segments beyond the fields, is refused", "[g474]") {
  // 170 MHz / 3 Mbit/s is 56.67 quanta: no prescaler gives it.
  CHECK_FALSE(compute_bit_timing({170'000'000, 3'000'000, 800}, kNominalLimits).ok);
  // 8 Mbit/s from 170 MHz: 21.25 quanta, none.
  CHECK_FALSE(compute_fdcan_timing(170'000'000, 1'000'000, 8'000'000).ok);
  // 125 kbit/s from 170 MHz: 1360 quanta; with prescalers up to 512 the segments fit (NBRP 9 bits).
  const BitTiming slow = compute_bit_timing({170'000'000, 125'000, 875}, kNominalLimits);
  REQUIRE(slow.ok);
  CHECK(slow.brp * slow.quanta_per_bit() == 1360u);
  CHECK(slow.tseg1 <= 256u);
  CHECK(slow.tseg2 <= 128u);
  // The data phase's fields are short: 1 Mbit/s from 160 MHz needs 160 quanta, at most 49 fit a
  // prescaler of 1 (1 + 32 + 16): a larger prescaler is taken.
  const BitTiming data = compute_bit_timing({160'000'000, 1'000'000, 750}, kDataLimits);
  REQUIRE(data.ok);
  CHECK(data.brp > 1u);
  CHECK(data.quanta_per_bit() <= 49u);
  CHECK(data.brp * data.quanta_per_bit() == 160u);
  // No goal: refused.
  CHECK_FALSE(compute_bit_timing({0, 1'000'000, 800}, kNominalLimits).ok);
  CHECK_FALSE(compute_bit_timing({80'000'000, 1'000'000, 1000}, kNominalLimits).ok);
  // A compile-time configuration, as the board file gives it.
  static_assert(compute_fdcan_timing(160'000'000, 1'000'000, 5'000'000).ok);
}
