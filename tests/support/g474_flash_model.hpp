// A register-level model of the STM32G474's flash interface (RM0440 section 3), written from the
// reference manual for the tests of the flash driver (hal/stm32g474/flash.hpp), which cannot run
// on the part here: the main memory (dual-bank mode, 2 KiB pages, erased to 0xFF), FLASH_KEYR's
// unlock sequence (3.3.5: a wrong key locks FLASH_CR until reset and raises a bus error),
// FLASH_CR ignoring writes while locked, page erase (3.3.6: PER, PNB, BKER, then STRT), standard
// programming (3.3.7: PG, two word writes to one double word) and its error flags: PROGERR (not
// erased, unless all zero), PGAERR (first word not double-word aligned, second of another double
// word), SIZERR (a byte or half-word write), PGSERR (a write without PG, PG with PER or MER, an
// erase with PG or MER, any operation while a programming error is left set), WRPERR (a
// write-protected page); BSY for a number of FLASH_SR reads per operation (its duration), EOP only
// while EOPIE is set (3.6). Fault injection: BSY that never clears.
#pragma once

#include <cstdint>
#include <vector>

#include "flex/hal/stm32g474/flash_registers.hpp"

namespace flex::test {

class G474FlashModel {
 public:
  static constexpr std::uint32_t kBusyPollsProgram = 3, kBusyPollsErase = 40;  // FLASH_SR reads while busy

  G474FlashModel() : memory_(hal::stm32g474::flash::kMainBytes, 0xFF) {}

  // The bus (RegisterBus).
  std::uint32_t read32(std::uint32_t address) {
    namespace f = hal::stm32g474::flash;
    if (in_main(address, 4)) {
      std::uint32_t v = 0;
      for (std::uint32_t b = 0; b < 4; ++b) v |= std::uint32_t{memory_[address - f::kMainBase + b]} << (8 * b);
      return v;
    }
    if (address == f::kRegistersBase + f::kSr) {
      if (busy_polls_ > 0 && !stuck_busy_ && --busy_polls_ == 0) finish();
      return sr_ | (busy_polls_ > 0 || stuck_busy_ ? f::sr::kBsy : 0u);
    }
    if (address == f::kRegistersBase + f::kCr) return cr_;
    if (address == f::kRegistersBase + f::kOptr) return 1u << 22;  // DBANK (the option's default on category 3)
    return 0;
  }

  void write32(std::uint32_t address, std::uint32_t value) {
    namespace f = hal::stm32g474::flash;
    if (in_main(address, 4)) return write_main(address, value);
    if (address == f::kRegistersBase + f::kKeyr) return key(value);
    if (address == f::kRegistersBase + f::kSr) {
      sr_ &= ~(value & f::sr::kClearable);  // rc_w1
      return;
    }
    if (address == f::kRegistersBase + f::kCr) return control(value);
  }

  // A byte or half-word store into the main memory (the driver never does one): SIZERR.
  void write_narrow(std::uint32_t address) {
    if (in_main(address, 1)) fail(hal::stm32g474::flash::sr::kSizerr);
  }

  // The state, for the tests.
  std::uint8_t byte(std::uint32_t address) const { return memory_[address - hal::stm32g474::flash::kMainBase]; }
  std::uint32_t sr() const { return sr_; }
  std::uint32_t cr() const { return cr_; }
  bool locked_until_reset() const { return locked_until_reset_; }
  int bus_errors() const { return bus_errors_; }
  int erases() const { return erases_; }
  int programs() const { return programs_; }
  void protect_page(std::uint32_t page_index) { protected_page_ = static_cast<int>(page_index); }  // WRP over one page (0 ... 255)
  void stick_busy(bool stuck) { stuck_busy_ = stuck; }
  void reset() {  // a system reset: the memory stays, the interface starts locked
    cr_ = hal::stm32g474::flash::cr::kResetValue;
    sr_ = 0;
    key_state_ = 0;
    locked_until_reset_ = false;
    half_ = false;
    busy_polls_ = 0;
  }

 private:
  static bool in_main(std::uint32_t address, std::uint32_t n) {
    namespace f = hal::stm32g474::flash;
    return address >= f::kMainBase && address - f::kMainBase + n <= f::kMainBytes;
  }

  void fail(std::uint32_t flag) {
    sr_ |= flag;
    if ((cr_ & hal::stm32g474::flash::cr::kErrie) != 0) sr_ |= hal::stm32g474::flash::sr::kOperr;
    half_ = false;
  }

