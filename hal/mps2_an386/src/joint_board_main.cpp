// The joint-board image for the MPS2 AN386 (QEMU -M mps2-an386, semihosting). Modes, from the
// semihosting command line (QEMU -append):
//   replay IN OUT   the board over recorded inputs, on its periodic tick (SysTick, 3 kHz):
//                   IN/config.bin, IN/sensors.bin, IN/can_rx.bin (the CAN port on semihosting
//                   files) -> OUTmotor.bin, OUTcan_tx.bin; prints a JSON line
//   budget          instructions per torque-loop tick (run under -icount shift=0: one
//                   instruction per ns of virtual time, SysTick at 25 MHz counts them), stack
//   (none)          budget
// Exit code: 0 done, 1 a failed run, 2 usage. Console lines are JSON.
#include <bit>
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
  char buf[1536];  // a path of the vector files (the host's absolute paths), or a JSON line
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

// Worst and total per context over a run, in SysTick counts, the measurement's own cost removed.
struct ContextBudget {
  std::uint32_t worst = 0, total = 0, calls = 0;
  void add(std::uint32_t counts) {
    worst = counts > worst ? counts : worst;
    total += counts;
    ++calls;
  }
};

std::uint32_t g_overhead = 0;  // counts of two back-to-back counter reads

template <typename F>
std::uint32_t timed(F&& f) {
  const std::uint32_t s = hal::mps2::counter_now();
  f();
  const std::uint32_t took = elapsed_counts(s);
  return took > g_overhead ? took - g_overhead : 0;
}

// The three contexts of one tick, each timed: the frames into the receive ring (the receive
// interrupt, per frame), the background's pass over them, the control interrupt, the background's
// frames of the tick.
struct BoardBudget {
  ContextBudget rx, control, background;
  std::uint32_t background_cycle = 0, background_cycle_worst = 0;  // per node cycle (3 ticks)
  void tick(const protocol::CanFrame* frames, int count, const fw::JointInputs& in, std::uint32_t k) {
    for (int i = 0; i < count; ++i) rx.add(timed([&] { g_app.receive(frames[i]); }));
    std::uint32_t bg = timed([] { g_app.background_receive(); });
    control.add(timed([&] { (void)g_app.control_tick(in); }));
    bg += timed([] { g_app.background_after_tick(); });
    g_app.transmit_queue().clear();  // on the bus
    background.add(bg);
    background_cycle += bg;
    if (k % 3 == 2) {
      background_cycle_worst = background_cycle > background_cycle_worst ? background_cycle : background_cycle_worst;
      background_cycle = 0;
    }
  }
};

BoardBudget g_stress;

void emit(Text& t, const char* name, const ContextBudget& b) {
  t << ",\"" << name << "_worst_counts\":" << b.worst << ",\"" << name << "_total_counts\":" << b.total << ",\"" << name
    << "_calls\":" << b.calls;
}

// Every state and fault the board has, with all its checks on, each tick's contexts timed: boot,
// enable, a scope capture while enabled, a watchdog timeout (safe stop, brake, fault), a reset,
// a parameter set staged and committed, a scope upload, an enable again, an encoder jump.
std::uint32_t g_stress_steps = 0;  // bit k: the stress run's step k reached its state

