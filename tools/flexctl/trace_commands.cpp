// flexctl record / decode / replay: CAN traces in the candump -L format (flex/trace).
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "flex/closedloop/closed_loop.hpp"
#include "flex/hal/socketcan/socketcan_port.hpp"
#include "flex/io/atomic_file.hpp"
#include "flex/node/realtime.hpp"
#include "flex/robot/robot.hpp"
#include "flex/trace/bus_replay.hpp"
#include "flex/trace/candump_log.hpp"
#include "flex/trace/decode.hpp"
#include "flex/trace/joint_replay.hpp"
#include "flex/trace/node_replay.hpp"
#include "flex/trace/scope.hpp"
#include "flex/trace/scope_session.hpp"
#include "flex/io/joint_params_yaml.hpp"
#include "flex/protocol/messages.hpp"

namespace flex::cli {

namespace {

volatile std::sig_atomic_t g_trace_stop = 0;
extern "C" void on_trace_signal(int) { g_trace_stop = 1; }

// An FD-capable port where the interface allows it (it then receives classic frames as well).
std::unique_ptr<hal::socketcan::SocketCanPort> open_port(const std::string& iface) {
  try {
    return std::make_unique<hal::socketcan::SocketCanPort>(iface, hal::socketcan::PortOptions{true, 4 << 20});
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find("not CAN FD capable") == std::string::npos) throw;
    return std::make_unique<hal::socketcan::SocketCanPort>(iface, hal::socketcan::PortOptions{false, 4 << 20});
  }
}

std::int64_t realtime_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

int record(const std::string& iface, const std::string& out_path, double duration_s) {
  auto port = open_port(iface);
  io::AtomicFile out(out_path);
  std::signal(SIGINT, on_trace_signal);
  std::signal(SIGTERM, on_trace_signal);
  const double end = node::monotonic_now_s() + duration_s;
  std::uint64_t frames = 0;
  hal::socketcan::TimedFrame rx[64];
  while (g_trace_stop == 0 && node::monotonic_now_s() < end) {
    if (!port->wait_readable(std::min(0.1, end - node::monotonic_now_s()))) continue;
    const int n = port->receive_timed(rx, 64);
    for (int i = 0; i < n; ++i) {
      // The kernel's receive time (microseconds); the clock now if it gave none.
      const std::int64_t t_ns = rx[i].timestamp_s > 0.0 ? static_cast<std::int64_t>(std::llround(rx[i].timestamp_s * 1e6)) * 1000
                                                         : realtime_ns();
      out.stream() << trace::format_line(trace::from_frame(rx[i].frame, t_ns, iface)) << "\n";
    }
    frames += static_cast<std::uint64_t>(n);
  }
  out.commit();
  const auto& st = port->status();
  std::cout << nlohmann::json{{"file", out_path}, {"iface", iface}, {"frames", frames}, {"error_frames", st.error_frames},
                              {"bus_off_events", st.bus_off_events}, {"fd", port->fd()}}.dump()
            << std::endl;
  return 0;
}

int decode(const std::string& path, const std::string& csv_path, bool lenient) {
  if (!csv_path.empty()) refuse_output_over_input("--csv", csv_path, {{"the trace", path}});
  const trace::ReadResult log = trace::read_log_file(path, lenient);
  trace::DecodeSummary s;
  if (csv_path.empty()) {
    s = trace::decode_trace(log.frames, nullptr);
  } else {
    io::AtomicFile csv(csv_path);
    s = trace::decode_trace(log.frames, &csv.stream());
    csv.commit();
  }
  nlohmann::json unknown = nlohmann::json::array();
  for (const auto& [id, count] : s.unknown_ids) {
    char hex[12];
    std::snprintf(hex, sizeof hex, "%03X", id);
    unknown.push_back({{"id", hex}, {"frames", count}});
  }
  nlohmann::json j = {{"file", path},
                      {"frames", s.frames},
                      {"accepted", s.accepted},
                      {"rejected", s.rejected},
                      {"rejected_by_reason", s.rejected_by_reason},
                      {"unknown", s.unknown},
                      {"unknown_ids", unknown},
                      {"not_protocol", s.not_protocol},
                      {"accepted_by_frame", s.accepted_by_frame},
                      {"skipped_lines", log.skipped},
                      {"skipped_line_numbers", log.skipped_lines}};
  if (!csv_path.empty()) {
    j["csv"] = csv_path;
    j["columns"] = s.columns;
  }
  std::cout << j.dump() << std::endl;
  return 0;
}

struct ReplayOptions {
  std::string file, iface, config, node_inputs;
  double speed = 1.0;
  bool loop = false;
  std::vector<std::string> maps, into;
};

int replay_onto_bus(const ReplayOptions& o) {
  const trace::ReadResult log = trace::read_log_file(o.file);
  if (log.frames.empty()) throw std::runtime_error("the trace " + o.file + " holds no frame");
  std::map<std::string, std::string> map;
  for (const auto& m : o.maps) {
    const auto eq = m.find('=');  // FROM=TO: checked while parsing (map_form)
    map[m.substr(0, eq)] = m.substr(eq + 1);
  }
  std::map<std::string, std::unique_ptr<hal::socketcan::SocketCanPort>> ports;
  const auto target = [&](const std::string& from) {
    const auto it = map.find(from);
    return it != map.end() ? it->second : o.iface;
  };
  for (const auto& f : log.frames) {
    const std::string to = target(f.iface);
    if (to.empty()) {
      throw CLI::ValidationError("--map", "the trace has frames logged on '" + f.iface + "': give --iface IF or --map " + f.iface + "=IF");
    }
    if (!ports.count(to)) ports[to] = open_port(to);
  }
  std::signal(SIGINT, on_trace_signal);
  std::signal(SIGTERM, on_trace_signal);
  struct WallClock {
    double now_s() const { return node::monotonic_now_s(); }
    void sleep_until(double t_s) const { node::sleep_until(t_s); }
  } clock;
  trace::BusReplayOptions options;
  options.speed = o.speed;
  options.loop = o.loop;
  options.stop = &g_trace_stop;
  const trace::BusReplayStats r = trace::replay_onto_bus(log.frames, options, clock, [&](const trace::TraceFrame& f) {
    return ports[target(f.iface)]->send(f.frame);
  });
  const std::uint64_t sent = r.sent, failed = r.failed, skipped = r.skipped, late = r.late, loops = r.loops;
  const double max_late_s = r.max_lateness_s;
  std::cout << nlohmann::json{{"file", o.file}, {"frames_sent", sent}, {"send_failures", failed}, {"skipped", skipped},
                              {"loops", loops}, {"late_frames", late}, {"max_lateness_s", max_late_s}, {"speed", o.speed}}.dump()
            << std::endl;
  return failed == 0 ? 0 : 1;
}

// --into's form (node, or joint and a whole number), checked while parsing; the joint's range
// needs the robot (replay_into).
void check_into_form(const std::vector<std::string>& into) {
  if (into[0] == "node") {
    if (into.size() != 1) throw CLI::ValidationError("--into", "node takes no joint number: --into node");
  } else if (into[0] == "joint") {
    if (into.size() != 2) throw CLI::ValidationError("--into", "joint takes the joint number: --into joint N");
    const std::string& n = into[1];
    if (n.empty() || n.size() > 3 || n.find_first_not_of("0123456789") != std::string::npos) {
      throw CLI::ValidationError("--into", "joint takes a joint number (1, 2, ...), not '" + n + "'");
    }
  } else {
    throw CLI::ValidationError("--into", "takes node or joint N, not '" + into[0] + "'");
  }
}

// A log of flexctl sim (interface sim0).
bool log_is_simulated(const trace::ReadResult& log) { return !log.frames.empty() && log.frames.front().iface == trace::kSimInterface; }

// Where the first mismatch is: the trace frame's index and its time (null if bit-exact or unknown).
void add_mismatch_place(nlohmann::json& j, const std::string& mismatch, std::optional<std::size_t> frame, double t_s) {
  j["first_mismatch_frame"] = frame ? nlohmann::json(*frame) : nlohmann::json();
  j["first_mismatch_t_s"] = !mismatch.empty() && t_s >= 0.0 ? nlohmann::json(t_s) : nlohmann::json();
}

int replay_into(const ReplayOptions& o) {
  const robot::Robot robot = robot::load_robot(o.config);
  const int joint = o.into[0] == "joint" ? std::stoi(o.into[1]) : 0;
  if (o.into[0] == "joint" && (joint < 1 || joint > robot.model.n)) {
    throw CLI::ValidationError("--into", "joint " + o.into[1] + " is not a joint of " + robot.config.name + ", which has joints 1 to " +
                                             std::to_string(robot.model.n));
  }
  const bool fd = robot.config.bus.format == "fd";
  const trace::ReadResult log = trace::read_log_file(o.file);
  nlohmann::json j = {{"file", o.file}, {"into", o.into[0]}};
  bool exact = false;
  if (joint == 0) {
    // The node's parameters as the simulated node had them: --node-inputs, or beside the log.
    std::string inputs_path = o.node_inputs;
    const std::filesystem::path beside = std::filesystem::path(o.file).parent_path() / trace::kNodeInputsFile;
    if (inputs_path.empty() && log_is_simulated(log) && std::filesystem::exists(beside)) inputs_path = beside.string();
    std::optional<trace::NodeInputs> inputs;
    if (!inputs_path.empty()) {
      inputs = trace::read_node_inputs(inputs_path, robot::node_params(robot));
      if (o.node_inputs.empty()) std::cerr << "flexctl replay: the node's parameters from " << inputs_path << " (beside the log)\n";
    }
    const auto r = trace::replay_into_node(robot, log.frames, fd, inputs ? &*inputs : nullptr);
    exact = r.bit_exact;
    j.update({{"bit_exact", r.bit_exact}, {"cycles", r.cycles}, {"frames_compared", r.frames_compared},
              {"corrupted_skipped", r.corrupted_skipped}});
    j["node_inputs"] = inputs_path.empty() ? nlohmann::json() : nlohmann::json(inputs_path);
    j["first_mismatch"] = r.first_mismatch.empty() ? nlohmann::json() : nlohmann::json(r.first_mismatch);
    add_mismatch_place(j, r.first_mismatch, r.first_mismatch_frame, r.first_mismatch_t_s);
  } else {
    const auto r = trace::replay_into_joint(robot, log.frames, fd, joint);
    exact = r.bit_exact;
    j.update({{"joint", joint}, {"bit_exact", r.bit_exact}, {"steps", r.steps}, {"frames_compared", r.frames_compared},
              {"corrupted_skipped", r.corrupted_skipped}});
    j["first_mismatch"] = r.first_mismatch.empty() ? nlohmann::json() : nlohmann::json(r.first_mismatch);
    add_mismatch_place(j, r.first_mismatch, r.first_mismatch_frame, r.first_mismatch_t_s);
  }
  std::cout << j.dump() << std::endl;
  if (exact) std::cerr << "flexctl replay: bit-exact: every recomputed frame equals the trace's\n";
  return exact ? 0 : 1;
}

struct ScopeOptions {
  std::string iface, out, trigger = "now";
  int joint = 1, ticks = protocol::kScopeCapacity;
  double timeout_s = 30.0;
};

int scope(const ScopeOptions& o) {
  const std::map<std::string, protocol::ScopeTrigger> triggers = {
      {"now", protocol::ScopeTrigger::kNow}, {"enable", protocol::ScopeTrigger::kEnable}, {"safe-stop", protocol::ScopeTrigger::kSafeStop}};
  auto port = open_port(o.iface);
  if (!port->fd()) throw std::runtime_error("the scope needs CAN FD (its frames are FD frames); " + o.iface + " is classic");
  std::signal(SIGINT, on_trace_signal);
  std::signal(SIGTERM, on_trace_signal);
  trace::ScopeSession session(o.joint, o.ticks, triggers.at(o.trigger));
  const double end = node::monotonic_now_s() + o.timeout_s;
  protocol::CanFrame rx[64], tx[trace::ScopeSession::kMaxRequests];
  bool told_waiting = false;
  while (!session.complete()) {
    if (g_trace_stop != 0) throw std::runtime_error("interrupted");
    const double now = node::monotonic_now_s();
    if (now > end) {
      throw std::runtime_error("no complete capture from joint " + std::to_string(o.joint) + " within " + std::to_string(o.timeout_s) +
                               " s (last phase " + std::to_string(static_cast<int>(session.phase())) +
                               "; a capture needs the joint's torque loop running, its upload the joint not enabled)");
    }
    const int requests = session.requests(now, tx);
    for (int i = 0; i < requests; ++i) {
      if (!port->send(tx[i])) throw std::runtime_error("cannot send on " + o.iface);
    }
    if (session.refused_while_enabled() > 0 && !told_waiting) {
      told_waiting = true;
      std::cerr << "flexctl scope: captured; the upload waits until joint " << o.joint << " is not enabled\n";
    }
    if (!port->wait_readable(0.05)) continue;
    const int n = port->receive(rx, 64);
    for (int i = 0; i < n; ++i) session.take(rx[i], node::monotonic_now_s());
  }
  trace::ScopeCapture c = session.capture();
  c.trigger = o.trigger;
  trace::write_scope_file(o.out, c);
  std::cout << nlohmann::json{{"file", o.out}, {"joint", o.joint}, {"ticks", c.records.size()}, {"trigger", o.trigger},
                              {"upload_requests", session.upload_requests()}, {"frames_sent", port->status().sent},
                              {"frames_rejected", session.frames_rejected()}}.dump()
            << std::endl;
  return 0;
}

int replay_scope(const std::string& file, const std::string& params_path) {
  const TorqueLoopParams params = io::load_joint_params(params_path);
  const trace::ScopeCapture c = trace::read_scope_file(file);
  const trace::ScopeReplayResult r = trace::replay_scope(c, params);
  nlohmann::json j = {{"file", file}, {"params", params_path}, {"joint", c.joint}, {"ticks", c.records.size()},
                      {"ticks_matched", r.ticks}, {"bit_exact", r.bit_exact}};
  j["first_mismatch"] = r.first_mismatch.empty() ? nlohmann::json() : nlohmann::json(r.first_mismatch);
  std::cout << j.dump() << std::endl;
  if (r.bit_exact) std::cerr << "flexctl replay-scope: bit-exact: tau_m of every captured tick recomputed\n";
  return r.bit_exact ? 0 : 1;
}

}  // namespace

