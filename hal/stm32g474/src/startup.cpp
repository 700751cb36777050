// Vector table and reset for the STM32G474 (Cortex-M4F): copy .data, zero .bss (never .noinit:
// the fault record), the FPU on (CP10, CP11), the static constructors, main. RM0440 14.3 Table 100
// gives the 102 interrupt positions; the joint board uses FDCAN1 line 0 (21) and line 1 (22) and
// TIM6_DACUNDER (54). Every fault (HardFault, MemManage, BusFault, UsageFault, NMI: RAM parity,
// flash ECC, the clock security system) and every interrupt no image expects makes the outputs
// safe first (board_make_safe), records itself and resets. No heap: _sbrk resets the board the
// same way, so that nothing that allocates works unnoticed.
#include <cstdint>

#include "flex/hal/armv7m.hpp"
#include "flex/hal/stm32g474/interrupts.hpp"
#include "flex/hal/stm32g474/mmio.hpp"
#include "flex/hal/stm32g474/rcc.hpp"
#include "flex/hal/stm32g474/startup.hpp"

namespace flex::hal::stm32g474 {

namespace {

constexpr std::uint32_t kMagic = 0x464A4652u;  // "FJFR"

struct FaultRecord {  // in .noinit: no initializers
  std::uint32_t magic, cause, pc, resets, check;
};
__attribute__((section(".noinit"))) FaultRecord g_record;

std::uint32_t check_of(const FaultRecord& r) { return ~(r.magic + r.cause + r.pc + r.resets); }

[[noreturn]] void fault(ResetCause cause, std::uint32_t pc) {
  board_make_safe();
  const std::uint32_t resets = (g_record.magic == kMagic && g_record.check == check_of(g_record) ? g_record.resets : 0) + 1;
  g_record = {kMagic, static_cast<std::uint32_t>(cause), pc, resets, 0};
  g_record.check = check_of(g_record);
  system_reset();
}

}  // namespace

void system_reset() {
  __asm__ volatile("dsb" ::: "memory");
  Mmio{}.write32(armv7m::scb::kAircr, armv7m::scb::kAircrKey | armv7m::scb::kSysResetReq);
  __asm__ volatile("dsb" ::: "memory");
  for (;;) {
  }
}

ResetInfo take_reset_info() {
  const Mmio bus;
  const std::uint32_t csr = bus.read32(rcc::kBase + rcc::kCsr);
  bus.write32(rcc::kBase + rcc::kCsr, csr | rcc::csr::kRmvf);
  const bool recorded = g_record.magic == kMagic && g_record.check == check_of(g_record);
  ResetInfo info;
  info.resets = recorded ? g_record.resets : 0;
  if ((csr & rcc::csr::kIwdgrstf) != 0) {
    info.cause = ResetCause::kWatchdog;
    ++info.resets;
  } else if ((csr & rcc::csr::kBorrstf) != 0) {  // a power-on (BOR) reset: nothing kept
    info = ResetInfo{};
  } else if (recorded && g_record.cause != 0) {  // a fault handler's reset (a software reset too)
    info.cause = static_cast<ResetCause>(g_record.cause);
    info.pc = g_record.pc;
  } else if ((csr & rcc::csr::kSftrstf) != 0) {
    info.cause = ResetCause::kSoftware;
  } else if ((csr & rcc::csr::kPinrstf) != 0) {
    info.cause = ResetCause::kPin;
  }
  g_record = {kMagic, 0, 0, info.resets, 0};
  g_record.check = check_of(g_record);
  return info;
}

}  // namespace flex::hal::stm32g474

using flex::hal::stm32g474::ResetCause;

extern "C" {
extern std::uint32_t __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[];
extern std::uint32_t __stack_top[];
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

void Default_Handler() { flex::hal::stm32g474::fault(ResetCause::kUnexpectedInterrupt, 0); }
void NMI_Handler() { flex::hal::stm32g474::fault(ResetCause::kHardFault, 0); }
void hard_fault_with_frame(const std::uint32_t* frame) { flex::hal::stm32g474::fault(ResetCause::kHardFault, frame[6]); }
void HardFault_Handler();  // hal/armv7m/hard_fault_entry.cpp: to hard_fault_with_frame
// The runtime's handlers: an image that has no runtime (the bootloader) leaves them the default's.
void FDCAN1_IT0_IRQHandler() __attribute__((weak, alias("Default_Handler")));
void FDCAN1_IT1_IRQHandler() __attribute__((weak, alias("Default_Handler")));
void TIM6_DAC_IRQHandler() __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler() __attribute__((weak, alias("Default_Handler")));

void* _sbrk(int) { flex::hal::stm32g474::fault(ResetCause::kHardFault, 0); }

[[noreturn]] void Reset_Handler() {
  for (std::uint32_t *src = __data_load, *dst = __data_start; dst < __data_end;) *dst++ = *src++;
  for (std::uint32_t* p = __bss_start; p < __bss_end;) *p++ = 0;
  *reinterpret_cast<volatile std::uint32_t*>(flex::hal::armv7m::scb::kCpacr) |= 0xFu << 20;
  __asm__ volatile("dsb\n isb" ::: "memory");
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  main();
  flex::hal::stm32g474::system_reset();  // main does not return on a board
}

using Handler = void (*)();

// The table, built at compile time: every interrupt the default's but the runtime's three. The
// stack's top is the first word (an address constant: the linker's symbol).
struct Handlers {
  Handler entries[15 + flex::hal::stm32g474::irq::kCount];
};
constexpr Handlers make_handlers() {
  namespace irq = flex::hal::stm32g474::irq;
  Handlers t{};
  const auto set = [&t](int exception, Handler h) { t.entries[exception - 1] = h; };  // 1 reset ... 15 SysTick, 16 + n interrupt n
  set(1, Reset_Handler);
  set(2, NMI_Handler);
  for (int k = 3; k <= 6; ++k) set(k, HardFault_Handler);  // HardFault, MemManage, BusFault, UsageFault
  set(11, Default_Handler);  // SVCall
  set(12, Default_Handler);  // DebugMonitor
  set(14, Default_Handler);  // PendSV
  set(15, SysTick_Handler);
  for (int n = 0; n < irq::kCount; ++n) set(16 + n, Default_Handler);
  set(16 + irq::kFdcan1It0, FDCAN1_IT0_IRQHandler);
  set(16 + irq::kFdcan1It1, FDCAN1_IT1_IRQHandler);
  set(16 + irq::kTim6Dacunder, TIM6_DAC_IRQHandler);
  return t;
}

struct VectorTable {
  std::uint32_t* stack_top;
  Handlers handlers;
};
__attribute__((section(".isr_vector"), used)) const VectorTable g_vectors = {__stack_top, make_handlers()};
static_assert(sizeof(VectorTable) == 4 * (16 + flex::hal::stm32g474::irq::kCount));
}
