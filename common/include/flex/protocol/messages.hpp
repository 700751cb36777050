// The protocol's frames: identifiers, layouts, enums (protocol version 1.3; the DBC is
// common/protocol/flexjoint.dbc, README "CAN protocol").
//
// Identifiers (11 bit; lower wins arbitration):
//   0x002        control      node -> joints   enable / disable / reset / stop (one joint or all)
//   0x003        board query  node -> joints   ask one joint or all for a page of board info
//   0x010 + j    emergency    joint j -> node  fault entered (code, state)
//   0x020        command      node -> joints   u of every joint, mode, counter (FD, 20 bytes)
//   0x021-0x023  command part node -> joints   classic CAN: u of joints 1-3, 4-6, 7
//   0x100 + j    state        joint j -> node  theta, theta', tau, state, fault, counter (FD, 12 bytes)
//   0x110 + j    state A      joint j -> node  classic CAN: theta, theta', counter
//   0x120 + j    state B      joint j -> node  classic CAN: tau, state, fault, counter
//   0x5A0 + j    scope status joint j -> node  capture phase, ticks captured, the estimator at its start (FD)
//   0x5C0 + j    scope data   joint j -> node  4 captured ticks: tau, u, tau_m raw (FD, 64 bytes)
//   0x580 + j    param ack    joint j -> node  staged / applied / refused, with the reason
//   0x600 + j    param write  node -> joint j  stage one value, commit the staged set, abort, or save
//   0x680 + j    board info   joint j -> node  one page: identity, configuration CRC, stream counters, a parameter
//   0x660 + j    boot status  joint j -> node  the bootloader's phase, its detail, the bytes received (firmware update)
//   0x6C0 + j    boot command node -> joint j  firmware update: begin, end, abort, start, status
//   0x6E0        boot data    node -> joints   56 bytes of an image at an offset, to every board updating (FD)
//   0x640 + j    scope request node -> joint j arm a capture (ticks, trigger), upload it, or abort
//   0x700        heartbeat    node -> joints   protocol version, node state, counter
//   0x700 + j    heartbeat    joint j -> node  protocol version, state, fault, counter, frames dropped
// Joints are numbered 1 ... kMaxJoints.
//
// Wire formats (two's complement, powers of two so that they map to the boards' fixed point by
// shifts): theta Q3.20 in 24 bits (+-8 rad, 0.95 urad), theta' Q8.15 in 24 bits (+-256 rad/s,
// 31 urad/s), tau and u Q9.6 in 16 bits (+-512 Nm, 0.0156 Nm: about the torque sensors' LSB).
#pragma once

#include <cstdint>

#include "flex/protocol/layout.hpp"

