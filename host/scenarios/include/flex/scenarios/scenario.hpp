// Scenarios of `flexctl sim`: the paper's experiments (section V) and the checks of the design,
// each a closed-loop run (closed_loop.hpp) that writes a trace and its measured figures.
#pragma once

#include <deque>
#include <filesystem>
#include <functional>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/trace/node_inputs.hpp"

namespace flex::scenarios {

// What the node did over the recorded cycles: limits hit, gbar iterations, faults (the closed
// loop holds its last command after a failed gbar; the summary says so).
struct LoopStats {
  std::size_t cycles = 0, limited_cycles = 0, faulted_cycles = 0;
  int max_gravity_iterations = 0;
};

// Where a scenario writes: the trace rows (one per node cycle) and progress.
class Recorder {
 public:
  explicit Recorder(int n_joints);
  // Appends the closed loop's current state as a trace row, with the external tip force.
  void record(closedloop::ClosedLoop& loop, double energy_J);
  // Writes DIR/trace.csv (atomically).
  void write_csv(const std::string& path) const;
  // Progress line on stderr every few seconds of wall time (runs longer than a few seconds).
  void progress(const std::string& scenario, double t_s, double end_s);
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return data_.size() / columns_.size(); }
  double at(std::size_t row, std::size_t column) const { return data_[row * columns_.size() + column]; }
  std::size_t column(const std::string& name) const;
  const LoopStats& stats() const { return stats_; }

 private:
  LoopStats stats_;
  std::vector<std::string> columns_;
  std::vector<double> data_;
  int n_;
  double last_progress_wall_s_ = 0.0;
  double started_wall_s_ = -1.0;
};

// One closed-loop run of a scenario: its trace, what the bus carried (over CAN: the candump -L
// lines since the boards last powered up, closed_loop.hpp's bus_power_up) and its figures. Its
// options log the bus into it, so it is neither copied nor moved.
struct Run {
  Run(std::string run_name, int n_joints) : name(std::move(run_name)), trace(n_joints) {}
  Run(const Run&) = delete;
  Run& operator=(const Run&) = delete;
  std::string name;  // its folder, runs/NAME, in a scenario of several runs (empty: the only run)
  Recorder trace;
  std::string can_log;
  trace::NodeInputs node_inputs;  // the node's parameters beside can_log (node_inputs.json)
  std::optional<double> fault_injected_at_s;          // when a fault run's log stops replaying bit-exactly
  nlohmann::json figures = nlohmann::json::object();  // what the index of summary.json says of it
  closedloop::ClosedLoopOptions options;              // for its closed loop: logs the bus into can_log
};

struct ScenarioResult {
  explicit ScenarioResult(const robot::Robot& robot);
  nlohmann::json summary;  // the measured figures (scenario-specific keys) and configuration
  std::deque<Run> runs;    // a deque: a run stays where it is while others are added
  // A new run (name: a folder name, unique in the scenario; empty for a scenario's only run) whose
  // closed loop is to use run.options: `options` with the bus logged into run.can_log.
  Run& start_run(const std::string& name, const closedloop::ClosedLoopOptions& options);

 private:
  int n_joints_;
  double joint_rate_hz_, node_rate_hz_;
};

// Where the paper's experiments (human-interaction, impact) take their gains from: empty, the
// paper's tables (their default); otherwise the user gave a robot config or --set controller.*, and
// this names it (the config's controller: section is used).
struct ScenarioContext {
  std::string user_gains;
};

using ScenarioFunction =
    std::function<ScenarioResult(const robot::Robot&, const closedloop::ClosedLoopOptions&, const ScenarioContext&)>;

struct ScenarioInfo {
  std::string name;
  std::string description;
  ScenarioFunction run;
  bool injects_faults = false;  // the node is meant to stop (a fault scenario); otherwise a stop is an error
};

const std::vector<ScenarioInfo>& registry();

// Runs a scenario by name: its runs' traces and logs, and the summary that run_scenario writes
// (the scenario's figures, "loop", "scenario", "robot", and the files' names relative to the
// output folder). Throws io::InputError for an unknown name.
ScenarioResult simulate_scenario(const std::string& name, const robot::Robot& robot, const closedloop::ClosedLoopOptions& options,
                                 const ScenarioContext& context = {});
// The folder of a run relative to the output folder: "" for a scenario's only run, else "runs/NAME/".
std::string run_folder(const ScenarioResult& result, const Run& run);
// Writes a simulated scenario into DIR (created): the layout below.
void write_scenario(const ScenarioResult& result, const std::string& out_dir);

// Runs a scenario by name and writes DIR/trace.csv, DIR/summary.json (and over CAN the logs);
// returns the summary. before_writing, if given, is called once the run succeeded, before DIR is
// created or written (flexctl sim --force clears a previous run's files there).
// A scenario of one run writes DIR/trace.csv and, over CAN, DIR/can.log and DIR/node_inputs.json;
// one of several writes each run into DIR/runs/NAME/ and an index, summary.json's "runs":
// [{"name", "folder", "trace", "can_log", "node_inputs", "fault_injected_at_s", "loop", "figures"}].
nlohmann::json run_scenario(const std::string& name, const robot::Robot& robot, const closedloop::ClosedLoopOptions& options,
                            const std::string& out_dir, const std::function<void()>& before_writing = {},
                            const ScenarioContext& context = {});

// The registry's entry of a scenario, or nullptr.
const ScenarioInfo* find_scenario(const std::string& name);

// A file name that a run writes into its folder (or a run's folder runs/NAME/): trace.csv,
// summary.json, can.log, node_inputs.json, can_N.log (an older layout), the plots of tools/plots/plot_sim.py
// (overview.png, force_position_x.png, force_position_y.png, impact_z.png), and the atomic
// writer's temporaries of these (NAME.tmp-XXXXXX, left by a killed run). What `flexctl sim
// --force` may remove, and nothing else.
bool written_by_a_run(const std::string& file_name);
// The same, said for messages and help texts.
inline constexpr const char* kWrittenByARunText =
    "trace.csv, summary.json, can.log, node_inputs.json, can_N.log, the PNG plots, also in runs/NAME/";

// The names in a folder, sorted (what --out holds, for messages and --force).
std::vector<std::string> sorted_entries(const std::filesystem::path& dir);

// flexctl sim --force: removes from DIR what a previous run wrote (written_by_a_run; in runs/NAME/
// too, and the folders left empty), and says what it removed and what it left (paths relative to
// DIR).
struct ClearedFolder {
  std::vector<std::string> removed, kept;
};
ClearedFolder clear_previous_run(const std::string& dir);
// DIR/summary.json is a summary flexctl sim wrote (what --force requires before it removes anything
// by its name: a folder of someone else's can.log and trace.csv is not cleared).
bool holds_a_run(const std::string& dir);

}  // namespace flex::scenarios
