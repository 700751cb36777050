#include <algorithm>
#include <filesystem>

#include "flex/io/atomic_file.hpp"
#include "flex/io/input_error.hpp"
#include "flex/scenarios/scenario.hpp"

namespace flex::scenarios {

// The scenarios, each in its own file.
using Scenario = ScenarioResult(const robot::Robot&, const closedloop::ClosedLoopOptions&, const ScenarioContext&);
Scenario free_motion, stiffness_probe, damping_modes, human_interaction, impact, node_silent, joint_silent, faults;

const std::vector<ScenarioInfo>& registry() {
  static const std::vector<ScenarioInfo> list{
      {"stiffness-probe", "static link-side stiffness with and without the correction (27)", stiffness_probe},
      {"human-interaction", "paper V-A: a hand pushes the tip in x and y (Table I, xi = 1)", human_interaction},
      {"impact", "paper V-B: moving down onto a stiff surface (Table II, xi = 0.7)", impact},
      {"free-motion", "released off the set point without external force: V must not increase", free_motion},
      {"damping-modes", "released along each decoupled direction of (37), xi = 0.7 and 1.0", damping_modes},
      {"node-silent", "over CAN: the node goes silent while the arm holds its pose; the boards stop it", node_silent, true},
      {"joint-silent", "over CAN: a joint stops reporting; the node stops every joint within 3 cycles", joint_silent, true},
      {"faults", "the fault-injection table: silent node and joint, corrupted bursts, frame loss, transport delay", faults, true},
  };
  return list;
}

const ScenarioInfo* find_scenario(const std::string& name) {
  for (const auto& s : registry()) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& path, const std::string& text) {
  io::AtomicFile file(path.string());
  file.stream() << text;
  file.commit();
}

nlohmann::json stats_json(const LoopStats& st) {
  return {{"cycles", st.cycles},
          {"limited_cycles", st.limited_cycles},
          {"faulted_cycles", st.faulted_cycles},
          {"max_gravity_iterations", st.max_gravity_iterations}};
}

// A scenario of one unnamed run: its files in the output folder itself, not in runs/NAME/.
bool only_run(const ScenarioResult& result) { return result.runs.size() == 1 && result.runs.front().name.empty(); }

}  // namespace

ScenarioResult simulate_scenario(const std::string& name, const robot::Robot& robot, const closedloop::ClosedLoopOptions& options,
                                 const ScenarioContext& context) {
  const ScenarioInfo* s = find_scenario(name);
  if (s == nullptr) {
    std::string known;
    for (const auto& info : registry()) known += (known.empty() ? "" : ", ") + info.name;
    throw io::InputError("unknown scenario '" + name + "' (known: " + known + ")");
  }
  ScenarioResult result = s->run(robot, options, context);
  LoopStats total;
  for (const Run& run : result.runs) {
    const LoopStats& st = run.trace.stats();
    total.cycles += st.cycles;
    total.limited_cycles += st.limited_cycles;
    total.faulted_cycles += st.faulted_cycles;
    total.max_gravity_iterations = std::max(total.max_gravity_iterations, st.max_gravity_iterations);
  }
  result.summary["loop"] = stats_json(total);
  result.summary["scenario"] = name;
  result.summary["robot"] = {{"config", robot.config.source}, {"name", robot.config.name},
                             {"joints", robot.model.n}, {"node_rate_hz", robot.config.node_rate_hz}, {"joint_rate_hz", robot.config.joint_rate_hz}};
  nlohmann::json can_logs = nlohmann::json::array();
  const bool one_run = only_run(result);
  nlohmann::json index = nlohmann::json::array();
  for (const Run& run : result.runs) {
    if (!one_run && run.name.empty()) throw std::logic_error("scenario " + name + ": a run of several has no name");
    const std::string folder = run_folder(result, run);
    nlohmann::json log, inputs;  // null: not over CAN
    if (!run.can_log.empty()) {
      log = folder + "can.log";
      inputs = folder + trace::kNodeInputsFile;
      can_logs.push_back(log);
    }
    const nlohmann::json fault_at = run.fault_injected_at_s ? nlohmann::json(*run.fault_injected_at_s) : nlohmann::json();
    if (one_run) {
      if (!inputs.is_null()) result.summary["node_inputs"] = inputs;
      result.summary["fault_injected_at_s"] = fault_at;
      break;
    }
    index.push_back({{"name", run.name},
                     {"folder", "runs/" + run.name},
                     {"trace", folder + "trace.csv"},
                     {"can_log", log},
                     {"node_inputs", inputs},
                     {"fault_injected_at_s", fault_at},
                     {"loop", stats_json(run.trace.stats())},
                     {"figures", run.figures}});
  }
  if (!one_run) result.summary["runs"] = index;
  if (!can_logs.empty()) result.summary["can_logs"] = can_logs;
  return result;
}

std::string run_folder(const ScenarioResult& result, const Run& run) { return only_run(result) ? "" : "runs/" + run.name + "/"; }

void write_scenario(const ScenarioResult& result, const std::string& out_dir) {
  const fs::path dir(out_dir);
  fs::create_directories(dir);
  for (const Run& run : result.runs) {
    const std::string folder = run_folder(result, run);
    fs::create_directories(dir / folder);
    run.trace.write_csv((dir / folder / "trace.csv").string());
    if (!run.can_log.empty()) {
      write_text(dir / folder / "can.log", run.can_log);
      write_text(dir / folder / trace::kNodeInputsFile, trace::to_json(run.node_inputs).dump() + "\n");
    }
  }
  write_text(dir / "summary.json", result.summary.dump(2) + "\n");
}

nlohmann::json run_scenario(const std::string& name, const robot::Robot& robot, const closedloop::ClosedLoopOptions& options,
                            const std::string& out_dir, const std::function<void()>& before_writing,
                            const ScenarioContext& context) {
  const ScenarioResult result = simulate_scenario(name, robot, options, context);  // a failing run leaves no folder behind
  if (before_writing) before_writing();
  write_scenario(result, out_dir);
  return result.summary;
}

}  // namespace flex::scenarios
