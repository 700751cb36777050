// The HardFault (and MemManage, BusFault, UsageFault) entry of every Cortex-M4 board: the
// exception frame's address (MSP or PSP, by EXC_RETURN bit 2: ARMv7-M B1.5.8) to the board's
// hard_fault_with_frame, whose word 6 is the faulting instruction's PC. Naked: no prologue may
// touch a stack that could be the fault's cause.
#include <cstdint>

extern "C" void hard_fault_with_frame(const std::uint32_t* frame);  // the board's

extern "C" __attribute__((naked)) void HardFault_Handler() {
  __asm__ volatile(
      "tst lr, #4\n"
      "ite eq\n"
      "mrseq r0, msp\n"
      "mrsne r0, psp\n"
      "b hard_fault_with_frame\n");
}
