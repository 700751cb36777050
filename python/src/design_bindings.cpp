// The design of section III and IV on numpy arrays: the stiffness (25), (26), (27), the damping
// (34), (35) with the damping ratios of (29), condition (18); and a robot's whole design as
// flexctl design --json reports it.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "flex/control/impedance_controller.hpp"
#include "flex/design/condition18.hpp"
#include "flex/design/damping.hpp"
#include "flex/design/stiffness.hpp"
#include "flex/scenarios/design_report.hpp"
#include "handles.hpp"

namespace flex::python {

namespace {

design::DampingDesign damping_design(const std::string& name) {
  if (name == "double_diagonalization") return design::DampingDesign::kDoubleDiagonalization;
  if (name == "factorization") return design::DampingDesign::kFactorization;
  throw py::value_error("design '" + name + "': double_diagonalization or factorization");
}

}  // namespace

void bind_design(py::module_& m) {
  m.def(
      "joint_stiffness_for_link_stiffness",
      [](const VectorIn& link, const VectorIn& joint) {
        const int n = static_cast<int>(joint.size());
        return design::joint_stiffness_for_link_stiffness(joint_vector(link, n, "link_stiffness"), joint_vector(joint, n, "joint_stiffness"));
      },
      py::arg("link_stiffness"), py::arg("joint_stiffness"), "(25): K_theta = (K_e^-1 - K^-1)^-1, per joint (Nm/rad)");
  m.def(
      "cartesian_stiffness_for_link_stiffness",
      [](const MatrixIn& link, const MatrixIn& J, const VectorIn& joint) {
        const model::Jacobian jac = jacobian_matrix(J, "J");
        return design::cartesian_stiffness_for_link_stiffness(matrix6(link, "link_stiffness"), jac,
                                                              joint_vector(joint, static_cast<int>(jac.cols()), "joint_stiffness"));
      },
      py::arg("link_stiffness"), py::arg("J"), py::arg("joint_stiffness"), "(27): K_x for the link-side K_ex at J, 6 x 6");
  m.def(
      "link_stiffness_of",
      [](const MatrixIn& Kx, const MatrixIn& J, const VectorIn& joint) {
        const model::Jacobian jac = jacobian_matrix(J, "J");
        return design::link_stiffness_of(matrix6(Kx, "cartesian_stiffness"), jac, joint_vector(joint, static_cast<int>(jac.cols()), "joint_stiffness"));
      },
      py::arg("cartesian_stiffness"), py::arg("J"), py::arg("joint_stiffness"), "(26): the link-side stiffness K_x gives, 6 x 6");
  m.def(
      "cartesian_mass",
      [](const MatrixIn& M, const VectorIn& B, const MatrixIn& J) {
        const model::Jacobian jac = jacobian_matrix(J, "J");
        const int n = static_cast<int>(jac.cols());
        return design::cartesian_mass(joint_matrix(M, n, "M"), joint_vector(B, n, "desired_motor_inertia"), jac);
      },
      py::arg("M"), py::arg("desired_motor_inertia"), py::arg("J"), "Lambda = (J (M + B_theta)^-1 J^T)^-1, 6 x 6");
  m.def(
      "damping",
      [](const MatrixIn& lambda, const MatrixIn& K, const VectorIn& xi, const std::string& which) {
        return design::damping(damping_design(which), matrix6(lambda, "Lambda"), matrix6(K, "stiffness"), vector6(xi, "damping_ratio"));
      },
      py::arg("Lambda"), py::arg("stiffness"), py::arg("damping_ratio"), py::arg("design") = "double_diagonalization",
      "D_x by (35) (double_diagonalization) or (34) (factorization), 6 x 6");
  m.def(
      "damping_ratios",
      [](const MatrixIn& lambda, const MatrixIn& D, const MatrixIn& K) {
        return design::damping_ratios(matrix6(lambda, "Lambda"), matrix6(D, "damping"), matrix6(K, "stiffness"));
      },
      py::arg("Lambda"), py::arg("damping"), py::arg("stiffness"), "the damping ratios of the 6 modes of (29), ascending");
  m.def(
      "modal_basis",
      [](const MatrixIn& lambda, const MatrixIn& K) {
        const design::ModalBasis b = design::modal_basis(matrix6(lambda, "Lambda"), matrix6(K, "stiffness"));
        return py::make_tuple(b.Q, b.stiffness);
      },
      py::arg("Lambda"), py::arg("stiffness"), "(Q, K0) with Lambda = Q Q^T, K_x = Q diag(K0) Q^T (K0 ascending)");
  m.def(
      "joint_damping",
      [](const MatrixIn& J, const MatrixIn& Dx, double nullspace_damping) {
        const model::Jacobian jac = jacobian_matrix(J, "J");
        return control::joint_damping(jac, matrix6(Dx, "damping"), finite(nullspace_damping, "nullspace_damping"),
                                      control::nullspace_projector(jac));
      },
      py::arg("J"), py::arg("damping"), py::arg("nullspace_damping"), "J^T D_x J + d_n N, n x n (the damping condition (18) sees)");
  m.def(
      "condition18_margin",
      [](const VectorIn& D, const VectorIn& Ks, const MatrixIn& joint_space_damping) {
        const int n = static_cast<int>(D.size());
        return design::condition18_margin(joint_vector(D, n, "joint_damping"), joint_vector(Ks, n, "torque_derivative_gain"),
                                          joint_matrix(joint_space_damping, n, "joint_space_damping"));
      },
      py::arg("joint_damping"), py::arg("torque_derivative_gain"), py::arg("joint_space_damping"),
      "condition (18)'s margin, Nms/rad: the smallest eigenvalue of D - 1/4 (K_s - D) (J^T D_x J + D_n)^-1 (K_s - D)");
  m.def(
      "design_report", [](const RobotHandle& h) { return to_python(scenarios::design_report(h.robot)); }, py::arg("robot"),
      "the robot's design at its equilibrium, as flexctl design --json prints it");
}

}  // namespace flex::python
