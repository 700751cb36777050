#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <utility>
#include <vector>

#include "command.hpp"
#include "flex/io/data_dir.hpp"
#include "flex/io/input_error.hpp"
#include "flex/scenarios/scenario.hpp"
#include "flex/scenarios/scenario_setup.hpp"

namespace flex::cli {

namespace {

// Names for a message: the first `most`, then how many more.
std::string some_names(const std::vector<std::string>& names, std::size_t most = 6) {
  std::string text;
  for (std::size_t k = 0; k < names.size() && k < most; ++k) text += (k == 0 ? "" : ", ") + names[k];
  if (names.size() > most) text += " and " + std::to_string(names.size() - most) + " more";
  return text;
}

// --out: a new or empty folder; a folder with anything in it only with --force (a new run's files
// must not sit beside a previous run's stale can_N.log or plots). Checked before the run.
void check_out_folder(const std::string& out, bool force) {
  std::error_code error;
  const auto status = std::filesystem::status(out, error);
  if (!std::filesystem::exists(status)) return;  // created once the run succeeded
  if (!std::filesystem::is_directory(status)) throw std::runtime_error("--out " + out + " exists and is not a folder");
  const std::vector<std::string> names = scenarios::sorted_entries(out);
  if (names.empty()) return;
  if (force && scenarios::holds_a_run(out)) return;
  if (force) {
    throw std::runtime_error("--force: --out " + out + " holds no summary.json of a flexctl sim run (" + some_names(names) +
                             "): nothing there is taken for a previous run's; give a new or empty folder");
  }
  throw std::runtime_error("--out " + out + " is not empty (" + some_names(names) +
                           "): give a new or empty folder, or --force to remove what a previous flexctl sim wrote there (" +
                           scenarios::kWrittenByARunText + ") and nothing else");
}

// --force: removes the files of a previous run (scenarios::clear_previous_run) and says which;
// the rest stays. Called once the new run succeeded, just before its files are written.
void clear_previous_run(const std::string& out) {
  const scenarios::ClearedFolder cleared = scenarios::clear_previous_run(out);
  std::cerr << "flexctl sim: --force: "
            << (cleared.removed.empty() ? "nothing of a previous run in " + out
                                        : "removed from " + out + ": " + some_names(cleared.removed, cleared.removed.size()));
  if (!cleared.kept.empty()) std::cerr << "; left alone (not written by flexctl sim): " << some_names(cleared.kept);
  std::cerr << "\n";
}

// An input of the run that --force would remove or the run overwrite: refused before the run.
void refuse_input_in_out_folder(const std::string& out, const std::vector<std::pair<std::string, std::string>>& inputs) {
  for (const auto& [what, input] : inputs) {
    const std::filesystem::path path(input);
    std::error_code missing;
    if (!input.empty() && scenarios::written_by_a_run(path.filename().string()) &&
        std::filesystem::equivalent(path.parent_path().empty() ? "." : path.parent_path(), out, missing)) {
      throw std::runtime_error(what + " " + input + " lies in --out " + out +
                               " under a name flexctl sim writes: refused, the run would replace it");
    }
  }
}

// The plot script, its arguments passed as a vector (no shell: any character in a path is just a
// character), its output on stderr (stdout is the summary's); waits for it. False if it could not
// start or did not exit 0 (the reason is on stderr).
bool write_plots(const std::string& out_dir) {
  std::string python = "/usr/bin/python3", script = io::data_file("plot_sim.py", FLEX_PLOT_SCRIPT), folder = out_dir;
  char* argv[] = {python.data(), script.data(), folder.data(), nullptr};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  const std::string what = python + " " + script + " " + out_dir;
  if (spawned != 0) {
    std::cerr << "flexctl sim: cannot start " << what << ": " << std::strerror(spawned) << "\n";
    return false;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      std::cerr << "flexctl sim: lost the plot script " << what << ": " << std::strerror(errno) << "\n";
      return false;
    }
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return true;
  std::cerr << "flexctl sim: the plot script " << what
            << (WIFEXITED(status) ? " exited with status " + std::to_string(WEXITSTATUS(status))
                                  : " was ended by signal " + std::to_string(WTERMSIG(status)))
            << " (its message is above; it needs python3 with numpy and matplotlib)\n";
  return false;
}

// What a run wrote, for the last line (summary.json's can_logs and runs; the plots if made).
std::string written_files(const nlohmann::json& summary, bool plots) {
  if (summary.contains("runs")) {
    const std::size_t n = summary["runs"].size();
    return std::string("summary.json") + (plots ? ", overview.png" : "") + " and runs/NAME/ for " + std::to_string(n) +
           " runs (trace.csv" + (summary.contains("can_logs") ? ", can.log, node_inputs.json" : "") + (plots ? ", overview.png" : "") +
           "; summary.json's \"runs\" is the index)";
  }
  std::string text = "trace.csv";
  if (summary.contains("can_logs")) text += ", can.log, node_inputs.json";
  text += ", summary.json";
  if (plots) text += ", plots (PNG)";
  return text;
}

}  // namespace

void add_sim_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("sim", "Closed-loop simulation of a scenario: trace.csv, summary.json, plots");
  struct Options {
    std::string scenario, out, config, transport;
    std::vector<std::string> sets;
    bool no_plots = false, force = false, list = false;
  };
  auto o = std::make_shared<Options>();
  std::string names;
  for (const auto& s : scenarios::registry()) names += (names.empty() ? "" : ", ") + s.name;
  auto* list = cmd->add_flag("--list", o->list, "list the scenarios (name: what it does, one per line) and exit");
  cmd->add_option("--scenario", o->scenario, "a scenario name (" + names + ") or a scenario FILE.yaml")->excludes(list);
  cmd->add_option("--out", o->out, "output folder: new or empty (created), or see --force")->excludes(list);
  cmd->add_flag("--force", o->force,
                std::string("use a non-empty --out that holds a previous flexctl sim run (its summary.json): remove what that "
                            "run wrote there (") +
                    scenarios::kWrittenByARunText + "), leave everything else");
  cmd->add_option("--config", o->config, "ROBOT.yaml (default: the project's lwr7, or the scenario file's)");
  add_set_option(cmd, o->sets);
  cmd->add_flag("--no-plots", o->no_plots, "skip the PNG plots");
  cmd->add_option("--transport", o->transport,
                  "can (default: node and boards, the joint-board application, over the simulated CAN bus) or direct "
                  "(the same node and boards over an ideal in-process bus: no loss, no wire time); overrides the scenario file's")
      ->check(CLI::IsMember({"can", "direct"}));
  cmd->callback([o, &action] {
    if (!o->list && (o->scenario.empty() || o->out.empty())) {
      throw CLI::RequiredError(o->scenario.empty() ? "--scenario" : "--out");
    }
    action = [o] {
      if (o->list) {
        for (const auto& s : scenarios::registry()) std::cout << s.name << ": " << s.description << "\n";
        return 0;
      }
      const scenarios::PreparedScenario run = scenarios::prepare_scenario(o->scenario, o->config, o->sets, o->transport);
      const scenarios::ScenarioFile& setup = run.setup;
      const robot::Robot& robot = run.robot;
      const bool is_file = scenarios::is_scenario_file(o->scenario);
      refuse_input_in_out_folder(o->out, {{"--scenario", is_file ? o->scenario : ""},
                                          {"the config", robot.config.source},
                                          {"the config's URDF", robot.config.urdf_path}});
      check_out_folder(o->out, o->force);
      const nlohmann::json summary = scenarios::run_scenario(
          setup.scenario, robot, setup.options, o->out, [o] { if (o->force) clear_previous_run(o->out); }, run.context);
      if (!o->no_plots) std::cerr << "flexctl sim: plotting into " << o->out << " ...\n";
      const bool plotted = o->no_plots || write_plots(o->out);
      nlohmann::json figures = summary;
      for (const char* bulky : {"ideal_impedance", "robot", "options", "runs"}) figures.erase(bulky);
      std::cout << figures.dump(2) << "\n";
      const std::string fault = scenarios::unexpected_fault(summary);
      if (!fault.empty()) std::cerr << "flexctl sim: error: " << fault << "\n";
      if (!plotted) std::cerr << "flexctl sim: error: the plots were not written (trace and summary were; --no-plots skips the plots)\n";
      std::cerr << "flexctl sim: " << setup.scenario << " -> " << o->out << ": " << written_files(summary, plotted && !o->no_plots)
                << "\n";
      if (!fault.empty()) return 1;
      return plotted ? 0 : 1;
    };
  });
}

}  // namespace flex::cli
