// The names of the protocol's enumerated values (flex/protocol/value_names.hpp): each enum named
// value by value, names unique and DBC-safe, and every enumerated signal's accepted raw range
// named in full.
#include <catch2/catch.hpp>
#include <cstring>
#include <set>
#include <string>

#include "flex/protocol/value_names.hpp"

using namespace flex::protocol;

TEST_CASE("protocol names: every enum value by its name", "[protocol]") {
  CHECK(std::string(state_name(JointState::kBoot)) == "boot");
  CHECK(std::string(state_name(JointState::kReady)) == "ready");
  CHECK(std::string(state_name(JointState::kEnabled)) == "enabled");
  CHECK(std::string(state_name(JointState::kSafeStop)) == "safe_stop");
  CHECK(std::string(state_name(JointState::kFault)) == "fault");
  CHECK(state_name(static_cast<JointState>(5)) == nullptr);
  CHECK(std::string(fault_name(FaultCode::kNone)) == "none");
  CHECK(std::string(fault_name(FaultCode::kCommandTimeout)) == "command_timeout");
  CHECK(std::string(fault_name(FaultCode::kVersionMismatch)) == "version_mismatch");
  CHECK(std::string(fault_name(FaultCode::kTorqueSensor)) == "torque_sensor");
  CHECK(std::string(fault_name(FaultCode::kEncoder)) == "encoder");
  CHECK(std::string(fault_name(FaultCode::kOverSpeed)) == "over_speed");
  CHECK(std::string(fault_name(FaultCode::kBusOff)) == "bus_off");
  CHECK(std::string(fault_name(FaultCode::kNodeRequest)) == "node_request");
  CHECK(std::string(fault_name(FaultCode::kParameters)) == "parameters");
  CHECK(std::string(fault_name(FaultCode::kInternal)) == "internal");
  CHECK(std::string(fault_name(FaultCode::kWatchdogReset)) == "watchdog_reset");
  CHECK(std::string(fault_name(FaultCode::kHardFault)) == "hard_fault");
  CHECK(fault_name(static_cast<FaultCode>(kMaxFaultCode + 1)) == nullptr);
  CHECK(std::string(value_name(kControlCommandNames, static_cast<std::uint8_t>(ControlCommand::kStop))) == "stop");
  CHECK(std::string(value_name(kModeNames, static_cast<std::uint8_t>(Mode::kDamp))) == "damp");
  CHECK(value_name(kModeNames, 0) == nullptr);
}

TEST_CASE("protocol names: unique identifiers per table, every enumerated signal's range named", "[protocol]") {
  for (const SignalValues& s : kSignalValues) {
    const Signal& sig = s.layout->signals[s.signal];
    INFO(s.layout->name << "." << sig.name << " (" << s.values->enum_name << ")");
    CHECK(signal_values(*s.layout, s.signal) == s.values);
    std::set<int> values;
    std::set<std::string> names;
    for (int i = 0; i < s.values->count; ++i) {
      const ValueName& v = s.values->entries[i];
      values.insert(v.value);
      names.insert(v.name);
      for (const char* c = v.name; *c != '\0'; ++c) CHECK(((*c >= 'a' && *c <= 'z') || *c == '_'));  // a DBC string, a JSON value
      CHECK(v.value < (1u << sig.length));
    }
    CHECK(values.size() == static_cast<std::size_t>(s.values->count));
    CHECK(names.size() == static_cast<std::size_t>(s.values->count));
    // A signal with an enum's range (narrower than its bits): each accepted value has a name.
    if (sig.max_raw < static_cast<std::int32_t>((1u << sig.length) - 1)) {
      for (std::int32_t raw = sig.min_raw; raw <= sig.max_raw; ++raw) CHECK(values.count(raw) == 1);
    }
  }
  CHECK(signal_values(kStateLayout, state::kTheta) == nullptr);
  CHECK(signal_values(kStateLayout, state::kState) == &kJointStateNames);
  CHECK(signal_values(kStateBLayout, state_b::kFault) == &kFaultCodeNames);
}
