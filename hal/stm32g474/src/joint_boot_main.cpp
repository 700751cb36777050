// The bootloader for the STM32G474 (joint-boot-g474.elf, at 0x0800 0000, 16 KiB; memory_map.hpp):
// the clock tree, the board's outputs safe, FDCAN1 polled (no interrupts: a bootloader is one
// loop), SysTick paces its ticks at 3 kHz, and the boot session (fw::run_boot_session): the image
// decided at power-up starts after kWindowTicks unless a begin for this joint arrives first; an
// application that took a begin reset into it (the handover) keeps it in control. With no valid
// image it stays. It writes only the update's region (the slots and the boot record), never its
// own pages nor the configuration's, and it starts an image by its vector table (VTOR, its stack,
// its reset handler).
// The robot's key: at kKeyAddress (its length as a u32, then the key), provisioned at
// commissioning by the debugger (hal/stm32g474/README.md); none (erased): every image is refused.
#include <cstdint>
#include <initializer_list>

#include "flex/firmware/accept_ids.hpp"
#include "flex/firmware/boot_session.hpp"
#include "flex/hal/armv7m.hpp"
#include "flex/hal/stm32g474/board_io.hpp"
#include "flex/hal/stm32g474/fdcan.hpp"
#include "flex/hal/stm32g474/flash.hpp"
#include "flex/hal/stm32g474/memory_map.hpp"
#include "flex/hal/stm32g474/mmio.hpp"
#include "flex/hal/stm32g474/rcc.hpp"
#include "flex/hal/stm32g474/startup.hpp"
#include FLEX_G474_BOARD_FILE
#include "bring_up.hpp"

using namespace flex;
using namespace flex::hal::stm32g474;

namespace {

constexpr std::uint32_t kWindowTicks = 300;  // 100 ms after power-up at 3 kHz
constexpr std::uint32_t kTickRate_hz = 3000;
constexpr std::uint32_t kFlashMaxPolls = 5'000'000;  // past t_ERASE max (24.5 ms) at 170 MHz

Mmio g_bus;
G474Flash<Mmio> g_flash(g_bus, kUpdateAddress, kUpdateBytes, kFlashMaxPolls);
G474Fdcan<Mmio> g_can(g_bus);
volatile std::uint32_t g_ticks = 0;

// The provisioned key: its length (1 ... kMaxKeyBytes) and bytes; 0 when none is there.
std::uint32_t provisioned_key(const std::uint8_t*& key) {
  const std::uint32_t length = g_bus.read32(kKeyAddress);
  key = reinterpret_cast<const std::uint8_t*>(kKeyAddress + 4);
  return length >= 1 && length <= kMaxKeyBytes ? length : 0;
}

// FDCAN1 polled as the session's port: a tick's frames in (after the tick's SysTick), the answers
// out as the Tx FIFO frees (bounded: a bus without acknowledgement drops them, the node retries).
struct FdcanPort {
  std::uint32_t seen = 0;
  template <typename Deliver>
  int receive(Deliver&& deliver) {
    while (g_ticks == seen) __asm__ volatile("wfi");
    seen = g_ticks;
    protocol::CanFrame f;
    for (int n = 0; n < fw::board_io::kMaxFramesPerTick && g_can.receive(f); ++n) deliver(f);
    (void)g_can.recover();  // only in bus-off, once
    return 0;
  }
  bool send(const protocol::CanFrame* frames, int n) {
    for (int i = 0; i < n; ++i) {
      for (std::uint32_t tries = 0; tries < 100'000 && !g_can.transmit(frames[i]); ++tries) {
      }
    }
    return true;
  }
};

[[noreturn]] void start_application(std::uint32_t vectors) {
  g_bus.write32(hal::armv7m::systick::kCsr, 0);
  const std::uint32_t stack = g_bus.read32(vectors), reset = g_bus.read32(vectors + 4);
  __asm__ volatile("cpsid i" ::: "memory");
  g_bus.write32(hal::armv7m::scb::kVtor, vectors);
  __asm__ volatile("dsb\n isb\n msr msp, %0\n cpsie i\n bx %1" ::"r"(stack), "r"(reset) : "memory");
  __builtin_unreachable();
}

}  // namespace

extern "C" {
void board_make_safe() { make_outputs_safe(g_bus, kBoard); }
void SysTick_Handler() { g_ticks = g_ticks + 1; }
}

int main() {
  (void)take_reset_info();
  if (!bring_up(g_bus)) stay_safe();
  for (const Pin& p : {kBoard.can_rx, kBoard.can_tx}) configure_pin(g_bus, p);
  const std::uint8_t* key = nullptr;
  const std::uint32_t key_bytes = provisioned_key(key);
  const int joint = provisioned_joint(g_bus, protocol::kMaxJoints, kBoard.joint);
  static fw::Updater<G474Flash<Mmio>> updater(g_flash, update_layout(), boot::HardwareType::kStm32G474, key, key_bytes, joint);
  const fw::Updater<G474Flash<Mmio>>::Boot decided = updater.decide_boot();
  Handover& h = *reinterpret_cast<Handover*>(kHandoverAddress);
  bool stay = h.magic == kHandoverMagic && h.request == kStayInBootloader;
  h.request = 0;
  static std::uint16_t ids[fw::kMaxAcceptIds];  // static: off the stack, as the session's frames
  static FdcanSettings s;
  s.timing = kFdcanTiming;
  s.fd = !kBoard.classic_can;
  s.accept_ids = ids;
  s.accept_count = fw::accept_ids(joint, true, ids);
  if (!g_can.configure(s)) {
    if (decided.start && !stay) start_application(kBodyAddress[decided.slot]);
    stay_safe();
  }
  g_bus.write32(hal::armv7m::systick::kRvr, kPll.sysclk_hz() / kTickRate_hz - 1);
  g_bus.write32(hal::armv7m::systick::kCvr, 0);
  g_bus.write32(hal::armv7m::systick::kCsr, hal::armv7m::systick::kEnable | hal::armv7m::systick::kTickInt | hal::armv7m::systick::kCoreClock);
  FdcanPort port;
  // In control until an image starts: a verified image that does not check (a flash error) or an
  // update that failed leaves the bootloader listening, for the next attempt.
  for (fw::Updater<G474Flash<Mmio>>::Boot b = decided;; ) {
    const auto r = fw::run_boot_session(updater, b, port, stay, kWindowTicks);
    if (r.end != fw::BootEnd::kStayInControl && r.start.start) start_application(kBodyAddress[r.start.slot]);
    b = r.start;
    stay = true;
  }
}
