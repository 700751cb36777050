// The board client against boards in process (the firmware's JointApp behind a link that ticks
// them in simulated time): the list with every identity page, parameters read, written whole and
// refused by rule, a second client continuing the parameter stream, the save into a board's flash
// and a board powered up from it, and the refusals for an enabled or an absent board.
#include <catch2/catch.hpp>
#include <cstring>
#include <deque>
#include <memory>
#include <vector>

#include "flex/boards/board_client.hpp"
#include "flex/boards/param_text.hpp"
#include "flex/common/joint_params_record.hpp"
#include "flex/firmware/joint_app.hpp"
#include "flex/firmware/params_storage.hpp"
#include "flex/hal/sim/sim_flash.hpp"

using namespace flex;
using protocol::CanFrame;

namespace {

constexpr double kTick_s = 1.0 / 3000.0;

// Boards on a bus: a frame sent reaches every board at its next tick; receive() runs one tick
// (simulated time) and hands out what the boards sent in it.
class SimBoards final : public boards::BoardLink {
 public:
  struct Board {
    int joint;
    std::unique_ptr<hal::sim::SimFlash> flash;
    std::unique_ptr<fw::FlashParamsStorage<hal::sim::SimFlash>> storage;
    fw::JointApp app;
  };

  void add(int joint, const TorqueLoopParams* boot = nullptr) {
    auto b = std::make_unique<Board>();
    b->joint = joint;
    b->flash = std::make_unique<hal::sim::SimFlash>(2);
    b->storage = std::make_unique<fw::FlashParamsStorage<hal::sim::SimFlash>>(*b->flash, 0);
    fw::JointAppConfig c;
    c.joint = joint;
    if (boot != nullptr) c.params = *boot;
    c.identity.hardware = 3;
    c.identity.firmware_version = 0x00010002u;
    c.identity.unique_id[0] = 0xABCD0000u + static_cast<std::uint32_t>(joint);
    c.storage = b->storage.get();
    REQUIRE(fw::JointApp::create(c, b->app));
    boards_.push_back(std::move(b));
  }
  Board& board(int joint) {
    for (auto& b : boards_) {
      if (b->joint == joint) return *b;
    }
    FAIL("no board " << joint);
    return *boards_.front();
  }

  bool send(const CanFrame& f) override {
    bus_.push_back(f);
    return true;
  }
  int receive(CanFrame* out, int max, double timeout_s) override {
    int n = 0;
    const double until = now_s_ + timeout_s;
    do {
      tick();
      while (!out_.empty() && n < max) {
        out[n++] = out_.front();
        out_.pop_front();
      }
    } while (n == 0 && now_s_ < until);
    return n;
  }
  double now_s() override { return now_s_; }

  // The node's side for an enable: heartbeat, command, enable (for the refusals).
  void enable_all() {
    protocol::HeartbeatMsg h;
    h.state = protocol::JointState::kReady;
    send(protocol::encode_node_heartbeat(h));
    protocol::CommandMsg m;
    send(protocol::encode_command(m));
    send(protocol::encode_control({0, protocol::ControlCommand::kEnable, 0}));
    tick();
    tick();
  }
  // Commands keep enabled boards from their watchdog while a client waits.
  bool feed = false;

 private:
  void tick() {
    std::vector<CanFrame> rx(bus_.begin(), bus_.end());
    bus_.clear();
    if (feed) {
      protocol::CommandMsg m;
      m.counter = ++command_counter_;
      rx.push_back(protocol::encode_command(m));
    }
    for (auto& b : boards_) {
      const fw::JointOutputs o = b->app.tick(rx.data(), static_cast<int>(rx.size()), fw::JointInputs{});
      for (int i = 0; i < o.frame_count; ++i) out_.push_back(o.frames[i]);
    }
    now_s_ += kTick_s;
  }
  std::vector<std::unique_ptr<Board>> boards_;
  std::deque<CanFrame> bus_, out_;
  double now_s_ = 0.0;
  std::uint8_t command_counter_ = 0;
};

TorqueLoopParams rounded(TorqueLoopParams p) {
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) p.*(f.member) = static_cast<double>(static_cast<float>(p.*(f.member)));
  return p;
}

}  // namespace

TEST_CASE("board client: the list names every board on the bus with each identity page", "[boards]") {
  SimBoards bus;
  for (int j : {1, 3, 7}) bus.add(j);
  boards::BoardClient client(bus);
  const boards::BoardList l = client.list();
  REQUIRE(l.boards.size() == 3);
  CHECK(l.enabled.empty());
  const int joints[] = {1, 3, 7};
  for (std::size_t i = 0; i < 3; ++i) {
    const boards::BoardIdentityReport& r = l.boards[i];
    CHECK(r.joint == joints[i]);
    CHECK(r.hardware == 3);
    CHECK(r.firmware_version == 0x00010002u);
    CHECK(r.unique_id[0] == 0xABCD0000u + static_cast<std::uint32_t>(joints[i]));
    CHECK(r.config_crc == params_record_crc(TorqueLoopParams{}));
  }
  CHECK(client.identity(3).unique_id[0] == l.boards[1].unique_id[0]);
}

