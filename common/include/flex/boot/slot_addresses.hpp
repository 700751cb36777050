// Where each board's two application slots put an image's body (its vector table first), for
// the host that signs an image (flexctl image sign: the link address in the header, from the
// body's reset vector) and for the boards' flash maps, which assert they agree
// (hal/mps2_an386/flash_map.hpp, hal/stm32g474/memory_map.hpp). A simulated board has none.
#pragma once

#include <cstdint>

#include "flex/boot/image_header.hpp"

namespace flex::boot {

struct SlotBodies {
  std::uint32_t address[2] = {0, 0};  // each slot's body
  std::uint32_t max_bytes = 0;        // a body's room (0: a board without addresses)
};

constexpr SlotBodies slot_bodies(HardwareType h) {
  switch (h) {
    case HardwareType::kMps2An386: return {{0x0001'0100, 0x0002'0100}, 0xFF00};     // 64 KiB slots, the body at +256
    case HardwareType::kStm32G474: return {{0x0800'4200, 0x0804'0200}, 0xFE00};     // 64 KiB slots, the body at +512
    default: return {};
  }
}

// The slot whose body holds address (a reset handler's), or -1.
constexpr int slot_holding(HardwareType h, std::uint32_t address) {
  const SlotBodies b = slot_bodies(h);
  for (int s = 0; s < 2; ++s) {
    if (b.max_bytes != 0 && address >= b.address[s] && address - b.address[s] < b.max_bytes) return s;
  }
  return -1;
}

}  // namespace flex::boot
