#include "flex/hal/mps2_an386/runtime.hpp"

#include "flex/firmware/accept_ids.hpp"

#include "flex/hal/mps2_an386/board.hpp"
#include "flex/hal/mps2_an386/cmsdk.hpp"
#include "flex/hal/mps2_an386/fault_record.hpp"

namespace flex::hal::mps2 {

namespace {

fw::JointApp* g_app = nullptr;
fw::JointInputs g_sensors;       // written by the background between ticks, read by the control interrupt
fw::MotorOutputs g_outputs;      // written by the control interrupt
protocol::CanFrame g_mailbox[kMailboxFrames];  // written by the background while nothing is scheduled
std::uint32_t g_delays[kMailboxFrames];
volatile int g_mailbox_count = 0, g_next = 0;
volatile bool g_idle = true;     // the background took every frame (cleared by the receive interrupt)
volatile std::uint32_t g_command_arrival = 0;  // SysTick at the latest command frame's receive interrupt
std::uint32_t g_commands_seen = 0;
RuntimeStats g_stats;  // the handlers' counts; the background polls ticks through a volatile read

std::uint32_t counts_since(std::uint32_t start) { return (start - counter_now()) & 0xFFFFFFu; }

void arm_timer1(std::uint32_t delay) {
  reg(timer::kTimer1 + timer::kCtrl) = 0;
  reg(timer::kTimer1 + timer::kReload) = 0xFFFFFFFFu;  // a write to RELOAD also sets VALUE (DDI 0479C 4.4.2): first
  reg(timer::kTimer1 + timer::kValue) = delay;
  reg(timer::kTimer1 + timer::kCtrl) = timer::kEnable | timer::kInterruptEnable;
}

// Masks the receive interrupt (priority 0x80 and below), not the control interrupt.
void mask_receive() { __asm__ volatile("msr basepri, %0" ::"r"(0x80u) : "memory"); }
void unmask() { __asm__ volatile("msr basepri, %0" ::"r"(0u) : "memory"); }

}  // namespace

void runtime_start(fw::JointApp& app, std::uint32_t tick_reload, std::uint32_t watchdog_counts) {
  g_app = &app;
  g_stats = RuntimeStats{};
  g_commands_seen = app.channels().command.sequence();
  start_counter();
  // Priorities: control above receive above the background (thread mode).
  reg8(nvic::kIpr + timer::kTimer0Irq) = 0x00;
  reg8(nvic::kIpr + timer::kTimer1Irq) = 0x80;
  reg(nvic::kIser0) = (1u << timer::kTimer0Irq) | (1u << timer::kTimer1Irq);
  reg(watchdog::kBase + watchdog::kLock) = watchdog::kUnlockKey;
  reg(watchdog::kBase + watchdog::kLoad) = watchdog_counts;
  reg(watchdog::kBase + watchdog::kControl) = watchdog::kInterruptEnable | watchdog::kResetEnable;
  reg(watchdog::kBase + watchdog::kLock) = 0;
  reg(timer::kTimer0 + timer::kCtrl) = 0;
  reg(timer::kTimer0 + timer::kReload) = tick_reload;  // also sets VALUE
  reg(timer::kTimer0 + timer::kValue) = tick_reload;
  reg(timer::kTimer0 + timer::kCtrl) = timer::kEnable | timer::kInterruptEnable;
}

void runtime_stop() {
  reg(timer::kTimer0 + timer::kCtrl) = 0;
  reg(timer::kTimer1 + timer::kCtrl) = 0;
  reg(nvic::kIcer0) = (1u << timer::kTimer0Irq) | (1u << timer::kTimer1Irq);
  reg(watchdog::kBase + watchdog::kLock) = watchdog::kUnlockKey;
  reg(watchdog::kBase + watchdog::kControl) = 0;
  reg(watchdog::kBase + watchdog::kLock) = 0;
}

// The sample and the outputs are several words: copied with interrupts off (a few instructions),
// so that the control interrupt never reads a half-written sample nor the background half-written outputs.
void runtime_set_sensors(const fw::JointInputs& in) {
  __asm__ volatile("cpsid i" ::: "memory");
  g_sensors = in;
  __asm__ volatile("cpsie i" ::: "memory");
}

// The controller's acceptance filter (a CAN controller's standard-id filters): the frames from the
// node to this joint (fw::accepts); the rest never raise the interrupt. Written out as compares:
// fw::accepts' loop over its list costs 128 bytes more of this image's flash, which it has not;
// the compiler checks the two agree on every identifier and joint.
namespace {

constexpr bool accepts_frame(std::uint32_t id, int joint) {
  using namespace protocol;
  return id == frame_id(kCommandLayout, joint) || id == frame_id(kControlLayout, joint) ||
         id == frame_id(kParamWriteLayout, joint) || id == frame_id(kNodeHeartbeatLayout, joint) ||
         id == frame_id(kScopeRequestLayout, joint) || id == frame_id(kBoardQueryLayout, joint) ||
         id == frame_id(kBootCommandLayout, joint) ||
         (id >= frame_id(kCommandPartLayout, 1) && id <= frame_id(kCommandPartLayout, 3));
}

constexpr bool agrees_with_accept_list() {
  for (int joint = 1; joint <= protocol::kMaxJoints; ++joint) {
    for (std::uint32_t id = 0; id <= 0x7FF; ++id) {
      if (accepts_frame(id, joint) != fw::accepts(id, joint, false)) return false;
    }
  }
  return true;
}
static_assert(agrees_with_accept_list(), "the acceptance filter is not fw::kAcceptList's (a layout from the node added or changed)");

}  // namespace

bool runtime_accepts(const protocol::CanFrame& f, int joint) { return accepts_frame(f.id, joint); }

void runtime_schedule(const protocol::CanFrame* frames, const std::uint32_t* delays, int count, int joint) {
  // The mailbox is rewritten with the receive interrupt masked, its timer stopped and a request it
  // had already raised withdrawn: no interrupt can deliver a half-written frame.
  mask_receive();
  reg(timer::kTimer1 + timer::kCtrl) = 0;
  reg(timer::kTimer1 + timer::kIntStatus) = 1;
  reg(nvic::kIcpr0) = 1u << timer::kTimer1Irq;
  if (g_next < g_mailbox_count) g_stats.frames_never_delivered += static_cast<std::uint32_t>(g_mailbox_count - g_next);
  if (count > kMailboxFrames) {
    g_stats.frames_never_delivered += static_cast<std::uint32_t>(count - kMailboxFrames);
    count = kMailboxFrames;
  }
  int accepted = 0;
  std::uint32_t previous = 0;
  for (int i = 0; i < count; ++i) {
    if (!runtime_accepts(frames[i], joint)) {
      ++g_stats.frames_filtered;
      continue;
    }
    g_mailbox[accepted] = frames[i];
    g_delays[accepted] = delays[i] - previous;
    previous = delays[i];
    ++accepted;
  }
  count = accepted;
  g_next = 0;
  g_mailbox_count = count;
  if (count > 0) {
    g_idle = false;
    arm_timer1(g_delays[0]);
  }
  unmask();
}

bool runtime_all_delivered() { return g_next >= g_mailbox_count; }
std::uint32_t runtime_ticks() { return *static_cast<volatile std::uint32_t*>(&g_stats.ticks); }  // written by the control interrupt
fw::MotorOutputs runtime_outputs() {
  __asm__ volatile("cpsid i" ::: "memory");
  const fw::MotorOutputs out = g_outputs;
  __asm__ volatile("cpsie i" ::: "memory");
  return out;
}
void runtime_feed_watchdog() {
  // Only when the control interrupt has run since the last feed: a stopped tick (a timer or its
  // interrupt off) must end in the NMI too, not only a stalled background.
  static std::uint32_t fed_at = 0;
  const std::uint32_t ticks = runtime_ticks();
  if (ticks == fed_at && ticks != 0) return;
  fed_at = ticks;
  // The lock ignores every other write: unlock, reload (any value), lock.
  reg(watchdog::kBase + watchdog::kLock) = watchdog::kUnlockKey;
  reg(watchdog::kBase + watchdog::kIntClear) = 1;
  reg(watchdog::kBase + watchdog::kLock) = 0;
}
const RuntimeStats& runtime_stats() { return g_stats; }

void runtime_background_idle() {
  mask_receive();  // the check and the flag together, against a frame arriving between them
  if (g_next >= g_mailbox_count && g_app->channels().rx.size() == 0) g_idle = true;
  unmask();
}

}  // namespace flex::hal::mps2