bool stress(fw::JointInputs in) {
  fw::JointAppConfig c;
  c.torque_sensor_limit_Nm = fw::TorqueQ::from_double(300.0);
  c.encoder_step_limit_rad = protocol::ThetaWire::from_double(0.002);
  c.residual_limit_Nm = fw::TorqueQ::from_double(17.6);
  if (!fw::JointApp::create(c, g_app)) return false;
  protocol::CommandMsg cmd;
  std::uint8_t control_counter = 0, param_counter = 0, scope_counter = 0;
  std::uint32_t k = 0;
  auto command = [&](double u) {
    cmd.counter = static_cast<std::uint8_t>(cmd.counter + 1);
    for (int j = 0; j < protocol::kMaxJoints; ++j) cmd.u[j] = protocol::TorqueWire::from_double(u);
    return protocol::encode_command(cmd);
  };
  auto control = [&](protocol::ControlCommand what) { return protocol::encode_control({0, what, control_counter++}); };
  auto scope = [&](protocol::ScopeOp op, protocol::ScopeTrigger trigger) {
    protocol::ScopeRequestMsg r;
    r.op = op;
    r.ticks = protocol::kScopeCapacity;
    r.trigger = trigger;
    r.counter = scope_counter++;
    return protocol::encode_scope_request(r, 1);
  };
  auto one = [&](const protocol::CanFrame& f) {
    g_start[0] = f;
    g_stress.tick(g_start, 1, in, k++);
  };
  auto idle = [&](std::uint32_t ticks, bool commands) {
    for (std::uint32_t i = 0; i < ticks; ++i) {
      in.tau_Nm = fw::TorqueQ::from_raw(in.tau_Nm.raw() + ((k & 7u) == 0 ? 4096 : -512));
      if (commands && k % 3 == 0) {
        one(command(3.0 + 0.01 * static_cast<double>(k % 50)));
      } else {
        g_stress.tick(nullptr, 0, in, k++);
      }
    }
  };
  protocol::HeartbeatMsg hb;
  one(protocol::encode_node_heartbeat(hb));
  idle(3, false);
  one(scope(protocol::ScopeOp::kArm, protocol::ScopeTrigger::kEnable));
  one(control(protocol::ControlCommand::kEnable));
  idle(600, true);  // the capture's 256 ticks and beyond
  const bool captured = g_app.scope_phase() == protocol::ScopePhase::kComplete;
  g_stress_steps |= captured ? 1u : 0u;
  one(scope(protocol::ScopeOp::kArm, protocol::ScopeTrigger::kSafeStop));
  idle(80, false);  // no command: the watchdog's safe stop (9 ticks), captured, the brake (60 ticks), the fault
  const bool faulted = g_app.state() == protocol::JointState::kFault;
  g_stress_steps |= faulted ? 2u : 0u;
  one(control(protocol::ControlCommand::kReset));
  idle(3, false);
  const TorqueLoopParams& p = g_app.params();
  const double values[] = {p.rate_hz, p.motor_inertia_kgm2, p.desired_motor_inertia_kgm2, p.stiffness_Nm_per_rad,
                           p.damping_Nms_per_rad, p.torque_derivative_gain_Nms_per_rad, p.tau_dot_cutoff_hz, p.motor_torque_limit_Nm};
  for (std::uint8_t f = 0; f < 8; ++f) {  // the whole set staged again (binary32 on the wire), then committed
    protocol::ParamWriteMsg w;
    w.param = f;
    w.op = protocol::ParamOp::kStage;
    w.value_bits = std::bit_cast<std::uint32_t>(static_cast<float>(values[f]));
    w.counter = param_counter++;
    one(protocol::encode_param_write(w, 1));
  }
  protocol::ParamWriteMsg commit;
  commit.op = protocol::ParamOp::kCommit;
  commit.counter = param_counter++;
  one(protocol::encode_param_write(commit, 1));
  idle(3, false);
  one(scope(protocol::ScopeOp::kUpload, protocol::ScopeTrigger::kNow));
  idle(protocol::kScopeCapacity / protocol::kScopeRecordsPerFrame + 4, false);  // the upload, one frame a tick
  one(control(protocol::ControlCommand::kEnable));
  idle(30, true);
  in.theta = protocol::ThetaWire::from_double(0.5);  // an encoder jump: a safe stop from the supervision
  idle(70, true);
  g_stress_steps |= g_app.fault() == protocol::FaultCode::kEncoder ? 4u : 0u;
  g_stress_steps |= static_cast<std::uint32_t>(g_app.state()) << 4 | static_cast<std::uint32_t>(g_app.fault()) << 8;
  return captured && faulted && g_app.fault() == protocol::FaultCode::kEncoder;
}

