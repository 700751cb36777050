// CAN traces (flex/trace): the candump -L format read and written, malformed lines reported with
// their line numbers, decoding by the protocol, and replay into the node's and a board's code
// over a trace made in process by the same pair as `flexctl node` / `flexctl virtual-robot
// --lockstep` (bit-exact; a changed bit is named).
#include <algorithm>
#include <bit>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/closedloop/virtual_robot.hpp"
#include "flex/io/numbers.hpp"
#include "flex/io/numeric_csv.hpp"
#include "flex/node/node_core.hpp"
#include "flex/protocol/messages.hpp"
#include "flex/robot/controller_setup.hpp"
#include "flex/trace/candump_log.hpp"
#include "flex/trace/decode.hpp"
#include "flex/trace/joint_replay.hpp"
#include "flex/trace/node_inputs.hpp"
#include "flex/trace/node_replay.hpp"
#include "flex/trace/scope.hpp"
#include "flex/trace/sim_log_time.hpp"

using namespace flex;

namespace {

const robot::Robot& lwr7() {
  static const auto r = robot::load_robot();
  return r;
}

// A lockstep session as the kernel would order it: each node cycle's frames, then the robot's
// step, 1 ms apart.
// configuring_cycles: the node cycles of the boards' configuration before it (ticks_per_cycle
// board ticks each).
std::vector<trace::TraceFrame> lockstep_trace(int cycles, bool fd = true, int* configuring_cycles = nullptr) {
  const auto params = robot::node_params(lwr7());  // what flexctl node applies (and the replay)
  control::ControllerData controller(lwr7().model);
  node::NodeCoreOptions no = robot::node_core_options(lwr7(), fd, true);  // as flexctl node: the boards configured first
  no.pace_when_stopped = true;
  node::NodeCore core(no);
  closedloop::ClosedLoopOptions o;
  o.can_bus = true;
  o.external_node = true;
  o.bus.fd = fd;
  closedloop::ClosedLoop loop(lwr7(), params, o);
  std::vector<trace::TraceFrame> log;
  std::vector<protocol::CanFrame> back;
  std::int64_t t = 1700000000LL * 1000000000LL;
  const auto add = [&](const protocol::CanFrame& f) { log.push_back(trace::from_frame(f, t += 10000, "vcan0")); };
  // As run_virtual_robot in lockstep: the node's frames are pending until a command completes,
  // then the robot steps with them in its first tick (frames after the command wait).
  std::vector<protocol::CanFrame> pending;
  const auto step = [&](const node::NodeCore::Output& out) {
    for (int i = 0; i < out.count; ++i) {
      add(out.frames[i]);
      pending.push_back(out.frames[i]);
      if (!closedloop::completes_command(out.frames[i], fd, 7)) continue;
      protocol::CanFrame tx[64];
      for (int k = 0; k < loop.ticks_per_cycle(); ++k) {
        const int n = k == 0 ? loop.external_tick(pending.data(), static_cast<int>(pending.size()), tx, 64)
                             : loop.external_tick(nullptr, 0, tx, 64);
        for (int m = 0; m < n; ++m) {
          add(tx[m]);
          back.push_back(tx[m]);
        }
      }
      pending.clear();
    }
  };
  // `cycles` node cycles from the start-up on: the boards' configuration before it is extra.
  int configuring = 0;
  for (int c = 0; c < cycles;) {
    (core.phase() == node::NodePhase::kConfiguring ? configuring : c) += 1;  // the phase the cycle runs in
    node::NodeCore::Output out;
    core.cycle(lwr7().model, params, controller, back.data(), static_cast<int>(back.size()), out);
    back.clear();
    step(out);
  }
  node::NodeCore::Output end;
  core.finish(end);
  step(end);
  if (configuring_cycles != nullptr) *configuring_cycles = configuring;
  return log;
}

}  // namespace

