// The simulator's CAN logs carry candump -L's own timestamps: whole microseconds, 6 decimals
// (canplayer reads the fraction as microseconds; 9 decimals played 1000 times too slowly).
//
// Rounding must not move a frame across a tick: a replay on the simulator's clock hands a frame
// to the first board tick (k / joint_rate) or node cycle (k / node_rate) at or after its
// timestamp, those instants computed as llround(k * (1 / rate) * 1e9) ns (joint_replay.cpp,
// node_replay.cpp). So the frame is logged at the microsecond below its end, unless one of those
// instants lies between that microsecond and the end: then at the microsecond above. Either way
// it stays on the same side of every instant as its exact end (the instants are far more than
// 1 us apart), and frames keep their order.
#pragma once

#include <cmath>
#include <cstdint>

namespace flex::trace {

inline std::int64_t sim_log_time_ns(std::int64_t end_ns, double joint_rate_hz, double node_rate_hz) {
  const std::int64_t below_ns = end_ns - end_ns % 1000;  // end_ns >= 0: the simulated clock starts at 0
  if (below_ns == end_ns) return end_ns;
  for (const double rate_hz : {joint_rate_hz, node_rate_hz}) {
    const double step_s = 1.0 / rate_hz;
    const auto k0 = static_cast<std::int64_t>(std::floor(static_cast<double>(below_ns) * 1e-9 * rate_hz));
    for (std::int64_t k = k0 - 1; k <= k0 + 1; ++k) {
      const auto at_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(k) * step_s * 1e9));
      if (at_ns >= below_ns && at_ns < end_ns) return below_ns + 1000;
    }
  }
  return below_ns;
}

}  // namespace flex::trace
