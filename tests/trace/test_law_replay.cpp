// A law of one's own over a recorded trace (trace::replay_law_into_node, the robot API's replay
// backend): the node's own law reproduces the recorded torques exactly, on a lockstep trace of
// flexctl node and on a simulator trace; another law's differences are measured; a law that
// throws stops the replay with the reason; RobotSession::replay runs a callback on a log file.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

#include "flex/api/robot_session.hpp"
#include "flex/closedloop/closed_loop.hpp"
#include "flex/io/input_error.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/trace/candump_log.hpp"
#include "flex/trace/node_replay.hpp"

using namespace flex;

namespace {

const robot::Robot& lwr7() {
  static const auto r = robot::load_robot();
  return r;
}

// flexctl sim's trace of a run over the simulated bus (interface sim0).
std::vector<trace::TraceFrame> sim_trace(int cycles) {
  std::vector<trace::TraceFrame> log;
  closedloop::ClosedLoopOptions o;
  o.can_bus = true;
  o.bus_monitor = [&](const protocol::CanFrame& f, double t_s) {
    log.push_back(trace::from_frame(f, std::llround(t_s * 1e9), trace::kSimInterface));
  };
  closedloop::ClosedLoop loop(lwr7(), robot::node_params(lwr7()), o);
  for (int k = 0; k < cycles; ++k) loop.cycle();
  return log;
}

// The gravity torques alone at theta: close to the impedance law at rest, not equal.
class GravityOnly final : public node::ControlLaw {
 public:
  node::LawStatus compute(const node::RobotState& s, model::VectorJ& u) override {
    if (++calls_ == throw_at_) throw std::runtime_error("a bug");
    u = model::gravity(lwr7().model, data_, s.theta);
    return node::LawStatus::kOk;
  }
  int throw_at_ = -1;

 private:
  model::Data data_{lwr7().model};
  int calls_ = 0;
};

}  // namespace

TEST_CASE("law replay: the node's own law over a simulator trace reproduces the recorded torques exactly", "[trace]") {
  const auto log = sim_trace(300);
  control::ControllerData controller(lwr7().model);
  const control::ImpedanceParams params = robot::node_params(lwr7());
  node::ImpedanceLaw own(lwr7().model, params, controller);
  const trace::LawReplayResult r = trace::replay_law_into_node(lwr7(), log, true, own);
  INFO(r.problem);
  CHECK(r.problem.empty());
  CHECK(r.commands_compared >= 300);
  CHECK(r.max_u_difference_Nm == 0.0);
  CHECK_FALSE(r.stopped);
}

TEST_CASE("law replay: another law's torques differ from the recording's by what it changes, and a throw stops it by name", "[trace]") {
  const auto log = sim_trace(300);
  GravityOnly gravity;
  const trace::LawReplayResult r = trace::replay_law_into_node(lwr7(), log, true, gravity);
  CHECK(r.commands_compared >= 300);
  CHECK(r.max_u_difference_Nm > 1e-3);  // no spring, no damping: not the recorded u
  CHECK(r.max_u_difference_Nm < 5.0);   // but the arm holds still: the difference is small
  CHECK(r.max_u_difference_joint >= 1);
  CHECK_FALSE(r.stopped);
  GravityOnly breaks;
  breaks.throw_at_ = 100;
  const trace::LawReplayResult b = trace::replay_law_into_node(lwr7(), log, true, breaks);
  CHECK(b.stopped);
  CHECK(b.stop_reason == node::StopReason::kLawThrew);
  CHECK(b.commands_compared == 99);  // the start-up's command and 98 cycles; the 100th call threw
}

TEST_CASE("law replay: the robot API's replay backend runs a callback on a candump log", "[trace]") {
  const auto log = sim_trace(200);
  const std::filesystem::path path = std::filesystem::temp_directory_path() / ("flex_test_law_replay_" + std::to_string(::getpid()) + ".log");
  {
    std::ofstream out(path);
    for (const auto& f : log) out << trace::format_line(f) << "\n";
  }
  auto arm = api::RobotSession::replay(lwr7(), path.string());
  std::uint64_t seen = 0;
  const api::Callback hold = [&](const api::State& s) {
    ++seen;
    return api::Command::torques(s.gravity());
  };
  api::ControlOptions o;
  o.budget_s = 1.0;  // function, not timing: a sanitizer build on a loaded CI machine overran 50 ms once
  const api::ControlResult r = arm->control(hold, o);
  std::filesystem::remove(path);
  INFO(r.reason);
  CHECK(r.started);
  CHECK(r.completed);
  CHECK(r.replay.commands_compared >= 200);
  CHECK(seen >= 200);
  CHECK(r.replay.max_u_difference_Nm > 0.0);
  GravityOnly law;
  CHECK_THROWS_AS(arm->start(law, o), std::logic_error);  // a replay keeps its own clock
  CHECK_THROWS_AS(api::RobotSession::replay(lwr7(), "/nonexistent/flex.log"), io::InputError);
}
