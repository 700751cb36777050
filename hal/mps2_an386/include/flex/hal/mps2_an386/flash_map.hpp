// Where things lie in the AN386's code memory (SSRAM1 as flash, config_flash.hpp): the bootloader
// image at 0x00000000 (64 KiB, never written by anything), the two application slots of 64 KiB
// (fw::SlotLayout: the image header at a slot's start, the body, vector table first, at +256),
// the robot's key (one page, provisioned at commissioning: a debugger or QEMU's loader puts it
// there; no frame reads it), the boot record's two pages and the configuration's two (ConfigFlash).
// The application is linked for slot 1, the first update's target (mps2_an386_slot.ld); an image
// for slot 0 would be a second link (its header does not say where it runs yet).
#pragma once

#include <cstdint>

#include "flex/firmware/updater.hpp"
#include "flex/hal/mps2_an386/config_flash.hpp"

namespace flex::hal::mps2 {

inline constexpr std::uint32_t kBootloaderBytes = 0x10000;
// The update's region: from the end of the bootloader to the configuration.
using UpdateFlash = SsramFlash<kBootloaderBytes, ConfigFlash::kBase - kBootloaderBytes>;
static_assert(Flash<UpdateFlash>);

inline constexpr std::uint32_t kSlotBytes = 0x10000;
inline constexpr std::uint32_t kKeyAddress = 0x003FD800u;         // one page: the key's length (u32), then the key
inline constexpr std::uint32_t kBootRecordAddress = 0x003FE000u;  // two pages
inline constexpr std::uint32_t kMaxKeyBytes = 64;

constexpr fw::SlotLayout update_layout() {
  fw::SlotLayout l;
  l.slot_offset[0] = 0;  // 0x00010000
  l.slot_offset[1] = kSlotBytes;
  l.slot_bytes = kSlotBytes;
  l.body_offset = 256;
  l.boot_record_offset = kBootRecordAddress - kBootloaderBytes;
  return l;
}
inline constexpr std::uint32_t kSlotAddress[2] = {kBootloaderBytes, kBootloaderBytes + kSlotBytes};
static_assert(kSlotAddress[1] + kSlotBytes <= kKeyAddress && kKeyAddress + 2048 <= kBootRecordAddress);

}  // namespace flex::hal::mps2