  void key(std::uint32_t value) {
    namespace f = hal::stm32g474::flash;
    if (locked_until_reset_ || (cr_ & f::cr::kLock) == 0) return wrong_key();  // a key into an unlocked register too
    if (key_state_ == 0 && value == f::kKey1) {
      key_state_ = 1;
    } else if (key_state_ == 1 && value == f::kKey2) {
      key_state_ = 0;
      cr_ &= ~f::cr::kLock;
    } else {
      wrong_key();
    }
  }
  void wrong_key() {
    locked_until_reset_ = true;
    cr_ |= hal::stm32g474::flash::cr::kLock;
    ++bus_errors_;
  }

  void control(std::uint32_t value) {
    namespace f = hal::stm32g474::flash;
    if (busy_polls_ > 0) finish();  // a write while busy stalls the bus until the operation ends
    if ((cr_ & f::cr::kLock) != 0) return;  // locked: ignored
    cr_ = value | (cr_ & f::cr::kOptlock);
    if ((value & f::cr::kLock) != 0) {
      cr_ = value | f::cr::kLock;
      return;
    }
    if ((value & f::cr::kStrt) == 0) return;
    cr_ &= ~f::cr::kStrt;
    if ((sr_ & f::sr::kProgramErrors) != 0) return fail(f::sr::kPgserr);
    if ((value & f::cr::kPer) == 0 || (value & (f::cr::kPg | f::cr::kMer1 | f::cr::kMer2 | f::cr::kFstpg)) != 0) {
      return fail(f::sr::kPgserr);
    }
    const std::uint32_t page = ((value & f::cr::kPnbMask) >> f::cr::kPnbShift) + ((value & f::cr::kBker) != 0 ? f::kPagesPerBank : 0);
    if (static_cast<int>(page) == protected_page_) return fail(f::sr::kWrperr);
    for (std::uint32_t b = 0; b < f::kPageBytes; ++b) memory_[page * f::kPageBytes + b] = 0xFF;
    ++erases_;
    start(kBusyPollsErase);
  }

  void write_main(std::uint32_t address, std::uint32_t value) {
    namespace f = hal::stm32g474::flash;
    if ((cr_ & f::cr::kPg) == 0 || (cr_ & (f::cr::kPer | f::cr::kMer1 | f::cr::kMer2)) != 0 || (sr_ & f::sr::kProgramErrors) != 0) {
      return fail(f::sr::kPgserr);
    }
    if (!half_) {
      if (address % 8 != 0) return fail(f::sr::kPgaerr);
      half_ = true;
      first_address_ = address;
      first_word_ = value;
      return;
    }
    half_ = false;
    if (address != first_address_ + 4) return fail(f::sr::kPgaerr);
    const std::uint32_t at = first_address_ - f::kMainBase;
    if (static_cast<int>(at / f::kPageBytes) == protected_page_) return fail(f::sr::kWrperr);
    const std::uint64_t word = std::uint64_t{first_word_} | std::uint64_t{value} << 32;
    bool erased = true;
    for (std::uint32_t b = 0; b < 8; ++b) erased = erased && memory_[at + b] == 0xFF;
    if (!erased && word != 0) return fail(f::sr::kProgerr);
    for (std::uint32_t b = 0; b < 8; ++b) memory_[at + b] = static_cast<std::uint8_t>(word >> (8 * b));
    ++programs_;
    start(kBusyPollsProgram);
  }

  void start(std::uint32_t polls) { busy_polls_ = polls; }
  void finish() {
    busy_polls_ = 0;
    if ((cr_ & hal::stm32g474::flash::cr::kEopie) != 0) sr_ |= hal::stm32g474::flash::sr::kEop;
  }

  std::vector<std::uint8_t> memory_;
  std::uint32_t cr_ = hal::stm32g474::flash::cr::kResetValue, sr_ = 0;
  int key_state_ = 0;
  bool locked_until_reset_ = false;
  bool half_ = false;  // the first word of a double word is latched
  std::uint32_t first_address_ = 0, first_word_ = 0;
  std::uint32_t busy_polls_ = 0;
  bool stuck_busy_ = false;
  int protected_page_ = -1;
  int bus_errors_ = 0, erases_ = 0, programs_ = 0;
};

}  // namespace flex::test
