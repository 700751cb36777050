// A SimFlash kept in a file, so that a simulated board's flash survives the process: what
// `flexctl virtual-robot --flash-dir` gives each board. The file is the flash array, read at
// construction (an absent file: created erased) and written in place after every program and
// erase: the bytes the operation changed (a double word, a page), in one write call, so that a
// killed process leaves the file before or after the operation. A torn operation (a power cut)
// is the model's; the file keeps what it left.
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
  FileFlash(const FileFlash&) = delete;
  FileFlash& operator=(const FileFlash&) = delete;
  ~FileFlash();

  FlashStatus erase_page(std::uint32_t offset) { return kept(flash_.erase_page(offset), offset - offset % page_bytes(), page_bytes()); }
  FlashStatus program(std::uint32_t offset, std::uint64_t value) { return kept(flash_.program(offset, value), offset, kFlashDoubleWordBytes); }
  FlashStatus read(std::uint32_t offset, std::uint8_t* out, std::size_t bytes) const { return flash_.read(offset, out, bytes); }
  const SimFlash& model() const { return flash_; }
  const std::string& path() const { return path_; }

 private:
  // Writes bytes [offset, offset + n) of the array into the file (throws std::runtime_error if it cannot).
  FlashStatus kept(FlashStatus s, std::uint32_t offset, std::uint32_t n);
  std::string path_;
  SimFlash flash_;
  int fd_ = -1;
};

static_assert(Flash<FileFlash>);

}  // namespace flex::hal::sim
