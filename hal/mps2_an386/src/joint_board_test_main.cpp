// The joint-board test image for the MPS2 AN386 (QEMU -M mps2-an386, semihosting): the same
// firmware and runtime as joint-board-mps2.elf, with the measurements and fault tests a product
// image does not carry (its flash and RAM budgets are the product image's). Modes (QEMU -append):
//   budget        instructions per context and per tick (m4_budget.py runs it under -icount and
//                 calibrates), stack
//   stall         the background stops after 30 enabled ticks: the watchdog's NMI makes the
//                 outputs safe and resets; the reset boots latched (kWatchdogReset) and reports
//   hardfault     a processor fault in the background after 30 enabled ticks: the same with kHardFault
//   rx-overflow   16 frames arrive while the background is busy for a tick: the ring keeps 8, the
//                 rest are counted and travel in the heartbeat
//   config        the persistent configuration across resets: a record saved, then a save of a
//                 new one cut by a reset after each of its flash operations in turn (the old record
//                 loads after every cut), then the new one saved whole and loaded
//   sha256 M K    the SHA-256 of message M and its HMAC-SHA256 with key K (hex; "-": empty;
//                 M "million-a": FIPS 180-4's million a's), as the bootloader computes them
// Each prints one JSON line. Exit code: 0 done, 1 a failed run, 2 usage.
#include <bit>
#include <cstdint>

#include "flex/boot/sha256.hpp"
#include "flex/common/joint_params_record.hpp"
#include "flex/firmware/config_store.hpp"
#include "flex/hal/mps2_an386/config_flash.hpp"
#include "flex/firmware/joint_app.hpp"
#include "flex/hal/mps2_an386/board.hpp"
#include "flex/hal/mps2_an386/default_robot_boards.hpp"
#include "flex/hal/mps2_an386/console.hpp"
#include "flex/hal/mps2_an386/fault_record.hpp"
#include "flex/hal/mps2_an386/runtime.hpp"
#include "flex/hal/mps2_an386/semihosting.hpp"
#include "flex/protocol/joint_heartbeat.hpp"

using namespace flex;
using hal::mps2::Text;

