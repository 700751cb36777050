// The STM32G474 flash driver (hal/stm32g474/flash.hpp) against the register-level model of
// RM0440's flash interface (tests/support/g474_flash_model.hpp): the model's own rules first (the
// unlock sequence, the error flags of a wrong sequence, a misaligned or repeated program, a
// protected page), then the driver through it: erase, program, read, each error mapped to the
// HAL's status, FLASH_CR locked after every operation, a BSY that never clears bounded, and the
// persistent configuration's records (ConfigStore) saved and loaded through both.
#include <catch2/catch.hpp>
#include <cstdint>

#include "flex/firmware/config_store.hpp"
#include "flex/hal/stm32g474/flash.hpp"
#include "g474_flash_model.hpp"

using namespace flex;
namespace f = hal::stm32g474::flash;
using Flash = hal::stm32g474::G474Flash<test::G474FlashModel>;

namespace {

constexpr std::uint32_t kPolls = 1000;  // ample for the model's busy time (40 reads an erase)
constexpr std::uint32_t kCr = f::kRegistersBase + f::kCr, kSr = f::kRegistersBase + f::kSr, kKeyr = f::kRegistersBase + f::kKeyr;

void unlock(test::G474FlashModel& m) {
  m.write32(kKeyr, f::kKey1);
  m.write32(kKeyr, f::kKey2);
}

}  // namespace

TEST_CASE("g474 flash model: FLASH_CR opens only to KEY1 then KEY2, a wrong key locks it until reset", "[g474]") {
  test::G474FlashModel m;
  CHECK((m.cr() & f::cr::kLock) != 0);
  m.write32(kCr, f::cr::kPg);  // locked: ignored
  CHECK((m.cr() & f::cr::kPg) == 0);
  m.write32(kKeyr, f::kKey2);  // the keys in the wrong order
  m.write32(kKeyr, f::kKey1);
  CHECK(m.locked_until_reset());
  CHECK(m.bus_errors() >= 1);
  unlock(m);  // too late: until reset
  CHECK((m.cr() & f::cr::kLock) != 0);
  m.reset();
  unlock(m);
  CHECK((m.cr() & f::cr::kLock) == 0);
  m.write32(kCr, f::cr::kLock);
  CHECK((m.cr() & f::cr::kLock) != 0);
}

TEST_CASE("g474 flash model: the programming errors of RM0440 3.3.7", "[g474]") {
  test::G474FlashModel m;
  unlock(m);
  const std::uint32_t a = f::kMainBase + 0x1000;
  m.write32(a, 0x11111111);  // PG not set
  CHECK((m.sr() & f::sr::kPgserr) != 0);
  m.write32(kCr, f::cr::kPg);
  m.write32(a, 1);  // an error left set: every operation is a sequence error
  m.write32(a + 4, 2);
  CHECK(m.programs() == 0);
  m.write32(kSr, f::sr::kClearable);
  CHECK((m.sr() & f::sr::kProgramErrors) == 0);
  m.write32(a + 4, 1);  // a first word off a double word
  CHECK((m.sr() & f::sr::kPgaerr) != 0);
  m.write32(kSr, f::sr::kClearable);
  m.write32(a, 1);
  m.write32(a + 12, 2);  // the second word of another double word
  CHECK((m.sr() & f::sr::kPgaerr) != 0);
  m.write32(kSr, f::sr::kClearable);
  m.write32(a, 0x01234567);
  m.write32(a + 4, 0x89ABCDEF);
  CHECK(m.programs() == 1);
  CHECK(m.byte(a) == 0x67);
  CHECK(m.byte(a + 7) == 0x89);
  CHECK((m.read32(kSr) & f::sr::kBsy) != 0);  // busy for a while
  for (int k = 0; k < 10; ++k) m.read32(kSr);
  CHECK((m.read32(kSr) & f::sr::kBsy) == 0);
  CHECK((m.sr() & f::sr::kEop) == 0);  // EOP only with EOPIE
  m.write32(a, 0);  // again, not all zero: PROGERR
  m.write32(a + 4, 1);
  CHECK((m.sr() & f::sr::kProgerr) != 0);
  m.write32(kSr, f::sr::kClearable);
  m.write32(kCr, f::cr::kPg | f::cr::kEopie);
  m.write32(a, 0);  // all zero over a programmed double word: allowed
  m.write32(a + 4, 0);
  CHECK(m.programs() == 2);
  for (int k = 0; k < 10; ++k) m.read32(kSr);
  CHECK((m.sr() & f::sr::kEop) != 0);
  m.write_narrow(a + 16);
  CHECK((m.sr() & f::sr::kSizerr) != 0);
  m.write32(kSr, f::sr::kClearable);
  m.write32(kCr, f::cr::kPg | f::cr::kPer | f::cr::kStrt);  // an erase with PG set
  CHECK((m.sr() & f::sr::kPgserr) != 0);
  CHECK(m.erases() == 0);
}

