// Vector table and reset for the MPS2 AN386 (Cortex-M4F): copy .data, zero .bss (never .noinit:
// the fault record, fault_record.hpp), paint the
// stack (for the high-water mark), enable the FPU (CP10/CP11 full access), run the static
// constructors, call main. No heap: _sbrk traps, so nothing that allocates can work unnoticed.
#include <cstdint>

#include "flex/hal/armv7m.hpp"
#include "flex/hal/mps2_an386/semihosting.hpp"

extern "C" {
extern std::uint32_t __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[];
extern std::uint32_t __stack_bottom[], __stack_top[];
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();

[[noreturn]] void fault_stop(const char* what) {
  flex::hal::mps2::semihost_write0(what);
  flex::hal::mps2::semihost_exit(70);
}

void Default_Handler() { fault_stop("joint-board: unexpected interrupt\n"); }
void NMI_Handler();        // fault_record.cpp: the watchdog
void HardFault_Handler();  // hal/armv7m/hard_fault_entry.cpp, then fault_record.cpp: outputs safe, a record, a reset
void SysTick_Handler();
void TIMER0_Handler();  // runtime.cpp: the control interrupt
void TIMER1_Handler();  // runtime.cpp: the CAN receive interrupt

// The heap does not exist on the board.
void* _sbrk(int) { fault_stop("joint-board: heap use (_sbrk)\n"); }

[[noreturn]] void Reset_Handler() {
  // Paint the stack below the current frame (64 bytes of margin for this function).
  std::uint32_t* sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = __stack_bottom; p < sp - 16; ++p) *p = 0x5AA5C33Cu;
  for (std::uint32_t *src = __data_load, *dst = __data_start; dst < __data_end;) *dst++ = *src++;
  for (std::uint32_t* p = __bss_start; p < __bss_end;) *p++ = 0;
  // CPACR: CP10 and CP11 full access, then synchronize before any FPU instruction.
  *reinterpret_cast<volatile std::uint32_t*>(flex::hal::armv7m::scb::kCpacr) |= 0xFu << 20;
  __asm__ volatile("dsb\n isb" ::: "memory");
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  flex::hal::mps2::semihost_exit(main());
}

using Handler = void (*)();
// Cortex-M4 exceptions 0-15 and the AN386's 32 external interrupts (unused: default handler).
__attribute__((section(".isr_vector"), used)) const Handler g_vectors[16 + 32] = {
    reinterpret_cast<Handler>(__stack_top), Reset_Handler,
    NMI_Handler,        // NMI: the CMSDK watchdog
    HardFault_Handler,  // HardFault
    HardFault_Handler,  // MemManage
    HardFault_Handler,  // BusFault
    HardFault_Handler,  // UsageFault
    nullptr, nullptr, nullptr, nullptr,
    Default_Handler,    // SVCall
    Default_Handler,    // DebugMonitor
    nullptr,
    Default_Handler,    // PendSV
    SysTick_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,  // IRQ 0-5
    Default_Handler, Default_Handler, TIMER0_Handler, TIMER1_Handler, Default_Handler, Default_Handler,    // IRQ 6-11
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler};
}
