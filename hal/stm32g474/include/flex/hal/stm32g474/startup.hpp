// What the start-up (src/startup.cpp: the vector table, the reset handler, the fault handlers)
// needs from an image, and what it gives it. Each image (the application, the bootloader)
// defines board_make_safe() and its interrupt handlers; the ones it does not define are the
// default handler's (outputs safe, a reset).
#pragma once

#include <cstdint>

namespace flex::hal::stm32g474 {

// Why the last reset came (RCC_CSR's flags, read once at boot and cleared: RM0440 7.4.28), and the
// fault handlers' record in RAM the start-up never clears.
enum class ResetCause : std::uint32_t { kPowerOn = 0, kWatchdog = 1, kHardFault = 2, kUnexpectedInterrupt = 3, kSoftware = 4, kPin = 5 };
struct ResetInfo {
  ResetCause cause = ResetCause::kPowerOn;
  std::uint32_t pc = 0;      // the faulting instruction (a HardFault)
  std::uint32_t resets = 0;  // fault resets since the last power-on
};
ResetInfo take_reset_info();

// A system reset (SCB AIRCR.SYSRESETREQ).
[[noreturn]] void system_reset();

}  // namespace flex::hal::stm32g474

extern "C" {
// The image's own: the motor off and the brake engaged, from any context, with registers only.
void board_make_safe();
int main();
}
