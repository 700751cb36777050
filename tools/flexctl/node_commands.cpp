// flexctl node: the central node on a real CAN interface (SocketCAN) at the config's rate.
// flexctl virtual-robot: the plant and the joint boards (the firmware code) behind a real interface.
// Together they are the whole robot, simulated, across a kernel CAN stack. Each prints one JSON
// summary line on stdout at the end; notices (real-time permissions) go to stderr.
#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "flex/api/config_reloader.hpp"
#include "flex/api/robot_session.hpp"
#include "flex/boards/board_client.hpp"
#include "flex/boards/param_text.hpp"
#include "flex/closedloop/virtual_robot.hpp"
#include "flex/hal/socketcan/socketcan_port.hpp"
#include "flex/io/image_file.hpp"
#include "flex/io/robot_config.hpp"
#include "flex/node/node_runner.hpp"
#include "flex/protocol/value_names.hpp"
#include "flex/robot/controller_setup.hpp"

namespace flex::cli {

namespace {

volatile std::sig_atomic_t g_stop = 0, g_reload = 0;
extern "C" void on_signal(int) { g_stop = 1; }
extern "C" void on_reload(int) { g_reload = 1; }

void install_signal_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

struct RunOptions {
  std::string iface, config;
  std::vector<std::string> sets;
  double duration_s = 10.0;
  bool lockstep = false, no_realtime = false, realtime = false, ideal_sensors = false;
  int priority = 80;
  std::uint64_t seed = 1;
  double linger_s = 0.0;
  std::string flash_dir, key;
};

void add_common(CLI::App* c, RunOptions& o) {
  c->add_option("--iface", o.iface, "CAN interface (SocketCAN), e.g. vcan0 or can0")->required();
  c->add_option("--config", o.config, "ROBOT.yaml (default: the project's lwr7); bus format from its bus: section");
  add_set_option(c, o.sets);
  c->add_option("--duration", o.duration_s, "seconds to run (robot time for virtual-robot; default 10)")
      ->check(CLI::Range(0.001, 1e6));
  c->add_flag("--no-realtime", o.no_realtime, "do not ask for SCHED_FIFO and mlockall");
  c->add_option("--priority", o.priority, "SCHED_FIFO priority (default 80)")->check(CLI::Range(1, 99));
}

node::RealtimeRequest realtime_request(const RunOptions& o) {
  node::RealtimeRequest r;
  r.sched_fifo = r.lock_memory = !o.no_realtime;
  r.priority = o.priority;
  return r;
}

void print_notices(const char* who, const node::RealtimeResult& r) {
  for (const auto& n : r.notices) std::cerr << "flexctl " << who << ": notice: " << n << "\n";
}

nlohmann::json realtime_json(const node::RealtimeResult& r) {
  return {{"sched_fifo", r.sched_fifo}, {"mlockall", r.memory_locked}};
}

nlohmann::json configuration_json(const node::ConfigResult& c) {
  return {{"failure", node::describe(c.failure)}, {"joint", c.joint}, {"status", c.status}, {"message", boards::configuration_text(c)}};
}

int run_node_command(const RunOptions& o) {
  const robot::Robot robot = robot::load_robot(o.config, o.sets);
  const bool fd = robot.config.bus.format == "fd";
  api::SocketCanOptions bus;
  bus.realtime = realtime_request(o);
  bus.lockstep = o.lockstep;
  bus.stop = &g_stop;
  const std::unique_ptr<api::RobotSession> arm = api::RobotSession::socketcan(robot, o.iface, bus);
  install_signal_handlers();
  // The robot file's law as the simulator applies it; the boards get ROBOT.yaml's parameter sets
  // (torque loop, supervision limits) and confirm them by CRC before anything is enabled.
  api::TunableImpedance law(robot, arm->impedance_params());
  api::ControlOptions run;
  run.duration_s = 1e9;  // --duration is wall time, start-up included
  run.wall_limit_s = o.duration_s;
  int reloads_applied = 0, reloads_refused = 0;
  const api::ControlResult r = [&] {
    // SIGHUP: re-read --config (with the same --set overrides) off the control thread.
    const std::string path = o.config.empty() ? io::default_robot_config_path() : o.config;
    std::signal(SIGHUP, on_reload);
    api::ConfigReloader reloader(robot, path, o.sets, law, &g_reload, [&path](bool applied, const std::string& error) {
      if (applied) {
        std::cerr << "flexctl node: reload of " << path << " applied" << std::endl;
      } else {
        std::cerr << "flexctl node: reload of " << path << " refused, the running parameters stay: " << error << std::endl;
      }
    });
    const api::ControlResult result = arm->control(law, run);
    reloads_applied = reloader.applied();
    reloads_refused = reloader.refused();
    std::signal(SIGHUP, SIG_DFL);
    return result;
  }();
  const node::NodeRunSummary& s = r.bus;
  print_notices("node", s.realtime);
  const auto& ps = r.port;
  nlohmann::json j = {{"role", "node"},
                      {"iface", o.iface},
                      {"format", fd ? "fd" : "classic"},
                      {"rate_hz", robot.config.node_rate_hz},
                      {"lockstep", o.lockstep},
                      {"cycles", s.cycles},
                      {"starting_cycles", s.starting_cycles},
                      {"deadline_misses", s.deadline_misses},
                      {"skipped_periods", s.skipped_periods},
                      {"frames_sent", s.frames_sent},
                      {"frames_received", s.frames_received},
                      {"frames_rejected", s.frames_rejected},
                      {"send_failures", s.send_failures},
                      {"commands_sent", s.commands_sent},
                      {"states_missing", s.states_missing},
                      {"max_consecutive_missing", s.max_consecutive_missing},
                      {"started", s.started},
                      {"stopped", s.stopped},
                      {"stopped_for_joint", s.stopped_for_joint},
                      {"tip_error_m", law.tip_error_m()},
                      {"max_tip_error_m", law.max_tip_error_m()},
                      {"lateness_s", {{"median", s.lateness_median_s}, {"p99", s.lateness_p99_s}, {"max", s.lateness_max_s}}},
                      {"bus", {{"error_frames", ps.error_frames}, {"bus_off_events", ps.bus_off_events}, {"bus_off", ps.bus_off}}},
                      {"realtime", realtime_json(s.realtime)},
                      {"reloads", {{"applied", reloads_applied}, {"refused", reloads_refused},
                                   {"taken_by_the_loop", law.changes_taken()}}}};
  if (s.config.failure != node::ConfigFailure::kNone) j["configuration"] = configuration_json(s.config);
  std::cout << j.dump() << std::endl;
  if (s.config.failure != node::ConfigFailure::kNone) {
    std::cerr << "flexctl node: error: " << boards::configuration_text(s.config) << ": nothing was enabled\n";
    return 1;
  }
  if (!s.started) {
    std::cerr << "flexctl node: error: no state from every joint within the start timeout: nothing was enabled\n";
    return 1;
  }
  return s.stopped ? 3 : 0;
}

int run_virtual_robot_command(const RunOptions& o) {
  const robot::Robot robot = robot::load_robot(o.config, o.sets);
  const control::ImpedanceParams params = robot::impedance_params(robot);
  const bool fd = robot.config.bus.format == "fd";
  closedloop::ClosedLoopOptions options;
  options.can_bus = true;
  options.external_node = true;
  options.bus.fd = fd;
  options.ideal_sensors = o.ideal_sensors;
  options.seed = o.seed;
  if (!o.key.empty() && o.flash_dir.empty()) throw std::runtime_error("--key needs --flash-dir (the boards keep their images there)");
  closedloop::VirtualBoardFlash flashes(o.flash_dir, o.key.empty() ? std::vector<std::uint8_t>{} : io::read_key_file(o.key));
  if (!o.flash_dir.empty()) {
    options.board_storage = [&flashes](int joint, TorqueLoopParams& p) { return flashes.storage(joint, p); };
    options.board_identity = [&flashes](int joint) { return flashes.identity(joint); };
  }
  closedloop::ClosedLoop loop(robot, params, options);
  hal::socketcan::SocketCanPort port(o.iface, {fd, 0});
  install_signal_handlers();
  closedloop::VirtualRobotOptions run;
  run.duration_s = o.duration_s;
  run.lockstep = o.lockstep;
  run.linger_s = o.linger_s;
  run.realtime = realtime_request(o);
  run.realtime.sched_fifo = run.realtime.lock_memory = o.realtime && !o.no_realtime;
  run.stop = &g_stop;
  if (!o.flash_dir.empty()) run.flash = &flashes;
  const closedloop::VirtualRobotSummary s = closedloop::run_virtual_robot(robot, loop, port, fd, run);
  if (!o.lockstep) print_notices("virtual-robot", s.realtime);
  nlohmann::json boards = nlohmann::json::array();
  for (int j = 1; j <= robot.model.n; ++j) {
    const auto& b = loop.board(j);
    boards.push_back({{"joint", j},
                      {"state", static_cast<int>(b.state())},
                      {"state_name", name_or_number(protocol::state_name(b.state()), static_cast<int>(b.state()))},
                      {"fault", static_cast<int>(b.fault())},
                      {"fault_name", name_or_number(protocol::fault_name(b.fault()), static_cast<int>(b.fault()))},
                      {"firmware_version", io::version_text(b.identity().firmware_version)},
                      {"in_bootloader", flashes.in_bootloader(j)},
                      {"frames_rejected", b.counts().total_rejected()}});
  }
  const auto& ps = port.status();
  nlohmann::json j = {{"role", "virtual-robot"},
                      {"iface", o.iface},
                      {"format", fd ? "fd" : "classic"},
                      {"lockstep", o.lockstep},
                      {"cycles", s.cycles},
                      {"ticks", s.ticks},
                      {"robot_time_s", s.robot_time_s},
                      {"enabled_cycles", s.enabled_cycles},
                      {"deadline_misses", s.deadline_misses},
                      {"frames_sent", s.frames_sent},
                      {"frames_received", s.frames_received},
                      {"frames_rejected", s.frames_rejected},
                      {"send_failures", s.send_failures},
                      {"commands_received", s.commands_received},
                      {"irregular_cycles", s.irregular_cycles},
                      {"tip_error_m", s.tip_error_m},
                      {"max_tip_error_m", s.max_tip_error_m},
                      {"ended_by", s.ended_by},
                      {"boards", boards},
                      {"bus", {{"error_frames", ps.error_frames}, {"bus_off_events", ps.bus_off_events}, {"bus_off", ps.bus_off}}}};
  if (!o.lockstep) j["realtime"] = realtime_json(s.realtime);
  std::cout << j.dump() << std::endl;
  return 0;
}

}  // namespace

void add_node_commands(CLI::App& app, Action& action) {
  auto o = std::make_shared<RunOptions>();
  auto* n = app.add_subcommand("node", "The central node on a real CAN interface (SocketCAN), at the config's rate");
  add_common(n, *o);
  n->add_flag("--lockstep", o->lockstep,
              "wait each cycle for every joint's state (against virtual-robot --lockstep: deterministic on a slow machine)");
  n->callback([o, &action] { action = [o] { return run_node_command(*o); }; });

  auto v = std::make_shared<RunOptions>();
  auto* r = app.add_subcommand("virtual-robot", "The simulated plant and its 7 joint boards behind a real CAN interface");
  add_common(r, *v);
  r->add_flag("--realtime", v->realtime,
              "wall clock: run the simulation under SCHED_FIFO with mlockall too (off by default: a simulator that "
              "cannot keep its 3 kHz tick would spin at real-time priority and starve the kernel's packet processing)");
  r->add_flag("--lockstep", v->lockstep, "advance one node cycle of robot time per command frame received (deterministic)");
  r->add_flag("--ideal-sensors", v->ideal_sensors, "ideal encoders and torque sensors instead of the config's models");
  r->add_option("--seed", v->seed, "sensor noise seed (default 1)");
  r->add_option("--linger", v->linger_s, "seconds to keep ticking on the wall clock after the node disabled the boards (scope uploads)")
      ->check(CLI::NonNegativeNumber);
  r->add_option("--flash-dir", v->flash_dir,
                "keep each board's flash in DIR/joint-N.flash: a parameter save and a firmware update survive, and the boards "
                "start with what they saved");
  r->add_option("--key", v->key,
                "the robot's KEY file (flexctl image keygen), provisioned into the boards: their bootloaders take images "
                "signed with it (flexctl flash; wall clock only)");
  r->callback([v, &action] { action = [v] { return run_virtual_robot_command(*v); }; });
}

}  // namespace flex::cli