int budget() {
  hal::mps2::start_counter();
  // Calibration: instructions per SysTick count (m4_budget.py chooses the icount shift).
  constexpr std::uint32_t kSpin = 100000;
  std::uint32_t t0 = hal::mps2::counter_now();
  spin(kSpin);
  const std::uint32_t spin_counts = elapsed_counts(t0);
  {
    const std::uint32_t s = hal::mps2::counter_now();
    g_overhead = elapsed_counts(s);
  }

  // The control interrupt alone, enabled, no request or command: a config whose watchdog never
  // trips in the measured ticks. Every sensor check on, at the default robot's joint 1 values
  // (closedloop::board_config).
  fw::JointAppConfig c;
  c.watchdog_ticks = 1000000;
  c.state_period_ticks = 1000000;
  c.state_phase_ticks = 999999;
  c.heartbeat_ticks = 1000000;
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
  for (int i = 0; i < 3; ++i) g_app.tick(start + i, 1, in, g_out);  // one request a tick
  constexpr std::uint32_t kTicks = 3000;
  std::int32_t tau_raw = in.tau_Nm.raw();
  t0 = hal::mps2::counter_now();
  for (std::uint32_t k = 0; k < kTicks; ++k) {
    in.tau_Nm = fw::TorqueQ::from_raw(tau_raw + static_cast<std::int32_t>(k & 255u) * 4096);  // a varying torque
    (void)g_app.control_tick(in);
  }
  const std::uint32_t loop_counts = elapsed_counts(t0);
  const bool enabled = g_app.state() == protocol::JointState::kEnabled;

  // A 1 kHz node cycle's worth with the default config: every third tick a command frame
  // (decode, CRC-32) and a state frame out (encode, CRC-16), each context timed.
  fw::JointAppConfig d;
  if (!fw::JointApp::create(d, g_app)) return 1;
  for (int i = 0; i < 3; ++i) g_app.tick(start + i, 1, in, g_out);
  BoardBudget cycle;
  for (std::uint32_t k = 0; k < kTicks; ++k) {
    protocol::CanFrame f[1];
    int count = 0;
    if (k % 3 == 0) {
      cmd.counter = static_cast<std::uint8_t>(cmd.counter + 1);
      f[0] = protocol::encode_command(cmd);
      count = 1;
    }
    cycle.tick(f, count, in, k);
  }
  const bool still_enabled = g_app.state() == protocol::JointState::kEnabled;
  // The receive interrupt's two paths: into a ring with room, into a full one (counted lost).
  if (!fw::JointApp::create(d, g_app)) return 1;
  ContextBudget rx_room, rx_full;
  for (std::uint32_t i = 0; i < fw::BoardChannels::kRxFrames; ++i) rx_room.add(timed([] { g_app.receive(g_start[1]); }));
  for (std::uint32_t i = 0; i < fw::BoardChannels::kRxFrames; ++i) rx_full.add(timed([] { g_app.receive(g_start[1]); }));
  const bool stressed = stress(in);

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
  const bool ok = enabled && still_enabled && stressed && bad == 0;
  Text& t = g_text;
  t = Text{};
  t << "{\"mode\":\"budget\",\"spin_instructions\":" << 2 * kSpin << ",\"spin_counts\":" << spin_counts
    << ",\"loop_ticks\":" << kTicks << ",\"loop_counts\":" << loop_counts << ",\"cycle_ticks\":" << kTicks
    << ",\"cycle_counts\":" << cycle.rx.total + cycle.control.total + cycle.background.total
    << ",\"cycle_node_background_worst_counts\":" << cycle.background_cycle_worst;
  emit(t, "cycle_rx", cycle.rx);
  emit(t, "cycle_control", cycle.control);
  emit(t, "cycle_background", cycle.background);
  emit(t, "stress_rx", g_stress.rx);
  emit(t, "stress_control", g_stress.control);
  emit(t, "stress_background", g_stress.background);
  t << ",\"stress_node_background_worst_counts\":" << g_stress.background_cycle_worst << ",\"stress_steps\":" << g_stress_steps;
  emit(t, "rx_room", rx_room);
  emit(t, "rx_full", rx_full);
  t << ",\"codec_runs\":" << kCodecRuns << ",\"decode_command_counts\":" << decode_counts
    << ",\"encode_state_counts\":" << encode_counts << ",\"enabled\":" << (ok ? 1u : 0u);
  report_stack(t);
  t << "}\n";
  hal::mps2::semihost_write0(t.buf);
  return ok ? 0 : 1;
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
