// The STM32G474's GPIO ports A to C (RM0440 9.4): a pin's mode (MODER, 9.4.1: input, output,
// alternate function, analog, the reset state), its alternate function (AFRL for pins 0-7, AFRH
// for 8-15, 9.4.9-9.4.10) and its output level, set or reset in one write (BSRR, 9.4.7: no
// read-modify-write that an interrupt could tear). The pins' clocks: RCC_AHB2ENR (rcc.hpp).
#pragma once

#include <cstdint>

#include "flex/hal/stm32g474/register_bus.hpp"

namespace flex::hal::stm32g474 {

enum class Port : std::uint8_t { kA = 0, kB = 1, kC = 2 };
enum class PinMode : std::uint8_t { kInput = 0, kOutput = 1, kAlternate = 2, kAnalog = 3 };  // MODER codes

struct Pin {
  Port port = Port::kA;
  std::uint8_t number = 0;  // 0 ... 15
  PinMode mode = PinMode::kInput;
  std::uint8_t alternate = 0;  // AF0 ... AF15 (kAlternate)
};

namespace gpio {
inline constexpr std::uint32_t kBase = 0x4800'0000, kPortStride = 0x400;  // 2.2.2 Table 3
inline constexpr std::uint32_t kModer = 0x00, kIdr = 0x10, kOdr = 0x14, kBsrr = 0x18, kAfrl = 0x20, kAfrh = 0x24;
constexpr std::uint32_t base(Port p) { return kBase + kPortStride * static_cast<std::uint32_t>(p); }
}  // namespace gpio

// The alternate function first, then the mode: the pin never drives another function's signal.
template <RegisterBus Bus>
void configure_pin(Bus& bus, const Pin& p) {
  const std::uint32_t base = gpio::base(p.port), n = p.number;
  if (p.mode == PinMode::kAlternate) {
    const std::uint32_t afr = base + (n < 8 ? gpio::kAfrl : gpio::kAfrh), shift = 4 * (n % 8);
    bus.write32(afr, (bus.read32(afr) & ~(0xFu << shift)) | std::uint32_t{p.alternate} << shift);
  }
  bus.write32(base + gpio::kModer, (bus.read32(base + gpio::kModer) & ~(3u << 2 * n)) | static_cast<std::uint32_t>(p.mode) << 2 * n);
}

template <RegisterBus Bus>
void set_pin(Bus& bus, const Pin& p, bool high) {
  bus.write32(gpio::base(p.port) + gpio::kBsrr, 1u << (p.number + (high ? 0u : 16u)));
}

}  // namespace flex::hal::stm32g474