void add_trace_commands(CLI::App& app, Action& action) {
  auto so = std::make_shared<ScopeOptions>();
  auto* sc = app.add_subcommand("scope", "Capture K ticks of a joint board's torque loop on a trigger and fetch them over CAN FD");
  sc->add_option("--iface", so->iface, "CAN interface (SocketCAN, CAN FD)")->required();
  sc->add_option("--joint", so->joint, "joint 1 ... 7")->required()->check(CLI::Range(1, protocol::kMaxJoints));
  sc->add_option("--ticks", so->ticks, "ticks to capture (default and at most " + std::to_string(protocol::kScopeCapacity) + ")")
      ->check(CLI::Range(1, protocol::kScopeCapacity));
  sc->add_option("--out", so->out, "FILE (JSON) to write")->required();
  sc->add_option("--trigger", so->trigger, "now (default: the next tick the loop runs), enable, or safe-stop")
      ->check(CLI::IsMember({"now", "enable", "safe-stop"}));
  sc->add_option("--timeout", so->timeout_s, "seconds to wait for the capture and its upload (default 30)")->check(CLI::PositiveNumber);
  sc->callback([so, &action] { action = [so] { return scope(*so); }; });

  struct ReplayScopeOptions {
    std::string file, params;
  };
  auto rs = std::make_shared<ReplayScopeOptions>();
  auto* rsc = app.add_subcommand("replay-scope", "Recompute a scope capture's tau_m with the torque loop and compare bit for bit");
  rsc->add_option("file", rs->file, "the capture (flexctl scope)")->required();
  rsc->add_option("--params", rs->params, "JOINT.yaml: the joint's torque-loop parameters")->required();
  rsc->callback([rs, &action] { action = [rs] { return replay_scope(rs->file, rs->params); }; });

  struct RecordOptions {
    std::string iface, out;
    double duration_s = 0.0;
  };
  auto r = std::make_shared<RecordOptions>();
  auto* rec = app.add_subcommand("record", "Record a CAN interface to a candump -L log (canplayer and python-can read it)");
  rec->add_option("--iface", r->iface, "CAN interface (SocketCAN)")->required();
  rec->add_option("--out", r->out, "FILE.log to write")->required();
  rec->add_option("--duration", r->duration_s, "seconds (default: until SIGINT)")->check(CLI::PositiveNumber);
  rec->callback([r, &action] {
    action = [r] { return record(r->iface, r->out, r->duration_s > 0.0 ? r->duration_s : 1e12); };
  });

  struct DecodeOptions {
    std::string file, csv;
    bool lenient = false;
  };
  auto d = std::make_shared<DecodeOptions>();
  auto* dec = app.add_subcommand("decode", "Decode a candump -L log by the protocol: a summary, and the signals as a wide CSV");
  dec->add_option("file", d->file, "FILE.log")->required();
  dec->add_option("--csv", d->csv, "OUT.csv: t_s, then every signal by name");
  dec->add_flag("--lenient", d->lenient, "skip and count malformed lines instead of stopping at the first");
  dec->callback([d, &action] { action = [d] { return decode(d->file, d->csv, d->lenient); }; });

  auto p = std::make_shared<ReplayOptions>();
  auto* rep = app.add_subcommand("replay", "Replay a candump -L log onto a CAN interface, or into the node's or a board's code");
  rep->add_option("file", p->file, "FILE.log")->required();
  auto* iface = rep->add_option("--iface", p->iface, "send onto this interface (on the log's timing, absolute schedule)");
  auto* speed = rep->add_option("--speed", p->speed, "time scale: 2 plays twice as fast (default 1)")->check(CLI::PositiveNumber);
  auto* loop = rep->add_flag("--loop", p->loop, "repeat until SIGINT");
  const CLI::Validator map_form(
      [](std::string& m) {
        const auto eq = m.find('=');
        return eq == std::string::npos || eq == 0 || eq + 1 == m.size() ? "takes FROM=TO, not '" + m + "'" : std::string();
      },
      "FROM=TO");
  auto* map = rep->add_option("--map", p->maps, "FROM=TO: frames logged on FROM go to TO (repeatable)")->check(map_form);
  rep->add_option("--into", p->into, "node, or joint N (1 to the robot's joints): recompute with the host build and compare bit for bit")
      ->expected(1, 2)
      ->excludes(iface)
      ->excludes(speed)
      ->excludes(loop)
      ->excludes(map);
  rep->add_option("--config", p->config, "ROBOT.yaml for --into (default: the project's lwr7)");
  rep->add_option("--node-inputs", p->node_inputs,
                  "FILE: the node's parameters per cycle for --into node (default: node_inputs.json beside a log of flexctl sim)");
  rep->callback([p, &action] {
    if (!p->into.empty()) {
      check_into_form(p->into);
    } else if (p->iface.empty() && p->maps.empty()) {
      throw CLI::RequiredError("--iface IF (or --map FROM=TO), or --into node|joint N,");
    }
    action = [p] { return p->into.empty() ? replay_onto_bus(*p) : replay_into(*p); };
  });
}

}  // namespace flex::cli
