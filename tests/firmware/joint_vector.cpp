// joint_vector: the bit-exact vectors of the joint board (firmware/board_io.hpp).
//   joint_vector record DIR [JOINT]   runs the simulated robot over CAN and records one board's
//                                     inputs: DIR/config.bin, sensors.bin, can_rx.bin
//   joint_vector replay DIR PREFIX    runs the host build of the board over them: DIR/PREFIXmotor.bin,
//                                     DIR/PREFIXcan_tx.bin (the M4 image writes the same files)
// The recorded run: start-up and enable, 1 s of holding the pose, the node silent for 30 ms (the
// watchdog expires: safe stop, brake, fault), commands resume (ignored; the node sees the faults
// and stops every joint), the node restarts (reset, starting, enable), 1 s,
// a stop request (fault), with 0.2 % of frames corrupted on the bus (rejected by the E2E check).
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/firmware/board_io.hpp"
#include "flex/robot/controller_setup.hpp"

using namespace flex;

namespace {

struct File {
  File(const std::string& file, const char* mode) : f(std::fopen(file.c_str(), mode)), path(file) {
    if (f == nullptr) {
      std::cerr << "joint_vector: cannot open " << path << "\n";
      std::exit(1);
    }
  }
  ~File() { std::fclose(f); }
  int read(std::uint8_t* out, int n) { return static_cast<int>(std::fread(out, 1, static_cast<std::size_t>(n), f)); }
  bool write(const std::uint8_t* in, int n) { return std::fwrite(in, 1, static_cast<std::size_t>(n), f) == static_cast<std::size_t>(n); }
  std::FILE* f;
  std::string path;
};

int record(const std::string& dir, int joint) {
  const robot::Robot robot = robot::load_robot();
  closedloop::ClosedLoopOptions options;
  options.can_bus = true;
  options.bus.corruption_probability = 0.002;
  options.seed = 7;
  closedloop::ClosedLoop loop(robot, robot::impedance_params(robot), options);
  File config(dir + "/config.bin", "wb"), sensors(dir + "/sensors.bin", "wb"), can_rx(dir + "/can_rx.bin", "wb");
  std::uint8_t c[fw::board_io::kConfigBytes];
  fw::board_io::encode_config(closedloop::board_config(robot, joint - 1, loop.params(), options), c);
  config.write(c, fw::board_io::kConfigBytes);
  std::uint64_t ticks = 0;
  bool overflow = false;
  loop.set_board_tap([&](int j, const fw::JointInputs& in, const protocol::CanFrame* frames, int count) {
    if (j != joint) return;
    std::uint8_t s[fw::board_io::kSensorBytes];
    fw::board_io::encode_inputs(in, s);
    sensors.write(s, fw::board_io::kSensorBytes);
    overflow = overflow || count > fw::board_io::kMaxFramesPerTick;
    fw::board_io::write_frames(can_rx, frames, count);
    ++ticks;
  });
  loop.reset_at_rest(robot::equilibrium(robot.config));  // again, with the tap: the start-up tick too
  const auto run = [&](int cycles) {
    for (int k = 0; k < cycles; ++k) loop.cycle();
  };
  run(1000);
  loop.set_node_silent(true);
  run(30);
  loop.set_node_silent(false);  // the node sees the boards' faults and stops every joint
  run(50);
  if (!loop.restart_node()) {  // the operator's recovery: reset, starting, enable
    std::cerr << "joint_vector: the node did not stop on the boards' faults\n";
    return 1;
  }
  run(1000);
  loop.send_control(protocol::ControlCommand::kStop);
  run(50);
  if (overflow) {
    std::cerr << "joint_vector: more than " << fw::board_io::kMaxFramesPerTick << " frames in one tick\n";
    return 1;
  }
  const auto& b = loop.board(joint);
  std::cout << "{\"ticks\":" << ticks << ",\"joint\":" << joint << ",\"frames_rejected\":" << b.counts().total_rejected()
            << ",\"final_state\":" << static_cast<int>(b.state()) << ",\"final_fault\":" << static_cast<int>(b.fault()) << "}\n";
  return 0;
}

int replay(const std::string& dir, const std::string& prefix) {
  File config(dir + "/config.bin", "rb"), sensors(dir + "/sensors.bin", "rb"), can_rx(dir + "/can_rx.bin", "rb");
  File motor(dir + "/" + prefix + "motor.bin", "wb"), can_tx(dir + "/" + prefix + "can_tx.bin", "wb");
  fw::JointApp app;
  std::uint32_t ticks = 0;
  fw::board_io::FileCanPort<File, File> port(can_rx, can_tx);
  const auto status = fw::board_io::run(config, sensors, port, motor, [] {}, app, ticks);
  std::cout << "{\"status\":" << static_cast<int>(status) << ",\"ticks\":" << ticks << "}\n";
  return status == fw::board_io::RunStatus::kOk ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "record" && (argc == 3 || argc == 4)) return record(argv[2], argc == 4 ? std::atoi(argv[3]) : 2);
  if (cmd == "replay" && argc == 4) return replay(argv[2], argv[3]);
  std::cerr << "usage: joint_vector record DIR [JOINT] | joint_vector replay DIR PREFIX\n";
  return 2;
}
