// The RegisterBus of the board itself: volatile 32-bit accesses to the memory-mapped registers
// (and to flash, which the flash driver programs through the same bus).
#pragma once

#include <cstdint>

#include "flex/hal/stm32g474/register_bus.hpp"

namespace flex::hal::stm32g474 {

struct Mmio {
  std::uint32_t read32(std::uint32_t address) const { return *reinterpret_cast<const volatile std::uint32_t*>(address); }
  void write32(std::uint32_t address, std::uint32_t value) const { *reinterpret_cast<volatile std::uint32_t*>(address) = value; }
};
static_assert(RegisterBus<Mmio>);
static_assert(RegisterBus<const Mmio>);

}  // namespace flex::hal::stm32g474