TEST_CASE("g474 flash driver: erase, program and read a region in bank 2 through the registers, locked after each", "[g474]") {
  test::G474FlashModel m;
  const std::uint32_t region = f::kMainBase + f::kBankBytes + 4 * f::kPageBytes;  // bank 2, page 4
  Flash flash(m, region, 2 * f::kPageBytes, kPolls);
  static_assert(hal::Flash<Flash>);
  CHECK(flash.size_bytes() == 2 * f::kPageBytes);
  CHECK(flash.page_bytes() == 2048u);
  CHECK(flash.program(8, 0x0807060504030201ull) == hal::FlashStatus::kOk);
  CHECK((m.cr() & f::cr::kLock) != 0);
  std::uint8_t b[8];
  REQUIRE(flash.read(8, b, 8) == hal::FlashStatus::kOk);
  for (int i = 0; i < 8; ++i) CHECK(b[i] == i + 1);
  CHECK(m.byte(region + 8) == 1);
  CHECK(flash.program(8, 1) == hal::FlashStatus::kNotErased);  // PROGERR
  CHECK((m.cr() & f::cr::kLock) != 0);
  CHECK(flash.program(8, 0) == hal::FlashStatus::kOk);  // the error cleared before it; zero over programmed
  CHECK(flash.erase_page(0) == hal::FlashStatus::kOk);
  CHECK(m.erases() == 1);
  CHECK(m.byte(region + 8) == 0xFF);
  CHECK(m.byte(region - 1) == 0xFF);  // the page before the region untouched (it was erased already)
  // The erase reached bank 2's page 4 through PNB and BKER.
  m.write32(kSr, 0);
  CHECK(flash.program(f::kPageBytes, 0x55) == hal::FlashStatus::kOk);
  CHECK(m.byte(region + f::kPageBytes) == 0x55);
  // Bounds and alignment are the driver's own checks, before any register.
  const int programs = m.programs();
  CHECK(flash.program(2 * f::kPageBytes, 0) == hal::FlashStatus::kOutOfRange);
  CHECK(flash.program(2 * f::kPageBytes - 4, 0) == hal::FlashStatus::kOutOfRange);
  CHECK(flash.program(12, 0) == hal::FlashStatus::kMisaligned);
  CHECK(flash.erase_page(100) == hal::FlashStatus::kMisaligned);
  CHECK(flash.erase_page(2 * f::kPageBytes) == hal::FlashStatus::kOutOfRange);
  CHECK(flash.read(2 * f::kPageBytes - 2, b, 4) == hal::FlashStatus::kOutOfRange);
  CHECK(m.programs() == programs);
  // A region outside the main memory, or not page aligned, has no bytes.
  CHECK(Flash(m, f::kMainBase + 100, f::kPageBytes, kPolls).size_bytes() == 0u);
  CHECK(Flash(m, f::kMainBase + f::kMainBytes - f::kPageBytes, 2 * f::kPageBytes, kPolls).size_bytes() == 0u);
  CHECK(Flash(m, 0x2000'0000, f::kPageBytes, kPolls).size_bytes() == 0u);
}

TEST_CASE("g474 flash driver: a protected page, a BSY that never clears, a flash locked until reset: device errors", "[g474]") {
  test::G474FlashModel m;
  Flash flash(m, f::kMainBase + 10 * f::kPageBytes, 4 * f::kPageBytes, kPolls);
  m.protect_page(11);
  CHECK(flash.erase_page(f::kPageBytes) == hal::FlashStatus::kDeviceError);  // WRPERR
  CHECK(flash.program(f::kPageBytes, 1) == hal::FlashStatus::kDeviceError);
  CHECK(flash.erase_page(0) == hal::FlashStatus::kOk);  // the next page: the flags were cleared first
  m.stick_busy(true);
  CHECK(flash.program(0, 1) == hal::FlashStatus::kDeviceError);  // bounded: kPolls reads of FLASH_SR
  m.stick_busy(false);
  CHECK(flash.program(0, 1) == hal::FlashStatus::kOk);
  m.write32(kKeyr, 0xDEAD);  // a stray key: FLASH_CR locked until reset
  CHECK(flash.program(8, 1) == hal::FlashStatus::kDeviceError);
  m.reset();
  CHECK(flash.program(8, 1) == hal::FlashStatus::kOk);
}

TEST_CASE("g474 flash driver: the persistent configuration's records saved and loaded through the registers", "[g474]") {
  test::G474FlashModel m;
  Flash flash(m, f::kMainBase + f::kBankBytes + 120 * f::kPageBytes, 2 * f::kPageBytes, kPolls);
  fw::ConfigStore<Flash> store(flash, 0);
  const std::uint8_t first[8] = {1, 2, 3, 4, 5, 6, 7, 8}, second[12] = {9, 8, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2};
  REQUIRE(store.save(first, sizeof first, 1) == hal::FlashStatus::kOk);
  REQUIRE(store.save(second, sizeof second, 1) == hal::FlashStatus::kOk);
  m.reset();  // a power cycle: the memory stays
  fw::ConfigStore<Flash> again(flash, 0);
  std::uint8_t out[12] = {};
  const auto loaded = again.load(out, sizeof out);
  REQUIRE(loaded.found);
  CHECK(loaded.bytes == sizeof second);
  for (std::size_t i = 0; i < sizeof second; ++i) CHECK(out[i] == second[i]);
  CHECK(m.erases() >= 1);
  CHECK((m.cr() & f::cr::kLock) != 0);
}
