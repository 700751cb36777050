// The simulator from Python: a scenario of flexctl sim run whole (its trace as numpy arrays, its
// summary as a dict), and the simulated robot stepped one node cycle at a time under the paper's
// Cartesian impedance law, retuned from Python between (or during) the steps. The loop runs in
// C++ with the GIL released.
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include <memory>
#include <mutex>

#include "bindings.hpp"
#include "flex/api/impedance_laws.hpp"
#include "flex/api/robot_session.hpp"
#include "flex/sim/contacts.hpp"
#include "flex/scenarios/scenario_setup.hpp"
#include "flex/trace/node_inputs.hpp"
#include "handles.hpp"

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

// flexctl sim's run without its files: the same set-up (scenario_setup.hpp), the same numbers.
// A node that faulted in a scenario that injects no fault is flexctl sim's error: a RuntimeError
// with its message, the run attached as its `result`.
py::dict run_scenario(const std::string& scenario, const std::string& config, const std::vector<std::string>& overrides,
                      const std::string& transport) {
  std::unique_ptr<scenarios::ScenarioResult> result;
  {
    py::gil_scoped_release release;
    const scenarios::PreparedScenario run = scenarios::prepare_scenario(scenario, config, overrides, transport);
    result = std::make_unique<scenarios::ScenarioResult>(
        scenarios::simulate_scenario(run.setup.scenario, run.robot, run.setup.options, run.context));
  }
  py::dict out, runs;
  out["summary"] = to_python(result->summary);
  for (const scenarios::Run& run : result->runs) {
    py::dict r;
    r["trace"] = trace_arrays(run.trace);
    r["can_log"] = run.can_log;
    r["node_inputs"] = run.can_log.empty() ? py::object(py::none()) : to_python(trace::to_json(run.node_inputs));
    r["figures"] = to_python(run.figures);
    runs[py::str(run.name)] = r;
  }
  out["runs"] = runs;
  if (!result->runs.empty()) out["trace"] = runs[py::str(result->runs.front().name)]["trace"];  // the (first) run's
  if (const std::string fault = scenarios::unexpected_fault(result->summary); !fault.empty()) {
    py::object error = py::reinterpret_steal<py::object>(PyObject_CallFunction(PyExc_RuntimeError, "s", fault.c_str()));
    error.attr("result") = out;
    PyErr_SetObject(PyExc_RuntimeError, error.ptr());
    throw py::error_already_set();
  }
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

  // Up to `cycles` node cycles (the start-up was done at construction); false once the run has
  // ended. Between chunks of cycles it takes the GIL back to see a signal (Ctrl-C raises
  // KeyboardInterrupt there).
  bool step(std::int64_t cycles) {
    if (cycles < 0) throw py::value_error("cycles: " + std::to_string(cycles) + ", not >= 0");
    constexpr std::int64_t kChunk = 100;  // 0.1 s of robot time at 1 kHz: a few ms of CPU
    for (std::int64_t done = 0; done < cycles;) {
      const std::int64_t chunk = std::min(kChunk, cycles - done);
      {
        py::gil_scoped_release release;
        const std::lock_guard<std::mutex> lock(mutex_);
        for (std::int64_t k = 0; k < chunk; ++k) {
          if (!control_->step()) return false;
        }
      }
      done += chunk;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
    py::gil_scoped_release release;  // as above: a step in another thread may hold the lock
    const std::lock_guard<std::mutex> lock(mutex_);
    return !control_->done();
  }

  void set_tip_wrench(const VectorIn& w) {
    const model::Vector6 value = vector6(w, "wrench");
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex_);
    wrench_.value = value;
    session_->simulation().set_tip_force(value.isZero(0.0) ? nullptr : &wrench_);
  }

  // The state and the run so far, copied under the lock with the GIL released (a step in another
  // thread holds the lock), then made Python objects.
  py::dict state() {
    struct Snapshot {
      double t_s = 0.0, tip_error_m = 0.0;
      std::uint64_t cycle = 0;
      bool running = false;
      sim::PlantState plant;
      Eigen::Matrix4d tip;
      model::Vector6 wrench;
      model::VectorJ u;
    } s;
    {
      py::gil_scoped_release release;
      const std::lock_guard<std::mutex> lock(mutex_);
      closedloop::ClosedLoop& loop = session_->simulation();
      s.t_s = loop.time_s();
      s.cycle = control_->result().cycles;
      s.running = !control_->done();
      s.plant = loop.plant().state();
      s.tip = loop.plant().tip_pose().matrix();
      s.wrench = loop.plant().tip_wrench();
      s.u = loop.command();
      s.tip_error_m = law_.tip_error_m();
    }
    py::dict d;
    d["t_s"] = s.t_s;
    d["cycle"] = s.cycle;
    d["running"] = s.running;
    d["theta_rad"] = s.plant.theta;
    d["theta_dot_rad_per_s"] = s.plant.theta_d;
    d["q_rad"] = s.plant.q;
    d["qd_rad_per_s"] = s.plant.qd;
    d["tip"] = s.tip;
    d["tip_wrench"] = s.wrench;
    d["u_Nm"] = s.u;
    d["tip_error_m"] = s.tip_error_m;
    return d;
  }

  py::dict result() {
    api::ControlResult r;
    std::uint64_t changes = 0;
    double max_tip_error_m = 0.0;
    {
      py::gil_scoped_release release;
      const std::lock_guard<std::mutex> lock(mutex_);
      r = control_->result();
      changes = law_.changes_taken();
      max_tip_error_m = law_.max_tip_error_m();
    }
    py::dict d;
    d["started"] = r.started;
    d["completed"] = r.completed;
    d["reason"] = r.reason;
    d["stopped_for_joint"] = r.stopped_for_joint;
    d["cycles"] = r.cycles;
    d["robot_time_s"] = r.robot_time_s;
    d["stiffness_changes_taken"] = changes;
    d["max_tip_error_m"] = max_tip_error_m;
    return d;
  }

  void finish() {
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex_);
    control_->finish();
  }

  api::CartesianImpedance& law() { return law_; }

 private:
  sim::ConstantWrench wrench_;  // before the session, whose plant may point at it: outlives it
  std::unique_ptr<api::RobotSession> session_;
  api::CartesianImpedance law_;  // refers to session_'s robot
  std::unique_ptr<api::ControlSession> control_;
  std::mutex mutex_;  // the loop, the plant's tip force, the law's cycle data: one step, change or read at a time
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
      .def(py::init([](const RobotHandle& h, double duration_s, std::optional<bool> fd) {
             if (!std::isfinite(duration_s) || duration_s < 0.0) {
               throw py::value_error("duration_s is " + std::to_string(duration_s) + ", not a finite number >= 0");
             }
             return std::make_unique<Simulation>(h.robot, duration_s, fd.value_or(h.robot.config.bus.format == "fd"));
           }),
           py::arg("robot"), py::arg("duration_s") = 10.0, py::arg("fd") = py::none(),
           "duration_s: robot time from the enable, then every joint disabled; fd: CAN FD or classic (default: the robot file's bus)")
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
