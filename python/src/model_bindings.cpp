// flexjoint.Model: a URDF's chain (model::Model) with its own buffers (model::Data), the
// rigid-body algorithms on numpy arrays. A Model is not for two threads at once (its buffers).
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/model/urdf_loader.hpp"
#include "handles.hpp"

namespace flex::python {

void bind_model(py::module_& m) {
  py::class_<ModelHandle>(m, "Model", "A serial chain from a URDF (base to tip) and its rigid-body algorithms")
      .def_property_readonly("n", [](const ModelHandle& h) { return h.model.n; }, "number of joints")
      .def_property_readonly("joint_names", [](const ModelHandle& h) { return h.model.joint_names; })
      .def_property_readonly("base_link", [](const ModelHandle& h) { return h.model.base_link; })
      .def_property_readonly("tip_link", [](const ModelHandle& h) { return h.model.tip_link; })
      .def_property_readonly("source", [](const ModelHandle& h) { return h.model.source; }, "the URDF it was loaded from")
      .def_property_readonly("lower_limit_rad", [](const ModelHandle& h) { return h.model.lower_limit_rad; })
      .def_property_readonly("upper_limit_rad", [](const ModelHandle& h) { return h.model.upper_limit_rad; })
      .def_property_readonly("velocity_limit_rad_per_s", [](const ModelHandle& h) { return h.model.velocity_limit_rad_per_s; })
      .def_property_readonly("effort_limit_Nm", [](const ModelHandle& h) { return h.model.effort_limit_Nm; })
      .def_property_readonly("gravity_m_per_s2", [](const ModelHandle& h) { return Eigen::Vector3d(h.model.gravity_m_per_s2); })
      .def(
          "forward_kinematics",
          [](ModelHandle& h, const VectorIn& q) -> Eigen::Matrix4d {
            return model::forward_kinematics(h.model, h.data, joint_vector(q, h.model.n, "q")).matrix();
          },
          py::arg("q"), "the tip's pose in the base frame, 4 x 4")
      .def(
          "jacobian", [](ModelHandle& h, const VectorIn& q) { return model::jacobian(h.model, h.data, joint_vector(q, h.model.n, "q")); },
          py::arg("q"), "the geometric Jacobian at the tip, 6 x n, rows [linear; angular], base frame")
      .def(
          "mass_matrix", [](ModelHandle& h, const VectorIn& q) { return model::crba(h.model, h.data, joint_vector(q, h.model.n, "q")); },
          py::arg("q"), "M(q), n x n (composite rigid body algorithm)")
      .def(
          "gravity", [](ModelHandle& h, const VectorIn& q) { return model::gravity(h.model, h.data, joint_vector(q, h.model.n, "q")); },
          py::arg("q"), "g(q), Nm")
      .def(
          "coriolis",
          [](ModelHandle& h, const VectorIn& q, const VectorIn& qd) {
            return model::coriolis(h.model, h.data, joint_vector(q, h.model.n, "q"), joint_vector(qd, h.model.n, "qd"));
          },
          py::arg("q"), py::arg("qd"), "C(q, qd) qd, Nm (gravity excluded)")
      .def(
          "nonlinear_effects",
          [](ModelHandle& h, const VectorIn& q, const VectorIn& qd) {
            return model::nonlinear_effects(h.model, h.data, joint_vector(q, h.model.n, "q"), joint_vector(qd, h.model.n, "qd"));
          },
          py::arg("q"), py::arg("qd"), "C(q, qd) qd + g(q), Nm")
      .def(
          "rnea",
          [](ModelHandle& h, const VectorIn& q, const VectorIn& qd, const VectorIn& qdd) {
            const int n = h.model.n;
            return model::rnea(h.model, h.data, joint_vector(q, n, "q"), joint_vector(qd, n, "qd"), joint_vector(qdd, n, "qdd"));
          },
          py::arg("q"), py::arg("qd"), py::arg("qdd"), "M(q) qdd + C(q, qd) qd + g(q), Nm (recursive Newton-Euler)")
      .def(
          "potential_energy",
          [](ModelHandle& h, const VectorIn& q) { return model::potential_energy(h.model, h.data, joint_vector(q, h.model.n, "q")); },
          py::arg("q"), "gravity's potential energy, J (zero at the base origin's height)")
      .def(
          "kinetic_energy",
          [](ModelHandle& h, const VectorIn& q, const VectorIn& qd) {
            return model::kinetic_energy(h.model, h.data, joint_vector(q, h.model.n, "q"), joint_vector(qd, h.model.n, "qd"));
          },
          py::arg("q"), py::arg("qd"), "1/2 qd^T M(q) qd, J")
      .def("__repr__", [](const ModelHandle& h) {
        return "<flexjoint.Model " + std::to_string(h.model.n) + " joints, " + h.model.base_link + " to " + h.model.tip_link + ">";
      });

  m.def(
      "load_urdf", [](const std::string& path, const std::string& base, const std::string& tip) { return ModelHandle(model::load_urdf(path, base, tip)); },
      py::arg("path"), py::arg("base") = "", py::arg("tip") = "",
      "A URDF's chain from base (default: the root link) to tip (default: the chain's end)");
  m.def(
      "parse_urdf",
      [](const std::string& xml, const std::string& name, const std::string& base, const std::string& tip) {
        return ModelHandle(model::parse_urdf(xml, name, base, tip));
      },
      py::arg("xml"), py::arg("name") = "<string>", py::arg("base") = "", py::arg("tip") = "", "The same from URDF text");
}

}  // namespace flex::python
