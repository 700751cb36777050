// Where things lie on the STM32G474RE (RM0440 2.2.2 Table 3, 2.4 SRAM, 3.3.1 Table 7 in dual-bank
// mode, DBANK = 1: two banks of 128 pages of 2 KiB) and the joint board's use of it, which the
// linker script (g474.ld.in), the bootloader and the application share:
//   bank 1  0x0800 0000  the bootloader, 16 KiB (never written by anything but a debugger)
//           0x0800 4000  application slot 0, 64 KiB (the image header, the body at +512)
//   bank 2  0x0804 0000  application slot 1, 64 KiB
//           0x0807 C000  the robot's key (one page: its length as a u32, then the key; provisioned
//                        at commissioning by a debugger, no frame reads it)
//           0x0807 D000  the boot record (two pages)
//           0x0807 F000  the persistent configuration (two pages)
// The CPU stalls on a fetch from the bank being written (3.3.8: read-while-write only across the
// banks), and an application in slot 1 runs from bank 2, where the records are: so the application
// writes flash (a configuration saved, its image confirmed) only while the joint is not enabled,
// and the watchdog's timeout outlasts the longest page erase (24.5 ms, the datasheet's t_ERASE max;
// the board's ticks stop during it, the brake holds). The bootloader writes either bank from bank 1.
// The body at +512: the vector table's alignment (118 entries: 16 system + 102 interrupts,
// rounded up to 128 words, ARMv7-M B3.2.5 VTOR).
// RAM: SRAM1 (80 KiB) and SRAM2 (16 KiB) from 0x2000 0000, CCM SRAM (32 KiB) aliased right after
// at 0x2001 8000 (2.4): 128 KiB in one block. The handover word pair at the end of SRAM2: CCM SRAM
// may be erased by a system reset (FLASH_OPTR.CCMSRAM_RST), SRAM2 is not.
#pragma once

#include <cstdint>

#include "flex/boot/slot_addresses.hpp"
#include "flex/firmware/updater.hpp"
#include "flex/hal/stm32g474/flash_registers.hpp"
#include "flex/hal/stm32g474/register_bus.hpp"

namespace flex::hal::stm32g474 {

inline constexpr std::uint32_t kFlashBase = flash::kMainBase;
inline constexpr std::uint32_t kBootloaderBytes = 16 * 1024;
inline constexpr std::uint32_t kSlotBytes = 64 * 1024;
inline constexpr std::uint32_t kBodyOffset = 512;
inline constexpr std::uint32_t kSlotAddress[2] = {kFlashBase + kBootloaderBytes, kFlashBase + flash::kBankBytes};
inline constexpr std::uint32_t kBodyAddress[2] = {kSlotAddress[0] + kBodyOffset, kSlotAddress[1] + kBodyOffset};
inline constexpr std::uint32_t kKeyAddress = 0x0807'C000;
inline constexpr std::uint32_t kBootRecordAddress = 0x0807'D000;
inline constexpr std::uint32_t kConfigAddress = 0x0807'F000;
inline constexpr std::uint32_t kConfigBytes = 2 * flash::kPageBytes;
inline constexpr std::uint32_t kMaxKeyBytes = 64;
// The board's joint number, in the key page's last word (flexctl image key-page --joint N): set
// once at commissioning, like the key, and kept by every update (the page is outside the slots).
inline constexpr std::uint32_t kJointNumberAddress = kKeyAddress + flash::kPageBytes - 4;
// The update's region: from the end of the bootloader to the configuration (both banks).
inline constexpr std::uint32_t kUpdateAddress = kFlashBase + kBootloaderBytes;
inline constexpr std::uint32_t kUpdateBytes = kConfigAddress - kUpdateAddress;

constexpr fw::SlotLayout update_layout() {
  fw::SlotLayout l;
  l.slot_offset[0] = kSlotAddress[0] - kUpdateAddress;
  l.slot_offset[1] = kSlotAddress[1] - kUpdateAddress;
  l.slot_bytes = kSlotBytes;
  l.body_offset = kBodyOffset;
  l.boot_record_offset = kBootRecordAddress - kUpdateAddress;
  l.body_address[0] = kBodyAddress[0];
  l.body_address[1] = kBodyAddress[1];
  return l;
}
static_assert(kBodyAddress[0] == boot::slot_bodies(boot::HardwareType::kStm32G474).address[0] &&
                  kBodyAddress[1] == boot::slot_bodies(boot::HardwareType::kStm32G474).address[1] &&
                  kSlotBytes - kBodyOffset == boot::slot_bodies(boot::HardwareType::kStm32G474).max_bytes,
              "the host signs images for these bodies (common/boot/slot_addresses.hpp)");

inline constexpr std::uint32_t kRamBase = 0x2000'0000;
inline constexpr std::uint32_t kRamBytes = 128 * 1024;  // SRAM1 + SRAM2 + the CCM SRAM alias
inline constexpr std::uint32_t kSram2End = 0x2001'8000;
inline constexpr std::uint32_t kHandoverAddress = kSram2End - 256;  // the linker script keeps it free
inline constexpr std::uint32_t kUniqueIdAddress = 0x1FFF'7590;      // 48.1: 96 bits, three words

// What the bootloader and the application tell each other across a start or a reset.
struct Handover {
  std::uint32_t magic;
  std::uint32_t request;  // kStayInBootloader: the application took an update's begin
};
inline constexpr std::uint32_t kHandoverMagic = 0x48414E44u;  // "HAND"
inline constexpr std::uint32_t kStayInBootloader = 1;

// The provisioned joint number (1 ... max_joints), or fallback (the board file's) when the word is
// erased or out of range.
template <RegisterBus Bus>
int provisioned_joint(Bus& bus, int max_joints, int fallback) {
  const std::uint32_t j = bus.read32(kJointNumberAddress);
  return j >= 1 && j <= static_cast<std::uint32_t>(max_joints) ? static_cast<int>(j) : fallback;
}

// The map holds only in dual-bank mode without dual-bank boot (FLASH_OPTR: DBANK 1, BFB2 0, the
// production values); both images check it at start and otherwise keep the outputs safe.
template <RegisterBus Bus>
bool flash_map_holds(Bus& bus) {
  const std::uint32_t o = bus.read32(flash::kRegistersBase + flash::kOptr);
  return (o & flash::optr::kDbank) != 0 && (o & flash::optr::kBfb2) == 0;
}

static_assert(kSlotAddress[0] + kSlotBytes <= kFlashBase + flash::kBankBytes, "slot 0 in bank 1");
static_assert(kSlotAddress[1] + kSlotBytes <= kKeyAddress && kKeyAddress + flash::kPageBytes <= kBootRecordAddress);
static_assert(kBootRecordAddress + 2 * flash::kPageBytes <= kConfigAddress && kConfigAddress + kConfigBytes == kFlashBase + flash::kMainBytes);
static_assert(kKeyAddress >= kFlashBase + flash::kBankBytes, "the records the application writes are in bank 2");
static_assert(kBodyOffset % 512 == 0 && kBodyOffset >= 64, "the vector table's alignment, after the 64-byte header");

}  // namespace flex::hal::stm32g474
