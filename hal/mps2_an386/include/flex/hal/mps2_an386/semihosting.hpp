// ARM semihosting on the Cortex-M (BKPT 0xAB): the debugger or QEMU (-semihosting) performs the
// call on the host. The board's console and, in QEMU, its files: sensor samples, CAN frames and
// motor outputs (this board has no CAN controller in QEMU). Operation numbers and argument
// blocks from ARM's "Semihosting for AArch32 and AArch64" (version 3).
#pragma once

#include <cstdint>

namespace flex::hal::mps2 {

enum class OpenMode : std::uint32_t { kReadBinary = 1, kWriteBinary = 5 };

int semihost_open(const char* path, OpenMode mode);  // -1 on failure
void semihost_close(int handle);
int semihost_read(int handle, std::uint8_t* out, int n);          // bytes read (0 at the end)
bool semihost_seek(int handle, std::uint32_t position);           // to a byte from the file's start
bool semihost_write(int handle, const std::uint8_t* in, int n);   // all written
void semihost_write0(const char* text);                           // console
int semihost_cmdline(char* out, int size);                        // the -append text; its length or -1
[[noreturn]] void semihost_exit(int code);                        // ends QEMU with this exit code

// A semihosting file as a board_io Source / Sink. Trivially destructible (the board's files are
// statics and nothing is destroyed at exit): close() explicitly.
class SemihostingFile {
 public:
  SemihostingFile() = default;
  bool open(const char* path, OpenMode mode) {
    close();
    position_ = 0;
    handle_ = semihost_open(path, mode);
    return ok();
  }
  void close() {
    if (handle_ >= 0) semihost_close(handle_);
    handle_ = -1;
  }
  SemihostingFile(const SemihostingFile&) = delete;
  SemihostingFile& operator=(const SemihostingFile&) = delete;
  bool ok() const { return handle_ >= 0; }
  int read(std::uint8_t* out, int n) {
    const int got = semihost_read(handle_, out, n);
    position_ += static_cast<std::uint32_t>(got);
    return got;
  }
  bool seek(std::uint32_t position) {
    position_ = position;
    return semihost_seek(handle_, position);
  }
  std::uint32_t position() const { return position_; }  // bytes from the start, as read
  bool write(const std::uint8_t* in, int n) { return semihost_write(handle_, in, n); }

 private:
  int handle_ = -1;
  std::uint32_t position_ = 0;
};

}  // namespace flex::hal::mps2
