// The pieces of the Python module _flexjoint, one file each, and what they share: numpy inputs
// read in place (Eigen::Ref on the caller's float64 array: no copy when it is contiguous, C order
// for matrices) and checked as the command line checks them, and nlohmann JSON as Python objects.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>
#include <string>

#include "flex/model/types.hpp"

namespace flex::python {

namespace py = pybind11;

using VectorIn = Eigen::Ref<const Eigen::VectorXd>;
using MatrixIn = Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

// A joint-space vector of n finite values; a ValueError naming `what` otherwise.
model::VectorJ joint_vector(const VectorIn& v, int n, const char* what);
// An n x n (joint-space) or 6 x 6 matrix of finite values; a ValueError naming `what` otherwise.
model::MatrixJ joint_matrix(const MatrixIn& m, int n, const char* what);
model::Matrix6 matrix6(const MatrixIn& m, const char* what);
model::Vector6 vector6(const VectorIn& v, const char* what);
// A finite number; a ValueError naming `what` otherwise.
double finite(double value, const char* what);
// A joint count of 1 to kMaxJoints; a ValueError naming `what` otherwise.
void check_joints(Eigen::Index n, const char* what);
// A 6 x n Jacobian.
model::Jacobian jacobian_matrix(const MatrixIn& m, const char* what);

// A JSON value as the Python object json.loads gives for its text (numbers exactly: nlohmann
// writes the shortest text that reads back to the same double).
py::object to_python(const nlohmann::json& value);

void bind_robot(py::module_& m);
void bind_model(py::module_& m);
void bind_design(py::module_& m);
void bind_simulation(py::module_& m);
void bind_traces(py::module_& m);

}  // namespace flex::python
