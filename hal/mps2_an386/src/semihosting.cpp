#include "flex/hal/mps2_an386/semihosting.hpp"

namespace flex::hal::mps2 {

namespace {

enum : std::uint32_t {
  kSysOpen = 0x01, kSysClose = 0x02, kSysWrite0 = 0x04, kSysWrite = 0x05, kSysRead = 0x06, kSysSeek = 0x0A,
  kSysGetCmdline = 0x15, kSysExitExtended = 0x20,
};
constexpr std::uint32_t kApplicationExit = 0x20026;  // ADP_Stopped_ApplicationExit

std::uint32_t call(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

// Not recognized as strlen (the library's is 220 bytes of flash for a path's length).
__attribute__((optimize("no-tree-loop-distribute-patterns"))) std::uint32_t length(const char* s) {
  std::uint32_t n = 0;
  while (s[n] != '\0') ++n;
  return n;
}

std::uint32_t word(const void* p) { return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(p)); }

}  // namespace

int semihost_open(const char* path, OpenMode mode) {
  const std::uint32_t args[3] = {word(path), static_cast<std::uint32_t>(mode), length(path)};
  return static_cast<int>(call(kSysOpen, args));
}

void semihost_close(int handle) {
  const std::uint32_t args[1] = {static_cast<std::uint32_t>(handle)};
  call(kSysClose, args);
}

int semihost_read(int handle, std::uint8_t* out, int n) {
  const std::uint32_t args[3] = {static_cast<std::uint32_t>(handle), word(out), static_cast<std::uint32_t>(n)};
  const std::uint32_t not_read = call(kSysRead, args);
  return not_read > static_cast<std::uint32_t>(n) ? 0 : n - static_cast<int>(not_read);
}

bool semihost_seek(int handle, std::uint32_t position) {
  const std::uint32_t args[2] = {static_cast<std::uint32_t>(handle), position};
  return call(kSysSeek, args) == 0;
}

bool semihost_write(int handle, const std::uint8_t* in, int n) {
  const std::uint32_t args[3] = {static_cast<std::uint32_t>(handle), word(in), static_cast<std::uint32_t>(n)};
  return call(kSysWrite, args) == 0;
}

void semihost_write0(const char* text) { call(kSysWrite0, text); }

int semihost_cmdline(char* out, int size) {
  std::uint32_t args[2] = {word(out), static_cast<std::uint32_t>(size)};
  if (call(kSysGetCmdline, args) != 0) return -1;
  return static_cast<int>(args[1]);
}

void semihost_exit(int code) {
  const std::uint32_t args[2] = {kApplicationExit, static_cast<std::uint32_t>(code)};
  call(kSysExitExtended, args);
  for (;;) {
  }
}

}  // namespace flex::hal::mps2
