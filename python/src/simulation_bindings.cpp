// The simulator from Python: a scenario of flexctl sim run whole (its trace as numpy arrays, its
// summary as a dict), and the simulated robot stepped one node cycle at a time under the paper's
// Cartesian impedance law, retuned from Python between (or during) the steps. The loop runs in
// C++ with the GIL released.
#include <pybind11/stl.h>

#include <memory>
#include <mutex>

#include "bindings.hpp"
#include "flex/api/impedance_laws.hpp"
#include "flex/api/robot_session.hpp"
#include "flex/sim/contacts.hpp"
#include "flex/scenarios/scenario_setup.hpp"

namespace flex::python {

namespace {

// A trace's columns as numpy arrays (one float64 array a column).
py::dict trace_arrays(const scenarios::Recorder& trace) {
  py::dict columns;
  const std::size_t rows = trace.rows();
  for (std::size_t c = 0; c < trace.columns().size(); ++c) {
    py::array_t<double> column(static_cast<py::ssize_t>(rows));
    auto out = column.mutable_unchecked<1>();
    for (std::size_t r = 0; r < rows; ++r) out(static_cast<py::ssize_t>(r)) = trace.at(r, c);
    columns[py::str(trace.columns()[c])] = column;
  }
  return columns;
}

// flexctl sim's run without its files: the same setup (scenario_setup.hpp), the same numbers.
py::dict run_scenario(const std::string& scenario, const std::string& config, const std::vector<std::string>& overrides,
                      const std::string& transport) {
  if (!transport.empty() && transport != "can" && transport != "direct") {
    throw py::value_error("transport '" + transport + "': can or direct");
  }
  std::unique_ptr<scenarios::ScenarioResult> result;
  {
    py::gil_scoped_release release;
    scenarios::ScenarioFile setup = scenarios::scenario_setup(scenario);
    if (!config.empty()) setup.config = config;
    if (!transport.empty()) setup.options.can_bus = transport == "can";
    const robot::Robot robot = robot::load_robot(setup.config, overrides);
    scenarios::apply_robot_bus(setup.options, robot);
    result = std::make_unique<scenarios::ScenarioResult>(
        scenarios::simulate_scenario(setup.scenario, robot, setup.options, scenarios::scenario_context(setup.config, overrides)));
  }
  py::dict out, runs;
  out["summary"] = to_python(result->summary);
  for (const scenarios::Run& run : result->runs) {
    py::dict r;
    r["trace"] = trace_arrays(run.trace);
    r["can_log"] = run.can_log;
    r["figures"] = to_python(run.figures);
    runs[py::str(run.name)] = r;
  }
  out["runs"] = runs;
  out["trace"] = runs[py::str(result->runs.front().name)]["trace"];  // the (first) run's
  return out;
}


// The simulated robot under the Cartesian impedance law, one node cycle per step.
class Simulation {
 public:
  Simulation(const robot::Robot& robot, double duration_s, bool fd)
      : session_(api::RobotSession::simulated(robot, fd)),
        law_(session_->description(), session_->impedance_params()) {
    api::ControlOptions options;
    options.duration_s = duration_s;
    control_ = session_->start(law_, options);
  }

  // Up to `cycles` node cycles (start-up included); false once the run has ended.
  bool step(int cycles) {
    if (cycles < 0) throw py::value_error("cycles: " + std::to_string(cycles) + ", not >= 0");
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex_);
    for (int k = 0; k < cycles; ++k) {
      if (!control_->step()) return false;
    }
    return !control_->done();
  }

  void set_tip_wrench(const VectorIn& w) {
    const model::Vector6 value = vector6(w, "wrench");
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex_);
    wrench_.value = value;
    session_->simulation().set_tip_force(value.isZero(0.0) ? nullptr : &wrench_);
  }

  py::dict state() {
    py::dict d;
    const std::lock_guard<std::mutex> lock(mutex_);
    closedloop::ClosedLoop& loop = session_->simulation();
    const sim::PlantState& s = loop.plant().state();
    d["t_s"] = loop.time_s();
    d["cycle"] = control_->result().cycles;
    d["running"] = !control_->done();
    d["theta_rad"] = model::VectorJ(s.theta);
    d["theta_dot_rad_per_s"] = model::VectorJ(s.theta_d);
    d["q_rad"] = model::VectorJ(s.q);
    d["qd_rad_per_s"] = model::VectorJ(s.qd);
    d["tip"] = Eigen::Matrix4d(loop.plant().tip_pose().matrix());
    d["tip_wrench"] = model::Vector6(loop.plant().tip_wrench());
    d["u_Nm"] = model::VectorJ(loop.command());
    d["tip_error_m"] = law_.tip_error_m();
    return d;
  }

