// A SimFlash kept in a file, so that a simulated board's flash survives the process: what
// `flexctl virtual-robot --flash-dir` gives each board. The file is the flash array, read at
// construction (an absent file: erased flash) and replaced whole after every program and erase
// (written beside it, then renamed: a killed process leaves the file before or after the
// operation). A torn operation (a power cut) is the model's; the file keeps what it left.
#pragma once

#include <string>

#include "flex/hal/sim/sim_flash.hpp"

namespace flex::hal::sim {

class FileFlash {
 public:
  // Throws std::runtime_error naming the file when it cannot be read or is not this flash's size.
  FileFlash(std::string path, std::uint32_t pages, std::uint32_t page_bytes = SimFlash::kG474PageBytes);

  std::uint32_t page_bytes() const { return flash_.page_bytes(); }
  std::uint32_t size_bytes() const { return flash_.size_bytes(); }
  FlashStatus erase_page(std::uint32_t offset) { return kept(flash_.erase_page(offset)); }
  FlashStatus program(std::uint32_t offset, std::uint64_t value) { return kept(flash_.program(offset, value)); }
  FlashStatus read(std::uint32_t offset, std::uint8_t* out, std::size_t bytes) const { return flash_.read(offset, out, bytes); }
  const SimFlash& model() const { return flash_; }
  const std::string& path() const { return path_; }

 private:
  FlashStatus kept(FlashStatus s);  // writes the file (throws std::runtime_error if it cannot)
  std::string path_;
  SimFlash flash_;
};

static_assert(Flash<FileFlash>);

}  // namespace flex::hal::sim
