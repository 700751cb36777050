// _flexjoint: the C++ side of the Python package flexjoint. The library's errors become Python
// exceptions with the messages flexctl prints after "flexctl: error: ": InputError (a file or
// value the checks refuse, "FILE:LINE: problem") and DesignError (a design condition that does
// not hold) are ValueErrors; std::invalid_argument a ValueError; any other a RuntimeError.
#include "bindings.hpp"
#include "flex/io/data_dir.hpp"
#include "flex/design/stiffness.hpp"
#include "flex/io/input_error.hpp"

PYBIND11_MODULE(_flexjoint, m) {
  namespace fp = flex::python;
  m.doc() = "flexjoint: Cartesian impedance control of flexible-joint arms (model, design, simulator, traces)";
  fp::py::register_exception<flex::io::InputError>(m, "InputError", PyExc_ValueError);
  fp::py::register_exception<flex::design::DesignError>(m, "DesignError", PyExc_ValueError);
  m.def("_set_package_data_dir", &flex::io::set_package_data_dir, fp::py::arg("path"),
        "where the installed package's data (share/flexjoint) is: searched after $FLEXJOINT_DATA_DIR");
  fp::bind_robot(m);
  fp::bind_model(m);
  fp::bind_design(m);
  fp::bind_simulation(m);
  fp::bind_traces(m);
}