using namespace flex::hal::mps2;

// The control interrupt: the tick's sample in, the board's control work, the outputs out.
extern "C" void TIMER0_Handler() {
  const std::uint32_t start = counter_now();
  reg(timer::kTimer0 + timer::kIntStatus) = 1;
  if (!g_idle) ++g_stats.late_frames;
  const flex::fw::MotorOutputs out = g_app->control_tick(g_sensors);
  g_actuator.motor_torque_raw = out.motor_torque_Nm.raw();
  g_actuator.brake = out.brake ? 1u : 0u;
  g_outputs = out;
  const std::uint32_t taken = g_app->channels().command.sequence();
  if (taken != g_commands_seen) {  // a command reached the loop (the latest one: the slot keeps only it): its latency
    const std::uint32_t latency = (g_command_arrival - start) & 0xFFFFFFu;
    if (latency > g_stats.command_latency_worst_counts) g_stats.command_latency_worst_counts = latency;
  }
  g_commands_seen = taken;
  ++g_stats.ticks;
  g_control_ticks = g_stats.ticks;
  if ((reg(timer::kTimer0 + timer::kIntStatus) & 1u) != 0) ++g_stats.overruns;  // the next tick is already due
  const std::uint32_t took = counts_since(start);
  if (took > g_stats.control_worst_counts) g_stats.control_worst_counts = took;
}

// The CAN receive interrupt: one frame from the controller (the mailbox) into the receive ring.
extern "C" void TIMER1_Handler() {
  const std::uint32_t start = counter_now();
  reg(timer::kTimer1 + timer::kIntStatus) = 1;
  const int k = g_next;
  if (k < g_mailbox_count) {
    g_idle = false;
    g_app->receive(g_mailbox[k]);
    const std::uint32_t id = g_mailbox[k].id;  // the command, or on classic CAN its parts (the last completes it)
    if (id == flex::protocol::frame_id(flex::protocol::kCommandLayout, 1) ||
        (id >= flex::protocol::frame_id(flex::protocol::kCommandPartLayout, 1) && id <= flex::protocol::frame_id(flex::protocol::kCommandPartLayout, 3))) {
      g_command_arrival = start;
    }
    g_next = k + 1;
    ++g_stats.frames_delivered;
  }
  if (g_next < g_mailbox_count) {
    reg(timer::kTimer1 + timer::kCtrl) = 0;
    reg(timer::kTimer1 + timer::kValue) = g_delays[g_next];
    reg(timer::kTimer1 + timer::kCtrl) = timer::kEnable | timer::kInterruptEnable;
  } else {
    reg(timer::kTimer1 + timer::kCtrl) = 0;
  }
  const std::uint32_t took = counts_since(start);
  if (took > g_stats.rx_worst_counts) g_stats.rx_worst_counts = took;
}
