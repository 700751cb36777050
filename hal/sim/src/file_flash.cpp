#include "flex/hal/sim/file_flash.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

namespace flex::hal::sim {

FileFlash::FileFlash(std::string path, std::uint32_t pages, std::uint32_t page_bytes) : path_(std::move(path)), flash_(pages, page_bytes) {
  std::ifstream in(path_, std::ios::binary);
  if (!in) return;  // no file yet: erased flash
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() != flash_.size_bytes()) {
    throw std::runtime_error(path_ + ": " + std::to_string(bytes.size()) + " bytes, not a flash of " + std::to_string(flash_.size_bytes()));
  }
  flash_.restore(bytes);
}

FlashStatus FileFlash::kept(FlashStatus s) {
  const std::string next = path_ + ".next";
  {
    std::ofstream out(next, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(flash_.bytes().data()), static_cast<std::streamsize>(flash_.bytes().size()));
    if (!out) throw std::runtime_error(next + ": cannot be written");
  }
  if (std::rename(next.c_str(), path_.c_str()) != 0) throw std::runtime_error(path_ + ": cannot be replaced");
  return s;
}

}  // namespace flex::hal::sim
