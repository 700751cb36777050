// The application's side of the bootloader on the MPS2 AN386 (joint-boot-mps2.elf starts it, with
// its own command line: `boot FRAMES_IN STATUS_OUT [JOINT]`): a JSON line with what runs (the
// version its slot's header carries, its vector table) and the configuration its flash keeps;
// then, if the bootloader handed the recorded bus over (flash_map.hpp's handover), the board runs
// on it: it confirms its image once it has run kConfirmTicks without a fault (the trial ends),
// and when it takes an update's begin (motor off, brake on) it asks the bootloader to stay and
// resets into it. Returns the exit code when the bus ends.
#pragma once

#include <cstdint>

#include "flex/firmware/joint_app.hpp"

namespace flex::hal::mps2 {

inline constexpr std::uint32_t kConfirmTicks = 300;  // 100 ms healthy at 3 kHz

// The version of the image that runs: its slot's header's when the bootloader started it (VTOR at
// a slot's body), the project's when it was loaded at 0.
std::uint32_t running_version();

int run_started_by_bootloader(const char* frames_in, int joint, fw::JointApp& app);

}  // namespace flex::hal::mps2
