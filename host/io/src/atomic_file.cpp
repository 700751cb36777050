#include "flex/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>

#include "flex/io/input_error.hpp"

namespace flex::io {

namespace {

// Creates TARGET.tmp-XXXXXX (a fresh name, O_EXCL) with mode 0666: the kernel takes the umask
// off, so the file gets the mode a plain open of the target would give it (mkstemp's 0600 would
// survive the rename). Returns the name.
std::string create_temporary(const std::string& target) {
  static constexpr char kNameChars[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  std::random_device random;
  int error = 0;
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string name = target + ".tmp-";
    for (int k = 0; k < 6; ++k) name += kNameChars[random() % (sizeof kNameChars - 1)];
    const int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      return name;
    }
    error = errno;
    if (error != EEXIST) break;  // only a taken name is worth another try
  }
  throw InputError(target, 0, std::string("cannot create: ") + std::strerror(error));
}

}  // namespace

AtomicFile::AtomicFile(std::string target_path) : target_(std::move(target_path)) {
  temporary_ = create_temporary(target_);
  out_.open(temporary_, std::ios::out | std::ios::trunc);
  if (!out_) {
    std::remove(temporary_.c_str());
    throw InputError(target_, 0, "cannot open for writing");
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(temporary_.c_str());
  }
}

void AtomicFile::commit() {
  out_.flush();
  out_.close();
  if (out_.fail()) throw InputError(target_, 0, "write failed");
  if (std::rename(temporary_.c_str(), target_.c_str()) != 0) {
    throw InputError(target_, 0, std::string("cannot rename into place: ") + std::strerror(errno));
  }
  committed_ = true;
}

}  // namespace flex::io
