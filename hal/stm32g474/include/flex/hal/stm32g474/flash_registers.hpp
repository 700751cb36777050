// The STM32G474's flash interface registers and its main memory, as facts from RM0440 (section 3
// "Embedded flash memory (FLASH) for category 3 devices"): 3.3.1 organization (dual-bank mode,
// DBANK = 1, the option's default: two banks of 128 pages of 2 KiB), 3.3.5 the unlock keys, 3.7
// the registers and their bits. The driver (flash.hpp) and the tests' register model use these.
#pragma once

#include <cstdint>

namespace flex::hal::stm32g474::flash {

// Memory map (RM0440 2.2, Table 3; 3.3.1, Table 7).
inline constexpr std::uint32_t kRegistersBase = 0x4002'2000;  // FLASH registers on AHB1
inline constexpr std::uint32_t kMainBase = 0x0800'0000;       // bank 1, page 0
inline constexpr std::uint32_t kPageBytes = 2048;             // DBANK = 1
inline constexpr std::uint32_t kPagesPerBank = 128;
inline constexpr std::uint32_t kBankBytes = kPageBytes * kPagesPerBank;  // 256 KiB; bank 2 at 0x0804 0000
inline constexpr std::uint32_t kMainBytes = 2 * kBankBytes;              // 512 KiB

// Register offsets (RM0440 3.7.1 to 3.7.7).
inline constexpr std::uint32_t kAcr = 0x00;   // access control (LATENCY)
inline constexpr std::uint32_t kKeyr = 0x08;  // 3.7.3 key
inline constexpr std::uint32_t kSr = 0x10;    // 3.7.5 status
inline constexpr std::uint32_t kCr = 0x14;    // 3.7.6 control
inline constexpr std::uint32_t kOptr = 0x20;  // 3.7.8 option (DBANK)
// FLASH_OPTR (3.7.8; 3.4.1: ST's production value 0xFFEF F8AA has DBANK set, BFB2 clear).
namespace optr {
inline constexpr std::uint32_t kDbank = 1u << 22;  // 1: dual bank, 2 KiB pages
inline constexpr std::uint32_t kBfb2 = 1u << 20;   // 1: boot from bank 2 when it holds a valid table
}  // namespace optr

// 3.3.5 "Unlocking the flash memory": KEY1 then KEY2 into FLASH_KEYR; any other sequence locks
// FLASH_CR until the next reset (and raises a bus error: a HardFault).
inline constexpr std::uint32_t kKey1 = 0x4567'0123;
inline constexpr std::uint32_t kKey2 = 0xCDEF'89AB;

// FLASH_SR (3.7.5). The flags but BSY are cleared by writing 1 (rc_w1). EOP is set only while
// EOPIE is set, OPERR only while ERRIE is (3.6, Table 16).
namespace sr {
inline constexpr std::uint32_t kEop = 1u << 0;
inline constexpr std::uint32_t kOperr = 1u << 1;
inline constexpr std::uint32_t kProgerr = 1u << 3;  // the double word was not erased (and the value not all zero)
inline constexpr std::uint32_t kWrperr = 1u << 4;   // write-protected (WRP, PCROP, securable area)
inline constexpr std::uint32_t kPgaerr = 1u << 5;   // alignment: a first word off a double word, a second of another
inline constexpr std::uint32_t kSizerr = 1u << 6;   // a byte or half-word written
inline constexpr std::uint32_t kPgserr = 1u << 7;   // sequence: a write without PG, PG with PER or MER, an error left set
inline constexpr std::uint32_t kMisserr = 1u << 8;
inline constexpr std::uint32_t kFasterr = 1u << 9;
inline constexpr std::uint32_t kRderr = 1u << 14;
inline constexpr std::uint32_t kOptverr = 1u << 15;
inline constexpr std::uint32_t kBsy = 1u << 16;
// The programming errors that make the next operation a sequence error until cleared (3.3.7).
inline constexpr std::uint32_t kProgramErrors = kProgerr | kWrperr | kPgaerr | kSizerr | kPgserr | kMisserr | kFasterr;
inline constexpr std::uint32_t kClearable = kEop | kOperr | kProgramErrors | kRderr | kOptverr;
}  // namespace sr

// FLASH_CR (3.7.6). Reset value 0xC000 0000: LOCK and OPTLOCK.
namespace cr {
inline constexpr std::uint32_t kPg = 1u << 0;
inline constexpr std::uint32_t kPer = 1u << 1;
inline constexpr std::uint32_t kMer1 = 1u << 2;
inline constexpr std::uint32_t kPnbShift = 3;  // PNB[6:0]: the page in its bank
inline constexpr std::uint32_t kPnbMask = 0x7Fu << kPnbShift;
inline constexpr std::uint32_t kBker = 1u << 11;  // the page is in bank 2
inline constexpr std::uint32_t kMer2 = 1u << 15;
inline constexpr std::uint32_t kStrt = 1u << 16;
inline constexpr std::uint32_t kFstpg = 1u << 18;
inline constexpr std::uint32_t kEopie = 1u << 24;
inline constexpr std::uint32_t kErrie = 1u << 25;
inline constexpr std::uint32_t kOptlock = 1u << 30;
inline constexpr std::uint32_t kLock = 1u << 31;
inline constexpr std::uint32_t kResetValue = kLock | kOptlock;
}  // namespace cr

}  // namespace flex::hal::stm32g474::flash