TEST_CASE("candump -L lines: classic, FD, remote, 29-bit and error frames round trip", "[trace]") {
  // Written as candump -L writes them: "(%010lu.%06lu)"; 9 decimals only for nanoseconds.
  for (const std::string line : {"(1700000000.123456) can0 123#DEADBEEF", "(1700000000.000001) vcan0 020##1" "00112233445566778899AABBCCDDEEFF00112233",
                                 "(0000000001.500000) can1 7FF#", "(0000000002.000000) can0 12345678#01", "(0000000003.000000) can0 123#R",
                                 "(0000000003.000000) can0 123#R4", "(0000000004.000000) can0 20000080#0000000000000000",
                                 "(0000000005.123456789) can0 101##3AA"}) {
    INFO(line);
    const auto f = trace::parse_line(line, "x.log", 1);
    CHECK(trace::format_line(f) == line);
  }
  const auto fd = trace::parse_line("(1.000000) can0 020##5AABB", "x.log", 1);  // FDF set (newer kernels); seconds not padded
  CHECK(fd.t_ns == 1000000000);
  CHECK(fd.frame.fd);
  CHECK(fd.frame.brs);
  CHECK(fd.frame.len == 2);
  CHECK(trace::format_line(fd) == "(0000000001.000000) can0 020##1AABB");
  const auto dots = trace::parse_line("(1.000000) can0 123#DE.AD.BE.EF R", "x.log", 1);  // python-can's direction token
  CHECK(dots.frame.len == 4);
  CHECK(dots.frame.data[3] == 0xEF);
}

TEST_CASE("a malformed line is an error naming the file and line, lenient reading skips and counts", "[trace]") {
  for (const std::string bad : {"(1.0) can0", "1.000000 can0 123#00", "(1.000000) can0 12#00", "(1.000000) can0 800#00",
                                "(1.000000) can0 123#0", "(1.000000) can0 123#GG", "(1.000000) can0 123#000000000000000000",
                                "(1.000000) can0 123##1" "00112233445566778899", "(1.000000) can0 123##9AA", "(x.000000) can0 123#00",
                                "(99999999999.000000) can0 123#00"}) {  // seconds beyond int64 nanoseconds (found by fuzzing)
    std::istringstream in("(1.000000) can0 123#00\n\n" + bad + "\n(2.000000) can0 124#01\n");
    INFO(bad);
    try {
      trace::read_log(in, "t.log");
      FAIL("no error");
    } catch (const trace::TraceError& e) {
      CHECK(e.line() == 3);
      CHECK(std::string(e.what()).rfind("t.log:3: ", 0) == 0);
    }
    std::istringstream again("(1.000000) can0 123#00\n\n" + bad + "\n(2.000000) can0 124#01\n");
    const auto r = trace::read_log(again, "t.log", true);
    CHECK(r.frames.size() == 2);
    CHECK(r.skipped == 1);
    CHECK(r.skipped_lines == std::vector<int>{3});
  }
}

TEST_CASE("decoding: accepted frames' signals in SI units, unknown identifiers and rejected frames counted", "[trace]") {
  protocol::CommandMsg cmd;
  cmd.counter = 9;
  for (int j = 0; j < 7; ++j) cmd.u[j] = protocol::TorqueWire::from_double(1.5 * (j + 1));
  protocol::CanFrame good = protocol::encode_command(cmd), bad = good, unknown;
  bad.data[4] ^= 1;
  unknown.id = 0x3AB;
  unknown.len = 2;
  std::vector<trace::TraceFrame> frames = {trace::from_frame(good, 1000000000, "can0"), trace::from_frame(bad, 2000000000, "can0"),
                                           trace::from_frame(unknown, 3000000000, "can0"), trace::from_frame(unknown, 4000000000, "can0")};
  std::ostringstream csv;
  const auto s = trace::decode_trace(frames, &csv);
  CHECK(s.frames == 4);
  CHECK(s.accepted == 1);
  CHECK(s.rejected == 1);
  CHECK(s.rejected_by_reason.begin()->first.find("CRC") != std::string::npos);
  CHECK(s.unknown == 2);
  CHECK(s.unknown_ids.at(0x3AB) == 2);
  std::istringstream rows(csv.str());
  std::string header, row;
  std::getline(rows, header);
  std::getline(rows, row);
  CHECK(header.rfind("t_s,control.target,", 0) == 0);
  CHECK(header.find(",command.u_7,") != std::string::npos);
  CHECK(header.find(",state_7.theta,") != std::string::npos);
  CHECK(row.rfind("1.000000000,", 0) == 0);
  CHECK(row.find(",9,1,1.5,3,4.5,6,7.5,9,10.5,") != std::string::npos);  // counter, mode, u_1 ... u_7 in Nm
  CHECK(!std::getline(rows, row));  // rejected and unknown frames have no row
}

