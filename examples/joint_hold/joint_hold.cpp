// A user's own joint-space law through the robot API: gravity compensation at the motor
// position, a joint spring towards where the arm started and a damper. Run it against the
// simulated robot, or against a robot on a CAN interface (flexctl virtual-robot on vcan0):
//
//   joint_hold                          the simulated robot, 2 s as fast as the CPU allows
//   joint_hold --iface vcan0 [--lockstep] [--duration 2] [--budget 0.0005]
//
// One JSON line on stdout: whether the run started and completed, why it stopped if it did, its
// cycles, and how far the joints strayed from where they started.
#include <cstdio>
#include <cstring>
#include <string>

#include "flex/api/robot_session.hpp"

int main(int argc, char** argv) {
  std::string iface;
  flex::api::ControlOptions options;
  options.duration_s = 2.0;
  options.budget_s = 0.5e-3;  // half a 1 kHz cycle
  flex::api::SocketCanOptions bus;
  bus.realtime.sched_fifo = bus.realtime.lock_memory = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--iface") && i + 1 < argc) iface = argv[++i];
    else if (!std::strcmp(argv[i], "--duration") && i + 1 < argc) options.duration_s = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--budget") && i + 1 < argc) options.budget_s = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--lockstep")) bus.lockstep = true;
    else return std::fprintf(stderr, "usage: joint_hold [--iface IFACE [--lockstep]] [--duration S] [--budget S]\n"), 2;
  }
  const flex::robot::Robot robot = flex::robot::load_robot();  // the project's default arm (lwr7)
  auto arm = iface.empty() ? flex::api::RobotSession::simulated(robot) : flex::api::RobotSession::socketcan(robot, iface, bus);

  // The law: 300 Nm/rad and 30 Nms/rad per joint around the start, gravity from the model.
  flex::model::VectorJ theta0;
  double strayed_rad = 0.0;
  const flex::api::Callback hold = [&](const flex::api::State& s) {
    if (s.cycle == 0) theta0 = s.theta;
    strayed_rad = std::max(strayed_rad, (s.theta - theta0).cwiseAbs().maxCoeff());
    return flex::api::Command::torques(s.gravity() - 300.0 * (s.theta - theta0) - 30.0 * s.theta_dot);
  };

  const flex::api::ControlResult r = arm->control(hold, options);
  std::printf("{\"started\":%s,\"completed\":%s,\"reason\":\"%s\",\"cycles\":%llu,\"strayed_rad\":%.6g,"
              "\"callback_worst_s\":%.3g,\"limited_cycles\":%llu}\n",
              r.started ? "true" : "false", r.completed ? "true" : "false", r.reason.c_str(),
              static_cast<unsigned long long>(r.cycles), strayed_rad, r.callback_worst_s,
              static_cast<unsigned long long>(r.limited_cycles));
  return r.completed ? 0 : 1;
}
