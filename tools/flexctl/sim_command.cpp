#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "flex/io/input_error.hpp"
#include "flex/io/yaml_fields.hpp"
#include "flex/scenarios/scenario.hpp"

namespace flex::cli {

namespace {

struct SimSetup {
  SimSetup() { options.can_bus = true; }  // over the simulated CAN bus unless `transport: direct`
  std::string scenario;
  std::string config;
  closedloop::ClosedLoopOptions options;
};

// FILE.yaml: `scenario: NAME` plus optional overrides of the run.
SimSetup read_scenario_file(const std::string& path) {
  const YAML::Node root = io::load_yaml_text(io::read_text_file(path), path);
  io::check_keys(root, path, "",
                 {"scenario", "config", "plant_steps_per_tick", "transport_delay_cycles", "sensors", "seed",
                  "velocity_cutoff_hz", "torque_feedback", "motor_friction", "transport", "bus_loss_probability",
                  "bus_corruption_probability"},
                 {"scenario"});
  SimSetup s;
  s.scenario = io::string_at(root, "scenario", path, "");
  if (root["config"]) {
    const std::filesystem::path c = io::string_at(root, "config", path, "");
    s.config = (c.is_absolute() ? c : std::filesystem::path(path).parent_path() / c).string();
  }
  const auto whole = [&](const char* key, int lo, int hi) {
    const double v = io::number_at(root, key, path, "");
    if (v != static_cast<int>(v) || v < lo || v > hi) {
      throw io::InputError(path, io::line_of(root[key]), std::string("'") + key + "' must be a whole number from " +
                                                             std::to_string(lo) + " to " + std::to_string(hi));
    }
    return static_cast<int>(v);
  };
  if (root["plant_steps_per_tick"]) s.options.plant_steps_per_tick = whole("plant_steps_per_tick", 1, 64);
  if (root["transport_delay_cycles"]) s.options.transport_delay_cycles = whole("transport_delay_cycles", 0, 50);
  if (root["seed"]) s.options.seed = static_cast<std::uint64_t>(whole("seed", 0, 1 << 30));
  if (root["velocity_cutoff_hz"]) {
    s.options.velocity_cutoff_hz = io::number_at(root, "velocity_cutoff_hz", path, "");
    if (!(s.options.velocity_cutoff_hz > 0.0)) {
      throw io::InputError(path, io::line_of(root["velocity_cutoff_hz"]), "'velocity_cutoff_hz' must be > 0");
    }
  }
  if (root["transport"]) {
    const std::string v = io::string_at(root, "transport", path, "");
    if (v != "direct" && v != "can") throw io::InputError(path, io::line_of(root["transport"]), "'transport' must be direct or can");
    s.options.can_bus = v == "can";
  }
  const auto probability = [&](const char* key, double& out) {
    if (!root[key]) return;
    out = io::number_at(root, key, path, "");
    if (!(out >= 0.0 && out <= 1.0)) throw io::InputError(path, io::line_of(root[key]), std::string("'") + key + "' must be in [0, 1]");
  };
  probability("bus_loss_probability", s.options.bus.loss_probability);
  probability("bus_corruption_probability", s.options.bus.corruption_probability);
  if (root["sensors"]) {
    const std::string v = io::string_at(root, "sensors", path, "");
    if (v != "ideal" && v != "modeled") throw io::InputError(path, io::line_of(root["sensors"]), "'sensors' must be ideal or modeled");
    s.options.ideal_sensors = v == "ideal";
  }
  const auto flag = [&](const char* key, bool& out) {
    if (!root[key]) return;
    const std::string v = io::string_at(root, key, path, "");
    if (v != "true" && v != "false") throw io::InputError(path, io::line_of(root[key]), std::string("'") + key + "' must be true or false");
    out = v == "true";
  };
  flag("torque_feedback", s.options.torque_feedback);
  flag("motor_friction", s.options.motor_friction);
  return s;
}

void write_plots(const std::string& out_dir) {
  const std::string command = std::string("/usr/bin/python3 '") + FLEX_PLOT_SCRIPT + "' '" + out_dir + "'";
  if (std::system(command.c_str()) != 0) {
    std::cerr << "flexctl sim: warning: plots not written (python3 with matplotlib needed: " << command << ")\n";
  }
}

}  // namespace

void add_sim_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("sim", "Closed-loop simulation of a scenario: trace.csv, summary.json, plots");
  struct Options {
    std::string scenario, out, config, transport;
    std::vector<std::string> sets;
    bool no_plots = false;
  };
  auto o = std::make_shared<Options>();
  std::string names;
  for (const auto& s : scenarios::registry()) names += (names.empty() ? "" : ", ") + s.name;
  cmd->add_option("--scenario", o->scenario, "a scenario name (" + names + ") or a scenario FILE.yaml")->required();
  cmd->add_option("--out", o->out, "output folder (created)")->required();
  cmd->add_option("--config", o->config, "ROBOT.yaml (default: the project's lwr7, or the scenario file's)");
  add_set_option(cmd, o->sets);
  cmd->add_flag("--no-plots", o->no_plots, "skip the PNG plots");
  cmd->add_option("--transport", o->transport,
                  "can (default: node and boards over the simulated CAN bus, the joint-board application) or direct "
                  "(in process, the torque loops only); overrides the scenario file's")
      ->check(CLI::IsMember({"can", "direct"}));
  cmd->callback([o, &action] {
    action = [o] {
      SimSetup setup;
      const bool is_file = o->scenario.size() > 5 &&
                           (o->scenario.ends_with(".yaml") || o->scenario.ends_with(".yml"));
      if (is_file) {
        setup = read_scenario_file(o->scenario);
      } else {
        setup.scenario = o->scenario;
      }
      if (!o->config.empty()) setup.config = o->config;
      if (!o->transport.empty()) setup.options.can_bus = o->transport == "can";
      const robot::Robot robot = robot::load_robot(setup.config, o->sets);
      setup.options.bus.fd = robot.config.bus.format == "fd";
      setup.options.bus.nominal_bitrate_bps = robot.config.bus.nominal_bitrate_bps;
      setup.options.bus.data_bitrate_bps = robot.config.bus.data_bitrate_bps;
      setup.options.bus.seed = setup.options.seed;
      const nlohmann::json summary = scenarios::run_scenario(setup.scenario, robot, setup.options, o->out);
      if (!o->no_plots) write_plots(o->out);
      nlohmann::json figures = summary;
      for (const char* bulky : {"ideal_impedance", "robot", "options"}) figures.erase(bulky);
      std::cout << figures.dump() << "\n";
      std::cerr << "flexctl sim: " << setup.scenario << " -> " << o->out << "/trace.csv, summary.json\n";
      const auto& loop = summary["loop"];
      if (loop["faulted_cycles"].get<std::size_t>() > 0) {
        std::cerr << "flexctl sim: warning: the node was faulted in " << loop["faulted_cycles"].get<std::size_t>()
                  << " cycles (gbar did not converge within gravity_max_iterations, or over CAN it lost a joint): it "
                     "held its last command (direct) or stopped every joint (CAN) from then on\n";
      }
      if (loop["limited_cycles"].get<std::size_t>() > 0) {
        std::cerr << "flexctl sim: note: u was limited (torque or torque rate) in " << loop["limited_cycles"].get<std::size_t>()
                  << " of " << loop["cycles"].get<std::size_t>() << " cycles: the energy argument holds only without limiting\n";
      }
      return 0;
    };
  });
}

}  // namespace flex::cli
