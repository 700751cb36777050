// The application's objects, shared by its two translation units: application_contexts.cpp (the
// interrupt handlers and the objects they use, built for speed) and joint_board_main.cpp (the
// start-up and the background loop, built for size).
#pragma once

#include <cstdint>

#include "flex/firmware/joint_app.hpp"
#include "flex/hal/stm32g474/board_io.hpp"
#include "flex/hal/stm32g474/clock_tree.hpp"
#include "flex/hal/stm32g474/mmio.hpp"
#include "flex/hal/stm32g474/runtime.hpp"
#include FLEX_G474_BOARD_FILE
#include "bring_up.hpp"  // kSysclk_hz

namespace flex::hal::stm32g474::app {

using Board = G474BoardIo<Mmio>;
using Runtime = G474Runtime<Mmio, Board>;

extern Mmio g_bus;
extern Board g_board;
extern fw::JointApp g_app;
extern Runtime g_runtime;

}  // namespace flex::hal::stm32g474::app
