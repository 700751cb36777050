// A firmware update of the virtual robot's boards (flexctl virtual-robot --flash-dir --key, the
// code it runs: ClosedLoop in external-node mode with VirtualBoardFlash) by the code `flexctl
// flash` runs (boards::update_boards), in process and simulated time: all 7 flashed and started,
// the new version reported and kept across a power-up, the configuration kept; each bad image
// refused by name (here or by the boards), a refusing board left in its bootloader and flashed
// again; an image that never confirms itself left at the next power-up; then the node holds
// the pose on the updated boards.
#include <catch2/catch.hpp>
#include <deque>
#include <filesystem>
#include <random>
#include <unistd.h>

#include "flex/boards/board_update.hpp"
#include "flex/closedloop/closed_loop.hpp"
#include "flex/closedloop/virtual_board_flash.hpp"
#include "flex/common/joint_params_record.hpp"
#include "flex/common/version.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/node/node_core.hpp"
#include "flex/robot/controller_setup.hpp"

using namespace flex;

namespace {

const robot::Robot& lwr7() {
  static const auto r = robot::load_robot();
  return r;
}

const std::vector<std::uint8_t> kKey(32, 0xA5);
const std::vector<int> kAll = {1, 2, 3, 4, 5, 6, 7};

std::vector<std::uint8_t> image(std::uint32_t version, boot::HardwareType hw = boot::HardwareType::kVirtual,
                                const std::vector<std::uint8_t>& key = kKey, std::size_t body_bytes = 20000, std::uint32_t link_address = 0) {
  std::mt19937 rng(version);
  std::vector<std::uint8_t> out(boot::kImageHeaderBytes + body_bytes);
  for (std::size_t i = boot::kImageHeaderBytes; i < out.size(); ++i) out[i] = static_cast<std::uint8_t>(rng());
  std::uint8_t header[boot::kImageHeaderBytes];
  boot::write_image_header({hw, version, 0xB0D1, static_cast<std::uint32_t>(body_bytes), 0, link_address}, out.data() + boot::kImageHeaderBytes,
                           key.data(), key.size(), header);
  std::copy(header, header + boot::kImageHeaderBytes, out.begin());
  return out;
}

struct Dir {
  Dir() : path(std::filesystem::temp_directory_path() / ("flex_virtual_update_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
  }
  ~Dir() { std::filesystem::remove_all(path); }
  std::filesystem::path path;
};

// The virtual robot powered up on the flash files in dir, behind a BoardLink: each receive runs
// the robot's ticks (boards, then their bootloaders) until a frame comes back.
class VirtualRobot final : public boards::BoardLink {
 public:
  explicit VirtualRobot(const std::string& dir, bool fd = true, const std::uint32_t (&body_addresses)[2] = {0, 0})
      : flash(dir, kKey, 1.0, body_addresses), params(robot::impedance_params(lwr7())), loop(lwr7(), params, options(flash, fd)) {}

  static closedloop::ClosedLoopOptions options(closedloop::VirtualBoardFlash& f, bool fd) {
    closedloop::ClosedLoopOptions o;
    o.can_bus = true;
    o.external_node = true;
    o.bus.fd = fd;
    o.board_storage = [&f](int joint, TorqueLoopParams& p) { return f.storage(joint, p); };
    o.board_identity = [&f](int joint) { return f.identity(joint); };
    return o;
  }
  bool send(const protocol::CanFrame& frame) override {
    to_boards.push_back(frame);
    return true;
  }
  int receive(protocol::CanFrame* out, int max, double timeout_s) override {
    const double until = now_s() + timeout_s;
    for (;;) {
      int n = 0;
      while (n < max && !to_host.empty()) {
        out[n++] = to_host.front();
        to_host.pop_front();
      }
      if (n > 0 || now_s() >= until) return n;
      tick();
    }
  }
  double now_s() override { return loop.time_s(); }
  void tick() {
    protocol::CanFrame tx[128];
    int sent = loop.external_tick(to_boards.data(), static_cast<int>(to_boards.size()), tx, 64);
    sent += flash.tick(loop, to_boards.data(), static_cast<int>(to_boards.size()), tx + sent, 64);
    to_boards.clear();
    to_host.insert(to_host.end(), tx, tx + sent);
    if (safe_stop_joint != 0) {  // that board reports a safe stop every tick
      protocol::StateMsg s;
      s.state = protocol::JointState::kSafeStop;
      s.counter = safe_stop_counter++;
      to_host.push_back(protocol::encode_state(s, safe_stop_joint));
    }
  }
  void run_for(double s) {
    const double until = now_s() + s;
    while (now_s() < until) tick();
    to_host.clear();
  }

