// The STM32G474's internal flash behind the HAL contract (hal/flash.hpp): a region of the main
// memory (page aligned, within one bank or across both), erased by page and programmed by double
// word with RM0440's sequences (3.3.5 unlock, 3.3.6 page erase, 3.3.7 standard programming),
// FLASH_CR locked again after every operation, so that a runaway write between operations finds it
// locked. `Bus` (register_bus.hpp) is the memory-mapped registers on the board, a register-level
// model of the flash interface in the tests.
//
// Every wait for BSY is bounded (max_polls reads of FLASH_SR: the board sets it from its clock and
// the datasheet's worst erase time); past it the operation is a device error. The wait blocks: on
// the bootloader that is what it does; the application erases and programs only while the joint is
// disabled, and places what it writes in the bank it does not execute from (3.3.8: no stall).
#pragma once

#include <cstddef>
#include <cstdint>

#include "flex/hal/flash.hpp"
#include "flex/hal/stm32g474/flash_registers.hpp"
#include "flex/hal/stm32g474/register_bus.hpp"

namespace flex::hal::stm32g474 {

template <RegisterBus Bus>
class G474Flash {
 public:
  // region_address: the region's first byte (page aligned, inside the main memory); region_bytes:
  // whole pages. A region that does not fit the main memory has size 0 (every access out of range).
  constexpr G474Flash(Bus& bus, std::uint32_t region_address, std::uint32_t region_bytes, std::uint32_t max_polls)
      : bus_(bus), base_(region_address), bytes_(fits(region_address, region_bytes) ? region_bytes : 0), max_polls_(max_polls) {}

  std::uint32_t page_bytes() const { return flash::kPageBytes; }
  std::uint32_t size_bytes() const { return bytes_; }

  FlashStatus erase_page(std::uint32_t offset) {
    if (offset >= bytes_) return FlashStatus::kOutOfRange;
    if (offset % flash::kPageBytes != 0) return FlashStatus::kMisaligned;
    const FlashStatus ready = begin();
    if (ready != FlashStatus::kOk) return ready;
    const std::uint32_t page = (base_ + offset - flash::kMainBase) / flash::kPageBytes;
    const std::uint32_t select = flash::cr::kPer | (page % flash::kPagesPerBank) << flash::cr::kPnbShift |
                                 (page >= flash::kPagesPerBank ? flash::cr::kBker : 0u);
    bus_.write32(flash::kRegistersBase + flash::kCr, select);
    bus_.write32(flash::kRegistersBase + flash::kCr, select | flash::cr::kStrt);
    return end();
  }

  // The double word's low word first (RM0440 3.3.7: the first word at the aligned address).
  FlashStatus program(std::uint32_t offset, std::uint64_t value) {
    if (offset >= bytes_ || bytes_ - offset < kFlashDoubleWordBytes) return FlashStatus::kOutOfRange;
    if (offset % kFlashDoubleWordBytes != 0) return FlashStatus::kMisaligned;
    const FlashStatus ready = begin();
    if (ready != FlashStatus::kOk) return ready;
    bus_.write32(flash::kRegistersBase + flash::kCr, flash::cr::kPg);
    bus_.write32(base_ + offset, static_cast<std::uint32_t>(value));
    bus_.write32(base_ + offset + 4, static_cast<std::uint32_t>(value >> 32));
    return end();
  }

  FlashStatus read(std::uint32_t offset, std::uint8_t* out, std::size_t n) const {
    if (offset > bytes_ || n > bytes_ - offset) return FlashStatus::kOutOfRange;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t at = base_ + offset + static_cast<std::uint32_t>(i);
      out[i] = static_cast<std::uint8_t>(bus_.read32(at & ~3u) >> (8 * (at & 3u)));
    }
    return FlashStatus::kOk;
  }

 private:
  static constexpr bool fits(std::uint32_t address, std::uint32_t bytes) {
    return address >= flash::kMainBase && address % flash::kPageBytes == 0 && bytes % flash::kPageBytes == 0 &&
           address - flash::kMainBase <= flash::kMainBytes && bytes <= flash::kMainBytes - (address - flash::kMainBase);
  }

  bool wait_idle() const {
    for (std::uint32_t k = 0; k < max_polls_; ++k) {
      if ((bus_.read32(flash::kRegistersBase + flash::kSr) & flash::sr::kBsy) == 0) return true;
    }
    return false;
  }

  // No operation under way, the flags of an earlier one cleared (else PGSERR), FLASH_CR unlocked.
  FlashStatus begin() {
    if (!wait_idle()) return FlashStatus::kDeviceError;
    bus_.write32(flash::kRegistersBase + flash::kSr, flash::sr::kClearable);
    if ((bus_.read32(flash::kRegistersBase + flash::kCr) & flash::cr::kLock) != 0) {
      bus_.write32(flash::kRegistersBase + flash::kKeyr, flash::kKey1);
      bus_.write32(flash::kRegistersBase + flash::kKeyr, flash::kKey2);
      if ((bus_.read32(flash::kRegistersBase + flash::kCr) & flash::cr::kLock) != 0) return FlashStatus::kDeviceError;
    }
    return FlashStatus::kOk;
  }

  // The operation's end: its errors, PG or PER cleared and FLASH_CR locked again.
  FlashStatus end() {
    const bool idle = wait_idle();
    const std::uint32_t status = bus_.read32(flash::kRegistersBase + flash::kSr);
    if (idle) bus_.write32(flash::kRegistersBase + flash::kCr, flash::cr::kLock);  // (a write while busy would stall the bus)
    if (!idle) return FlashStatus::kDeviceError;
    if ((status & flash::sr::kProgerr) != 0) return FlashStatus::kNotErased;
    if ((status & flash::sr::kPgaerr) != 0) return FlashStatus::kMisaligned;
    if ((status & flash::sr::kProgramErrors) != 0) return FlashStatus::kDeviceError;
    return FlashStatus::kOk;
  }

  Bus& bus_;
  std::uint32_t base_, bytes_, max_polls_;
};

}  // namespace flex::hal::stm32g474
