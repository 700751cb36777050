#include "flex/hal/mps2_an386/replay.hpp"

#include "flex/hal/mps2_an386/board.hpp"
#include "flex/hal/file_can_port.hpp"
#include "flex/hal/mps2_an386/console.hpp"
#include "flex/hal/mps2_an386/semihosting.hpp"

namespace flex::hal::mps2 {

namespace {

using fw::board_io::RunStatus;

SemihostingFile g_config, g_sensors, g_can_rx, g_motor, g_can_tx;
hal::FileCanPort<SemihostingFile, SemihostingFile> g_port(g_can_rx, g_can_tx);
protocol::CanFrame g_frames[fw::board_io::kMaxFramesPerTick];
std::uint32_t g_delays[fw::board_io::kMaxFramesPerTick];

bool open(SemihostingFile& file, const char* a, const char* b, OpenMode mode) {
  char path[384];  // the vector's folder is a host path
  return file.open(join(path, sizeof path, a, b), mode);
}

// A 32-bit LCG (Numerical Recipes' constants): the arrival points, reproducible from the seed.
std::uint32_t next_random(std::uint32_t& state) {
  state = state * 1664525u + 1013904223u;
  return state >> 8;
}

// The next tick's sample for the control interrupt and its frames for the receive interrupt, at
// sorted random delays within the first fifth of the tick. 1: loaded; 0: the vector ended; <0: error.
int load_next(std::uint32_t tick_reload, std::uint32_t& random, int joint) {
  std::uint8_t s[fw::board_io::kSensorBytes];
  const int got = g_sensors.read(s, fw::board_io::kSensorBytes);
  if (got == 0) return 0;
  fw::JointInputs in;
  if (got != fw::board_io::kSensorBytes || !fw::board_io::decode_inputs(s, in)) return -1;
  int count = 0;
  if (g_port.receive([&](const protocol::CanFrame& f) { g_frames[count++] = f; }) < 0) return -1;
  runtime_set_sensors(in);
  // The first fifth of the tick: the rest leaves the background its longest pass (a parameter
  // commit's design in software double, about 0.75 tick at 250 M instructions a second) before
  // the next tick, as the host's fixed order assumes; a frame it has not taken by then is counted.
  const std::uint32_t window = tick_reload / 5;
  for (int i = 0; i < count; ++i) {
    const std::uint32_t d = 1 + next_random(random) % window;
    int k = i;  // insertion: the delays increase, equal ones one count apart
    while (k > 0 && g_delays[k - 1] >= d) {
      g_delays[k] = g_delays[k - 1];
      --k;
    }
    g_delays[k] = d;
  }
  for (int i = 1; i < count; ++i) {
    if (g_delays[i] <= g_delays[i - 1]) g_delays[i] = g_delays[i - 1] + 1;
  }
  runtime_schedule(g_frames, g_delays, count, joint);
  return 1;
}

}  // namespace

ReplayResult replay_vector(const char* in, const char* out, std::uint32_t tick_reload, std::uint32_t seed, fw::JointApp& app) {
  ReplayResult r;
  const bool opened = open(g_config, in, "/config.bin", OpenMode::kReadBinary) && open(g_sensors, in, "/sensors.bin", OpenMode::kReadBinary) &&
                      open(g_can_rx, in, "/can_rx.bin", OpenMode::kReadBinary) && open(g_motor, out, "motor.bin", OpenMode::kWriteBinary) &&
                      open(g_can_tx, out, "can_tx.bin", OpenMode::kWriteBinary);
  if (!opened) {
    r.status = RunStatus::kBadConfig;
    return r;
  }
  std::uint8_t record[fw::board_io::kConfigBytes];
  fw::JointAppConfig c;
  if (g_config.read(record, fw::board_io::kConfigBytes) != fw::board_io::kConfigBytes || !fw::board_io::decode_config(record, c)) {
    r.status = RunStatus::kBadConfig;
  } else if (c.identity = board_identity(c.joint); !fw::JointApp::create(c, app)) {
    r.status = RunStatus::kRefusedConfig;
  }
  std::uint32_t random = seed;
  const int first = r.status == RunStatus::kOk ? load_next(tick_reload, random, app.joint()) : 0;
  if (first < 0) r.status = g_port.status() != protocol::FrameStreamStatus::kOk ? fw::board_io::run_status(g_port.status()) : RunStatus::kBadFrame;
  if (first > 0) {
    // Three ticks of watchdog: a background pass takes a fraction of one.
    runtime_start(app, tick_reload, 3 * (tick_reload + 1));
    for (std::uint32_t seen = 0;;) {
      std::uint32_t work = 0;  // this interval's background work, in SysTick counts (the interrupts in it included)
      while (runtime_ticks() == seen) {
        const bool frames = app.channels().rx.size() > 0;
        const std::uint32_t start = counter_now();
        app.background_receive();
        if (frames) work += (start - counter_now()) & 0xFFFFFFu;
        runtime_background_idle();
        runtime_feed_watchdog();
      }
      const std::uint32_t now = runtime_ticks();
      r.ticks_missed += now - seen - 1;
      seen = now;
      const std::uint32_t start = counter_now();
      app.background_after_tick();
      work += (start - counter_now()) & 0xFFFFFFu;
      if (work > r.background_worst_counts) r.background_worst_counts = work;
      std::uint8_t m[fw::board_io::kMotorBytes];
      fw::board_io::encode_motor(runtime_outputs(), app, m);
      if (!g_motor.write(m, fw::board_io::kMotorBytes) || !g_port.end_tick(app.transmit_queue())) {
        r.status = RunStatus::kWriteFailed;
        break;
      }
      ++r.ticks;
      const int next = load_next(tick_reload, random, app.joint());
      if (next <= 0) {
        if (next < 0) r.status = g_port.status() != protocol::FrameStreamStatus::kOk ? fw::board_io::run_status(g_port.status()) : RunStatus::kBadFrame;
        break;
      }
    }
    runtime_stop();
  }
  SemihostingFile* const files[] = {&g_config, &g_sensors, &g_can_rx, &g_motor, &g_can_tx};
  for (SemihostingFile* f : files) f->close();  // flushes the outputs before the exit
  return r;
}

}  // namespace flex::hal::mps2
