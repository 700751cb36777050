// Where things lie in the AN386's code memory (SSRAM1 as flash, config_flash.hpp): the bootloader
// image at 0x00000000 (64 KiB, never written by anything), the two application slots of 64 KiB
// (fw::SlotLayout: the image header at a slot's start, the body, vector table first, at +256),
// the robot's key (one page, provisioned at commissioning: a debugger or QEMU's loader puts it
// there; no frame reads it), the boot record's two pages and the configuration's two (ConfigFlash).
// The application is linked for a slot (joint-board-mps2-slot0.elf, -slot1.elf): an update's
// target is the slot that does not run, and its header's link address must be that slot's body
// (an image for the other slot is refused, kWrongSlot).
#pragma once

#include <cstdint>

#include "flex/boot/slot_addresses.hpp"
#include "flex/firmware/updater.hpp"
#include "flex/hal/mps2_an386/config_flash.hpp"

namespace flex::hal::mps2 {

inline constexpr std::uint32_t kBootloaderBytes = 0x10000;
// The update's region: from the end of the bootloader to the configuration.
constexpr SsramFlash update_flash() { return SsramFlash(kBootloaderBytes, kConfigAddress - kBootloaderBytes); }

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
  l.body_address[0] = kBootloaderBytes + l.body_offset;
  l.body_address[1] = kBootloaderBytes + kSlotBytes + l.body_offset;
  return l;
}
inline constexpr std::uint32_t kSlotAddress[2] = {kBootloaderBytes, kBootloaderBytes + kSlotBytes};
inline constexpr std::uint32_t kBodyAddress[2] = {update_layout().body_address[0], update_layout().body_address[1]};
static_assert(kBodyAddress[0] == boot::slot_bodies(boot::HardwareType::kMps2An386).address[0] &&
                  kBodyAddress[1] == boot::slot_bodies(boot::HardwareType::kMps2An386).address[1] &&
                  kSlotBytes - update_layout().body_offset == boot::slot_bodies(boot::HardwareType::kMps2An386).max_bytes,
              "the host signs images for these bodies (common/boot/slot_addresses.hpp)");

// What the bootloader and the application tell each other across a start or a reset: a word
// pair at the top of RAM, which neither image places anything in and a reset leaves as it was.
// In QEMU it also carries where on the recorded bus the other left off (their CAN port is one
// file: the frames one of them took are not the other's).
struct Handover {
  std::uint32_t magic;
  std::uint32_t request;         // kStayInBootloader: the application took an update's begin
  std::uint32_t frames_offset;   // the recorded bus's next byte
};
inline constexpr std::uint32_t kHandoverMagic = 0x48414E44u;  // "HAND"
inline constexpr std::uint32_t kStayInBootloader = 1;
inline Handover& handover() { return *reinterpret_cast<Handover*>(0x203FFF00u); }  // below the top of SSRAM2/3 (4 MiB)
static_assert(kSlotAddress[1] + kSlotBytes <= kKeyAddress && kKeyAddress + 2048 <= kBootRecordAddress);

}  // namespace flex::hal::mps2
