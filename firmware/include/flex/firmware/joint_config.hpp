// A joint board's configuration: its joint, its parameter set at boot (the torque loop, the limits
// and the sensor checks: TorqueLoopParams), its periods. Validated by JointApp::create; sent to
// the M4 image by board_io's config record.
#pragma once

#include <cstdint>

#include "flex/common/joint_params.hpp"
#include "flex/firmware/torque_formats.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::fw {

class ParamsStorage;  // params_storage.hpp

// What the board reports about itself (protocol::InfoPage), filled by its platform: the hardware
// (boot::HardwareType), the versions as boot::image_version, the 96-bit unique id.
struct BoardIdentity {
  std::uint32_t hardware = 0;
  std::uint32_t firmware_version = 0, build_id = 0, bootloader_version = 0;
  std::uint32_t unique_id[3] = {};
};
// A board without a unique-id register of its own (QEMU's, a simulated one): its unique id is a
// tag naming the platform and its joint number.
constexpr BoardIdentity numbered_identity(std::uint32_t hardware, std::uint32_t firmware_version, std::uint32_t tag, int joint) {
  BoardIdentity id;
  id.hardware = hardware;
  id.firmware_version = firmware_version;
  id.unique_id[0] = tag;
  id.unique_id[1] = static_cast<std::uint32_t>(joint);
  return id;
}

struct JointAppConfig {
  int joint = 1;          // 1 ... protocol::kMaxJoints
  bool classic = false;   // classic CAN 2.0 frames instead of CAN FD
  TorqueLoopParams params{};  // the parameter set at boot (validated by JointApp::create)
  // Periods and timeouts in ticks of the torque loop.
  std::uint32_t state_period_ticks = 3;     // one state frame per node cycle (3 kHz / 1 kHz)
  std::uint32_t watchdog_ticks = 9;         // 3 ms: three node cycles at 1 kHz (issue: at most 5 ms)
  std::uint32_t brake_engage_ticks = 60;    // 20 ms: a spring-applied holding brake's engage time (estimate)
  std::uint32_t heartbeat_ticks = 300;      // 100 ms
  std::uint32_t state_phase_ticks = 0;      // the state goes out when ticks % state_period_ticks == this
  std::int32_t max_counter_gap = 2;         // frames a stream may lose in a row
  std::int32_t counter_sync_frames = 2;     // in-order frames after a counter jump before a stream is trusted again
  BoardIdentity identity{};
  ParamsStorage* storage = nullptr;  // where a save goes (the platform's, outliving the app); null: saves refused
};

// The configuration's whole-number settings, one list per type: its name, its member, its least
// allowed value. JointApp::create checks them and board_io's config record carries them from these
// lists (a setting added here is checked and carried; test_joint_app_safety walks every entry).
template <typename T>
struct Setting {
  const char* name;
  T JointAppConfig::*member;
  T least;
};
using TickSetting = Setting<std::uint32_t>;
using CounterSetting = Setting<std::int32_t>;
inline constexpr TickSetting kTickSettings[] = {
    {"state_period_ticks", &JointAppConfig::state_period_ticks, 1},
    {"watchdog_ticks", &JointAppConfig::watchdog_ticks, 1},
    {"brake_engage_ticks", &JointAppConfig::brake_engage_ticks, 0},
    {"heartbeat_ticks", &JointAppConfig::heartbeat_ticks, 1},
    {"state_phase_ticks", &JointAppConfig::state_phase_ticks, 0},  // reduced modulo the period
};
inline constexpr CounterSetting kCounterSettings[] = {
    {"max_counter_gap", &JointAppConfig::max_counter_gap, 0},
    {"counter_sync_frames", &JointAppConfig::counter_sync_frames, 1},
};

inline constexpr int kTickSettingCount = static_cast<int>(sizeof kTickSettings / sizeof kTickSettings[0]);
inline constexpr int kCounterSettingCount = static_cast<int>(sizeof kCounterSettings / sizeof kCounterSettings[0]);

// A configuration's numbers as flat tables in the lists' orders (kTorqueLoopFields, kTickSettings,
// kCounterSettings): the form a generated header gives a board image its defaults in
// (flexctl board-config --format cpp).
struct ConfigTables {
  double params[kTorqueLoopFieldCount];
  std::uint32_t ticks[kTickSettingCount];
  std::int32_t counters[kCounterSettingCount];
  bool classic;
};
// Sets c's parameter set, periods, counters and frame format from t (joint, identity and storage
// stay).
constexpr void apply(const ConfigTables& t, JointAppConfig& c) {
  for (int i = 0; i < kTorqueLoopFieldCount; ++i) c.params.*kTorqueLoopFields[i].member = t.params[i];
  for (int i = 0; i < kTickSettingCount; ++i) c.*kTickSettings[i].member = t.ticks[i];
  for (int i = 0; i < kCounterSettingCount; ++i) c.*kCounterSettings[i].member = t.counters[i];
  c.classic = t.classic;
}

// The ticks that send a state frame (the control interrupt samples for it, the background encodes it).
constexpr bool state_due(std::uint32_t tick, std::uint32_t period_ticks, std::uint32_t phase_ticks) {
  return tick % period_ticks == phase_ticks % period_ticks;
}

}  // namespace flex::fw