namespace {

fw::JointApp g_app;   // static: the stack stays within its 2 KiB budget
char g_cmdline[512];
Text g_text;
protocol::CanFrame g_start[3];
protocol::CanFrame g_burst[fw::BoardChannels::kRxFrames];  // static: the stack stays within its budget
fw::JointOutputs g_out;

void report_stack(Text& t) {
  t.field("stack_used_bytes", hal::mps2::stack_high_water_bytes()).field("stack_reserved_bytes", hal::mps2::stack_size_bytes());
}

std::uint32_t elapsed_counts(std::uint32_t start) { return (start - hal::mps2::counter_now()) & 0xFFFFFFu; }

// A known instruction count: `subs` and a taken `bne` per iteration.
__attribute__((noinline)) void spin(std::uint32_t iterations) {
  __asm__ volatile("1: subs %0, %0, #1\n bne 1b" : "+r"(iterations) : : "cc");
}

// Worst and total per context over a run, in SysTick counts, the measurement's own cost removed.
struct ContextBudget {
  std::uint32_t worst = 0, total = 0, calls = 0, worst_call = 0;
  void add(std::uint32_t counts) {
    if (counts > worst) worst_call = calls;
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
// Per node cycle (3 ticks): the worst of the cyclic ones (a command in, a state out) and the worst
// of those that also send the board's heartbeat (one in 100 ms).
struct BoardBudget {
  ContextBudget rx, control, background;
  std::uint32_t background_cycle = 0, background_cycle_worst = 0, background_heartbeat_cycle_worst = 0;
  bool heartbeat_in_cycle = false;
  void tick(const protocol::CanFrame* frames, int count, const fw::JointInputs& in, std::uint32_t k) {
    for (int i = 0; i < count; ++i) rx.add(timed([&] { g_app.receive(frames[i]); }));
    std::uint32_t bg = timed([] { g_app.background_receive(); });
    control.add(timed([&] { (void)g_app.control_tick(in); }));
    bg += timed([] { g_app.background_after_tick(); });
    fw::TxQueue& tx = g_app.transmit_queue();
    for (int i = 0; i < tx.size(); ++i) heartbeat_in_cycle = heartbeat_in_cycle || tx.at(i).id == protocol::frame_id(protocol::kJointHeartbeatLayout, g_app.joint());
    tx.clear();  // on the bus
    background.add(bg);
    background_cycle += bg;
    if (k % 3 == 2) {
      std::uint32_t& worst = heartbeat_in_cycle ? background_heartbeat_cycle_worst : background_cycle_worst;
      worst = background_cycle > worst ? background_cycle : worst;
      background_cycle = 0;
      heartbeat_in_cycle = false;
    }
  }
};

BoardBudget g_stress;

void emit(Text& t, const char* name, const ContextBudget& b) {
  t << ",\"" << name << "_worst_counts\":" << b.worst << ",\"" << name << "_total_counts\":" << b.total << ",\"" << name
    << "_calls\":" << b.calls << ",\"" << name << "_worst_call\":" << b.worst_call;
}

// Every state and fault the board has, with all its checks on, each tick's contexts timed: boot,
// enable, a scope capture while enabled, a watchdog timeout (safe stop, brake, fault), a reset,
// a parameter set staged and committed, a scope upload, an enable again, an encoder jump.
std::uint32_t g_stress_steps = 0;  // bit k: the stress run's step k reached its state

bool stress(fw::JointInputs in) {
  fw::JointAppConfig c;
  c.params.torque_sensor_limit_Nm = 300.0;
  c.params.encoder_step_limit_rad = 0.002;
  c.params.residual_limit_Nm = 17.6;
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
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) {  // the whole set staged again (binary32 on the wire), then committed
    protocol::ParamWriteMsg w;
    w.param = static_cast<std::uint8_t>(f.field);
    w.op = protocol::ParamOp::kStage;
    w.value_bits = std::bit_cast<std::uint32_t>(static_cast<float>(p.*f.member));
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
  // trips in the measured ticks. Every sensor check on: the default robot's joint 1 as its node
  // configures it (generated from robot::board_config: default_robot_boards.hpp).
  fw::JointAppConfig c;
  fw::apply(hal::robot_boards::kBoards[0], c);
  c.watchdog_ticks = 1000000;
  c.state_period_ticks = 1000000;
  c.state_phase_ticks = 999999;
  c.heartbeat_ticks = 1000000;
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
  // A burst: a full ring of commands in one tick (the old board_io's maximum, 8), each decoded.
  BoardBudget burst;
  const std::uint32_t accepted_before = g_app.counts().accepted;
  for (protocol::CanFrame& f : g_burst) {
    cmd.counter = static_cast<std::uint8_t>(cmd.counter + 1);
    f = protocol::encode_command(cmd);
  }
  burst.tick(g_burst, static_cast<int>(fw::BoardChannels::kRxFrames), in, 0);
  const bool burst_ok = g_app.counts().accepted - accepted_before == fw::BoardChannels::kRxFrames;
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
    protocol::encode_state(state, 3, g_start[0]);  // in place, as the board sends it
  }
  const std::uint32_t encode_counts = elapsed_counts(t0);
  const bool ok = enabled && still_enabled && burst_ok && stressed && bad == 0;
  Text& t = g_text;
  t << "{\"mode\":\"budget\",\"spin_instructions\":" << 2 * kSpin << ",\"spin_counts\":" << spin_counts
    << ",\"loop_ticks\":" << kTicks << ",\"loop_counts\":" << loop_counts << ",\"cycle_ticks\":" << kTicks
    << ",\"cycle_counts\":" << cycle.rx.total + cycle.control.total + cycle.background.total
    << ",\"cycle_node_background_worst_counts\":" << cycle.background_cycle_worst
    << ",\"cycle_node_background_heartbeat_worst_counts\":" << cycle.background_heartbeat_cycle_worst;
  emit(t, "cycle_rx", cycle.rx);
  emit(t, "cycle_control", cycle.control);
  emit(t, "cycle_background", cycle.background);
  emit(t, "stress_rx", g_stress.rx);
  emit(t, "stress_control", g_stress.control);
  emit(t, "stress_background", g_stress.background);
  t << ",\"stress_node_background_worst_counts\":" << g_stress.background_cycle_worst << ",\"stress_steps\":" << g_stress_steps;
  emit(t, "burst_rx", burst.rx);
  emit(t, "burst_background", burst.background);
  t << ",\"burst_frames\":" << fw::BoardChannels::kRxFrames;
  emit(t, "rx_room", rx_room);
  emit(t, "rx_full", rx_full);
  t << ",\"codec_runs\":" << kCodecRuns << ",\"decode_command_counts\":" << decode_counts
    << ",\"encode_state_counts\":" << encode_counts << ",\"enabled\":" << (ok ? 1u : 0u);
  report_stack(t);
  t << "}\n";
  t.flush();
  return ok ? 0 : 1;
}


// --- Fault tests: the board enabled by a node, then the background fails. ---

constexpr std::uint32_t kTickReload = hal::mps2::kSystemClockHz / 3000 - 1;
constexpr std::uint32_t kWatchdogCounts = 3 * (kTickReload + 1);  // three ticks, as in replay
constexpr std::uint32_t kTicksBeforeFailure = 30;

protocol::CommandMsg g_cmd;
protocol::CanFrame g_node_frames[hal::mps2::kMailboxFrames];
std::uint32_t g_delays[hal::mps2::kMailboxFrames];

protocol::CanFrame next_command() {
  g_cmd.counter = static_cast<std::uint8_t>(g_cmd.counter + 1);
  for (int j = 0; j < protocol::kMaxJoints; ++j) g_cmd.u[j] = protocol::TorqueWire::from_double(2.0);
  return protocol::encode_command(g_cmd);
}

// The board enabled in thread mode (the fixed order), then the runtime with a command a node
// cycle; returns after `ticks` ticks with the background still running.
bool enable_and_run(std::uint32_t ticks) {
  fw::JointAppConfig c;
  if (!fw::JointApp::create(c, g_app)) return false;
  protocol::HeartbeatMsg hb;
  fw::JointInputs in;
  in.tau_Nm = fw::TorqueQ::from_double(2.0);
  g_start[0] = protocol::encode_node_heartbeat(hb);
  g_start[1] = protocol::encode_control({0, protocol::ControlCommand::kEnable, 0});
  g_start[2] = next_command();
  for (int i = 0; i < 3; ++i) g_app.tick(g_start + i, 1, in, g_out);
  if (g_app.state() != protocol::JointState::kEnabled) return false;
  hal::mps2::runtime_set_sensors(in);
  hal::mps2::runtime_start(g_app, kTickReload, kWatchdogCounts);
  for (std::uint32_t seen = 0; seen < ticks;) {
    while (hal::mps2::runtime_ticks() == seen) {
      g_app.background_receive();
      hal::mps2::runtime_feed_watchdog();
    }
    seen = hal::mps2::runtime_ticks();
    g_app.background_after_tick();
    g_app.transmit_queue().clear();  // on the bus
    if (seen % 3 == 0) {
      g_node_frames[0] = next_command();
      g_delays[0] = kTickReload / 4;
      hal::mps2::runtime_schedule(g_node_frames, g_delays, 1, g_app.joint());
    }
  }
  return g_app.state() == protocol::JointState::kEnabled;
}

// After the fault's reset: the board boots latched in the fault; its first heartbeat says so.
int report_reset(const hal::mps2::FaultRecord& r) {
  const protocol::FaultCode latched =
      r.cause == hal::mps2::ResetCause::kWatchdog ? protocol::FaultCode::kWatchdogReset : protocol::FaultCode::kHardFault;
  fw::JointAppConfig c;
  if (!fw::JointApp::create(c, g_app)) return 1;
  g_app.latch_boot_fault(latched);
  fw::JointInputs in;
  protocol::HeartbeatMsg beat{};
  protocol::JointHealth health{};
  bool heard = false;
  std::uint32_t ticks = 0;
  for (; ticks < 2 * c.heartbeat_ticks && !heard; ++ticks) {
    g_app.tick(nullptr, 0, in, g_out);
    for (int i = 0; i < g_out.frame_count; ++i) {
      heard = heard || protocol::decode_joint_heartbeat(g_out.frames[i], c.joint, beat, health) == protocol::DecodeStatus::kOk;
    }
  }
  Text& t = g_text;
  t << "{\"mode\":\"" << (r.cause == hal::mps2::ResetCause::kWatchdog ? "stall" : "hardfault") << "\",\"cause\":\""
    << (r.cause == hal::mps2::ResetCause::kWatchdog ? "watchdog" : "hard_fault") << "\"";
  t.field("failure_tick", kTicksBeforeFailure).field("fault_tick", r.tick).field("pc", r.pc);
  t.field("motor_torque_raw_at_fault", r.motor_torque_raw).field("brake_at_fault", r.brake).field("resets", r.resets);
  t.field("motor_torque_raw_made_safe", r.safe_torque_raw).field("brake_made_safe", r.safe_brake);
  t.field("heartbeat_heard", heard ? 1u : 0u).field("heartbeat_tick", ticks);
  t.field("heartbeat_state", static_cast<std::uint32_t>(beat.state)).field("heartbeat_fault", static_cast<std::uint32_t>(beat.fault));
  t.field("board_state", static_cast<std::uint32_t>(g_app.state())).field("board_fault", static_cast<std::uint32_t>(g_app.fault()));
  t << "}\n";
  t.flush();
  return heard && beat.fault == latched && g_app.state() == protocol::JointState::kFault ? 0 : 1;
}

int fail_background(bool stall) {
  if (!enable_and_run(kTicksBeforeFailure)) {
    hal::mps2::semihost_write0("{\"error\":\"the board did not run enabled\"}\n");
    return 1;
  }
  if (stall) {
    for (;;) __asm__ volatile("nop");  // the background hangs: nobody decodes, nobody feeds the watchdog
  }
  __asm__ volatile("udf #0");  // an undefined instruction: UsageFault, escalated to HardFault
  return 1;
}

int rx_overflow() {
  if (!enable_and_run(6)) return 1;
  const std::uint32_t dropped_before = g_app.frames_dropped();
  // 16 frames, 60 timer counts apart, while the background is busy for most of a tick.
  for (int i = 0; i < hal::mps2::kMailboxFrames; ++i) {
    g_node_frames[i] = next_command();
    g_delays[i] = 40 + 60 * static_cast<std::uint32_t>(i);
  }
  const std::uint32_t at = hal::mps2::runtime_ticks();
  hal::mps2::runtime_schedule(g_node_frames, g_delays, hal::mps2::kMailboxFrames, g_app.joint());
  while (!hal::mps2::runtime_all_delivered()) {
  }
  const std::uint32_t overflows = g_app.channels().rx.overflows();
  // The background again: it drains the ring and its heartbeat carries the loss.
  fw::JointAppConfig c;
  protocol::HeartbeatMsg beat{};
  protocol::JointHealth health{};
  bool heard = false;
  for (std::uint32_t seen = hal::mps2::runtime_ticks(); !heard && seen < at + 2 * c.heartbeat_ticks;) {
    while (hal::mps2::runtime_ticks() == seen) {
      g_app.background_receive();
      hal::mps2::runtime_feed_watchdog();
    }
    seen = hal::mps2::runtime_ticks();
    g_app.background_after_tick();
    fw::TxQueue& tx = g_app.transmit_queue();
    for (int i = 0; i < tx.size(); ++i) {
      heard = heard || protocol::decode_joint_heartbeat(tx.at(i), c.joint, beat, health) == protocol::DecodeStatus::kOk;
    }
    tx.clear();
  }
  hal::mps2::runtime_stop();
  Text& t = g_text;
  t << "{\"mode\":\"rx-overflow\"";
  t.field("frames_sent", static_cast<std::uint32_t>(hal::mps2::kMailboxFrames)).field("ring_capacity", fw::BoardChannels::kRxFrames);
  t.field("ring_overflows", overflows).field("frames_dropped_before", dropped_before).field("frames_dropped", g_app.frames_dropped());
  t.field("heartbeat_heard", heard ? 1u : 0u).field("heartbeat_frames_dropped", health.frames_dropped);
  t.field("state", static_cast<std::uint32_t>(g_app.state()));
  t << "}\n";
  t.flush();
  return heard && overflows > 0 && health.frames_dropped == overflows ? 0 : 1;
}

std::uint8_t g_message[160], g_key[160];  // what a 511-byte command line can carry

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// Hex into out; -1 if not hex or too long.
int from_hex(const char* hex, std::uint8_t* out, int capacity) {
  if (hal::mps2::equal(hex, "-")) return 0;
  int n = 0;
  for (; hex[2 * n] != 0; ++n) {
    const int hi = hex_value(hex[2 * n]), lo = hi < 0 ? -1 : hex_value(hex[2 * n + 1]);
    if (lo < 0 || n >= capacity) return -1;
    out[n] = static_cast<std::uint8_t>(hi << 4 | lo);
  }
  return n;
}

void put_hex(Text& t, const boot::Digest& d) {
  static const char* digits = "0123456789abcdef";
  char text[2 * boot::kSha256Bytes + 1];
  for (std::size_t i = 0; i < boot::kSha256Bytes; ++i) {
    text[2 * i] = digits[d.bytes[i] >> 4];
    text[2 * i + 1] = digits[d.bytes[i] & 15];
  }
  text[2 * boot::kSha256Bytes] = 0;
  t << "\"" << text << "\"";
}

int sha256_mode(const char* message_hex, const char* key_hex) {
  const int key_bytes = from_hex(key_hex, g_key, sizeof g_key);
  boot::Sha256 sha;
  boot::HmacSha256 mac(g_key, key_bytes < 0 ? 0 : static_cast<std::size_t>(key_bytes));
  int message_bytes = 0;
  if (hal::mps2::equal(message_hex, "million-a")) {
    for (std::uint8_t& b : g_message) b = 'a';
    for (int i = 0; i < 1000000 / 100; ++i) {
      sha.add(g_message, 100);
      mac.add(g_message, 100);
    }
    message_bytes = 1000000;
  } else {
    message_bytes = from_hex(message_hex, g_message, sizeof g_message);
    if (message_bytes < 0 || key_bytes < 0) {
      hal::mps2::semihost_write0("{\"error\":\"sha256: message and key in lower-case hex, at most 160 bytes each\"}\n");
      return 2;
    }
    sha.add(g_message, static_cast<std::size_t>(message_bytes));
    mac.add(g_message, static_cast<std::size_t>(message_bytes));
  }
  Text& t = g_text;
  t << "{\"mode\":\"sha256\"";
  t.field("message_bytes", static_cast<std::uint32_t>(message_bytes)).field("key_bytes", static_cast<std::uint32_t>(key_bytes));
  t << ",\"sha256\":";
  put_hex(t, sha.finish());
  t << ",\"hmac\":";
  put_hex(t, mac.finish());
  t << "}\n";
  t.flush();
  return 0;
}

// The config test's progress across its resets (.noinit: the start-up leaves it alone).
struct ConfigTest {
  std::uint32_t magic, phase, cut, boots, old_kept;
};
constexpr std::uint32_t kConfigTestMagic = 0x43464754u;
__attribute__((section(".noinit"))) ConfigTest g_config_test;

bool load_params(const fw::ConfigStore<hal::mps2::ConfigFlash>& store, TorqueLoopParams& out) {
  std::uint8_t record[kJointParamsRecordBytes];
  const auto got = store.load(record, sizeof record);
  return got.found && read_params_record(record, got.bytes, got.format, out).ok();
}

int config_mode() {
  hal::mps2::SsramFlash flash = hal::mps2::config_flash();
  fw::ConfigStore<hal::mps2::ConfigFlash> store(flash, 0);
  ConfigTest& s = g_config_test;
  if (s.magic != kConfigTestMagic) s = {kConfigTestMagic, 0, 0, 0, 0};
  ++s.boots;
  TorqueLoopParams old_set, new_set, loaded;
  old_set.damping_Nms_per_rad = 27.0;
  new_set.damping_Nms_per_rad = 31.0;
  static std::uint8_t old_record[kJointParamsRecordBytes], new_record[kJointParamsRecordBytes];
  write_params_record(old_set, old_record);
  write_params_record(new_set, new_record);
  auto fail = [&](const char* why) {
    s.magic = 0;
    Text& t = g_text;
    t << "{\"mode\":\"config\",\"error\":\"" << why << "\"";
    t.field("phase", s.phase).field("cut", s.cut).field("boots", s.boots);
    t << "}\n";
    t.flush();
    return 1;
  };
  if (s.phase == 0) {  // the first boot: no record yet, then the old one saved
    if (load_params(store, loaded)) return fail("a record before any was saved");
    for (std::uint32_t i = 0; i < flash.size_bytes(); i += flash.page_bytes()) (void)flash.erase_page(i);
    if (store.save(old_record, sizeof old_record, kJointParamsRecordFormat) != hal::FlashStatus::kOk) return fail("the first save failed");
    s.phase = 1;
    hal::mps2::system_reset();
  }
  if (s.phase == 1) {  // the old record after each cut; then the new save, cut after s.cut operations
    if (!load_params(store, loaded) || loaded.damping_Nms_per_rad != old_set.damping_Nms_per_rad) return fail("the old record is gone");
    if (s.cut > 0) ++s.old_kept;
    if (store.begin_save(new_record, sizeof new_record, kJointParamsRecordFormat) != hal::FlashStatus::kOk) return fail("begin_save");
    for (std::uint32_t k = 0; k < s.cut && store.saving(); ++k) {
      if (store.step() != hal::FlashStatus::kOk) return fail("a step failed");
    }
    if (!store.saving()) s.phase = 2;  // the save completed: every cut point has been tried
    ++s.cut;
    hal::mps2::system_reset();  // the power is lost here
  }
  if (!load_params(store, loaded) || loaded.damping_Nms_per_rad != new_set.damping_Nms_per_rad) return fail("the new record did not load");
  Text& t = g_text;
  t << "{\"mode\":\"config\"";
  t.field("boots", s.boots).field("cut_points", s.cut - 1).field("old_kept", s.old_kept).field("new_loaded", 1u);
  t << "}\n";
  t.flush();
  s.magic = 0;
  return 0;
}

}  // namespace

int main() {
  const hal::mps2::FaultRecord record = hal::mps2::take_fault_record();
  if (record.cause != hal::mps2::ResetCause::kPowerOn) return report_reset(record);
  char* words[4] = {};
  const int length = hal::mps2::semihost_cmdline(g_cmdline, sizeof g_cmdline);
  if (length < 0) {
    hal::mps2::semihost_write0("{\"error\":\"the semihosting command line is missing or longer than 511 bytes\"}\n");
    return 2;
  }
  const int count = hal::mps2::split(g_cmdline, words, 4);
  using hal::mps2::equal;
  if (count <= 1 || equal(words[1], "budget")) return budget();
  if (equal(words[1], "stall")) return fail_background(true);
  if (equal(words[1], "hardfault")) return fail_background(false);
  if (equal(words[1], "rx-overflow")) return rx_overflow();
  if (equal(words[1], "sha256") && count == 4) return sha256_mode(words[2], words[3]);
  if (equal(words[1], "config")) return config_mode();
  hal::mps2::semihost_write0("usage: joint-board-mps2-test.elf budget | stall | hardfault | rx-overflow | config | sha256 MESSAGE KEY\n");
  return 2;
}