TEST_CASE("decoding: every CSV number reads back to its raw value bit for bit, 32-bit and float signals too", "[trace]") {
  // Raw values whose physical value needs more than 9 significant digits (2097152001 * 2^-21 =
  // 1000.000000477: "%.9g" printed 1000), a float's bits, a 24-bit angle's last LSB.
  std::int32_t scope[protocol::kMaxSignals] = {};
  scope[protocol::scope_data::kIndex] = 4;
  scope[protocol::scope_data::kCounter] = 7;
  const std::int32_t records[] = {2097152001, -2147483646, 2147483647, -2147483647 - 1, 1, -1, 123456789, -987654321, 3, 5, 7, 11};
  for (int k = 0; k < 12; ++k) scope[protocol::scope_data::kRecord0 + k] = records[k];
  std::int32_t write[protocol::kMaxSignals] = {};
  write[protocol::param_write::kParam] = 3;
  write[protocol::param_write::kOp] = 0;
  write[protocol::param_write::kValue] = std::bit_cast<std::int32_t>(0.1f);
  write[protocol::param_write::kCounter] = 1;
  std::int32_t state[protocol::kMaxSignals] = {};
  state[protocol::state::kTheta] = 8388607;
  state[protocol::state::kThetaDot] = -8388607;
  state[protocol::state::kTau] = -32767;
  state[protocol::state::kState] = 2;
  state[protocol::state::kCounter] = 9;
  struct Frame {
    const protocol::Layout& layout;
    int joint;
    const std::int32_t* raw;
    std::string column;  // "<frame>_<joint>." prefix of its columns
  };
  const Frame sent[] = {{protocol::kScopeDataLayout, 2, scope, "scope_data_2."}, {protocol::kParamWriteLayout, 5, write, "param_write_5."},
                        {protocol::kStateLayout, 3, state, "state_3."}};
  std::vector<trace::TraceFrame> frames;
  std::int64_t t_ns = 1700000000LL * 1000000000LL + 123456789;
  for (const Frame& f : sent) {
    protocol::CanFrame frame;
    REQUIRE(protocol::encode_raw(f.layout, f.joint, f.raw, frame));
    frames.push_back(trace::from_frame(frame, t_ns += 1001, "can0"));
  }
  std::ostringstream csv;
  REQUIRE(trace::decode_trace(frames, &csv).accepted == 3);
  std::istringstream rows(csv.str());
  std::string line;
  std::getline(rows, line);
  const std::vector<std::string> header = io::split_csv_line(line);
  for (const Frame& f : sent) {
    REQUIRE(std::getline(rows, line));
    const std::vector<std::string> cells = io::split_csv_line(line);
    REQUIRE(cells.size() == header.size());
    for (int k = 0; k < f.layout.signal_count; ++k) {
      const protocol::Signal& sig = f.layout.signals[k];
      const auto column = std::find(header.begin(), header.end(), f.column + sig.name) - header.begin();
      REQUIRE(column < static_cast<long>(header.size()));
      const std::string& text = cells[static_cast<std::size_t>(column)];
      INFO(f.column << sig.name << " = " << text);
      const auto value = io::parse_double(text);
      REQUIRE(value);
      const std::int32_t back = sig.is_float ? std::bit_cast<std::int32_t>(static_cast<float>(*value))
                                             : static_cast<std::int32_t>(std::ldexp(*value, sig.frac_bits));
      CHECK(back == f.raw[k]);
      if (!sig.is_float) CHECK(std::ldexp(static_cast<double>(f.raw[k]), -sig.frac_bits) == *value);  // the same double
    }
  }
}