namespace flex::protocol {

inline constexpr std::uint8_t kVersionMajor = 1;
// 1.1: the joint heartbeat carries frames_dropped (8 bytes); 1.2: faults watchdog_reset, hard_fault;
// 1.3: board query and board info, the parameter save
inline constexpr std::uint8_t kVersionMinor = 4;
inline constexpr int kMaxJoints = 7;  // one FD command frame carries u of 7 joints

// Fractional bits of the wire formats.
inline constexpr int kThetaFrac = 20, kThetaDotFrac = 15, kTorqueFrac = 6;

enum class JointState : std::uint8_t { kBoot = 0, kReady = 1, kEnabled = 2, kSafeStop = 3, kFault = 4 };
enum class Mode : std::uint8_t { kTorque = 1, kDamp = 2 };  // apply u; or local motor damping
// kStop: the node orders a safe stop (it lost a joint, or its own law failed): fault kNodeRequest.
enum class ControlCommand : std::uint8_t { kEnable = 1, kDisable = 2, kReset = 3, kStop = 4 };
enum class ParamOp : std::uint8_t { kStage = 0, kCommit = 1, kAbort = 2 };
// Param ack status: 0 staged, 1 applied, 2 aborted, then refusals (>= 16: ParamStatus + 16).
enum class AckStatus : std::uint8_t {
  kStaged = 0, kApplied = 1, kAborted = 2, kUnknownParam = 3, kNotWhileEnabled = 4, kNothingStaged = 5,
  kSaved = 6,         // the active set is in the board's flash (the answer to a save)
  kSaveFailed = 7,    // the flash refused (the previous saved set stands)
  kNoStorage = 8,     // this board keeps no configuration (a save is refused)
  kInvalidBase = 16  // + the ParamStatus code of the rejected set (flex/common/joint_params.hpp)
};
// A save: a commit of parameter kSaveParam with the value kSaveValue ("save" in ASCII,
// little-endian, as CANopen's store-parameters object 1010h asks for it): no stray commit saves.
inline constexpr std::uint8_t kSaveParam = 63;
inline constexpr std::uint32_t kSaveValue = 0x65766173u;
// Board info pages (the board query asks for one; the board answers with it, known or not).
// Versions as boot::image_version (major << 24 | minor << 16 | patch); the unique id is 96 bits in
// three pages, least significant first; the stream counters page holds the last counter the board
// accepted on its control (bits 0-7), parameter (8-15) and scope (16-23) streams, with bit 24 + k
// set when stream k is synchronized: a sender that resumes a stream (a second flexctl run)
// continues it there instead of being refused as stale. Parameter pages: the active set's field
// (kParamPageBase + TorqueLoopField) as IEEE-754 binary32 bits.
enum class InfoPage : std::uint8_t {
  kHardware = 0, kFirmwareVersion = 1, kBuildId = 2, kBootloaderVersion = 3, kConfigCrc = 4,
  kUniqueId0 = 5, kUniqueId1 = 6, kUniqueId2 = 7, kStreamCounters = 8,
  kParamBase = 32,  // + TorqueLoopField (1 ... 63)
};
inline constexpr std::uint8_t kMaxInfoPage = 127;
// Firmware update (firmware/updater.hpp): the node begins an update on each board (the image's
// size), sends the image once to all of them (boot data, multicast: a board takes the frame at the
// offset it expects and ignores the others), ends it on each (its CRC-32P4: the transfer check),
// and starts the new image where it verified. Every command is answered with the boot status.
enum class BootOp : std::uint8_t { kBegin = 1, kEnd = 2, kAbort = 3, kStart = 4, kStatus = 5 };
enum class BootPhase : std::uint8_t {
  kIdle = 0,       // in the bootloader, nothing under way
  kErasing = 1,    // the target slot being erased (one page a pass)
  kReceiving = 2,  // taking boot data; `received` says up to where
  kVerified = 3,   // the image is whole, checked (CRC, hardware, tag) and its header written: kStart boots it
  kRefused = 4,    // the image failed a check (detail: boot::ImageCheck) or the transfer's CRC (detail 0xFF)
  kFailed = 5,     // the flash refused (detail: hal::FlashStatus), or a command out of order (detail 0xFE)
  kApplication = 6,  // the application answers: detail 1, it resets into its bootloader (a begin while the
                     // motor is off and the brake holds); detail 0, refused (enabled, stopping or in fault)
};
inline constexpr int kBootDataBytes = 56;  // per boot data frame (7 double words of flash)
// Per classic boot data frame: 8 bytes less the frame's index (2) and its CRC-8; the index times
// this is the offset, so an image of up to 65536 x 5 bytes (320 KiB) is addressed.
inline constexpr int kBootDataClassicBytes = 5;
inline constexpr std::uint8_t kBootDetailTransferCrc = 0xFF;  // kRefused: the end's CRC is not what arrived
inline constexpr std::uint8_t kBootDetailOutOfOrder = 0xFE;   // kFailed: a command the phase does not take

// The counter a sender continues a board's parameter stream with, from its stream counters page
// (InfoPage::kStreamCounters): the one after the last accepted, or any (0) if none was yet.
constexpr std::uint8_t next_param_counter(std::uint32_t stream_counters_page) {
  const bool synced = ((stream_counters_page >> 25) & 1u) != 0;  // bit 24 + 1: the parameter stream
  return synced ? static_cast<std::uint8_t>(((stream_counters_page >> 8) & 0xFFu) + 1) : std::uint8_t{0};
}
// The scope: a capture of the torque loop's ticks on a trigger, uploaded while the board is not
// enabled (flex/firmware/joint_app.hpp).
inline constexpr int kScopeCapacity = 256;  // ticks a board holds (85 ms at 3 kHz; 3 KiB of RAM)
inline constexpr int kScopeRecordsPerFrame = 4;
enum class ScopeOp : std::uint8_t { kArm = 1, kUpload = 2, kAbort = 3 };
enum class ScopeTrigger : std::uint8_t { kNow = 0, kEnable = 1, kSafeStop = 2 };
// Capture phase; kRefusedEnabled: an upload asked for while enabled (retry once disabled).
enum class ScopePhase : std::uint8_t { kIdle = 0, kArmed = 1, kCapturing = 2, kComplete = 3, kUploading = 4, kRefusedEnabled = 5 };
// Why a joint faulted (5 bits; latched until a reset).
enum class FaultCode : std::uint8_t {
  kNone = 0, kCommandTimeout = 1, kVersionMismatch = 2, kTorqueSensor = 3, kEncoder = 4, kOverSpeed = 5,
  kBusOff = 6, kNodeRequest = 7, kParameters = 8, kInternal = 9,
  kWatchdogReset = 10,  // the board reset by its hardware watchdog (a stalled background), latched at boot
  kHardFault = 11,      // the board reset after a processor fault, latched at boot
};
inline constexpr std::uint8_t kMaxFaultCode = static_cast<std::uint8_t>(FaultCode::kHardFault);

// Layout table indices of the signals, per frame.
namespace command { enum : std::uint8_t { kCounter, kMode, kU1 }; }
namespace command_part { enum : std::uint8_t { kCounter, kMode, kUa, kUb, kUc }; }
namespace state { enum : std::uint8_t { kTheta, kThetaDot, kTau, kState, kFault, kCounter }; }
namespace state_a { enum : std::uint8_t { kTheta, kThetaDot, kCounter }; }
namespace state_b { enum : std::uint8_t { kTau, kState, kFault, kCounter }; }
namespace control { enum : std::uint8_t { kTarget, kCommand, kCounter }; }
namespace emergency { enum : std::uint8_t { kFault, kState, kCounter }; }
namespace param_write { enum : std::uint8_t { kParam, kOp, kValue, kCounter }; }
namespace scope_request { enum : std::uint8_t { kOp, kTicks, kTrigger, kCounter }; }
namespace scope_status { enum : std::uint8_t { kPhase, kCaptured, kCounter, kPreviousTau, kTauDot, kHasPrevious }; }
namespace scope_data { enum : std::uint8_t { kIndex, kCounter, kRecord0 }; }  // then tau, u, tau_m per record
namespace param_ack { enum : std::uint8_t { kParam, kOp, kStatus, kCounter }; }
namespace board_query { enum : std::uint8_t { kTarget, kPage, kCounter }; }
namespace boot_command { enum : std::uint8_t { kOp, kValue, kCounter }; }
namespace boot_status { enum : std::uint8_t { kPhase, kDetail, kReceived, kCounter }; }
namespace boot_data { enum : std::uint8_t { kOffset, kCounter, kWord0 }; }  // then 13 more words
namespace boot_data_classic { enum : std::uint8_t { kIndex, kByte0 }; }  // then 4 more bytes
namespace board_info { enum : std::uint8_t { kPage, kKnown, kValue, kCounter }; }
namespace node_heartbeat { enum : std::uint8_t { kMajor, kMinor, kNodeState, kCounter }; }
namespace joint_heartbeat { enum : std::uint8_t { kMajor, kMinor, kState, kFault, kCounter, kFramesDropped }; }

namespace detail {
inline constexpr std::int32_t kI16Min = -32768, kI16Max = 32767, kI24Min = -8388608, kI24Max = 8388607;
inline constexpr std::int32_t kI32Min = -2147483647 - 1, kI32Max = 2147483647;
constexpr Signal u8(const char* n, std::uint16_t bit, std::int32_t lo = 0, std::int32_t hi = 255) {
  return {n, bit, 8, false, 0, lo, hi, ""};
}
constexpr Signal torque16(const char* n, std::uint16_t bit) { return {n, bit, 16, true, kTorqueFrac, kI16Min, kI16Max, "Nm"}; }
}  // namespace detail

using detail::u8;
using detail::torque16;

inline constexpr Layout kCommandLayout{
    "command", 0x020, false, true, 20, Direction::kNodeToJoint, Timing::kCyclic, CrcKind::kCrc32P4, 16, command::kCounter, 9,
    {u8("counter", 0), u8("mode", 8, 1, 2), torque16("u_1", 16), torque16("u_2", 32), torque16("u_3", 48),
     torque16("u_4", 64), torque16("u_5", 80), torque16("u_6", 96), torque16("u_7", 112)}};

// Classic CAN: three frames (0x021, 0x022, 0x023 as joint-group 1, 2, 3), a 4-bit counter.
inline constexpr Layout kCommandPartLayout{
    "command_part", 0x020, true, false, 8, Direction::kNodeToJoint, Timing::kCyclic, CrcKind::kCrc8J1850, 7,
    command_part::kCounter, 5,
    {{"counter", 0, 4, false, 0, 0, 15, ""}, {"mode", 4, 4, false, 0, 1, 2, ""}, torque16("u_a", 8), torque16("u_b", 24),
     torque16("u_c", 40)}};

inline constexpr Layout kStateLayout{
    "state", 0x100, true, true, 12, Direction::kJointToNode, Timing::kCyclic, CrcKind::kCrc16Ccitt, 10, state::kCounter, 6,
    {{"theta", 0, 24, true, kThetaFrac, detail::kI24Min, detail::kI24Max, "rad"},
     {"theta_dot", 24, 24, true, kThetaDotFrac, detail::kI24Min, detail::kI24Max, "rad/s"},
     torque16("tau", 48),
     {"state", 64, 3, false, 0, 0, 4, ""},
     {"fault", 67, 5, false, 0, 0, kMaxFaultCode, ""},
     u8("counter", 72)}};

inline constexpr Layout kStateALayout{
    "state_a", 0x110, true, false, 8, Direction::kJointToNode, Timing::kCyclic, CrcKind::kCrc8J1850, 7, state_a::kCounter, 3,
    {{"theta", 0, 24, true, kThetaFrac, detail::kI24Min, detail::kI24Max, "rad"},
     {"theta_dot", 24, 24, true, kThetaDotFrac, detail::kI24Min, detail::kI24Max, "rad/s"},
     u8("counter", 48)}};

inline constexpr Layout kStateBLayout{
    "state_b", 0x120, true, false, 5, Direction::kJointToNode, Timing::kCyclic, CrcKind::kCrc8J1850, 4, state_b::kCounter, 4,
    {torque16("tau", 0), {"state", 16, 3, false, 0, 0, 4, ""}, {"fault", 19, 5, false, 0, 0, kMaxFaultCode, ""}, u8("counter", 24)}};

inline constexpr Layout kControlLayout{
    "control", 0x002, false, false, 5, Direction::kNodeToJoint, Timing::kSporadic, CrcKind::kCrc16Ccitt, 3,
    control::kCounter, 3, {u8("target", 0, 0, kMaxJoints), u8("command", 8, 1, 4), u8("counter", 16)}};

inline constexpr Layout kEmergencyLayout{
    "emergency", 0x010, true, false, 5, Direction::kJointToNode, Timing::kSporadic, CrcKind::kCrc16Ccitt, 3,
    emergency::kCounter, 3, {u8("fault", 0, 1, kMaxFaultCode), u8("state", 8, 0, 4), u8("counter", 16)}};

inline constexpr Layout kParamWriteLayout{
    "param_write", 0x600, true, false, 8, Direction::kNodeToJoint, Timing::kSporadic, CrcKind::kCrc16Ccitt, 6,
    param_write::kCounter, 4,
    {{"param", 0, 6, false, 0, 0, 63, ""}, {"op", 6, 2, false, 0, 0, 2, ""},
     {"value", 8, 32, false, 0, detail::kI32Min, detail::kI32Max, "", true},  // IEEE-754 binary32 bits, SI units
     u8("counter", 40)}};

inline constexpr Layout kParamAckLayout{
    "param_ack", 0x580, true, false, 5, Direction::kJointToNode, Timing::kSporadic, CrcKind::kCrc16Ccitt, 3,
    param_ack::kCounter, 4,
    {{"param", 0, 6, false, 0, 0, 63, ""}, {"op", 6, 2, false, 0, 0, 2, ""}, u8("status", 8), u8("counter", 16)}};

// The query's counter is echoed in the answer (which query it answers) and not checked: a query
// changes nothing on the board, so a replayed one costs one answer; a stale-counter check would
// lock out every new client (each starts its stream anew). Answered only while the board is not
// enabled (offline, like the scope: outside the cyclic schedule's bus budget).
inline constexpr Layout kBoardQueryLayout{
    "board_query", 0x003, false, false, 5, Direction::kNodeToJoint, Timing::kOffline, CrcKind::kCrc16Ccitt, 3,
    board_query::kCounter, 3, {u8("target", 0, 0, kMaxJoints), u8("page", 8, 0, kMaxInfoPage), u8("counter", 16)}};

// known = 0: a page this board does not have (value 0).
inline constexpr Layout kBoardInfoLayout{
    "board_info", 0x680, true, false, 8, Direction::kJointToNode, Timing::kOffline, CrcKind::kCrc16Ccitt, 6,
    board_info::kCounter, 4,
    {{"page", 0, 7, false, 0, 0, kMaxInfoPage, ""}, {"known", 7, 1, false, 0, 0, 1, ""},
     {"value", 8, 32, false, 0, detail::kI32Min, detail::kI32Max, ""}, u8("counter", 40)}};

inline constexpr Layout kBootCommandLayout{
    "boot_command", 0x6C0, true, false, 8, Direction::kNodeToJoint, Timing::kOffline, CrcKind::kCrc16Ccitt, 6,
    boot_command::kCounter, 3, {u8("op", 0, 1, 5), {"value", 8, 32, false, 0, detail::kI32Min, detail::kI32Max, ""}, u8("counter", 40)}};

inline constexpr Layout kBootStatusLayout{
    "boot_status", 0x660, true, false, 8, Direction::kJointToNode, Timing::kOffline, CrcKind::kCrc16Ccitt, 6,
    boot_status::kCounter, 4,
    {u8("phase", 0, 0, 6), u8("detail", 8), {"received", 16, 24, false, 0, 0, 16777215, "byte"}, u8("counter", 40)}};

namespace detail {
constexpr Signal word(const char* n, std::uint16_t bit) { return {n, bit, 32, false, 0, kI32Min, kI32Max, ""}; }
}  // namespace detail

inline constexpr Layout kBootDataLayout{
    "boot_data", 0x6E0, false, true, 64, Direction::kNodeToJoint, Timing::kOffline, CrcKind::kCrc32P4, 60,
    boot_data::kCounter, 16,
    {{"offset", 0, 24, false, 0, 0, 16777215, "byte"}, u8("counter", 24), detail::word("data_0", 32), detail::word("data_1", 64),
     detail::word("data_2", 96), detail::word("data_3", 128), detail::word("data_4", 160), detail::word("data_5", 192),
     detail::word("data_6", 224), detail::word("data_7", 256), detail::word("data_8", 288), detail::word("data_9", 320),
     detail::word("data_10", 352), detail::word("data_11", 384), detail::word("data_12", 416), detail::word("data_13", 448)}};

// The boot data on a classic bus (1.4): the frame's index (offset / kBootDataClassicBytes, which
// also serves as its alive counter: one more per frame of a pass), its CRC-8, 5 image bytes.
inline constexpr Layout kBootDataClassicLayout{
    "boot_data_classic", 0x6E1, false, false, 8, Direction::kNodeToJoint, Timing::kOffline, CrcKind::kCrc8J1850, 2,
    boot_data_classic::kIndex, 6,
    {{"index", 0, 16, false, 0, 0, 65535, "frame"}, u8("data_0", 24), u8("data_1", 32), u8("data_2", 40), u8("data_3", 48),
     u8("data_4", 56)}};

inline constexpr Layout kNodeHeartbeatLayout{
    "node_heartbeat", 0x700, false, false, 6, Direction::kNodeToJoint, Timing::kSporadic, CrcKind::kCrc16Ccitt, 4,
    node_heartbeat::kCounter, 4, {u8("version_major", 0), u8("version_minor", 8), u8("node_state", 16), u8("counter", 24)}};

// frames_dropped: the frames the board could not send since its start (JointApp::frames_dropped()),
// saturated at 65535, never wrapped.
inline constexpr Layout kJointHeartbeatLayout{
    "joint_heartbeat", 0x700, true, false, 8, Direction::kJointToNode, Timing::kSporadic, CrcKind::kCrc16Ccitt, 6,
    joint_heartbeat::kCounter, 6,
    {u8("version_major", 0), u8("version_minor", 8), {"state", 16, 3, false, 0, 0, 4, ""},
     {"fault", 19, 5, false, 0, 0, kMaxFaultCode, ""}, u8("counter", 24), {"frames_dropped", 32, 16, false, 0, 0, 65535, "frame"}}};

// Every layout, for the DBC test, the budget and the receivers.
inline constexpr Layout kScopeRequestLayout{
    "scope_request", 0x640, true, false, 8, Direction::kNodeToJoint, Timing::kSporadic, CrcKind::kCrc16Ccitt, 5,
    scope_request::kCounter, 4,
    {u8("op", 0, 1, 3), {"ticks", 8, 16, false, 0, 1, kScopeCapacity, "tick"}, u8("trigger", 24, 0, 2), u8("counter", 32)}};

inline constexpr Layout kScopeStatusLayout{
    "scope_status", 0x5A0, true, true, 16, Direction::kJointToNode, Timing::kOffline, CrcKind::kCrc16Ccitt, 13,
    scope_status::kCounter, 6,
    {u8("phase", 0, 0, 5), {"captured", 8, 16, false, 0, 0, kScopeCapacity, "tick"}, u8("counter", 24),
     {"previous_tau", 32, 32, true, 21, detail::kI32Min, detail::kI32Max, "Nm"},
     {"tau_dot", 64, 32, true, 14, detail::kI32Min, detail::kI32Max, "Nm/s"}, u8("has_previous", 96, 0, 1)}};

namespace detail {
constexpr Signal i32q(const char* n, std::uint16_t bit, std::int8_t frac, const char* unit) {
  return {n, bit, 32, true, frac, kI32Min, kI32Max, unit};
}
}  // namespace detail

inline constexpr Layout kScopeDataLayout{
    "scope_data", 0x5C0, true, true, 64, Direction::kJointToNode, Timing::kOffline, CrcKind::kCrc32P4, 51,
    scope_data::kCounter, 14,
    {{"index", 0, 16, false, 0, 0, kScopeCapacity - 1, "tick"}, u8("counter", 16),
     detail::i32q("tau_0", 24, 21, "Nm"), detail::i32q("u_0", 56, 21, "Nm"), detail::i32q("tau_m_0", 88, 21, "Nm"),
     detail::i32q("tau_1", 120, 21, "Nm"), detail::i32q("u_1", 152, 21, "Nm"), detail::i32q("tau_m_1", 184, 21, "Nm"),
     detail::i32q("tau_2", 216, 21, "Nm"), detail::i32q("u_2", 248, 21, "Nm"), detail::i32q("tau_m_2", 280, 21, "Nm"),
     detail::i32q("tau_3", 312, 21, "Nm"), detail::i32q("u_3", 344, 21, "Nm"), detail::i32q("tau_m_3", 376, 21, "Nm")}};

inline constexpr const Layout* kAllLayouts[] = {&kControlLayout,  &kEmergencyLayout, &kCommandLayout,   &kCommandPartLayout,   &kStateLayout,         &kStateALayout,
                                                &kStateBLayout,   &kParamAckLayout,  &kParamWriteLayout, &kNodeHeartbeatLayout, &kJointHeartbeatLayout,
                                                &kScopeRequestLayout, &kScopeStatusLayout, &kScopeDataLayout, &kBoardQueryLayout,
                                                &kBoardInfoLayout, &kBootCommandLayout, &kBootStatusLayout, &kBootDataLayout,
                                                &kBootDataClassicLayout};
inline constexpr int kLayoutCount = static_cast<int>(sizeof(kAllLayouts) / sizeof(kAllLayouts[0]));

// How many instances (identifiers) a layout has: per joint, the classic command's 3 groups, or 1.
constexpr int instances(const Layout& l, int joints) {
  if (&l == &kCommandPartLayout) return (joints + 2) / 3;
  return l.per_joint ? joints : 1;
}

// The layout whose identifier range contains id (for joints 1 ... kMaxJoints), and the joint (or
// group) number; nullptr if none.
const Layout* layout_for_id(std::uint32_t id, int& joint);

}  // namespace flex::protocol
