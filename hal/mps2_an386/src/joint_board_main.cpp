// The joint-board image for the MPS2 AN386 (QEMU -M mps2-an386, semihosting). Modes, from the
// semihosting command line (QEMU -append):
//   replay IN OUT   the board over recorded inputs, on its periodic tick (SysTick, 3 kHz):
//                   IN/config.bin, IN/sensors.bin, IN/can_rx.bin (the CAN port on semihosting
//                   files) -> OUTmotor.bin, OUTcan_tx.bin; prints a JSON line
//   budget          instructions per torque-loop tick (run under -icount shift=0: one
//                   instruction per ns of virtual time, SysTick at 25 MHz counts them), stack
//   (none)          budget
// Exit code: 0 done, 1 a failed run, 2 usage. Console lines are JSON.
#include <cstdint>

#include "flex/firmware/board_io.hpp"
#include "flex/hal/mps2_an386/board.hpp"
#include "flex/hal/mps2_an386/semihosting.hpp"

using namespace flex;
using hal::mps2::OpenMode;
using hal::mps2::SemihostingFile;

namespace {

// Text helpers without a C library.
struct Text {
  char buf[384];  // a path of the vector files (the host's absolute paths), or a JSON line
  int n = 0;
  Text& operator<<(const char* s) {
    while (*s != '\0' && n < static_cast<int>(sizeof buf) - 1) buf[n++] = *s++;
    buf[n] = '\0';
    return *this;
  }
  Text& operator<<(std::uint32_t v) {
    char digits[11];
    int k = 0;
    do {
      digits[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    while (k > 0 && n < static_cast<int>(sizeof buf) - 1) buf[n++] = digits[--k];
    buf[n] = '\0';
    return *this;
  }
};

// The board's state and buffers live in static storage, sized at compile time (the stack stays
// within its 2 KiB budget).
fw::JointApp g_app;
char g_cmdline[512];  // the semihosting command line: the image's path and the -append text
Text g_text;
SemihostingFile g_config, g_sensors, g_can_rx, g_motor, g_can_tx;
fw::board_io::FileCanPort<SemihostingFile, SemihostingFile> g_port(g_can_rx, g_can_tx);
protocol::CanFrame g_start[3];
fw::JointOutputs g_out;

bool equal(const char* a, const char* b) {
  while (*a != '\0' && *a == *b) ++a, ++b;
  return *a == *b;
}

// Splits the command line in place: the first word is the image name; returns the word count.
int split(char* line, char** words, int max) {
  int count = 0;
  for (char* p = line; *p != '\0' && count < max;) {
    while (*p == ' ') *p++ = '\0';
    if (*p == '\0') break;
    words[count++] = p;
    while (*p != '\0' && *p != ' ') ++p;
  }
  return count;
}

bool open(SemihostingFile& file, const char* a, const char* b, OpenMode mode) {
  g_text = Text{};
  g_text << a << b;
  return file.open(g_text.buf, mode);
}

void report_stack(Text& t) {
  t << ",\"stack_used_bytes\":" << hal::mps2::stack_high_water_bytes() << ",\"stack_reserved_bytes\":"
    << hal::mps2::stack_size_bytes();
}

int replay(const char* in, const char* out) {
  const bool opened = open(g_config, in, "/config.bin", OpenMode::kReadBinary) &&
                      open(g_sensors, in, "/sensors.bin", OpenMode::kReadBinary) &&
                      open(g_can_rx, in, "/can_rx.bin", OpenMode::kReadBinary) &&
                      open(g_motor, out, "motor.bin", OpenMode::kWriteBinary) &&
                      open(g_can_tx, out, "can_tx.bin", OpenMode::kWriteBinary);
  if (!opened) {
    hal::mps2::semihost_write0("{\"error\":\"cannot open the vector files\"}\n");
    return 1;
  }
  // The torque loop's tick: 25 MHz / 8333 = 3000.1 Hz (the nearest whole reload to 3 kHz).
  hal::mps2::start_tick(hal::mps2::kSystemClockHz / 3000 - 1);
  std::uint32_t ticks = 0;
  const auto status = fw::board_io::run(g_config, g_sensors, g_port, g_motor, [] { hal::mps2::wait_tick(); }, g_app, ticks);
  hal::mps2::stop_tick();
  SemihostingFile* const files[] = {&g_config, &g_sensors, &g_can_rx, &g_motor, &g_can_tx};
  for (SemihostingFile* f : files) f->close();  // flushes the outputs before the exit
  Text& t = g_text;
  t = Text{};
  t << "{\"mode\":\"replay\",\"status\":" << static_cast<std::uint32_t>(status) << ",\"ticks\":" << ticks;
  report_stack(t);
  t << "}\n";
  hal::mps2::semihost_write0(t.buf);
  return status == fw::board_io::RunStatus::kOk ? 0 : 1;
}

std::uint32_t elapsed_counts(std::uint32_t start) { return (start - hal::mps2::counter_now()) & 0xFFFFFFu; }

// A known instruction count: `subs` and a taken `bne` per iteration.
__attribute__((noinline)) void spin(std::uint32_t iterations) {
  __asm__ volatile("1: subs %0, %0, #1\n bne 1b" : "+r"(iterations) : : "cc");
}

int budget() {
  hal::mps2::start_counter();
  // Calibration: instructions per SysTick count (40 under -icount shift=0 at 25 MHz).
  constexpr std::uint32_t kSpin = 100000;
  std::uint32_t t0 = hal::mps2::counter_now();
  spin(kSpin);
  const std::uint32_t spin_counts = elapsed_counts(t0);

  // The tick alone (filter, eq. 17, limits, watchdog, state machine), enabled, no frames: a
  // config whose state and heartbeat frames never fall due in the measured ticks.
  fw::JointAppConfig c;
  c.watchdog_ticks = 1000000;
  c.state_period_ticks = 1000000;
  c.state_phase_ticks = 999999;
  c.heartbeat_ticks = 1000000;
  // Every sensor check on, at the default robot's joint 1 values (closedloop::board_config).
  c.torque_sensor_limit_Nm = fw::TorqueQ::from_double(300.0);
  c.encoder_step_limit_rad = protocol::ThetaWire::from_double(0.002);
  c.residual_limit_Nm = fw::TorqueQ::from_double(17.6);
  if (!fw::JointApp::create(c, g_app)) return 1;
  protocol::CanFrame* start = g_start;
  protocol::HeartbeatMsg hb;
  start[0] = protocol::encode_node_heartbeat(hb);
  protocol::CommandMsg cmd;
  for (int j = 0; j < protocol::kMaxJoints; ++j) cmd.u[j] = protocol::TorqueWire::from_double(3.0);
  start[1] = protocol::encode_command(cmd);
  start[2] = protocol::encode_control({0, protocol::ControlCommand::kEnable, 0});
  fw::JointInputs in;
  in.tau_Nm = fw::TorqueQ::from_double(2.5);
  g_app.tick(start, 3, in);
  constexpr std::uint32_t kTicks = 3000;
  std::int32_t tau_raw = in.tau_Nm.raw();
  t0 = hal::mps2::counter_now();
  for (std::uint32_t k = 0; k < kTicks; ++k) {
    in.tau_Nm = fw::TorqueQ::from_raw(tau_raw + static_cast<std::int32_t>(k & 255u) * 4096);  // a varying torque
    g_app.tick(nullptr, 0, in, g_out);
  }
  const std::uint32_t loop_counts = elapsed_counts(t0);
  const bool enabled = g_app.state() == protocol::JointState::kEnabled;

  // A 1 kHz node cycle's worth: every third tick a command frame (decode, CRC-32) and a state
  // frame out (encode, CRC-16), the default config.
  fw::JointAppConfig d;
  if (!fw::JointApp::create(d, g_app)) return 1;
  g_app.tick(start, 3, in);
  std::uint32_t cycle_counts = 0, worst_counts = 0;
  for (std::uint32_t k = 0; k < kTicks; ++k) {
    protocol::CanFrame f[1];
    int count = 0;
    if (k % 3 == 0) {
      cmd.counter = static_cast<std::uint8_t>(cmd.counter + 1);
      f[0] = protocol::encode_command(cmd);
      count = 1;
    }
    const std::uint32_t s = hal::mps2::counter_now();
    g_app.tick(f, count, in, g_out);
    const std::uint32_t took = elapsed_counts(s);
    cycle_counts += took;
    worst_counts = took > worst_counts ? took : worst_counts;
  }
  // The cyclic codec alone: a command decoded, a state encoded (kCodecRuns each).
  constexpr std::uint32_t kCodecRuns = 300;
  const protocol::CanFrame command_frame = protocol::encode_command(cmd);
  protocol::CommandMsg decoded;
  std::uint32_t bad = 0;
  t0 = hal::mps2::counter_now();
  for (std::uint32_t k = 0; k < kCodecRuns; ++k) bad += protocol::decode_command(command_frame, decoded) != protocol::DecodeStatus::kOk;
  const std::uint32_t decode_counts = elapsed_counts(t0);
  protocol::StateMsg state;
  state.theta = protocol::ThetaWire::from_double(0.5);
  t0 = hal::mps2::counter_now();
  for (std::uint32_t k = 0; k < kCodecRuns; ++k) {
    state.counter = static_cast<std::uint8_t>(k);
    g_start[0] = protocol::encode_state(state, 3);
  }
  const std::uint32_t encode_counts = elapsed_counts(t0);
  const bool still_enabled = g_app.state() == protocol::JointState::kEnabled;
  Text& t = g_text;
  t = Text{};
  t << "{\"mode\":\"budget\",\"spin_instructions\":" << 2 * kSpin << ",\"spin_counts\":" << spin_counts
    << ",\"loop_ticks\":" << kTicks << ",\"loop_counts\":" << loop_counts << ",\"cycle_ticks\":" << kTicks
    << ",\"cycle_counts\":" << cycle_counts << ",\"cycle_worst_counts\":" << worst_counts << ",\"codec_runs\":" << kCodecRuns
    << ",\"decode_command_counts\":" << decode_counts << ",\"encode_state_counts\":" << encode_counts
    << ",\"enabled\":" << (enabled && still_enabled && bad == 0 ? 1u : 0u);
  report_stack(t);
  t << "}\n";
  hal::mps2::semihost_write0(t.buf);
  return enabled && still_enabled && bad == 0 ? 0 : 1;
}

}  // namespace

int main() {
  char* words[4] = {};
  const int length = hal::mps2::semihost_cmdline(g_cmdline, sizeof g_cmdline);
  if (length < 0) {  // no command line, or longer than the buffer: never guess a mode
    hal::mps2::semihost_write0("{\"error\":\"the semihosting command line is missing or longer than 511 bytes\"}\n");
    return 2;
  }
  const int count = split(g_cmdline, words, 4);
  if (count >= 2 && equal(words[1], "replay") && count == 4) return replay(words[2], words[3]);
  if (count <= 1 || equal(words[1], "budget")) return budget();
  hal::mps2::semihost_write0("usage: joint-board-mps2.elf replay IN_DIR OUT_PREFIX | budget\n");
  return 2;
}