TEST_CASE("replay into the node and into each board: bit-exact on a lockstep trace, a changed bit is named", "[trace]") {
  int configuring = 0;
  auto log = lockstep_trace(300, true, &configuring);
  CHECK(configuring > 10);  // the boards configured first: 8 stages, a commit, two queries each
  const auto node = trace::replay_into_node(lwr7(), log, true);
  INFO(node.first_mismatch);
  CHECK(node.bit_exact);
  CHECK(node.cycles == static_cast<std::uint64_t>(300 + configuring));
  for (int j = 1; j <= 7; ++j) {
    const auto joint = trace::replay_into_joint(lwr7(), log, true, j);
    INFO("joint " << j << ": " << joint.first_mismatch);
    CHECK(joint.bit_exact);
    CHECK(joint.frames_compared >= 300);
  }
  // A node command with u_4 one step off (a valid frame: its CRC recomputed): the replay names it.
  // (A frame that fails its CRC was changed on the bus: skipped and counted, not a mismatch.)
  for (std::size_t i = log.size() / 2; i < log.size(); ++i) {
    if (log[i].id == protocol::kCommandLayout.base_id) {
      protocol::CommandMsg c;
      REQUIRE(protocol::decode_command(log[i].frame, c) == protocol::DecodeStatus::kOk);
      c.u[3] = protocol::TorqueWire::from_raw(c.u[3].raw() + 1);
      log[i].frame = protocol::encode_command(c);
      const auto r = trace::replay_into_node(lwr7(), log, true);
      CHECK_FALSE(r.bit_exact);
      CHECK(r.first_mismatch.find("frame " + std::to_string(i)) != std::string::npos);
      CHECK(r.first_mismatch.find("u_4") != std::string::npos);
      log[i].frame.data[5] ^= 0x10;  // now corrupted on the bus: skipped
      const auto skipped = trace::replay_into_node(lwr7(), log, true);
      CHECK(skipped.bit_exact);
      CHECK(skipped.corrupted_skipped == 1);
      break;
    }
  }
  // A state of joint 5 with its counter changed (CRC recomputed): the board's replay names the
  // tick and the signal.
  auto log2 = lockstep_trace(50);
  for (auto& f : log2) {
    protocol::StateMsg st;
    if (f.id == protocol::frame_id(protocol::kStateLayout, 5) && protocol::decode_state(f.frame, 5, st) == protocol::DecodeStatus::kOk &&
        st.counter == 30) {
      st.counter = 31;
      f.frame = protocol::encode_state(st, 5);
      break;
    }
  }
  const auto r5 = trace::replay_into_joint(lwr7(), log2, true, 5);
  INFO(r5.first_mismatch);
  CHECK_FALSE(r5.bit_exact);
  CHECK(r5.first_mismatch.find("joint 5, id 105: trace frame ") != std::string::npos);
  CHECK(r5.first_mismatch.find("counter: recorded raw 31, computed raw 30") != std::string::npos);
  // The state of the 31st step after the configuration's cycles (3 ticks each).
  CHECK(r5.first_mismatch.find("tick " + std::to_string(93 + 3 * configuring) + ",") != std::string::npos);
}

