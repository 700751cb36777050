// The MPS2 AN386 board (Cortex-M4F at 25 MHz, ZBT SSRAM at 0x00000000 for code and 0x20000000
// for data; ARM DAI 0386): the periodic tick from SysTick, the cycle counter for budgets, the
// painted stack's high-water mark. The vector table and start-up are in startup.cpp.
#pragma once

#include <cstdint>

#include "flex/firmware/joint_config.hpp"

namespace flex::hal::mps2 {

inline constexpr std::uint32_t kSystemClockHz = 25000000;  // AN386 SYSCLK (QEMU: mps2 sysclk)

// SysTick interrupt every reload + 1 clock cycles; wait_tick() sleeps (WFI) until the next one.
void start_tick(std::uint32_t reload);
void stop_tick();
void wait_tick();
std::uint32_t ticks_elapsed();  // interrupts since start_tick

// SysTick as a free-running 24-bit down counter of core clocks, interrupt off (budgets).
void start_counter();
std::uint32_t counter_now();  // decreasing; elapsed = (start - now) & 0xFFFFFF

// Bytes of the stack ever used: the start-up painted it, this finds the deepest overwritten word.
// What this board reports about itself (protocol::InfoPage). The AN386 has no unique-id register:
// its unique id is "MPS2" and the joint number (a real board reads its silicon's, hal/stm32g474).
fw::BoardIdentity board_identity(int joint);

std::uint32_t stack_high_water_bytes();
std::uint32_t stack_size_bytes();

}  // namespace flex::hal::mps2
