// The names of the protocol's enumerated signal values: one table per enum of messages.hpp, and
// which signal of which frame carries it. The DBC's VAL_ tables are written from these
// (host/canbus/src/dbc.cpp), and summaries that print a state or fault by name use them, so that
// every name exists once. tests/unit/test_protocol.cpp checks that each table names exactly the
// values its enum declares and its signals accept.
#pragma once

#include <cstdint>

#include "flex/protocol/messages.hpp"

namespace flex::protocol {

struct ValueName {
  std::uint8_t value;
  const char* name;
};

struct ValueTable {
  const char* enum_name;  // the C++ enum (for messages)
  const ValueName* entries;
  int count;
};

namespace detail {
inline constexpr ValueName kJointStateNames[] = {
    {static_cast<std::uint8_t>(JointState::kBoot), "boot"},         {static_cast<std::uint8_t>(JointState::kReady), "ready"},
    {static_cast<std::uint8_t>(JointState::kEnabled), "enabled"},   {static_cast<std::uint8_t>(JointState::kSafeStop), "safe_stop"},
    {static_cast<std::uint8_t>(JointState::kFault), "fault"}};
inline constexpr ValueName kFaultCodeNames[] = {
    {static_cast<std::uint8_t>(FaultCode::kNone), "none"},
    {static_cast<std::uint8_t>(FaultCode::kCommandTimeout), "command_timeout"},
    {static_cast<std::uint8_t>(FaultCode::kVersionMismatch), "version_mismatch"},
    {static_cast<std::uint8_t>(FaultCode::kTorqueSensor), "torque_sensor"},
    {static_cast<std::uint8_t>(FaultCode::kEncoder), "encoder"},
    {static_cast<std::uint8_t>(FaultCode::kOverSpeed), "over_speed"},
    {static_cast<std::uint8_t>(FaultCode::kBusOff), "bus_off"},
    {static_cast<std::uint8_t>(FaultCode::kNodeRequest), "node_request"},
    {static_cast<std::uint8_t>(FaultCode::kParameters), "parameters"},
    {static_cast<std::uint8_t>(FaultCode::kInternal), "internal"},
    {static_cast<std::uint8_t>(FaultCode::kWatchdogReset), "watchdog_reset"},
    {static_cast<std::uint8_t>(FaultCode::kHardFault), "hard_fault"}};
inline constexpr ValueName kControlCommandNames[] = {
    {static_cast<std::uint8_t>(ControlCommand::kEnable), "enable"},
    {static_cast<std::uint8_t>(ControlCommand::kDisable), "disable"},
    {static_cast<std::uint8_t>(ControlCommand::kReset), "reset"},
    {static_cast<std::uint8_t>(ControlCommand::kStop), "stop"}};
inline constexpr ValueName kModeNames[] = {{static_cast<std::uint8_t>(Mode::kTorque), "torque"},
                                           {static_cast<std::uint8_t>(Mode::kDamp), "damp"}};
inline constexpr ValueName kParamOpNames[] = {{static_cast<std::uint8_t>(ParamOp::kStage), "stage"},
                                              {static_cast<std::uint8_t>(ParamOp::kCommit), "commit"},
                                              {static_cast<std::uint8_t>(ParamOp::kAbort), "abort"}};
inline constexpr ValueName kScopeOpNames[] = {{static_cast<std::uint8_t>(ScopeOp::kArm), "arm"},
                                              {static_cast<std::uint8_t>(ScopeOp::kUpload), "upload"},
                                              {static_cast<std::uint8_t>(ScopeOp::kAbort), "abort"}};
inline constexpr ValueName kScopeTriggerNames[] = {{static_cast<std::uint8_t>(ScopeTrigger::kNow), "now"},
                                                   {static_cast<std::uint8_t>(ScopeTrigger::kEnable), "enable"},
                                                   {static_cast<std::uint8_t>(ScopeTrigger::kSafeStop), "safe_stop"}};
inline constexpr ValueName kScopePhaseNames[] = {
    {static_cast<std::uint8_t>(ScopePhase::kIdle), "idle"},           {static_cast<std::uint8_t>(ScopePhase::kArmed), "armed"},
    {static_cast<std::uint8_t>(ScopePhase::kCapturing), "capturing"}, {static_cast<std::uint8_t>(ScopePhase::kComplete), "complete"},
    {static_cast<std::uint8_t>(ScopePhase::kUploading), "uploading"},
    {static_cast<std::uint8_t>(ScopePhase::kRefusedEnabled), "refused_enabled"}};
inline constexpr ValueName kBootOpNames[] = {
    {static_cast<std::uint8_t>(BootOp::kBegin), "begin"}, {static_cast<std::uint8_t>(BootOp::kEnd), "end"},
    {static_cast<std::uint8_t>(BootOp::kAbort), "abort"}, {static_cast<std::uint8_t>(BootOp::kStart), "start"},
    {static_cast<std::uint8_t>(BootOp::kStatus), "status"}};
inline constexpr ValueName kBootPhaseNames[] = {
    {static_cast<std::uint8_t>(BootPhase::kIdle), "idle"},         {static_cast<std::uint8_t>(BootPhase::kErasing), "erasing"},
    {static_cast<std::uint8_t>(BootPhase::kReceiving), "receiving"}, {static_cast<std::uint8_t>(BootPhase::kVerified), "verified"},
    {static_cast<std::uint8_t>(BootPhase::kRefused), "refused"},   {static_cast<std::uint8_t>(BootPhase::kFailed), "failed"},
    {static_cast<std::uint8_t>(BootPhase::kApplication), "application"}};

template <int N>
constexpr ValueTable table(const char* enum_name, const ValueName (&entries)[N]) {
  return {enum_name, entries, N};
}
}  // namespace detail

inline constexpr ValueTable kJointStateNames = detail::table("JointState", detail::kJointStateNames);
inline constexpr ValueTable kFaultCodeNames = detail::table("FaultCode", detail::kFaultCodeNames);
inline constexpr ValueTable kControlCommandNames = detail::table("ControlCommand", detail::kControlCommandNames);
inline constexpr ValueTable kModeNames = detail::table("Mode", detail::kModeNames);
inline constexpr ValueTable kParamOpNames = detail::table("ParamOp", detail::kParamOpNames);
inline constexpr ValueTable kScopeOpNames = detail::table("ScopeOp", detail::kScopeOpNames);
inline constexpr ValueTable kScopeTriggerNames = detail::table("ScopeTrigger", detail::kScopeTriggerNames);
inline constexpr ValueTable kScopePhaseNames = detail::table("ScopePhase", detail::kScopePhaseNames);
inline constexpr ValueTable kBootOpNames = detail::table("BootOp", detail::kBootOpNames);
inline constexpr ValueTable kBootPhaseNames = detail::table("BootPhase", detail::kBootPhaseNames);

// The name of value in table, or nullptr if the table has none.
constexpr const char* value_name(const ValueTable& table, std::uint8_t value) {
  for (int i = 0; i < table.count; ++i) {
    if (table.entries[i].value == value) return table.entries[i].name;
  }
  return nullptr;
}
constexpr const char* state_name(JointState s) { return value_name(kJointStateNames, static_cast<std::uint8_t>(s)); }
constexpr const char* fault_name(FaultCode f) { return value_name(kFaultCodeNames, static_cast<std::uint8_t>(f)); }
constexpr const char* boot_phase_name(BootPhase p) { return value_name(kBootPhaseNames, static_cast<std::uint8_t>(p)); }

// A signal that carries an enum: the frame's layout, the signal's index in it, the names.
struct SignalValues {
  const Layout* layout;
  std::uint8_t signal;
  const ValueTable* values;
};

// Every enumerated signal of the protocol (the node heartbeat's node_state uses JointState's
// ready and enabled for the node's own state).
inline constexpr SignalValues kSignalValues[] = {
    {&kControlLayout, control::kCommand, &kControlCommandNames},
    {&kEmergencyLayout, emergency::kFault, &kFaultCodeNames},
    {&kEmergencyLayout, emergency::kState, &kJointStateNames},
    {&kCommandLayout, command::kMode, &kModeNames},
    {&kCommandPartLayout, command_part::kMode, &kModeNames},
    {&kStateLayout, state::kState, &kJointStateNames},
    {&kStateLayout, state::kFault, &kFaultCodeNames},
    {&kStateBLayout, state_b::kState, &kJointStateNames},
    {&kStateBLayout, state_b::kFault, &kFaultCodeNames},
    {&kParamWriteLayout, param_write::kOp, &kParamOpNames},
    {&kParamAckLayout, param_ack::kOp, &kParamOpNames},
    {&kNodeHeartbeatLayout, node_heartbeat::kNodeState, &kJointStateNames},
    {&kJointHeartbeatLayout, joint_heartbeat::kState, &kJointStateNames},
    {&kJointHeartbeatLayout, joint_heartbeat::kFault, &kFaultCodeNames},
    {&kScopeRequestLayout, scope_request::kOp, &kScopeOpNames},
    {&kScopeRequestLayout, scope_request::kTrigger, &kScopeTriggerNames},
    {&kScopeStatusLayout, scope_status::kPhase, &kScopePhaseNames},
    {&kBootCommandLayout, boot_command::kOp, &kBootOpNames},
    {&kBootStatusLayout, boot_status::kPhase, &kBootPhaseNames}};

// The names of a layout's signal, or nullptr if it carries no enum.
constexpr const ValueTable* signal_values(const Layout& layout, int signal) {
  for (const SignalValues& s : kSignalValues) {
    if (s.layout == &layout && s.signal == signal) return s.values;
  }
  return nullptr;
}

}  // namespace flex::protocol
