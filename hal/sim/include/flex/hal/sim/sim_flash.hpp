// A host model of an STM32G4's internal flash (hal/flash.hpp's rules), for the persistent
// configuration and the bootloader in process and in the virtual robot: 2 KiB pages erased to
// 0xFF, a double word programmed once after an erase, and the program and erase times of the
// STM32G474's datasheet (DS12288, "Flash memory characteristics") summed as the time the flash
// was busy.
//
// A power cut can be armed at any operation: that program or erase is torn and the flash stays
// unpowered (every later operation kPowerLost) until power_on(). What a torn operation leaves:
//   program, kUnreadable  the double word fails its ECC on every read until its page is erased
//   program, kMixed       only its first 4 bytes are programmed, the ECC passes (the other bits
//                         still erased): a readable mix of old and new
//   erase, either mode    the page's first half erased, the second half as it was, and the double
//                         word where the erase stopped unreadable (kUnreadable) or erased (kMixed)
#pragma once

#include <cstdint>
#include <vector>

#include "flex/hal/flash.hpp"

namespace flex::hal::sim {

// DS12288 (STM32G474xx), Flash memory characteristics, at 170 MHz: typical and maximum.
struct FlashTiming {
  double program_double_word_s = 81.7e-6;  // t_prog, 64-bit programming (max 90.8 us)
  double erase_page_s = 22.0e-3;           // t_ERASE, one 2 KiB page (max 24.5 ms)
};
inline constexpr FlashTiming kG474TypicalTiming{};
inline constexpr FlashTiming kG474MaxTiming{90.8e-6, 24.5e-3};

class SimFlash {
 public:
  static constexpr std::uint32_t kG474PageBytes = 2048;  // RM0440: dual-bank mode (DBANK = 1), category 3
  enum class CutMode : std::uint8_t { kUnreadable, kMixed };

  // pages x page_bytes of erased flash. page_bytes: a multiple of the double word.
  explicit SimFlash(std::uint32_t pages, std::uint32_t page_bytes = kG474PageBytes, FlashTiming timing = kG474TypicalTiming);

  std::uint32_t page_bytes() const { return page_bytes_; }
  std::uint32_t size_bytes() const { return static_cast<std::uint32_t>(bytes_.size()); }
  FlashStatus erase_page(std::uint32_t offset);
  FlashStatus program(std::uint32_t offset, std::uint64_t value);
  FlashStatus read(std::uint32_t offset, std::uint8_t* out, std::size_t bytes) const;

  // The operation numbered `operation` (0: the next program or erase from now on) is torn.
  void cut_power_at(std::uint64_t operation, CutMode mode);
  void power_on() { powered_ = true; }  // the supply is back; what the cut left stays
  bool powered() const { return powered_; }

  std::uint64_t operations() const { return programs_ + erases_; }  // attempted programs and erases
  std::uint64_t programs() const { return programs_; }
  std::uint64_t erases() const { return erases_; }
  double busy_s() const { return busy_s_; }  // program and erase time, the torn ones included
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }  // the array as the silicon holds it
  // The array as it was kept (FileFlash): a double word that is not all 0xFF counts as
  // programmed. Throws std::invalid_argument for another size.
  void restore(const std::vector<std::uint8_t>& bytes);

 private:
  bool cut_now();  // counts an operation; true if it is the armed one
  std::uint32_t page_bytes_;
  FlashTiming timing_;
  std::vector<std::uint8_t> bytes_;
  std::vector<bool> programmed_;  // per double word: since its page's erase
  std::vector<bool> unreadable_;  // per double word: a torn operation left its ECC failing
  std::uint64_t programs_ = 0, erases_ = 0;
  bool cut_armed_ = false;
  std::uint64_t cut_at_ = 0;
  CutMode cut_mode_ = CutMode::kUnreadable;
  bool powered_ = true;
  double busy_s_ = 0.0;
};

static_assert(Flash<SimFlash>);

}  // namespace flex::hal::sim
