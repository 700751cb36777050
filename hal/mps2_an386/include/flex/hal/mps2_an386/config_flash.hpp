// The AN386's code memory standing in for an STM32G4 flash bank (the AN386 has no flash
// controller): ZBT SSRAM1, 4 MiB at 0x00000000, which QEMU reloads only where the loaded image's
// segments lie at a reset, leaving the rest as it was, as flash would. The rules of hal/flash.hpp
// are enforced in software: a page is erased to 0xFF; a double word is programmed only while it
// reads all ones (erased), or with zeros; a program of anything else is PROGERR. (The one
// difference from the G4: a double word programmed with all ones counts as still erased; the
// config store never programs one.) No program or erase time is modelled.
//
// The flash map (flash_map.hpp) gives each user its region: the bootloader's image at the start,
// which the regions above it cannot reach (offsets are from a region's base), as the G4's write
// protection keeps a bootloader's pages.
#pragma once

#include <cstddef>
#include <cstdint>

#include "flex/hal/flash.hpp"

namespace flex::hal::mps2 {

// One region of SSRAM1 as flash: base and size in whole pages (one class for every region, so
// that the code over it, the config store's, is there once).
class SsramFlash {
 public:
  static constexpr std::uint32_t kPageBytes = 2048;
  constexpr SsramFlash(std::uint32_t base, std::uint32_t bytes) : base_(base), bytes_(bytes) {}

  std::uint32_t base() const { return base_; }
  std::uint32_t page_bytes() const { return kPageBytes; }
  std::uint32_t size_bytes() const { return bytes_; }

  FlashStatus erase_page(std::uint32_t offset) {
    if (offset >= size_bytes()) return FlashStatus::kOutOfRange;
    if (offset % kPageBytes != 0) return FlashStatus::kMisaligned;
    for (std::uint32_t i = 0; i < kPageBytes; i += 4) word(offset + i) = 0xFFFFFFFFu;
    return FlashStatus::kOk;
  }

  FlashStatus program(std::uint32_t offset, std::uint64_t value) {
    if (offset >= size_bytes()) return FlashStatus::kOutOfRange;
    if (offset % kFlashDoubleWordBytes != 0) return FlashStatus::kMisaligned;
    const bool erased = word(offset) == 0xFFFFFFFFu && word(offset + 4) == 0xFFFFFFFFu;
    if (!erased && value != 0) return FlashStatus::kNotErased;
    word(offset) = static_cast<std::uint32_t>(value);
    word(offset + 4) = static_cast<std::uint32_t>(value >> 32);
    return FlashStatus::kOk;
  }

  FlashStatus read(std::uint32_t offset, std::uint8_t* out, std::size_t bytes) const {
    if (offset > size_bytes() || bytes > size_bytes() - offset) return FlashStatus::kOutOfRange;
    const auto* from = reinterpret_cast<const volatile std::uint8_t*>(base_ + offset);
    for (std::size_t i = 0; i < bytes; ++i) out[i] = from[i];
    return FlashStatus::kOk;
  }

 private:
  volatile std::uint32_t& word(std::uint32_t offset) const { return *reinterpret_cast<volatile std::uint32_t*>(base_ + offset); }
  std::uint32_t base_, bytes_;
};

static_assert(Flash<SsramFlash>);

// The persistent configuration's two pages: the last 4 KiB of SSRAM1, far past any image.
inline constexpr std::uint32_t kConfigAddress = 0x003FF000u, kConfigBytes = 2 * SsramFlash::kPageBytes;
constexpr SsramFlash config_flash() { return SsramFlash(kConfigAddress, kConfigBytes); }
using ConfigFlash = SsramFlash;

}  // namespace flex::hal::mps2
