// The joint-board image for the MPS2 AN386 (QEMU -M mps2-an386, semihosting), from the
// semihosting command line (QEMU -append). Two builds of this file:
//   standalone (joint-board-mps2.elf, at 0): the board's three contexts (runtime.hpp) over a
//     recorded vector (replay.hpp):
//       replay IN OUT [SEED]   -> OUTmotor.bin, OUTcan_tx.bin; a JSON line with the run's figures
//   in a slot (FLEX_MPS2_SLOT_IMAGE: joint-board-mps2-slot0/1.elf, what an update carries):
//       boot FRAMES STATUS [J] started by the bootloader (joint-boot-mps2.elf, whose command line
//                              this is): application_boot.hpp
//   Each build holds only its mode: the flash budget (32 KiB) holds for each image.
// Run it under -icount (a fixed virtual time per instruction, so the frames' arrival points inside
// the ticks are reproducible). A reset after a fault (the watchdog's NMI, a HardFault) comes back
// here with the fault record: the line reports it and the image exits 1 (a board would boot
// latched in that fault). The budgets and fault tests are in the test image
// (joint_board_test_main.cpp). Exit code: 0 done, 1 a failed run, 2 usage.
#include <cstdint>

#include "flex/hal/mps2_an386/board.hpp"
#include "flex/hal/mps2_an386/application_boot.hpp"
#include "flex/hal/mps2_an386/console.hpp"
#include "flex/hal/mps2_an386/fault_record.hpp"
#include "flex/hal/mps2_an386/replay.hpp"
#include "flex/hal/mps2_an386/semihosting.hpp"

using namespace flex;
using namespace flex::hal::mps2;

namespace {

fw::JointApp g_app;   // static: the stack stays within its 2 KiB budget
char g_cmdline[512];  // the semihosting command line: the image's path and the -append text
Text g_text;

std::uint32_t parse(const char* s) {
  std::uint32_t v = 0;
  while (*s >= '0' && *s <= '9') v = v * 10 + static_cast<std::uint32_t>(*s++ - '0');
  return v;
}

}  // namespace

int main() {
  const FaultRecord record = take_fault_record();
  char* words[5] = {};
  const int length = semihost_cmdline(g_cmdline, sizeof g_cmdline);
  if (length < 0) {  // no command line, or longer than the buffer: never guess a mode
    semihost_write0("{\"error\":\"the semihosting command line is missing or longer than 511 bytes\"}\n");
    return 2;
  }
  const int count = split(g_cmdline, words, 5);
  Text& t = g_text;
  if (record.cause != ResetCause::kPowerOn) {
    t << "{\"mode\":\"reset\"" << ",\"cause\":\"" << (record.cause == ResetCause::kWatchdog ? "watchdog" : "hard_fault") << "\"";
    t.field("tick", record.tick).field("pc", record.pc).field("resets", record.resets);
    t << "}\n";
    t.flush();
    return 1;
  }
#if FLEX_MPS2_SLOT_IMAGE
  if (count < 4 || count > 5 || !equal(words[1], "boot")) {
    semihost_write0("usage: joint-board-mps2-slotN.elf boot FRAMES STATUS [JOINT] (the bootloader's command line)\n");
    return 2;
  }
  return run_started_by_bootloader(words[2], count == 5 ? static_cast<int>(parse(words[4])) : 1, g_app);
#else
  if (count < 4 || count > 5 || !equal(words[1], "replay")) {
    semihost_write0("usage: joint-board-mps2.elf replay IN_DIR OUT_PREFIX [SEED]\n");
    return 2;
  }
  // The torque loop's tick: 25 MHz / 8333 = 3000.1 Hz (the nearest whole reload to 3 kHz).
  const std::uint32_t reload = kSystemClockHz / 3000 - 1;
  const ReplayResult r = replay_vector(words[2], words[3], reload, count == 5 ? parse(words[4]) : 1u, g_app);
  const RuntimeStats& s = runtime_stats();
  t << "{\"mode\":\"replay\"";
  t.field("status", static_cast<std::uint32_t>(r.status)).field("ticks", r.ticks).field("ticks_missed", r.ticks_missed);
  t.field("overruns", s.overruns).field("late_frames", s.late_frames).field("frames_delivered", s.frames_delivered);
  t.field("frames_never_delivered", s.frames_never_delivered).field("frames_filtered", s.frames_filtered).field("tick_counts", reload + 1);
  t.field("control_worst_counts", s.control_worst_counts).field("rx_worst_counts", s.rx_worst_counts);
  t.field("command_latency_worst_counts", s.command_latency_worst_counts).field("background_worst_counts", r.background_worst_counts);
  t.field("stack_used_bytes", stack_high_water_bytes()).field("stack_reserved_bytes", stack_size_bytes());
  t << "}\n";
  t.flush();
  return r.status == fw::board_io::RunStatus::kOk ? 0 : 1;
#endif
}
