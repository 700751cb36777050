#include "flex/hal/sim/file_flash.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

namespace flex::hal::sim {

namespace {

std::runtime_error file_error(const std::string& path, const char* what) {
  return std::runtime_error(path + ": " + what + ": " + std::strerror(errno));
}

// All of n bytes at offset in one call where the kernel takes them (a regular file does).
void write_at(int fd, const std::string& path, const std::uint8_t* bytes, std::size_t n, off_t offset) {
  while (n > 0) {
    const ssize_t w = ::pwrite(fd, bytes, n, offset);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw file_error(path, "cannot be written");
    bytes += w;
    n -= static_cast<std::size_t>(w);
    offset += w;
  }
}

}  // namespace

FileFlash::FileFlash(std::string path, std::uint32_t pages, std::uint32_t page_bytes) : path_(std::move(path)), flash_(pages, page_bytes) {
  {
    std::ifstream in(path_, std::ios::binary);
    if (in) {
      const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (bytes.size() != flash_.size_bytes()) {
        throw std::runtime_error(path_ + ": " + std::to_string(bytes.size()) + " bytes, not a flash of " +
                                 std::to_string(flash_.size_bytes()));
      }
      flash_.restore(bytes);
    }
  }
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw file_error(path_, "cannot be opened");
  struct stat st {};
  if (::fstat(fd_, &st) == 0 && st.st_size == 0) {  // new: the erased array
    try {
      write_at(fd_, path_, flash_.bytes().data(), flash_.bytes().size(), 0);
    } catch (...) {
      ::close(fd_);
      throw;
    }
  }
}

FileFlash::~FileFlash() {
  if (fd_ >= 0) ::close(fd_);
}

FlashStatus FileFlash::kept(FlashStatus s, std::uint32_t offset, std::uint32_t n) {
  if (offset >= flash_.size_bytes()) return s;  // refused by the model: nothing changed
  if (n > flash_.size_bytes() - offset) n = flash_.size_bytes() - offset;
  write_at(fd_, path_, flash_.bytes().data() + offset, n, static_cast<off_t>(offset));
  return s;
}

}  // namespace flex::hal::sim
