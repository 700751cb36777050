#include "flex/hal/mps2_an386/board.hpp"

#include "flex/boot/image_header.hpp"
#include "flex/common/version.hpp"
#include "flex/hal/armv7m.hpp"

namespace flex::hal::mps2 {

namespace {

volatile std::uint32_t& reg(std::uint32_t address) { return *reinterpret_cast<volatile std::uint32_t*>(address); }
constexpr std::uint32_t kSystCsr = armv7m::systick::kCsr, kSystRvr = armv7m::systick::kRvr, kSystCvr = armv7m::systick::kCvr;
using armv7m::systick::kEnable, armv7m::systick::kTickInt, armv7m::systick::kCoreClock;

volatile std::uint32_t g_ticks = 0;
volatile std::uint32_t g_seen = 0;

}  // namespace

extern "C" void SysTick_Handler() { g_ticks = g_ticks + 1; }

void start_tick(std::uint32_t reload) {
  reg(kSystCsr) = 0;
  reg(kSystRvr) = reload & 0xFFFFFFu;
  reg(kSystCvr) = 0;
  g_ticks = 0;
  g_seen = 0;
  reg(kSystCsr) = kEnable | kTickInt | kCoreClock;
}

void stop_tick() { reg(kSystCsr) = 0; }

void wait_tick() {
  while (g_ticks == g_seen) __asm__ volatile("wfi");
  g_seen = g_seen + 1;
}

std::uint32_t ticks_elapsed() { return g_ticks; }

void start_counter() {
  reg(kSystCsr) = 0;
  reg(kSystRvr) = 0xFFFFFFu;
  reg(kSystCvr) = 0;
  reg(kSystCsr) = kEnable | kCoreClock;
}

std::uint32_t counter_now() { return reg(kSystCvr); }

extern "C" std::uint32_t __stack_bottom[], __stack_top[];  // linker script
inline constexpr std::uint32_t kPaint = 0x5AA5C33Cu;        // startup.cpp paints with this

fw::BoardIdentity board_identity(int joint) {
  constexpr std::uint32_t kTag = 0x3253504Du;  // "MPS2"
  return fw::numbered_identity(static_cast<std::uint32_t>(boot::HardwareType::kMps2An386), kProjectVersion, kTag, joint);
}

std::uint32_t stack_high_water_bytes() {
  const std::uint32_t* p = __stack_bottom;
  while (p < __stack_top && *p == kPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) - reinterpret_cast<std::uintptr_t>(p));
}

std::uint32_t stack_size_bytes() {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(__stack_bottom));
}

}  // namespace flex::hal::mps2
