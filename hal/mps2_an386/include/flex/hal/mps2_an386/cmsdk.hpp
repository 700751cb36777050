// The AN386's peripherals the joint board uses, as facts: the CMSDK APB timers and watchdog
// (Arm Cortex-M System Design Kit TRM, DDI 0479C: 4.4 timer, 4.6 watchdog; AN386 memory map and
// interrupts, ARM DAI 0386C section 3: timer 0 at 0x40000000 on IRQ 8, timer 1 at 0x40001000 on
// IRQ 9, the watchdog at 0x40008000 on NMI); the core's NVIC and SCB are armv7m.hpp's.
#pragma once

#include <cstdint>

#include "flex/hal/armv7m.hpp"

namespace flex::hal::mps2 {

inline volatile std::uint32_t& reg(std::uint32_t address) { return *reinterpret_cast<volatile std::uint32_t*>(address); }
inline volatile std::uint8_t& reg8(std::uint32_t address) { return *reinterpret_cast<volatile std::uint8_t*>(address); }

namespace timer {  // CMSDK APB timer: a 32-bit down counter reloaded at 0, an interrupt at 0
inline constexpr std::uint32_t kTimer0 = 0x40000000, kTimer1 = 0x40001000;
inline constexpr int kTimer0Irq = 8, kTimer1Irq = 9;
inline constexpr std::uint32_t kCtrl = 0x00, kValue = 0x04, kReload = 0x08, kIntStatus = 0x0C;  // write 1 to IntStatus clears
inline constexpr std::uint32_t kEnable = 1u << 0, kInterruptEnable = 1u << 3;
}  // namespace timer

namespace watchdog {  // CMSDK APB watchdog: at 0 the interrupt (NMI here) and a reload; at 0 again with it pending, a reset
inline constexpr std::uint32_t kBase = 0x40008000;
inline constexpr std::uint32_t kLoad = 0x000, kValue = 0x004, kControl = 0x008, kIntClear = 0x00C, kLock = 0xC00;
inline constexpr std::uint32_t kInterruptEnable = 1u << 0, kResetEnable = 1u << 1;
inline constexpr std::uint32_t kUnlockKey = 0x1ACCE551;  // any other value locks
}  // namespace watchdog

namespace nvic = armv7m::nvic;
namespace scb = armv7m::scb;

}  // namespace flex::hal::mps2
