// bench_node_timing [SECONDS]: the central node's timing at 1 kHz on this machine, on the wall
// clock, against the simulated bus: each cycle wakes on an absolute deadline (node::Pacer,
// clock_nanosleep TIMER_ABSTIME on CLOCK_MONOTONIC) and runs one closed-loop cycle over CAN (the
// node's cycle, the simulated bus, the 7 boards' ticks and the plant). Reported per run: wake-up
// lateness (median, 99th percentile, max), deadline misses, the cycle's work time; one run under
// SCHED_FIFO with mlockall, one under the normal scheduler. JSON on stdout.
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/node/realtime.hpp"
#include "flex/robot/controller_setup.hpp"

using namespace flex;

namespace {

nlohmann::json run(const robot::Robot& robot, double seconds, bool fifo) {
  nlohmann::json out;
  std::thread worker([&] {
    closedloop::ClosedLoopOptions options;
    options.can_bus = true;
    closedloop::ClosedLoop loop(robot, robot::impedance_params(robot), options);
    node::RealtimeRequest request;
    request.sched_fifo = request.lock_memory = fifo;
    const node::RealtimeResult rt = node::enter_realtime(request);
    const auto cycles = static_cast<std::size_t>(seconds * robot.config.node_rate_hz);
    node::LatenessStats lateness(cycles), work(cycles);
    node::Pacer pacer(1.0 / robot.config.node_rate_hz);
    pacer.start();
    for (std::size_t k = 0; k < cycles; ++k) {
      lateness.add(pacer.wait());
      const double t0 = node::monotonic_now_s();
      loop.cycle();
      work.add(node::monotonic_now_s() - t0);
    }
    out = {{"sched_fifo", rt.sched_fifo},
           {"mlockall", rt.memory_locked},
           {"notices", rt.notices},
           {"cycles", cycles},
           {"deadline_misses", pacer.deadline_misses()},
           {"skipped_periods", pacer.skipped_periods()},
           {"lateness_s", {{"median", lateness.median_s()}, {"p99", lateness.percentile_s(99.0)}, {"max", lateness.max_s()}}},
           {"cycle_work_s", {{"median", work.median_s()}, {"p99", work.percentile_s(99.0)}, {"max", work.max_s()}}},
           {"node_stopped", loop.node_stats().stopped}};
  });
  worker.join();
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 10.0;
  if (!(seconds > 0.0)) {
    std::cerr << "usage: bench_node_timing [SECONDS > 0]\n";
    return 2;
  }
  const robot::Robot robot = robot::load_robot();
  nlohmann::json j = {{"benchmark", "node_timing"},
                      {"rate_hz", robot.config.node_rate_hz},
                      {"seconds_per_run", seconds},
                      {"clock", "CLOCK_MONOTONIC, clock_nanosleep TIMER_ABSTIME"},
                      {"work", "closed-loop cycle over the simulated CAN bus (node, 7 boards x 3 ticks, plant)"}};
  j["runs"] = {{"sched_fifo", run(robot, seconds, true)}, {"sched_other", run(robot, seconds, false)}};
  std::cout << j.dump(1) << std::endl;
  return 0;
}
