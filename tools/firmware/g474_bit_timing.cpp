// The STM32G474's FDCAN bit timing for kernel clocks (hal/stm32g474/fdcan_bit_timing.hpp), as a
// table for people and the register values for a bring-up: one JSON line per clock.
//   g474_bit_timing [KERNEL_HZ ...]     (default: 80, 160 and 170 MHz; 1 Mbit/s nominal, 5 Mbit/s data)
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "flex/hal/stm32g474/fdcan_bit_timing.hpp"

using namespace flex::hal::stm32g474;

namespace {

template <typename Segment>
void print_segment(const char* name, const Segment& s, std::uint32_t kernel_hz) {
  const std::uint32_t quanta = 1 + s.tseg1 + s.tseg2;
  std::printf("\"%s\": {\"brp\": %u, \"tseg1\": %u, \"tseg2\": %u, \"sjw\": %u, \"quanta_per_bit\": %u, \"bit_rate\": %u, \"sample_point_percent\": %.1f}",
              name, s.brp, s.tseg1, s.tseg2, s.sjw, quanta, kernel_hz / (s.brp * quanta), 100.0 * (1 + s.tseg1) / quanta);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::uint32_t> clocks = {80'000'000, 160'000'000, 170'000'000};
  if (argc > 1) clocks.clear();
  for (int i = 1; i < argc; ++i) clocks.push_back(static_cast<std::uint32_t>(std::strtoul(argv[i], nullptr, 10)));
  int status = 0;
  for (const std::uint32_t k : clocks) {
    const FdcanTiming t = compute_fdcan_timing(k, 1'000'000, 5'000'000);
    if (!t.ok) {
      std::printf("{\"kernel_hz\": %u, \"ok\": false}\n", k);
      status = 1;
      continue;
    }
    std::printf("{\"kernel_hz\": %u, \"ok\": true, ", k);
    print_segment("nominal", t.nominal, k);
    std::printf(", ");
    print_segment("data", t.data, k);
    std::printf(", \"tdco\": %u, \"nbtp\": \"0x%08x\", \"dbtp\": \"0x%08x\", \"tdcr\": \"0x%08x\"}\n", (tdcr(t.data) >> 8) & 0x7Fu,
                nbtp(t.nominal), dbtp(t.data, true), tdcr(t.data));
  }
  return status;
}
