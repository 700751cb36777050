// Scenarios of `flexctl sim`: the paper's experiments (section V) and the checks of the design,
// each a closed-loop run (closed_loop.hpp) that writes a trace and its measured figures.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "flex/closedloop/closed_loop.hpp"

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

struct ScenarioResult {
  nlohmann::json summary;  // the measured figures (scenario-specific keys) and configuration
  Recorder trace;
};

using ScenarioFunction = std::function<ScenarioResult(const robot::Robot&, const closedloop::ClosedLoopOptions&)>;

struct ScenarioInfo {
  std::string name;
  std::string description;
  ScenarioFunction run;
};

const std::vector<ScenarioInfo>& registry();

// Runs a scenario by name and writes DIR/trace.csv, DIR/summary.json (and over CAN the logs);
// returns the summary. before_writing, if given, is called once the run succeeded, before DIR is
// created or written (flexctl sim --force clears a previous run's files there).
nlohmann::json run_scenario(const std::string& name, const robot::Robot& robot, const closedloop::ClosedLoopOptions& options,
                            const std::string& out_dir, const std::function<void()>& before_writing = {});

// A file name that a run writes into its folder: trace.csv, summary.json, can.log, can_N.log,
// the plots of tools/plots/plot_sim.py (overview.png, force_position_x.png, force_position_y.png,
// impact_z.png), and the atomic writer's temporaries of these (NAME.tmp-XXXXXX, left by a killed
// run). What `flexctl sim --force` may remove from a folder, and nothing else.
bool written_by_a_run(const std::string& file_name);

}  // namespace flex::scenarios
