// How the STM32G474 drivers reach their peripherals: 32-bit reads and writes at absolute
// addresses. On the board, the memory-mapped registers; in the tests, a register-level model of
// the peripheral written from RM0440 (tests/support/g474_*_model.hpp).
#pragma once

#include <concepts>
#include <cstdint>

namespace flex::hal::stm32g474 {

template <typename B>
concept RegisterBus = requires(B& bus, std::uint32_t address, std::uint32_t value) {
  { bus.read32(address) } -> std::same_as<std::uint32_t>;
  bus.write32(address, value);
};

}  // namespace flex::hal::stm32g474