  closedloop::VirtualBoardFlash flash;
  control::ImpedanceParams params;
  closedloop::ClosedLoop loop;
  std::vector<protocol::CanFrame> to_boards;
  std::deque<protocol::CanFrame> to_host;
  int safe_stop_joint = 0;
  std::uint8_t safe_stop_counter = 0;
};

boards::UpdateReport update(VirtualRobot& robot, const std::vector<std::uint8_t>& img, std::vector<int> joints = kAll,
                            bool fd = true) {
  boards::UpdateOptions o;
  o.client.fd = fd;
  o.flash.classic = !fd;
  return boards::update_boards(robot, std::move(joints), img, o);
}
boards::UpdateReport update(VirtualRobot& robot, const std::vector<std::vector<std::uint8_t>>& images, std::vector<int> joints = kAll) {
  return boards::update_boards(robot, std::move(joints), images, boards::UpdateOptions{});
}

std::uint32_t version_of(VirtualRobot& r, int joint) { return r.loop.board(joint).identity().firmware_version; }

}  // namespace

TEST_CASE("virtual robot update: all 7 flashed, the new version runs and is kept across a power-up with the configuration",
          "[flash]") {
  for (const bool fd : {true, false}) {
  INFO((fd ? "CAN FD" : "classic CAN"));
  Dir dir;
  const std::uint32_t v2 = boot::image_version(2, 3, 4);
  std::uint32_t crc3 = 0;
  {
    VirtualRobot r(dir.path.string(), fd);
    for (const int j : kAll) CHECK(version_of(r, j) == kProjectVersion);  // no image in a slot: the board's own
    crc3 = r.loop.board(3).config_crc();
    const boards::UpdateReport u = update(r, image(v2), kAll, fd);
    for (const auto& b : u.boards) INFO(b.message);
    REQUIRE(u.all_ok());
    CHECK(u.boards.size() == 7);
    for (const auto& b : u.boards) {
      REQUIRE(b.before);
      REQUIRE(b.after);
      CHECK(b.before->firmware_version == kProjectVersion);
      CHECK(b.after->firmware_version == v2);
      CHECK(b.after->build_id == 0xB0D1);
      CHECK(b.after->config_crc == b.before->config_crc);  // the configuration survives the update
      CHECK(b.attempts == 1);
    }
    CHECK(u.elapsed_s < 2.0);
    for (const int j : kAll) CHECK_FALSE(r.flash.in_bootloader(j));
    r.run_for(1.2);  // the new image confirms itself after 1 s without a fault
  }
  VirtualRobot again(dir.path.string(), fd);  // power-up on the same flash
  for (const int j : kAll) CHECK(version_of(again, j) == v2);
  CHECK(again.loop.board(3).config_crc() == crc3);
  }
}

TEST_CASE("virtual robot update: bad images refused by name, the boards keep their firmware, a refusing board is flashed again",
          "[flash]") {
  Dir dir;
  VirtualRobot r(dir.path.string());
  const auto refused = [&](const std::vector<std::uint8_t>& img, const std::string& text) {
    INFO(text);
    try {
      update(r, img);
      FAIL("not refused");
    } catch (const boards::BoardError& e) {
      CHECK_THAT(e.what(), Catch::Contains("refused, nothing was sent") && Catch::Contains(text));
    }
  };
  const std::uint32_t v2 = boot::image_version(2, 0, 0);
  refused(image(v2, boot::HardwareType::kVirtual, {}), "the image is not signed");
  refused(image(v2, boot::HardwareType::kMps2An386, kKey, 20000, 0x0002'0100), "joint 1 is a virtual board, the image is for mps2-an386");
  refused(image(v2, boot::HardwareType::kMps2An386), "the image is linked for neither slot of a mps2-an386 board");
  auto truncated = image(v2);
  truncated.resize(truncated.size() - 100);
  refused(truncated, "truncated");
  auto flipped = image(v2);
  flipped[boot::kImageHeaderBytes + 1000] ^= 0x10;
  refused(flipped, "does not match its CRC");
  refused(std::vector<std::uint8_t>(200, 0x42), "not a joint-board image");
  for (const int j : kAll) CHECK_FALSE(r.flash.in_bootloader(j));

  // Signed with another robot's key: only the boards can tell. Each refuses it; none is started.
  const boards::UpdateReport wrong = update(r, image(v2, boot::HardwareType::kVirtual, std::vector<std::uint8_t>(32, 0x11)), {2, 5});
  CHECK_FALSE(wrong.all_ok());
  for (const auto& b : wrong.boards) {
    CHECK_THAT(b.message, Catch::Contains("does not verify with this robot's key"));
    CHECK(b.attempts == 1);  // not sent again: the board's own check refused it
    CHECK(r.flash.in_bootloader(b.joint));
  }
  boards::BoardClient client(r);
  const boards::BoardList l = client.list();
  CHECK(l.boards.size() == 5);  // the others run their firmware on
  REQUIRE(l.in_bootloader.size() == 2);
  CHECK(l.in_bootloader[0].joint == 2);
  CHECK(l.in_bootloader[0].status.phase == protocol::BootPhase::kRefused);
  // A board left in its bootloader takes the next update.
  const boards::UpdateReport good = update(r, image(v2), {2, 5});
  REQUIRE(good.all_ok());
  for (const auto& b : good.boards) CHECK_FALSE(b.before);  // it was in its bootloader: no identity before
  CHECK(version_of(r, 2) == v2);
  CHECK(version_of(r, 1) == kProjectVersion);
}

TEST_CASE("virtual robot update: an image that never confirms itself is left at the next power-up", "[flash]") {
  Dir dir;
  const std::uint32_t v2 = boot::image_version(2, 0, 0), v3 = boot::image_version(3, 0, 0);
  {
    VirtualRobot r(dir.path.string());
    REQUIRE(update(r, image(v2)).all_ok());
    r.run_for(1.2);  // v2 confirmed
    REQUIRE(update(r, image(v3), {4}).all_ok());
    CHECK(version_of(r, 4) == v3);
    r.run_for(0.2);  // powered off before v3 confirmed itself
  }
  VirtualRobot r(dir.path.string());
  CHECK(version_of(r, 4) == v2);  // back to the previous image
  CHECK(version_of(r, 3) == v2);
}

TEST_CASE("virtual robot update: a board that is not ready is refused before anything is sent", "[flash]") {
  Dir dir;
  VirtualRobot r(dir.path.string());
  r.safe_stop_joint = 6;  // its state frames say safe stop
  try {
    update(r, image(boot::image_version(2, 0, 0)));
    FAIL("not refused");
  } catch (const boards::BoardError& e) {
    CHECK_THAT(e.what(), Catch::Contains("refused, nothing was sent: joint 6 is in safe_stop"));
  }
  for (const int j : kAll) CHECK_FALSE(r.flash.in_bootloader(j));
}

TEST_CASE("virtual robot update: the node configures and enables the updated boards, and holds the pose", "[flash]") {
  Dir dir;
  VirtualRobot r(dir.path.string());
  REQUIRE(update(r, image(boot::image_version(2, 0, 0))).all_ok());
  const node::NodeCoreOptions o = robot::node_core_options(lwr7(), true, true);
  node::NodeCore core(o);
  control::ControllerData controller(lwr7().model);
  model::Data data(lwr7().model);
  const Eigen::Vector3d tip0 = model::forward_kinematics(lwr7().model, data, r.loop.plant().state().q).translation();
  std::vector<protocol::CanFrame> back;
  double max_error = 0.0;
  for (int k = 0; k < 1500; ++k) {
    node::NodeCore::Output out;
    core.cycle(lwr7().model, r.params, controller, back.data(), static_cast<int>(back.size()), out);
    back.clear();
    r.to_boards.assign(out.frames, out.frames + out.count);
    for (int t = 0; t < r.loop.ticks_per_cycle(); ++t) r.tick();
    back.assign(r.to_host.begin(), r.to_host.end());
    r.to_host.clear();
    if (core.phase() == node::NodePhase::kRunning) {
      max_error = std::max(max_error, (model::forward_kinematics(lwr7().model, data, r.loop.plant().state().q).translation() - tip0).norm());
    }
  }
  CHECK(core.phase() == node::NodePhase::kRunning);
  for (const int j : kAll) CHECK(r.loop.board(j).state() == protocol::JointState::kEnabled);
  CHECK(max_error < 1e-3);
}

TEST_CASE("virtual robot update: boards whose slots have addresses take the image linked for the slot each updates, of two", "[flash]") {
  constexpr std::uint32_t kBodies[2] = {0x0800'4200, 0x0804'0200};  // as a G474's
  Dir dir;
  VirtualRobot r(dir.path.string(), true, kBodies);
  const std::uint32_t v2 = boot::image_version(2, 0, 0);
  const auto for_slot = [&](std::uint32_t version, int slot) { return image(version, boot::HardwareType::kVirtual, kKey, 20000, kBodies[slot]); };
  // A board without an image updates slot 1: the slot-0 image is refused at its first frame, and
  // the slot-1 image given then (not a retry of the same).
  boards::UpdateReport u = update(r, {for_slot(v2, 0), for_slot(v2, 1)});
  for (const auto& b : u.boards) INFO(b.message);
  REQUIRE(u.all_ok());
  for (const auto& b : u.boards) CHECK(b.attempts == 2);
  r.run_for(1.2);  // confirmed: the boards run slot 1 and update slot 0 next
  // One image, for the slot they run: refused by each board by name, each still in its bootloader
  // for the next attempt; the firmware in slot 1 not touched.
  const std::uint32_t v3 = boot::image_version(3, 0, 0);
  u = update(r, {for_slot(v3, 1)}, {2, 6});
  CHECK_FALSE(u.all_ok());
  for (const auto& b : u.boards) {
    CHECK_THAT(b.message, Catch::Contains("linked for another slot") && Catch::Contains("--image twice"));
    CHECK(b.attempts == 1);
  }
  u = update(r, {for_slot(v3, 1), for_slot(v3, 0)}, {2, 6});
  REQUIRE(u.all_ok());
  CHECK(version_of(r, 2) == v3);
  CHECK(version_of(r, 1) == v2);
  // Two images that are not one firmware, or both for one slot: refused before anything is sent.
  for (const auto& pair : {std::vector<std::vector<std::uint8_t>>{for_slot(v3, 0), for_slot(v2, 1)},
                           std::vector<std::vector<std::uint8_t>>{for_slot(v3, 0), for_slot(v3, 0)}}) {
    try {
      update(r, pair, {3});
      FAIL("not refused");
    } catch (const boards::BoardError& e) {
      CHECK_THAT(e.what(), Catch::Contains("refused, nothing was sent"));
    }
  }
}