namespace {

struct Board {
  Board() : config(closedloop::board_config(lwr7(), 1, robot::impedance_params(lwr7()), options())) {
    REQUIRE(fw::JointApp::create(config, app));
  }
  static closedloop::ClosedLoopOptions options() {
    closedloop::ClosedLoopOptions o;
    o.can_bus = true;
    return o;
  }
  // One tick with frames in; the board's frames go through the node's inbox to the assembler.
  void tick(std::vector<protocol::CanFrame> in, double tau_Nm) {
    fw::JointInputs inputs;
    inputs.tau_Nm = fw::TorqueQ::from_double(tau_Nm);
    const auto out = app.tick(in.data(), static_cast<int>(in.size()), inputs);
    for (int i = 0; i < out.frame_count; ++i) {
      const auto m = inbox.receive(out.frames[i]);
      if (m.kind == protocol::NodeInbox::Kind::kScopeStatus) last_status = m.scope_status;
      assembler.feed(m);
    }
  }
  protocol::CanFrame request(protocol::ScopeOp op, int ticks = 1, protocol::ScopeTrigger t = protocol::ScopeTrigger::kNow) {
    return protocol::encode_scope_request({op, static_cast<std::uint16_t>(ticks), t, counter++}, 2);
  }
  protocol::CanFrame command(double u) {
    protocol::CommandMsg c;
    c.counter = command_counter++;
    for (auto& v : c.u) v = protocol::TorqueWire::from_double(u);
    return protocol::encode_command(c);
  }
  fw::JointAppConfig config;
  fw::JointApp app;
  protocol::NodeInbox inbox{7, false};
  trace::ScopeAssembler assembler{2};
  protocol::ScopeStatusMsg last_status;
  std::uint8_t counter = 0, command_counter = 0;
};

}  // namespace

TEST_CASE("scope: a capture while enabled, uploaded once disabled, recomputed bit for bit by replay-scope", "[scope]") {
  Board b;
  protocol::HeartbeatMsg hb;
  b.tick({protocol::encode_node_heartbeat(hb), b.command(10.0), protocol::encode_control({0, protocol::ControlCommand::kEnable, 0})}, 9.0);
  CHECK(b.app.state() == protocol::JointState::kReady);  // one request a tick: the heartbeat's, then the enable
  b.tick({}, 9.0);
  REQUIRE(b.app.state() == protocol::JointState::kEnabled);
  for (int k = 0; k < 20; ++k) b.tick({b.command(10.0)}, 9.0 + 0.2 * k);  // tau moving: tau' is not 0 at the start
  b.tick({b.request(protocol::ScopeOp::kArm, 101)}, 13.0);
  CHECK(b.last_status.phase == protocol::ScopePhase::kCapturing);  // armed, and triggered (now) in the same tick
  for (int k = 0; k < 150; ++k) b.tick(k % 3 == 0 ? std::vector<protocol::CanFrame>{b.command(10.0 + 0.1 * k)} : std::vector<protocol::CanFrame>{},
                                       9.0 + 0.05 * k);
  CHECK(b.last_status.phase == protocol::ScopePhase::kComplete);
  CHECK(b.last_status.captured == 101);
  b.tick({b.command(12.0), b.request(protocol::ScopeOp::kUpload)}, 10.0);
  CHECK(b.last_status.phase == protocol::ScopePhase::kRefusedEnabled);  // not while enabled: the cyclic budget
  b.tick({protocol::encode_control({0, protocol::ControlCommand::kDisable, 1})}, 10.0);
  b.tick({b.request(protocol::ScopeOp::kUpload)}, 10.0);
  for (int k = 0; k < 30 && !b.assembler.complete(); ++k) b.tick({}, 10.0);
  REQUIRE(b.assembler.complete());
  CHECK(b.inbox.counts().total_rejected() == 0);
  trace::ScopeCapture c = b.assembler.capture();
  CHECK(c.records.size() == 101);
  const std::string path = (std::filesystem::temp_directory_path() / "flex_test_scope.json").string();
  trace::write_scope_file(path, c);
  const auto back = trace::read_scope_file(path);
  CHECK(back.records.size() == 101);
  const auto r = trace::replay_scope(back, b.config.params);
  INFO(r.first_mismatch);
  CHECK(r.bit_exact);
  CHECK(r.ticks == 101);
  // The estimator's start state matters: without it the first ticks differ.
  auto cold = back;
  cold.header.has_previous = false;
  cold.header.tau_dot_raw = 0;
  CHECK_FALSE(trace::replay_scope(cold, b.config.params).bit_exact);
  // A changed record is named by its tick.
  auto bad = back;
  bad.records[57].tau_m_raw += 1;
  const auto rb = trace::replay_scope(bad, b.config.params);
  CHECK_FALSE(rb.bit_exact);
  CHECK(rb.first_mismatch.rfind("tick 57:", 0) == 0);
}

