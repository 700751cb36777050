#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>

#include "flex/io/atomic_file.hpp"
#include "flex/io/input_error.hpp"
#include "flex/scenarios/scenario.hpp"
#include "flex/trace/candump_log.hpp"
#include "flex/trace/sim_log_time.hpp"

namespace flex::scenarios {

ScenarioResult free_motion(const robot::Robot&, const closedloop::ClosedLoopOptions&);
ScenarioResult stiffness_probe(const robot::Robot&, const closedloop::ClosedLoopOptions&);
ScenarioResult damping_modes(const robot::Robot&, const closedloop::ClosedLoopOptions&);
ScenarioResult human_interaction(const robot::Robot&, const closedloop::ClosedLoopOptions&);
ScenarioResult impact(const robot::Robot&, const closedloop::ClosedLoopOptions&);
ScenarioResult node_silent(const robot::Robot&, const closedloop::ClosedLoopOptions&);
ScenarioResult joint_silent(const robot::Robot&, const closedloop::ClosedLoopOptions&);
ScenarioResult faults(const robot::Robot&, const closedloop::ClosedLoopOptions&);

const std::vector<ScenarioInfo>& registry() {
  static const std::vector<ScenarioInfo> list{
      {"stiffness-probe", "static link-side stiffness with and without the correction (27)", stiffness_probe},
      {"human-interaction", "paper V-A: a hand pushes the tip in x and y (Table I, xi = 1)", human_interaction},
      {"impact", "paper V-B: moving down onto a stiff surface (Table II, xi = 0.7)", impact},
      {"free-motion", "released off the set point without external force: V must not increase", free_motion},
      {"damping-modes", "released along each decoupled direction of (37), xi = 0.7 and 1.0", damping_modes},
      {"node-silent", "over CAN: the node goes silent while the arm holds its pose; the boards stop it", node_silent},
      {"joint-silent", "over CAN: a joint stops reporting; the node stops every joint within 3 cycles", joint_silent},
      {"faults", "the fault-injection table: silent node and joint, corrupted bursts, frame loss, transport delay", faults},
  };
  return list;
}

bool written_by_a_run(const std::string& file_name) {
  std::string name = file_name;
  // An atomic writer's temporary: NAME.tmp- and 6 letters or digits (io::AtomicFile).
  const std::size_t tmp = name.rfind(".tmp-");
  if (tmp != std::string::npos && name.size() == tmp + 11 &&
      std::all_of(name.begin() + static_cast<std::ptrdiff_t>(tmp + 5), name.end(), [](unsigned char c) { return std::isalnum(c) != 0; })) {
    name.resize(tmp);
  }
  // Keep in step with the plot script's savefig names (tools/plots/plot_sim.py).
  static const std::set<std::string> kFixed{"trace.csv",          "summary.json",         "can.log",     "overview.png",
                                            "force_position_x.png", "force_position_y.png", "impact_z.png"};
  if (kFixed.count(name) != 0) return true;
  // can_N.log: one log per run of a multi-run scenario.
  return name.size() > 8 && name.starts_with("can_") && name.ends_with(".log") &&
         std::all_of(name.begin() + 4, name.end() - 4, [](unsigned char c) { return std::isdigit(c) != 0; });
}

nlohmann::json run_scenario(const std::string& name, const robot::Robot& robot, const closedloop::ClosedLoopOptions& options,
                            const std::string& out_dir, const std::function<void()>& before_writing) {
  for (const auto& s : registry()) {
    if (s.name != name) continue;
    // Over CAN, the bus as a listener logs it (candump -L, interface sim0, the simulated time in
    // whole microseconds, sim_log_time.hpp), one log per closed-loop run; kept in memory so that a
    // failing run leaves no folder behind.
    auto logs = std::make_shared<std::vector<std::string>>();
    auto last_t = std::make_shared<double>(0.0);
    closedloop::ClosedLoopOptions run_options = options;
    const double joint_rate_hz = robot.config.joint_rate_hz, node_rate_hz = robot.config.node_rate_hz;
    run_options.bus_monitor = [logs, last_t, joint_rate_hz, node_rate_hz](const protocol::CanFrame& f, double t_s) {
      if (logs->empty() || t_s < *last_t - 1e-12) logs->emplace_back();  // a new run starts at 0
      *last_t = t_s;
      const std::int64_t t_ns = trace::sim_log_time_ns(std::llround(t_s * 1e9), joint_rate_hz, node_rate_hz);
      logs->back() += trace::format_line(trace::from_frame(f, t_ns, "sim0"));
      logs->back() += '\n';
    };
    ScenarioResult result = s.run(robot, run_options);  // a failing run leaves no folder behind
    const LoopStats& st = result.trace.stats();
    result.summary["loop"] = {{"cycles", st.cycles},
                              {"limited_cycles", st.limited_cycles},
                              {"faulted_cycles", st.faulted_cycles},
                              {"max_gravity_iterations", st.max_gravity_iterations}};
    if (before_writing) before_writing();
    std::filesystem::create_directories(out_dir);
    result.summary["scenario"] = name;
    result.summary["robot"] = {{"config", robot.config.source}, {"name", robot.config.name},
                               {"node_rate_hz", robot.config.node_rate_hz}, {"joint_rate_hz", robot.config.joint_rate_hz}};
    result.trace.write_csv((std::filesystem::path(out_dir) / "trace.csv").string());
    nlohmann::json can_logs = nlohmann::json::array();
    for (std::size_t k = 0; k < logs->size(); ++k) {
      const std::string file = logs->size() == 1 ? "can.log" : "can_" + std::to_string(k + 1) + ".log";
      io::AtomicFile log((std::filesystem::path(out_dir) / file).string());
      log.stream() << (*logs)[k];
      log.commit();
      can_logs.push_back(file);
    }
    if (!can_logs.empty()) result.summary["can_logs"] = can_logs;
    io::AtomicFile summary((std::filesystem::path(out_dir) / "summary.json").string());
    summary.stream() << result.summary.dump(2) << "\n";
    summary.commit();
    return result.summary;
  }
  std::string known;
  for (const auto& s : registry()) known += (known.empty() ? "" : ", ") + s.name;
  throw io::InputError("unknown scenario '" + name + "' (known: " + known + ")");
}

}  // namespace flex::scenarios
