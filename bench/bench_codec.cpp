// The cyclic frames' codec on the host and what it costs the simulator: decode of a command and
// encode of a state by the fast path (fixed_layout.hpp) against the table path (decode_raw,
// encode_raw) in the same run, and `flexctl sim --scenario free-motion`'s closed loop over the
// simulated CAN bus with its log, as a real-time factor (simulated s per wall s; the goal:
// at least 40). Prints one JSON document on stdout.
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "bench_harness.hpp"
#include "flex/protocol/codec.hpp"
#include "flex/protocol/fixed_layout.hpp"
#include "flex/protocol/messages.hpp"
#include "flex/robot/robot.hpp"
#include "flex/scenarios/scenario.hpp"

using namespace flex;

int main() {
  bench::Settings settings;
  nlohmann::json out;
  out["statistic"] = "median over repetitions of the mean ns per call of a batch; fast and table path interleaved";
  protocol::CommandMsg cmd;
  for (int j = 0; j < protocol::kMaxJoints; ++j) cmd.u[j] = protocol::TorqueWire::from_double(1.5 * j - 4.0);
  const protocol::CanFrame command = protocol::encode_command(cmd);
  std::int32_t raw[protocol::kMaxSignals];
  const bench::Pair decode = bench::compare(
      [&](std::int64_t) { bench::do_not_optimize(protocol::decode_fixed<protocol::kCommandLayout>(0, command, raw)); },
      [&](std::int64_t) { bench::do_not_optimize(protocol::decode_raw(protocol::kCommandLayout, 0, command, raw)); }, settings);
  std::int32_t state_raw[protocol::kMaxSignals] = {123456, -65432, 1234, 2, 0, 7};
  protocol::CanFrame frame;
  const bench::Pair encode = bench::compare(
      [&](std::int64_t k) {
        state_raw[protocol::state::kCounter] = static_cast<std::int32_t>(k & 0xFF);
        protocol::encode_fixed<protocol::kStateLayout>(3, state_raw, frame);
        bench::do_not_optimize(frame);
      },
      [&](std::int64_t k) {
        state_raw[protocol::state::kCounter] = static_cast<std::int32_t>(k & 0xFF);
        protocol::encode_raw(protocol::kStateLayout, 3, state_raw, frame);
        bench::do_not_optimize(frame);
      },
      settings);
  out["decode_command_ns"] = {{"fast", decode.a_ns}, {"table", decode.b_ns}, {"speedup", decode.b_ns / decode.a_ns}};
  out["encode_state_ns"] = {{"fast", encode.a_ns}, {"table", encode.b_ns}, {"speedup", encode.b_ns / encode.a_ns}};

  // The simulator: free-motion (10 s simulated) over CAN with its log, as flexctl sim runs it
  // without plots; the median of 5 runs.
  const robot::Robot robot = robot::load_robot();
  closedloop::ClosedLoopOptions options;
  options.can_bus = true;
  const auto dir = std::filesystem::temp_directory_path() / "flex_bench_codec_free_motion";
  std::vector<double> wall_s;
  double simulated_s = 0.0;
  for (int run = 0; run < 5; ++run) {
    std::filesystem::remove_all(dir);
    const auto start = std::chrono::steady_clock::now();
    const nlohmann::json summary = scenarios::run_scenario("free-motion", robot, options, dir.string());
    wall_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    simulated_s = summary["duration_s"].get<double>();
  }
  std::filesystem::remove_all(dir);
  const double median_s = bench::median(wall_s);
  out["sim_free_motion"] = {{"simulated_s", simulated_s},
                            {"wall_s_median_of_5", median_s},
                            {"real_time_factor", simulated_s / median_s},
                            {"goal_real_time_factor", 40},
                            {"what", "scenarios::run_scenario(\"free-motion\") over the simulated CAN bus, trace, log and node inputs written"}};
  std::printf("%s\n", out.dump(1).c_str());
  return 0;
}
