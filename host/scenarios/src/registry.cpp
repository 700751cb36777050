#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "flex/io/atomic_file.hpp"
#include "flex/io/input_error.hpp"
#include "flex/scenarios/scenario.hpp"
#include "flex/trace/candump_log.hpp"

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

nlohmann::json run_scenario(const std::string& name, const robot::Robot& robot, const closedloop::ClosedLoopOptions& options,
                            const std::string& out_dir) {
  for (const auto& s : registry()) {
    if (s.name != name) continue;
    // Over CAN, the bus as a listener logs it (candump -L, interface sim0, the simulated time),
    // one log per closed-loop run; kept in memory so that a failing run leaves no folder behind.
    auto logs = std::make_shared<std::vector<std::string>>();
    auto last_t = std::make_shared<double>(0.0);
    closedloop::ClosedLoopOptions run_options = options;
    run_options.bus_monitor = [logs, last_t](const protocol::CanFrame& f, double t_s) {
      if (logs->empty() || t_s < *last_t - 1e-12) logs->emplace_back();  // a new run starts at 0
      *last_t = t_s;
      logs->back() += trace::format_line(trace::from_frame(f, std::llround(t_s * 1e9), "sim0"));
      logs->back() += '\n';
    };
    ScenarioResult result = s.run(robot, run_options);  // a failing run leaves no folder behind
    const LoopStats& st = result.trace.stats();
    result.summary["loop"] = {{"cycles", st.cycles},
                              {"limited_cycles", st.limited_cycles},
                              {"faulted_cycles", st.faulted_cycles},
                              {"max_gravity_iterations", st.max_gravity_iterations}};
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
