#include "flex/trace/scope.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "flex/firmware/torque_loop.hpp"
#include "flex/io/atomic_file.hpp"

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

ScopeCapture read_scope_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the scope capture " + path);
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": not JSON: " + e.what());
  }
  const auto fail = [&](const std::string& what) -> ScopeCapture { throw std::runtime_error(path + ": " + what); };
  if (!j.is_object() || j.value("format", "") != "flexjoint-scope-1") return fail("not a flexjoint-scope-1 capture (\"format\")");
  ScopeCapture c;
  try {
    c.joint = j.at("joint").get<int>();
    c.trigger = j.value("trigger", "now");
    const auto& e = j.at("estimator");
    c.header.previous_tau_raw = e.at("previous_tau_raw").get<std::int32_t>();
    c.header.tau_dot_raw = e.at("tau_dot_raw").get<std::int32_t>();
    c.header.has_previous = e.at("has_previous").get<bool>();
    for (const auto& r : j.at("records")) {
      if (!r.is_array() || r.size() != 3) return fail("every record is [tau_raw, u_raw, tau_m_raw]");
      c.records.push_back({r[0].get<std::int32_t>(), r[1].get<std::int32_t>(), r[2].get<std::int32_t>()});
    }
  } catch (const nlohmann::json::exception& e) {
    return fail(std::string("missing or wrong key: ") + e.what());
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