TEST_CASE("scope: a capture armed for the safe stop starts there, a bad file is a clear error", "[scope]") {
  Board b;
  protocol::HeartbeatMsg hb;
  b.tick({protocol::encode_node_heartbeat(hb), b.command(5.0), protocol::encode_control({0, protocol::ControlCommand::kEnable, 0})}, 5.0);
  b.tick({b.request(protocol::ScopeOp::kArm, 40, protocol::ScopeTrigger::kSafeStop)}, 5.0);
  for (int k = 0; k < 10; ++k) b.tick({b.command(5.0)}, 5.0);
  CHECK(b.last_status.phase == protocol::ScopePhase::kArmed);
  b.tick({protocol::encode_control({0, protocol::ControlCommand::kStop, 1})}, 5.0);
  for (int k = 0; k < 100; ++k) b.tick({}, 5.0 - 0.01 * k);
  CHECK(b.app.state() == protocol::JointState::kFault);
  CHECK(b.last_status.phase == protocol::ScopePhase::kComplete);
  CHECK(b.last_status.captured == 40);
  b.tick({b.request(protocol::ScopeOp::kUpload)}, 4.0);
  for (int k = 0; k < 20 && !b.assembler.complete(); ++k) b.tick({}, 4.0);
  REQUIRE(b.assembler.complete());
  CHECK(trace::replay_scope(b.assembler.capture(), b.config.params).bit_exact);

  const std::string path = (std::filesystem::temp_directory_path() / "flex_test_scope_bad.json").string();
  std::ofstream(path) << "{\"format\": \"flexjoint-scope-1\", \"joint\": 2, \"estimator\": {}, \"records\": []}";
  CHECK_THROWS_WITH(trace::read_scope_file(path), Catch::Contains(path) && Catch::Contains("previous_tau_raw"));
}

TEST_CASE("the simulator's node configures its boards at start-up: each set written and confirmed, and replayed from the node inputs", "[trace]") {
  for (const bool torque_feedback : {true, false}) {
    INFO(std::string(torque_feedback ? "with torque feedback (the robot's sets)" : "without (B_theta = B: the node inputs carry the sets)"));
    std::vector<trace::TraceFrame> log;
    trace::NodeInputs inputs;
    closedloop::ClosedLoopOptions o;
    o.can_bus = true;
    o.torque_feedback = torque_feedback;
    o.bus_monitor = [&](const protocol::CanFrame& f, double t_s) {
      log.push_back(trace::from_frame(f, std::llround(t_s * 1e9), trace::kSimInterface));
    };
    o.node_params_monitor = [&](std::uint64_t cycle, const control::ImpedanceParams& p) { inputs.record(cycle, p); };
    o.node_boards_monitor = [&](const node::BoardConfigOptions& b) { inputs.boards.assign(b.params, b.params + b.joints); };
    closedloop::ClosedLoop loop(lwr7(), robot::node_params(lwr7()), o);
    for (int k = 0; k < 50; ++k) loop.cycle();
    REQUIRE(inputs.boards.size() == 7);
    // Every field of every joint staged, each set committed, before anything runs (t = 0).
    int writes = 0, applied = 0;
    for (const auto& f : log) {
      int joint = 0;
      const protocol::Layout* l = protocol::layout_for_id(f.id, joint);
      if (f.t_ns == 0 && l == &protocol::kParamWriteLayout) ++writes;
      protocol::ParamAckMsg a;
      if (f.t_ns == 0 && l == &protocol::kParamAckLayout && protocol::decode_param_ack(f.frame, joint, a) == protocol::DecodeStatus::kOk &&
          a.status == static_cast<std::uint8_t>(protocol::AckStatus::kApplied)) {
        ++applied;
      }
    }
    CHECK(writes == 7 * (kTorqueLoopFieldCount + 1));
    CHECK(applied == 7);
    CHECK(loop.node_stats().starting_cycles > 2);
    for (int j = 1; j <= 7; ++j) {
      const TorqueLoopParams& board = loop.board(j).params();
      CHECK(board.desired_motor_inertia_kgm2 == static_cast<double>(static_cast<float>(inputs.boards[static_cast<std::size_t>(j - 1)].desired_motor_inertia_kgm2)));
    }
    const auto node = trace::replay_into_node(lwr7(), log, true, &inputs);
    INFO(node.first_mismatch);
    CHECK(node.bit_exact);
    CHECK(trace::replay_into_joint(lwr7(), log, true, 3).bit_exact);
    // The node inputs as flexctl sim writes them, read back.
    const trace::NodeInputs back = trace::node_inputs_from_json(trace::to_json(inputs), robot::node_params(lwr7()), "node_inputs.json");
    REQUIRE(back.boards.size() == 7);
    CHECK(std::memcmp(&back.boards[4], &inputs.boards[4], sizeof(TorqueLoopParams)) == 0);
    if (!torque_feedback) {
      // Without the sets the replay writes the robot's: it differs at the first of B_theta's writes.
      trace::NodeInputs without = inputs;
      without.boards.clear();
      CHECK_FALSE(trace::replay_into_node(lwr7(), log, true, &without).bit_exact);
    }
  }
}

