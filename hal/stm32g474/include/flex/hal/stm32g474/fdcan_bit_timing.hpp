// FDCAN bit timing of the STM32G474 (RM0440 44.3.3 "Bit timing", registers 44.4.3 FDCAN_DBTP,
// 44.4.7 FDCAN_NBTP, 44.4.14 FDCAN_TDCR), computed at compile time from the kernel clock
// (fdcan_ker_ck), with integers only (this header is board code).
//
// RM0440's formulas: tq = (BRP + 1) x t_ker, bit time = 1 tq (sync) + (TSEG1 + 1) tq + (TSEG2 + 1)
// tq, the sample point at the end of TSEG1. Here every value is the functional one (the register
// field plus one). A bit rate is met exactly or not at all: the prescaler must divide the kernel
// clock into a whole number of quanta per bit. Of those prescalers, the one whose sample point is
// nearest the goal wins (a tie: the smaller prescaler, more quanta a bit); SJW is the whole phase
// segment 2 (as far as its field reaches), the widest resynchronisation.
//
// Transmitter delay compensation (RM0440 44.3.4): the secondary sample point is the measured
// transceiver loop delay plus TDCO (in kernel clock periods, "mtq"); TDCO puts it at the data
// phase's sample point (ISO 11898-1's recommendation), which must stay within TDCO's 7 bits.
#pragma once

#include <cstdint>

namespace flex::hal::stm32g474 {

// The functional ranges of the fields (RM0440 44.4.3, 44.4.7: field width, value + 1).
struct SegmentLimits {
  std::uint32_t brp_max, tseg1_max, tseg2_max, sjw_max;
};
inline constexpr SegmentLimits kNominalLimits{512, 256, 128, 128};  // NBRP[8:0], NTSEG1[7:0], NTSEG2[6:0], NSJW[6:0]
inline constexpr SegmentLimits kDataLimits{32, 32, 16, 16};         // DBRP[4:0], DTSEG1[4:0], DTSEG2[3:0], DSJW[3:0]
inline constexpr std::uint32_t kTdcoMax = 127;                      // TDCO[6:0], in kernel clock periods

struct BitTimingGoal {
  std::uint32_t kernel_hz = 0;
  std::uint32_t bit_rate_bps = 0;
  std::uint32_t sample_point_permille = 0;  // from the bit's start
};

// Functional values (quanta, prescaler); ok false: no prescaler gives the bit rate exactly.
struct BitTiming {
  bool ok = false;
  std::uint32_t brp = 0, tseg1 = 0, tseg2 = 0, sjw = 0;
  constexpr std::uint32_t quanta_per_bit() const { return 1 + tseg1 + tseg2; }
  constexpr std::uint32_t bit_rate_bps(std::uint32_t kernel_hz) const { return kernel_hz / (brp * quanta_per_bit()); }
  // The sample point as a fraction (numerator, denominator) of the bit: (1 + tseg1) / quanta.
  constexpr std::uint32_t sample_quanta() const { return 1 + tseg1; }
};

constexpr BitTiming compute_bit_timing(const BitTimingGoal& goal, const SegmentLimits& limits) {
  BitTiming best;
  std::uint64_t best_error = 0, best_quanta = 1;  // |1000 s - sp q| / q, compared as fractions
  if (goal.kernel_hz == 0 || goal.bit_rate_bps == 0 || goal.sample_point_permille >= 1000) return best;
  for (std::uint32_t brp = 1; brp <= limits.brp_max; ++brp) {
    const std::uint64_t per_bit = std::uint64_t{brp} * goal.bit_rate_bps;
    if (goal.kernel_hz % per_bit != 0) continue;
    const auto quanta = static_cast<std::uint32_t>(goal.kernel_hz / per_bit);
    // The sample point's quantum, rounded to the nearest: 1 (sync) + tseg1.
    const std::uint32_t s = (quanta * goal.sample_point_permille + 500) / 1000;
    if (s < 2 || s >= quanta) continue;
    const std::uint32_t tseg1 = s - 1, tseg2 = quanta - s;
    if (tseg1 > limits.tseg1_max || tseg2 > limits.tseg2_max) continue;
    const std::uint64_t target = std::uint64_t{quanta} * goal.sample_point_permille, at = std::uint64_t{1000} * s;
    const std::uint64_t error = at > target ? at - target : target - at;
    if (best.ok && error * best_quanta >= best_error * quanta) continue;  // not nearer (a tie keeps the smaller brp)
    best = {true, brp, tseg1, tseg2, tseg2 < limits.sjw_max ? tseg2 : limits.sjw_max};
    best_error = error;
    best_quanta = quanta;
  }
  return best;
}

// FDCAN_NBTP (RM0440 44.4.7): NSJW[31:25], NBRP[24:16], NTSEG1[15:8], NTSEG2[6:0].
constexpr std::uint32_t nbtp(const BitTiming& n) {
  return (n.sjw - 1) << 25 | (n.brp - 1) << 16 | (n.tseg1 - 1) << 8 | (n.tseg2 - 1);
}
// FDCAN_DBTP (RM0440 44.4.3): TDC[23], DBRP[20:16], DTSEG1[12:8], DTSEG2[7:4], DSJW[3:0].
constexpr std::uint32_t dbtp(const BitTiming& d, bool tdc) {
  return (tdc ? 1u : 0u) << 23 | (d.brp - 1) << 16 | (d.tseg1 - 1) << 8 | (d.tseg2 - 1) << 4 | (d.sjw - 1);
}
// The transmitter delay compensation offset that puts the secondary sample point at the data
// sample point, in kernel clock periods; above kTdcoMax it cannot be set.
constexpr std::uint32_t tdc_offset(const BitTiming& d) { return d.brp * d.sample_quanta(); }
// FDCAN_TDCR (RM0440 44.4.14): TDCO[14:8], TDCF[6:0] (0: no filter window).
constexpr std::uint32_t tdcr(const BitTiming& d) { return tdc_offset(d) << 8; }

// The whole configuration of a bus: nominal (arbitration) and, on CAN FD, data phase.
struct FdcanTiming {
  BitTiming nominal, data;
  bool ok = false;
};
constexpr FdcanTiming compute_fdcan_timing(std::uint32_t kernel_hz, std::uint32_t nominal_bps, std::uint32_t data_bps,
                                           std::uint32_t nominal_sample_permille = 800, std::uint32_t data_sample_permille = 750) {
  FdcanTiming t;
  t.nominal = compute_bit_timing({kernel_hz, nominal_bps, nominal_sample_permille}, kNominalLimits);
  t.data = compute_bit_timing({kernel_hz, data_bps, data_sample_permille}, kDataLimits);
  t.ok = t.nominal.ok && t.data.ok && tdc_offset(t.data) <= kTdcoMax;
  return t;
}

}  // namespace flex::hal::stm32g474
