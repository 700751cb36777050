#include "flex/trace/scope.hpp"

#include <algorithm>
#include <climits>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "flex/firmware/torque_loop.hpp"
#include "flex/io/atomic_file.hpp"
#include "flex/io/input_error.hpp"

namespace flex::trace {

bool ScopeAssembler::feed(const protocol::NodeInbox::Message& m) {
  if (m.joint != joint_) return complete();
  if (m.kind == protocol::NodeInbox::Kind::kScopeStatus && m.scope_status.phase == protocol::ScopePhase::kComplete &&
      !started_) {
    started_ = true;  // the upload's header
    capture_.joint = joint_;
    capture_.header = m.scope_status;
    capture_.records.clear();
  } else if (m.kind == protocol::NodeInbox::Kind::kScopeData && started_ && !complete()) {
    if (m.scope_data.index != capture_.records.size()) {
      ++out_of_order_;  // a lost frame: the upload must start over
      started_ = false;
      return false;
    }
    for (int r = 0; r < protocol::kScopeRecordsPerFrame && !complete(); ++r) capture_.records.push_back(m.scope_data.records[r]);
  }
  return complete();
}

void write_scope_file(const std::string& path, const ScopeCapture& c) {
  nlohmann::json records = nlohmann::json::array();
  for (const auto& r : c.records) records.push_back({r.tau_raw, r.u_raw, r.tau_m_raw});
  const nlohmann::json j = {
      {"format", "flexjoint-scope-1"},
      {"joint", c.joint},
      {"ticks", c.records.size()},
      {"trigger", c.trigger},
      {"estimator",
       {{"previous_tau_raw", c.header.previous_tau_raw}, {"tau_dot_raw", c.header.tau_dot_raw}, {"has_previous", c.header.has_previous}}},
      {"formats", {{"tau_raw", "Q10.21 Nm"}, {"u_raw", "Q10.21 Nm"}, {"tau_m_raw", "Q10.21 Nm"}, {"tau_dot_raw", "Q17.14 Nm/s"}}},
      {"records", records}};
  io::AtomicFile out(path);
  out.stream() << j.dump(1) << "\n";
  out.commit();
}

namespace {

// A raw value of the capture: an integer within int32 (a float or a larger number would be
// narrowed by nlohmann's get<>, a double out of range even undefined behaviour).
std::int32_t raw_at(const nlohmann::json& v, const std::string& what) {
  const bool fits = v.is_number_unsigned() ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(INT32_MAX)
                    : v.is_number_integer() ? v.get<std::int64_t>() >= INT32_MIN && v.get<std::int64_t>() <= INT32_MAX
                                            : false;
  if (!fits) throw std::out_of_range("'" + what + "' must be an integer within int32, not " + v.dump());
  return static_cast<std::int32_t>(v.get<std::int64_t>());
}

}  // namespace

ScopeCapture read_scope_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::InputError(path, 0, "cannot open the scope capture for reading");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // The line of the byte where parsing stopped (e.byte is 1-based).
    const auto end = text.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(e.byte, text.size()));
    throw io::InputError(path, 1 + static_cast<int>(std::count(text.begin(), end, '\n')), std::string("not JSON: ") + e.what());
  }
  const auto fail = [&](const std::string& what) -> ScopeCapture { throw io::InputError(path, 0, what); };
  ScopeCapture c;
  try {
    if (!j.is_object() || !j.contains("format") || j["format"] != "flexjoint-scope-1") {
      return fail("not a flexjoint-scope-1 capture (\"format\")");
    }
    c.joint = raw_at(j.at("joint"), "joint");
    if (c.joint < 1 || c.joint > protocol::kMaxJoints) return fail("'joint' must be 1 to " + std::to_string(protocol::kMaxJoints));
    c.trigger = j.value("trigger", "now");
    const auto& e = j.at("estimator");
    c.header.previous_tau_raw = raw_at(e.at("previous_tau_raw"), "estimator.previous_tau_raw");
    c.header.tau_dot_raw = raw_at(e.at("tau_dot_raw"), "estimator.tau_dot_raw");
    c.header.has_previous = e.at("has_previous").get<bool>();
    const auto& records = j.at("records");
    if (!records.is_array()) return fail("'records' must be a list");
    if (records.size() > static_cast<std::size_t>(protocol::kScopeCapacity)) {
      return fail("more records than a board captures (" + std::to_string(protocol::kScopeCapacity) + ")");
    }
    for (const auto& r : records) {
      if (!r.is_array() || r.size() != 3) return fail("every record is [tau_raw, u_raw, tau_m_raw]");
      c.records.push_back({raw_at(r[0], "tau_raw"), raw_at(r[1], "u_raw"), raw_at(r[2], "tau_m_raw")});
    }
  } catch (const nlohmann::json::exception& e) {
    return fail(std::string("missing or wrong key: ") + e.what());
  } catch (const std::out_of_range& e) {
    return fail(e.what());
  }
  if (c.records.empty()) return fail("no records");
  c.header.captured = static_cast<std::uint16_t>(c.records.size());
  return c;
}

ScopeReplayResult replay_scope(const ScopeCapture& c, const TorqueLoopParams& params) {
  fw::TorqueLoopCoefficients coefficients;
  const ParamCheck check = fw::design_torque_loop(params, coefficients);
  if (!check.ok()) throw std::invalid_argument(std::string("replay-scope: the parameters are invalid: ") + key_name(check.field) + ": " +
                                               describe(check.status));
  fw::TorqueLoop loop(coefficients);
  loop.restore_estimator({fw::TorqueQ::from_raw(c.header.previous_tau_raw), fw::TorqueRateQ::from_raw(c.header.tau_dot_raw),
                          c.header.has_previous});
  ScopeReplayResult r;
  for (const auto& rec : c.records) {
    const auto out = loop.step(fw::TorqueQ::from_raw(rec.u_raw), fw::TorqueQ::from_raw(rec.tau_raw));
    if (out.tau_m_Nm.raw() != rec.tau_m_raw) {
      r.first_mismatch = "tick " + std::to_string(r.ticks) + ": recorded tau_m raw " + std::to_string(rec.tau_m_raw) +
                         ", computed " + std::to_string(out.tau_m_Nm.raw());
      return r;
    }
    ++r.ticks;
  }
  r.bit_exact = true;
  return r;
}

}  // namespace flex::trace