TEST_CASE("board client: a set written whole, read back, and the CRC the node computes from it", "[boards]") {
  SimBoards bus;
  bus.add(2);
  boards::BoardClient client(bus);
  const boards::ParamValues values = {{TorqueLoopField::kStiffness, 8123.4}, {TorqueLoopField::kDamping, 17.3}};
  client.write_params(2, values);
  TorqueLoopParams expected;  // the fields not written stay as they were
  expected.stiffness_Nm_per_rad = static_cast<double>(8123.4f);
  expected.damping_Nms_per_rad = static_cast<double>(17.3f);
  const TorqueLoopParams read = client.read_params(2);
  CHECK(read.stiffness_Nm_per_rad == static_cast<double>(8123.4f));
  CHECK(read.damping_Nms_per_rad == static_cast<double>(17.3f));
  // binary32 on the wire: the board runs the values rounded to float, and says so by CRC.
  CHECK(bus.board(2).app.params().stiffness_Nm_per_rad == static_cast<double>(8123.4f));
  CHECK(client.read_page(2, static_cast<std::uint8_t>(protocol::InfoPage::kConfigCrc)) == params_record_crc(expected));
  // Every field written: the robot's set as the wire carries it.
  TorqueLoopParams robot;
  robot.desired_motor_inertia_kgm2 = 0.13;
  boards::ParamValues all;
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) all.push_back({f.field, robot.*(f.member)});
  client.write_params(2, all);
  CHECK(client.read_page(2, static_cast<std::uint8_t>(protocol::InfoPage::kConfigCrc)) == params_record_crc(rounded(robot)));
}

TEST_CASE("board client: a refused set names the rule and the joint, and the board keeps its set", "[boards]") {
  SimBoards bus;
  bus.add(4);
  boards::BoardClient client(bus);
  const std::uint32_t before = client.read_page(4, static_cast<std::uint8_t>(protocol::InfoPage::kConfigCrc));
  CHECK_THROWS_WITH(client.write_params(4, {{TorqueLoopField::kStiffness, -5.0}}), "joint 4 refused the set: joint stiffness K must be > 0");
  CHECK(client.read_page(4, static_cast<std::uint8_t>(protocol::InfoPage::kConfigCrc)) == before);
  // Not staged half: the next good write starts from the active set.
  client.write_params(4, {{TorqueLoopField::kDamping, 21.0}});
  CHECK(bus.board(4).app.params().stiffness_Nm_per_rad == TorqueLoopParams{}.stiffness_Nm_per_rad);
}

TEST_CASE("board client: a second client continues the board's parameter stream (not refused as a replay)", "[boards]") {
  SimBoards bus;
  bus.add(5);
  for (int run = 0; run < 3; ++run) {
    INFO("client " << run);
    boards::BoardClient client(bus);
    client.write_params(5, {{TorqueLoopField::kStiffness, 9000.0 + run}});
    CHECK(bus.board(5).app.params().stiffness_Nm_per_rad == 9000.0 + run);
  }
}

TEST_CASE("board client: a save survives the board's power cycle", "[boards]") {
  SimBoards bus;
  bus.add(6);
  boards::BoardClient client(bus);
  client.write_params(6, {{TorqueLoopField::kStiffness, 7777.0}});
  client.save(6);
  TorqueLoopParams loaded;
  const auto l = bus.board(6).storage->load(loaded);
  REQUIRE(l.found);
  REQUIRE(l.check.ok());
  CHECK(loaded.stiffness_Nm_per_rad == 7777.0);
  SimBoards again;
  again.add(6, &loaded);
  boards::BoardClient second(again);
  CHECK(second.read_params(6).stiffness_Nm_per_rad == 7777.0);
}

TEST_CASE("board client: an enabled board and an absent one are refused by name", "[boards]") {
  SimBoards bus;
  bus.add(1);
  bus.add(2);
  bus.enable_all();
  bus.feed = true;
  boards::BoardClient client(bus);
  CHECK_THROWS_WITH(client.write_params(1, {{TorqueLoopField::kStiffness, 9000.0}}),
                    "joint 1 is enabled: a board answers and takes parameters only while it is disabled");
  CHECK(bus.board(1).app.params().stiffness_Nm_per_rad == TorqueLoopParams{}.stiffness_Nm_per_rad);
  CHECK_THROWS_WITH(client.save(2), "joint 2 is enabled: a board answers and takes parameters only while it is disabled");
  const boards::BoardList l = client.list();
  CHECK(l.boards.empty());
  CHECK(l.enabled == std::vector<int>{1, 2});
  CHECK_THROWS_WITH(client.read_params(3), Catch::Contains("joint 3 did not answer"));
  CHECK_THROWS_WITH(client.read_page(9, 0), "joint 9: joints are numbered 1 to 7");
}

TEST_CASE("board client: a value read as binary32 prints as the shortest decimal of that binary32", "[boards]") {
  CHECK(boards::binary32_decimal(static_cast<double>(0.32f)) == 0.32);
  CHECK(boards::binary32_decimal(10000.0) == 10000.0);
  for (const double v : {0.1, 1e-7, 123456.789, 3.4e38, -2.5e-3}) {
    INFO(v);
    CHECK(static_cast<float>(boards::binary32_decimal(v)) == static_cast<float>(v));
  }
}
