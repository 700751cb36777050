// The HAL contract's flash (hal/README.md): what the persistent configuration and the bootloader
// need from a board's internal flash, with the STM32G4's rules (RM0440, "Embedded flash memory": "Flash program
// and erase operations", "Programming errors", "Error code correction"), which every backend enforces:
//   - a page (2 KiB in the G474's dual-bank mode) is erased whole, to 0xFF;
//   - a double word (8 bytes at an 8-aligned offset) is programmed once after an erase: programming
//     one that is not erased fails (PROGERR), except with all zeros, which the G4 allows;
//   - a read of a double word whose programming or erase was cut (power lost) may fail its ECC
//     (ECCD), or may read back a mix of old and new bits that the ECC passes.
// Offsets are from the start of the backend's region. Nothing here blocks or allocates.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>

namespace flex::hal {

enum class FlashStatus : std::uint8_t {
  kOk,
  kOutOfRange,   // past the region
  kMisaligned,   // a program not at a double-word boundary (PGAERR), an erase not at a page start
  kNotErased,    // PROGERR: the double word was programmed since its page's erase
  kEccError,     // ECCD on read: the double word's program or erase was cut
  kPowerLost,    // the supply failed during or before this operation: nothing more happens
  kDeviceError,  // the flash controller refused or did not finish: locked, WRPERR, PGSERR, SIZERR, busy past its time
};

inline constexpr std::uint32_t kFlashDoubleWordBytes = 8;

template <typename F>
concept Flash = requires(F& flash, const F& cflash, std::uint32_t offset, std::uint64_t value, std::uint8_t* out,
                         std::size_t bytes) {
  { cflash.page_bytes() } -> std::same_as<std::uint32_t>;
  { cflash.size_bytes() } -> std::same_as<std::uint32_t>;
  { flash.erase_page(offset) } -> std::same_as<FlashStatus>;  // offset: the page's first byte
  { flash.program(offset, value) } -> std::same_as<FlashStatus>;  // little-endian, as the G4 stores it
  { cflash.read(offset, out, bytes) } -> std::same_as<FlashStatus>;
};

}  // namespace flex::hal
