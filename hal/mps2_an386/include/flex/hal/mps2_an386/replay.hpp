// The board over a recorded vector on its three contexts (runtime.hpp): the background reads each
// tick's sample and frames from the files, hands the sample to the control interrupt and the
// frames to the receive interrupt at seeded random points of the tick's first fifth (the rest
// leaves the background time for its longest pass before the next tick, which the run checks:
// late_frames), and writes the outputs of each tick. The same outputs as the host's fixed order.
//   IN/config.bin, IN/sensors.bin, IN/can_rx.bin -> OUTmotor.bin, OUTcan_tx.bin
#pragma once

#include <cstdint>

#include "flex/firmware/board_io.hpp"
#include "flex/hal/mps2_an386/runtime.hpp"

namespace flex::hal::mps2 {

struct ReplayResult {
  fw::board_io::RunStatus status = fw::board_io::RunStatus::kOk;
  std::uint32_t ticks = 0, ticks_missed = 0;
  std::uint32_t background_worst_counts = 0;  // the longest background work between two ticks (decode, inbox, encode)
};

// tick_reload: timer counts per tick minus one; seed: the frames' arrival points.
ReplayResult replay_vector(const char* in, const char* out, std::uint32_t tick_reload, std::uint32_t seed, fw::JointApp& app);

}  // namespace flex::hal::mps2