  py::dict result() const {
    const api::ControlResult r = [this] {
      const std::lock_guard<std::mutex> lock(mutex_);
      return control_->result();
    }();
    py::dict d;
    d["started"] = r.started;
    d["completed"] = r.completed;
    d["reason"] = r.reason;
    d["stopped_for_joint"] = r.stopped_for_joint;
    d["cycles"] = r.cycles;
    d["robot_time_s"] = r.robot_time_s;
    d["stiffness_changes_taken"] = law_.changes_taken();
    d["max_tip_error_m"] = law_.max_tip_error_m();
    return d;
  }

  void finish() {
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex_);
    control_->finish();
  }

  api::CartesianImpedance& law() { return law_; }

 private:
  std::unique_ptr<api::RobotSession> session_;
  api::CartesianImpedance law_;  // refers to session_'s robot
  std::unique_ptr<api::ControlSession> control_;
  sim::ConstantWrench wrench_;
  mutable std::mutex mutex_;  // the loop and the plant's tip force: one step or change at a time
};

}  // namespace

void bind_simulation(py::module_& m) {
  m.def(
      "scenarios",
      [] {
        py::list list;
        for (const auto& s : scenarios::registry()) {
          py::dict d;
          d["name"] = s.name;
          d["description"] = s.description;
          d["injects_faults"] = s.injects_faults;
          list.append(d);
        }
        return list;
      },
      "flexctl sim's scenarios: name, description, injects_faults");
  m.def("run_scenario", &run_scenario, py::arg("scenario"), py::arg("config") = "", py::arg("overrides") = std::vector<std::string>{},
        py::arg("transport") = "",
        "Runs a scenario (a name or a scenario FILE.yaml) as flexctl sim does, without writing files: "
        "{'summary': dict (summary.json's), 'trace': {column: array}, 'runs': {name: {'trace', 'can_log', 'figures'}}}");

  py::class_<Simulation>(m, "Simulation",
                         "The simulated robot (its boards behind the simulated CAN bus) under the robot file's Cartesian "
                         "impedance law, one node cycle a step; the loop runs in C++ with the GIL released")
      .def(py::init<const robot::Robot&, double, bool>(), py::arg("robot"), py::arg("duration_s") = 10.0, py::arg("fd") = true,
           "duration_s: robot time from the enable, then every joint disabled")
      .def("step", &Simulation::step, py::arg("cycles") = 1, "runs up to `cycles` node cycles; False once the run has ended")
      .def(
          "set_target",
          [](Simulation& s, const VectorIn& position, const VectorIn& orientation_wxyz) {
            if (position.size() != 3) throw py::value_error("position: " + std::to_string(position.size()) + " values, not 3");
            if (orientation_wxyz.size() != 4) throw py::value_error("orientation_wxyz: " + std::to_string(orientation_wxyz.size()) + " values, not 4");
            s.law().set_target(Eigen::Vector3d(position), Eigen::Quaterniond(orientation_wxyz[0], orientation_wxyz[1], orientation_wxyz[2], orientation_wxyz[3]));
          },
          py::arg("position"), py::arg("orientation_wxyz"), "the set point x_s: position (m, base frame) and a quaternion w, x, y, z")
      .def(
          "set_link_stiffness", [](Simulation& s, const MatrixIn& K) { s.law().set_link_stiffness(matrix6(K, "link_stiffness")); },
          py::arg("link_stiffness"), "K_ex (6 x 6, N/m and Nm/rad), reached through the rate limit and the energy tank")
      .def(
          "set_damping_ratio", [](Simulation& s, const VectorIn& xi) { s.law().set_damping_ratio(vector6(xi, "damping_ratio")); },
          py::arg("damping_ratio"), "the damping ratios of the design, one per Cartesian direction")
      .def("set_tip_wrench", &Simulation::set_tip_wrench, py::arg("wrench"), "a constant tip wrench [force; moment] (base frame; zeros: none)")
      .def("state", &Simulation::state, "the plant's state (ground truth), the tip, the applied u, the law's tip error")
      .def("result", &Simulation::result, "the run so far: started, completed, the stop's reason, cycles")
      .def("finish", &Simulation::finish, "ends the run: every joint disabled");
}

}  // namespace flex::python