TEST_CASE("a trace of the simulator (interface sim0) replays into the node and every board bit for bit", "[trace]") {
  std::vector<trace::TraceFrame> log;
  closedloop::ClosedLoopOptions o;
  o.can_bus = true;
  o.bus.corruption_probability = 0.002;  // rejected frames are part of what the code must reproduce
  o.bus_monitor = [&](const protocol::CanFrame& f, double t_s) {
    log.push_back(trace::from_frame(f, std::llround(t_s * 1e9), trace::kSimInterface));
  };
  o.faults.joint_silent.push_back({6, {400 / lwr7().config.node_rate_hz}});  // the node stops every joint; the boards' safe stop follows
  closedloop::ClosedLoop loop(lwr7(), robot::node_params(lwr7()), o);
  for (int k = 0; k < 500; ++k) loop.cycle();
  REQUIRE(loop.node_stats().stopped);
  const auto node = trace::replay_into_node(lwr7(), log, true);
  INFO(node.first_mismatch);
  CHECK(node.bit_exact);
  CHECK(node.cycles >= 500);
  for (int j = 1; j <= 7; ++j) {
    if (j == 6) continue;  // silenced: its frames are not in the trace
    const auto joint = trace::replay_into_joint(lwr7(), log, true, j);
    INFO("joint " << j << ": " << joint.first_mismatch);
    CHECK(joint.bit_exact);
  }
}

