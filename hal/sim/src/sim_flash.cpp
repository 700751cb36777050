#include "flex/hal/sim/sim_flash.hpp"

#include <stdexcept>
#include <string>

namespace flex::hal::sim {

SimFlash::SimFlash(std::uint32_t pages, std::uint32_t page_bytes, FlashTiming timing)
    : page_bytes_(page_bytes), timing_(timing) {
  if (pages == 0 || page_bytes == 0 || page_bytes % kFlashDoubleWordBytes != 0) {
    throw std::invalid_argument("flash model: pages must be > 0 and a page a whole number of 8-byte double words");
  }
  bytes_.assign(static_cast<std::size_t>(pages) * page_bytes, 0xFF);
  programmed_.assign(bytes_.size() / kFlashDoubleWordBytes, false);
  unreadable_.assign(bytes_.size() / kFlashDoubleWordBytes, false);
}

void SimFlash::restore(const std::vector<std::uint8_t>& bytes) {
  if (bytes.size() != bytes_.size()) {
    throw std::invalid_argument("flash model: " + std::to_string(bytes.size()) + " bytes kept, the flash has " + std::to_string(bytes_.size()));
  }
  bytes_ = bytes;
  for (std::size_t w = 0; w < programmed_.size(); ++w) {
    bool erased = true;
    for (std::size_t b = 0; b < kFlashDoubleWordBytes; ++b) erased = erased && bytes_[w * kFlashDoubleWordBytes + b] == 0xFF;
    programmed_[w] = !erased;
    unreadable_[w] = false;
  }
}

void SimFlash::cut_power_at(std::uint64_t operation, CutMode mode) {
  cut_armed_ = true;
  cut_at_ = operations() + operation;
  cut_mode_ = mode;
}

bool SimFlash::cut_now() {
  const bool cut = cut_armed_ && operations() == cut_at_;
  if (cut) {
    cut_armed_ = false;
    powered_ = false;
  }
  return cut;
}

FlashStatus SimFlash::erase_page(std::uint32_t offset) {
  if (!powered_) return FlashStatus::kPowerLost;
  if (offset >= size_bytes()) return FlashStatus::kOutOfRange;
  if (offset % page_bytes_ != 0) return FlashStatus::kMisaligned;
  const bool cut = cut_now();
  ++erases_;
  busy_s_ += timing_.erase_page_s;
  const std::size_t first = offset / kFlashDoubleWordBytes, words = page_bytes_ / kFlashDoubleWordBytes;
  const std::size_t erased = cut ? words / 2 : words;  // a cut erase stops half way
  for (std::size_t w = first; w < first + erased; ++w) {
    for (std::size_t b = 0; b < kFlashDoubleWordBytes; ++b) bytes_[w * kFlashDoubleWordBytes + b] = 0xFF;
    programmed_[w] = false;
    unreadable_[w] = false;
  }
  if (cut) {
    unreadable_[first + erased] = cut_mode_ == CutMode::kUnreadable;
    return FlashStatus::kPowerLost;
  }
  return FlashStatus::kOk;
}

FlashStatus SimFlash::program(std::uint32_t offset, std::uint64_t value) {
  if (!powered_) return FlashStatus::kPowerLost;
  if (offset >= size_bytes()) return FlashStatus::kOutOfRange;
  if (offset % kFlashDoubleWordBytes != 0) return FlashStatus::kMisaligned;
  const std::size_t w = offset / kFlashDoubleWordBytes;
  if (programmed_[w] && value != 0) return FlashStatus::kNotErased;  // PROGERR: nothing is written
  const bool cut = cut_now();
  ++programs_;
  busy_s_ += timing_.program_double_word_s;
  // Programming only clears bits (1 -> 0): an all-zero value over a programmed word is allowed.
  const std::size_t bytes = cut && cut_mode_ == CutMode::kMixed ? 4 : kFlashDoubleWordBytes;
  if (!cut || cut_mode_ == CutMode::kMixed) {
    for (std::size_t b = 0; b < bytes; ++b) bytes_[offset + b] &= static_cast<std::uint8_t>(value >> (8 * b));
  }
  programmed_[w] = true;
  if (cut) {
    unreadable_[w] = cut_mode_ == CutMode::kUnreadable;
    return FlashStatus::kPowerLost;
  }
  return FlashStatus::kOk;
}

FlashStatus SimFlash::read(std::uint32_t offset, std::uint8_t* out, std::size_t bytes) const {
  if (offset > size_bytes() || bytes > size_bytes() - offset) return FlashStatus::kOutOfRange;
  if (!powered_) return FlashStatus::kPowerLost;
  for (std::size_t w = offset / kFlashDoubleWordBytes; bytes > 0 && w <= (offset + bytes - 1) / kFlashDoubleWordBytes; ++w) {
    if (unreadable_[w]) return FlashStatus::kEccError;
  }
  for (std::size_t i = 0; i < bytes; ++i) out[i] = bytes_[offset + i];
  return FlashStatus::kOk;
}

}  // namespace flex::hal::sim
