// The application's interrupt contexts (runtime.hpp): the control tick, the CAN receive and the
// CAN error interrupts, and the objects they work on, constant-initialized (no constructor runs
// before a fault handler may need board_make_safe). Built for speed (hal/stm32g474/images.cmake).
#include "application.hpp"

namespace flex::hal::stm32g474::app {

Mmio g_bus;
Board g_board(g_bus, kBoard, kSysclk_hz, TorqueLoopParams{}.rate_hz);  // the rate until the configuration is known
fw::JointApp g_app;
Runtime g_runtime(g_bus, g_app, g_board);

}  // namespace flex::hal::stm32g474::app

using namespace flex::hal::stm32g474::app;

extern "C" {
void board_make_safe() { g_board.make_safe(); }
void TIM6_DAC_IRQHandler() { g_runtime.on_tick(); }
void FDCAN1_IT0_IRQHandler() { g_runtime.on_receive(); }
void FDCAN1_IT1_IRQHandler() { g_runtime.on_error(); }
}
