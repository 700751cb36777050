// The real-time path allocates nothing: the C allocator (which Eigen calls directly) and global
// operator new/delete are replaced by counting versions, and the node's control cycle (and a
// plant step) run while the count is watched. AddressSanitizer owns malloc and new itself, so
// the asan build cannot count: there the checks report that they did not run (the host build
// runs them).
#include <catch2/catch.hpp>
#include <atomic>
#include <cstdlib>
#include <new>

#include "flex/api/impedance_laws.hpp"
#include "flex/api/robot_session.hpp"
#include "flex/control/impedance_controller.hpp"
#include "flex/control/stiffness_transition.hpp"
#include "flex/node/node_core.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/robot/controller_setup.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

#if !defined(__SANITIZE_ADDRESS__)
#define FLEX_COUNTS_MALLOC 1
// glibc's own entry points, so that the replacements below can forward to them.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t size) {
  ++g_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  ++g_allocations;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  ++g_allocations;
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t align, std::size_t size) {
  ++g_allocations;
  return __libc_memalign(align, size);
}
int posix_memalign(void** out, std::size_t align, std::size_t size) {
  ++g_allocations;
  *out = __libc_memalign(align, size);
  return *out ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}
#endif

#if FLEX_COUNTS_MALLOC
void* operator new(std::size_t size) {
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  if (void* p = std::aligned_alloc(static_cast<std::size_t>(align), (size + static_cast<std::size_t>(align) - 1) & ~(static_cast<std::size_t>(align) - 1))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#endif

// Under AddressSanitizer nothing is counted: say so instead of passing silently.
#define FLEX_REQUIRE_COUNTING()                                                          \
  do {                                                                                   \
    if (!FLEX_COUNTS_MALLOC) {                                                           \
      WARN("AddressSanitizer build: allocations are not counted; the host build checks"); \
      return;                                                                            \
    }                                                                                    \
  } while (false)

#ifndef FLEX_COUNTS_MALLOC
#define FLEX_COUNTS_MALLOC 0
#endif

TEST_CASE("the counting allocator counts", "[alloc]") {
  FLEX_REQUIRE_COUNTING();
  const long before = g_allocations.load();
  int* volatile p = new int(3);  // volatile: the allocation cannot be elided
  delete p;
  CHECK(g_allocations.load() - before == 1);
  // An Eigen dynamic matrix allocates through malloc (what the fixed-maximum-size types avoid).
  const long eigen_before = g_allocations.load();
  Eigen::MatrixXd m = Eigen::MatrixXd::Random(7, 7);
  volatile double sink = m(0, 0);
  (void)sink;
  CHECK(g_allocations.load() - eigen_before >= 1);
}

TEST_CASE("the node's control cycle allocates nothing (both damping designs, both modes)", "[alloc]") {
  FLEX_REQUIRE_COUNTING();
  const auto robot = flex::robot::load_robot();
  auto params = flex::robot::impedance_params(robot);
  flex::control::ControllerData data(robot.model);
  flex::model::VectorJ theta = flex::robot::equilibrium(robot.config);
  const flex::model::VectorJ theta_dot = flex::model::VectorJ::Constant(robot.model.n, 0.1);
  flex::control::compute(robot.model, params, data, theta, theta_dot);  // warm: first cycle
  for (const auto design : {flex::design::DampingDesign::kDoubleDiagonalization, flex::design::DampingDesign::kFactorization}) {
    for (const auto mode : {flex::control::Mode::kCartesian, flex::control::Mode::kJoint}) {
      params.damping_design = design;
      params.mode = mode;
      const long before = g_allocations.load();
      for (int k = 0; k < 1000; ++k) {
        theta[0] = 0.01 * std::sin(0.01 * k);
        REQUIRE(flex::control::compute(robot.model, params, data, theta, theta_dot) == flex::control::Status::kOk);
      }
      CHECK(g_allocations.load() - before == 0);
    }
  }
}

TEST_CASE("what a cycle may take over allocates nothing: a reloaded parameter set, a stiffness step", "[alloc]") {
  FLEX_REQUIRE_COUNTING();
  const auto robot = flex::robot::load_robot();
  const auto reloaded = flex::robot::impedance_params(robot);
  auto active = reloaded;
  flex::control::ControllerData data(robot.model);
  const flex::model::VectorJ theta = flex::robot::equilibrium(robot.config);
  const flex::model::VectorJ theta_dot = flex::model::VectorJ::Constant(robot.model.n, 0.1);
  flex::control::compute(robot.model, active, data, theta, theta_dot);
  flex::control::StiffnessTransition transition(active.cartesian_stiffness);
  transition.request(2.0 * active.cartesian_stiffness);
  const long before = g_allocations.load();
  for (int k = 0; k < 100; ++k) {
    active = reloaded;  // api::TunableImpedance takes a staged set over like this
    transition.update(data, theta_dot, active);
  }
  CHECK(g_allocations.load() - before == 0);
}

TEST_CASE("the retunable laws' cycle allocates nothing, a staged set point, stiffness or whole set taken over included", "[alloc]") {
  FLEX_REQUIRE_COUNTING();
  const auto robot = flex::robot::load_robot();
  const auto params = flex::robot::impedance_params(robot);
  flex::api::CartesianImpedance cartesian(robot, params);
  flex::api::JointImpedance joint(robot, params, flex::model::VectorJ::Constant(robot.model.n, 2000.0),
                                  flex::model::VectorJ::Constant(robot.model.n, 30.0));
  flex::model::VectorJ theta = flex::robot::equilibrium(robot.config), u(robot.model.n);
  const flex::model::VectorJ theta_dot = flex::model::VectorJ::Constant(robot.model.n, 0.1), tau = flex::model::VectorJ::Zero(robot.model.n);
  for (flex::api::TunableImpedance* law : {static_cast<flex::api::TunableImpedance*>(&cartesian), static_cast<flex::api::TunableImpedance*>(&joint)}) {
    const flex::node::RobotState state{theta, theta_dot, tau, 0, 0.0};
    REQUIRE(law->compute(state, u) == flex::node::LawStatus::kOk);  // warm: first cycle
    flex::model::Matrix6 softer = flex::robot::requested_link_stiffness(robot.config.controller);
    softer.topLeftCorner<3, 3>() *= 0.5;
    cartesian.set_link_stiffness(softer);  // staged outside the cycle (the setter may allocate)
    cartesian.set_target(params.desired_position_m + Eigen::Vector3d(0, 0, 0.01), params.desired_orientation);
    joint.set_target(theta);
    law->set_params(params);
    const long before = g_allocations.load();
    for (int k = 0; k < 200; ++k) {
      theta[0] = 0.01 * std::sin(0.01 * k);
      REQUIRE(law->compute(state, u) == flex::node::LawStatus::kOk);
    }
    CHECK(g_allocations.load() - before == 0);
    CHECK(law->changes_taken() >= 1);
  }
}

TEST_CASE("a plant step allocates nothing", "[alloc]") {
  FLEX_REQUIRE_COUNTING();
  const auto robot = flex::robot::load_robot();
  flex::sim::Plant plant(robot.model, flex::robot::plant_params(robot.config));
  plant.step(1.0 / 3000);
  const long before = g_allocations.load();
  for (int k = 0; k < 1000; ++k) plant.step(1.0 / 3000);
  CHECK(g_allocations.load() - before == 0);
}

TEST_CASE("the node's bus cycle (NodeCore: decode the states, supervise, the law, encode) allocates nothing", "[alloc]") {
  FLEX_REQUIRE_COUNTING();
  const auto robot = flex::robot::load_robot();
  const auto params = flex::robot::impedance_params(robot);
  flex::control::ControllerData data(robot.model);
  const flex::model::VectorJ theta = flex::robot::equilibrium(robot.config);
  for (const bool fd : {true, false}) {
    flex::node::NodeCore core(flex::node::NodeCoreOptions{robot.model.n, fd});
    flex::node::NodeCore::Output out;
    // Every joint's state, as the boards send it, with the given counter and a small motion.
    flex::protocol::CanFrame states[2 * flex::protocol::kMaxJoints];
    const auto fill_states = [&](int k, flex::protocol::JointState state = flex::protocol::JointState::kEnabled) {
      int count = 0;
      for (int j = 1; j <= robot.model.n; ++j) {
        flex::protocol::StateMsg m;
        m.theta = flex::protocol::ThetaWire::from_double(theta[j - 1] + 1e-4 * std::sin(0.01 * k));
        m.state = state;
        m.counter = static_cast<std::uint8_t>(k);
        if (fd) {
          states[count++] = flex::protocol::encode_state(m, j);
        } else {
          states[count++] = flex::protocol::encode_state_a(m, j);
          states[count++] = flex::protocol::encode_state_b(m, j);
        }
      }
      return count;
    };
    // The starting phase, as on a bus: heartbeat and idle command, then the first states of the
    // ready boards (counter 255, the one before the loop's first) and the node runs.
    core.cycle(robot.model, params, data, nullptr, 0, out);
    out.count = 0;
    const int first = fill_states(255, flex::protocol::JointState::kReady);
    core.cycle(robot.model, params, data, states, first, out);
    REQUIRE(core.phase() == flex::node::NodePhase::kRunning);
    const long before = g_allocations.load();
    for (int k = 0; k < 1000; ++k) {
      const int count = fill_states(k);
      out.count = 0;
      core.cycle(robot.model, params, data, states, count, out);
    }
    CHECK(g_allocations.load() - before == 0);
    CHECK(core.stats().states_received == 7u * 1000u);
    CHECK(core.counts().total_rejected() == 0);
    CHECK_FALSE(core.stats().stopped);
  }
}

TEST_CASE("a user's control callback through the robot API (api::RobotSession, the simulated robot) allocates nothing per cycle", "[alloc]") {
  FLEX_REQUIRE_COUNTING();
  const auto robot = flex::robot::load_robot();
  auto arm = flex::api::RobotSession::simulated(robot);
  // A torque answer with a model quantity asked for, then a Cartesian answer for the built-in law.
  bool cartesian = false;
  const flex::api::Callback law = [&](const flex::api::State& s) {
    if (cartesian) {
      Eigen::Isometry3d pose = s.tip();
      pose.translation().z() += 1e-3;
      return flex::api::Command::cartesian_target(pose);
    }
    return flex::api::Command::torques(s.gravity() - 30.0 * s.theta_dot);
  };
  flex::api::CallbackLaw adapter(law, robot, arm->impedance_params(), 1.0);
  flex::api::ControlOptions o;
  o.duration_s = 10.0;
  auto session = arm->start(adapter, o);
  for (int k = 0; k < 50; ++k) REQUIRE(session->step());  // running (the start-up was done by start())
  REQUIRE(session->node().phase() == flex::node::NodePhase::kRunning);
  for (const bool answer_cartesian : {false, true}) {
    cartesian = answer_cartesian;
    const long before = g_allocations.load();
    for (int k = 0; k < 500; ++k) REQUIRE(session->step());  // the node, the law, the boards and the plant
    CHECK(g_allocations.load() - before == 0);
  }
}
