#include "flex/hal/mps2_an386/fault_record.hpp"

#include "flex/hal/mps2_an386/cmsdk.hpp"

namespace flex::hal::mps2 {

namespace {

constexpr std::uint32_t kMagic = 0x464A4652u;  // "FJFR"

__attribute__((section(".noinit"))) FaultRecord g_record;

std::uint32_t check_of(const FaultRecord& r) {
  return ~(r.magic + static_cast<std::uint32_t>(r.cause) + r.tick + r.pc + static_cast<std::uint32_t>(r.motor_torque_raw) + r.brake +
           static_cast<std::uint32_t>(r.safe_torque_raw) + r.safe_brake + r.resets);
}

}  // namespace

Actuator g_actuator = {0, 1};
volatile std::uint32_t g_control_ticks = 0;

FaultRecord take_fault_record() {
  const bool valid = g_record.magic == kMagic && g_record.check == check_of(g_record);
  FaultRecord previous = valid ? g_record : FaultRecord{};
  g_record = FaultRecord{};
  g_record.magic = kMagic;
  g_record.resets = previous.resets;
  g_record.check = check_of(g_record);
  return previous;
}

void fault_reset(ResetCause cause, std::uint32_t pc) {
  const std::int32_t torque = g_actuator.motor_torque_raw;
  const std::uint32_t brake = g_actuator.brake;
  g_actuator.motor_torque_raw = 0;  // safe first: no torque, brake on
  g_actuator.brake = 1;
  FaultRecord r{};
  r.magic = kMagic;
  r.cause = cause;
  r.tick = g_control_ticks;
  r.pc = pc;
  r.motor_torque_raw = torque;
  r.brake = brake;
  r.safe_torque_raw = g_actuator.motor_torque_raw;  // read back: what the outputs are now
  r.safe_brake = g_actuator.brake;
  r.resets = (g_record.magic == kMagic ? g_record.resets : 0) + 1;
  r.check = check_of(r);
  g_record = r;
  system_reset();
}

void system_reset() {
  __asm__ volatile("dsb" ::: "memory");
  reg(scb::kAircr) = scb::kAircrKey | scb::kSysResetReq;
  __asm__ volatile("dsb" ::: "memory");
  for (;;) {
  }
}

}  // namespace flex::hal::mps2

// The watchdog's interrupt: the background stopped feeding it.
extern "C" void NMI_Handler() { flex::hal::mps2::fault_reset(flex::hal::mps2::ResetCause::kWatchdog, 0); }

// A processor fault: the stacked frame's PC (word 6) names the instruction.
extern "C" void hard_fault_with_frame(const std::uint32_t* frame) {
  flex::hal::mps2::fault_reset(flex::hal::mps2::ResetCause::kHardFault, frame[6]);
}
