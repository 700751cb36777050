// The Cortex-M4's system registers the boards use, as facts from the ARMv7-M Architecture
// Reference Manual (DDI 0403E): the NVIC (B3.4.3: set and clear enable, set and clear pending, a
// priority byte per interrupt, of which a part implements the top bits), the SCB (B3.2.2: VTOR,
// AIRCR with its key and SYSRESETREQ, SHPR3 for SysTick's priority, CPACR for the FPU) and
// SysTick (B3.3.2). Shared by every Cortex-M4 board (hal/mps2_an386, hal/stm32g474).
#pragma once

#include <cstdint>

namespace flex::hal::armv7m {

namespace nvic {
inline constexpr std::uint32_t kIser0 = 0xE000E100, kIcer0 = 0xE000E180;  // set / clear enable, 32 interrupts a word
inline constexpr std::uint32_t kIspr0 = 0xE000E200, kIcpr0 = 0xE000E280;  // set / clear pending
inline constexpr std::uint32_t kIpr = 0xE000E400;                         // a priority byte per interrupt
// The word and bit of an interrupt in the enable and pending registers.
constexpr std::uint32_t word(std::uint32_t base, int irq) { return base + 4u * static_cast<std::uint32_t>(irq / 32); }
constexpr std::uint32_t bit(int irq) { return 1u << (irq % 32); }
}  // namespace nvic

namespace scb {
inline constexpr std::uint32_t kVtor = 0xE000ED08;
inline constexpr std::uint32_t kAircr = 0xE000ED0C;
inline constexpr std::uint32_t kAircrKey = 0x05FAu << 16, kSysResetReq = 1u << 2;
inline constexpr std::uint32_t kShpr3 = 0xE000ED20;  // bits 31:24 SysTick's priority
inline constexpr std::uint32_t kCpacr = 0xE000ED88;  // CP10 and CP11: bits 23:20
}  // namespace scb

namespace systick {
inline constexpr std::uint32_t kCsr = 0xE000E010, kRvr = 0xE000E014, kCvr = 0xE000E018;
inline constexpr std::uint32_t kEnable = 1u << 0, kTickInt = 1u << 1, kCoreClock = 1u << 2;
}  // namespace systick

}  // namespace flex::hal::armv7m
