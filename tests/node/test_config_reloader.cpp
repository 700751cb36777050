// The config reloader (api/config_reloader.hpp) on a copy of the default robot file: a good
// reload reaches the running law (its stiffness through the transition), a broken file is
// refused with the reason and the law keeps its set; request() and a signal handler's flag both
// reach the reloader's thread.
#include <catch2/catch.hpp>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <unistd.h>

#include "flex/api/config_reloader.hpp"
#include "flex/closedloop/closed_loop.hpp"
#include "flex/io/robot_config.hpp"
#include "flex/robot/controller_setup.hpp"

using namespace flex;
namespace fs = std::filesystem;

namespace {

// A copy of the default robot's folder (the URDF beside it), removed at the end.
struct RobotCopy {
  fs::path dir = fs::temp_directory_path() / ("flex_test_reloader_" + std::to_string(::getpid()));
  fs::path file;
  RobotCopy() {
    const fs::path source = fs::path(io::default_robot_config_path());
    fs::remove_all(dir);
    fs::create_directories(dir);
    fs::copy(source.parent_path(), dir, fs::copy_options::recursive);
    file = dir / source.filename();
  }
  ~RobotCopy() { fs::remove_all(dir); }
  void replace(const std::string& key, const std::string& value) const {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    in.close();
    // The line "  key: value   # comment": its value replaced, the comment kept. (Plain string search:
    // std::regex trips GCC 12's maybe-uninitialized warning in the sanitizer build.)
    std::string edited = text.str();
    const std::string head = "\n  " + key + ":";
    const std::size_t at = edited.find(head);
    REQUIRE(at != std::string::npos);
    const std::size_t from = at + head.size();
    const std::size_t to = edited.find_first_of("#\n", from);
    edited.replace(from, to - from, " " + value + " ");
    std::ofstream(file) << edited;
  }
};

void take(api::TunableImpedance& law, const robot::Robot& robot, int cycles) {
  const model::VectorJ theta = robot::equilibrium(robot.config), zero = model::VectorJ::Zero(robot.model.n);
  model::VectorJ u(robot.model.n);
  for (int k = 0; k < cycles; ++k) REQUIRE(law.compute(node::RobotState{theta, zero, zero, 0, 0.0}, u) == node::LawStatus::kOk);
}

bool wait_for(const std::function<bool()>& done) {
  for (int k = 0; k < 200 && !done(); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return done();
}

}  // namespace

TEST_CASE("config reloader: a good file reaches the running law, a broken one is refused by name and changes nothing", "[reloader]") {
  const RobotCopy copy;
  const robot::Robot robot = robot::load_robot(copy.file.string());
  api::TunableImpedance law(robot, robot::node_params(robot));
  std::vector<std::string> reports;
  api::ConfigReloader reloader(robot, copy.file.string(), {}, law, nullptr,
                               [&](bool applied, const std::string& m) { reports.push_back(applied ? "applied" : m); });
  copy.replace("torque_rate_limit_Nm_per_s", "-5");
  const robot::ParamsUpdate bad = reloader.reload_now();
  CHECK_FALSE(bad.applied);
  CHECK_THAT(bad.error, Catch::Contains("torque_rate_limit_Nm_per_s"));
  take(law, robot, 1);
  CHECK(law.changes_taken() == 0);
  CHECK(law.running().torque_rate_limit_Nm_per_s == robot::node_params(robot).torque_rate_limit_Nm_per_s);

  copy.replace("torque_rate_limit_Nm_per_s", "50000");
  copy.replace("link_stiffness_N_per_m", "[600, 5000, 5000]");
  const robot::ParamsUpdate good = reloader.reload_now();
  REQUIRE(good.applied);
  take(law, robot, 1);
  CHECK(law.changes_taken() == 1);
  CHECK(law.running().torque_rate_limit_Nm_per_s == 50000.0);
  const model::Matrix6 target = robot::node_params(robot::load_robot(copy.file.string())).cartesian_stiffness;
  CHECK(law.running().cartesian_stiffness != target);  // on its way: the transition's rate limit
  take(law, robot, 1200);
  CHECK((law.running().cartesian_stiffness - target).norm() < 1e-9 * target.norm());
  CHECK(reloader.applied() == 1);
  CHECK(reloader.refused() == 1);
  REQUIRE(reports.size() == 2);
  CHECK(reports[1] == "applied");
}

TEST_CASE("config reloader: request() and a signal handler's flag reach its thread, and the flag is cleared", "[reloader]") {
  const RobotCopy copy;
  const robot::Robot robot = robot::load_robot(copy.file.string());
  api::TunableImpedance law(robot, robot::node_params(robot));
  volatile std::sig_atomic_t flag = 0;
  api::ConfigReloader reloader(robot, copy.file.string(), {}, law, &flag);
  reloader.request();
  CHECK(wait_for([&] { return reloader.applied() == 1; }));
  flag = 1;
  CHECK(wait_for([&] { return reloader.applied() == 2; }));
  CHECK(flag == 0);
  copy.replace("torque_rate_limit_Nm_per_s", "-5");
  reloader.request();
  CHECK(wait_for([&] { return reloader.refused() == 1; }));
}

TEST_CASE("config reloader: a file whose rates differ (they need a restart) is refused", "[reloader]") {
  const RobotCopy copy;
  const robot::Robot robot = robot::load_robot(copy.file.string());
  api::TunableImpedance law(robot, robot::node_params(robot));
  copy.replace("node_rate_hz", "500");
  api::ConfigReloader reloader(robot, copy.file.string(), {}, law);
  const robot::ParamsUpdate u = reloader.reload_now();
  CHECK_FALSE(u.applied);
  CHECK_THAT(u.error, Catch::Contains("rates"));
}