TEST_CASE("the simulator's log times: whole microseconds on the same side of every tick, replayed as the exact times", "[trace]") {
  constexpr double kJoint_hz = 3000.0, kNode_hz = 1000.0;
  // Ticks at 333333 ns, 666667 ns, cycles at 1000000 ns (as the replays compute them).
  CHECK(trace::sim_log_time_ns(333333, kJoint_hz, kNode_hz) == 333000);  // at the tick: by it
  CHECK(trace::sim_log_time_ns(333334, kJoint_hz, kNode_hz) == 334000);  // just after: not by it
  CHECK(trace::sim_log_time_ns(333999, kJoint_hz, kNode_hz) == 333000 + 1000);
  CHECK(trace::sim_log_time_ns(333332, kJoint_hz, kNode_hz) == 333000);
  CHECK(trace::sim_log_time_ns(1000001, kJoint_hz, kNode_hz) == 1001000);  // just after a node cycle
  CHECK(trace::sim_log_time_ns(999999, kJoint_hz, kNode_hz) == 999000);
  CHECK(trace::sim_log_time_ns(500, kJoint_hz, kNode_hz) == 1000);  // not the start-up's t = 0
  CHECK(trace::sim_log_time_ns(2000000, kJoint_hz, kNode_hz) == 2000000);

  // A run over the bus (with corrupted frames), logged with exact and with rounded times: the
  // replays into the node and into every board give the same results.
  std::vector<trace::TraceFrame> exact, rounded;
  closedloop::ClosedLoopOptions o;
  o.can_bus = true;
  o.bus.corruption_probability = 0.002;
  o.bus_monitor = [&](const protocol::CanFrame& f, double t_s) {
    const std::int64_t t_ns = std::llround(t_s * 1e9);
    exact.push_back(trace::from_frame(f, t_ns, trace::kSimInterface));
    rounded.push_back(trace::from_frame(f, trace::sim_log_time_ns(t_ns, kJoint_hz, kNode_hz), trace::kSimInterface));
  };
  REQUIRE(lwr7().config.joint_rate_hz == kJoint_hz);
  REQUIRE(lwr7().config.node_rate_hz == kNode_hz);
  closedloop::ClosedLoop loop(lwr7(), robot::node_params(lwr7()), o);
  for (int k = 0; k < 500; ++k) loop.cycle();
  REQUIRE(exact.size() > 3000);
  for (std::size_t i = 0; i < exact.size(); ++i) {
    const std::int64_t t = exact[i].t_ns, r = rounded[i].t_ns;
    CHECK(r % 1000 == 0);
    CHECK(std::abs(r - t) < 1000);
    if (i > 0) CHECK(r >= rounded[i - 1].t_ns);
    // The same side of the ticks and cycles around it.
    for (const double rate_hz : {kJoint_hz, kNode_hz}) {
      const auto k0 = static_cast<std::int64_t>(static_cast<double>(t) * 1e-9 * rate_hz);
      for (std::int64_t k = k0 - 1; k <= k0 + 2; ++k) {
        const auto at = static_cast<std::int64_t>(std::llround(static_cast<double>(k) * (1.0 / rate_hz) * 1e9));
        if ((r <= at) != (t <= at)) FAIL_CHECK("frame " << i << " at " << t << " ns, logged " << r << ": crosses " << at);
      }
    }
  }
  const auto node_exact = trace::replay_into_node(lwr7(), exact, true), node_rounded = trace::replay_into_node(lwr7(), rounded, true);
  CHECK(node_rounded.bit_exact == node_exact.bit_exact);
  CHECK(node_rounded.cycles == node_exact.cycles);
  CHECK(node_rounded.frames_compared == node_exact.frames_compared);
  CHECK(node_rounded.first_mismatch == node_exact.first_mismatch);
  CHECK(node_rounded.frames_compared > 0);
  for (int j = 1; j <= 7; ++j) {
    const auto a = trace::replay_into_joint(lwr7(), exact, true, j), b = trace::replay_into_joint(lwr7(), rounded, true, j);
    INFO("joint " << j << ": " << a.first_mismatch << " / " << b.first_mismatch);
    CHECK(b.bit_exact == a.bit_exact);
    CHECK(b.steps == a.steps);
    CHECK(b.frames_compared == a.frames_compared);
    CHECK(b.first_mismatch == a.first_mismatch);
  }
}

TEST_CASE("replay of a classic CAN lockstep trace (command parts, state halves) is bit-exact", "[trace]") {
  const auto log = lockstep_trace(200, false);
  const auto node = trace::replay_into_node(lwr7(), log, false);
  INFO(node.first_mismatch);
  CHECK(node.bit_exact);
  for (int j = 1; j <= 7; ++j) {
    const auto joint = trace::replay_into_joint(lwr7(), log, false, j);
    INFO("joint " << j << ": " << joint.first_mismatch);
    CHECK(joint.bit_exact);
    CHECK(joint.frames_compared >= 400);  // state A and B halves
  }
}
