#include <cmath>
#include <stdexcept>

#include "bindings.hpp"

namespace flex::python {

namespace {

// Every value finite, or a ValueError naming the first that is not.
template <typename M>
void require_finite(const M& m, const char* what) {
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (!std::isfinite(m(r, c))) {
        const std::string at = m.cols() == 1 ? "[" + std::to_string(r) + "]" : "[" + std::to_string(r) + ", " + std::to_string(c) + "]";
        throw py::value_error(std::string(what) + at + " is " + std::to_string(m(r, c)) + ", not a finite number");
      }
    }
  }
}

void require_shape(const MatrixIn& m, Eigen::Index rows, Eigen::Index cols, const char* what) {
  if (m.rows() != rows || m.cols() != cols) {
    throw py::value_error(std::string(what) + " is " + std::to_string(m.rows()) + " x " + std::to_string(m.cols()) + ", not " +
                          std::to_string(rows) + " x " + std::to_string(cols));
  }
  require_finite(m, what);
}

}  // namespace

void check_joints(Eigen::Index n, const char* what) {
  if (n < 1 || n > model::kMaxJoints) {
    throw py::value_error(std::string(what) + ": " + std::to_string(n) + " joints, not 1 to " + std::to_string(model::kMaxJoints));
  }
}

model::VectorJ joint_vector(const VectorIn& v, int n, const char* what) {
  check_joints(n, what);
  if (v.size() != n) {
    throw py::value_error(std::string(what) + ": " + std::to_string(v.size()) + " values for a model with " + std::to_string(n) + " joints");
  }
  require_finite(v, what);
  return v;
}

model::MatrixJ joint_matrix(const MatrixIn& m, int n, const char* what) {
  check_joints(n, what);
  require_shape(m, n, n, what);
  return m;
}

model::Matrix6 matrix6(const MatrixIn& m, const char* what) {
  require_shape(m, 6, 6, what);
  return m;
}

double finite(double value, const char* what) {
  if (!std::isfinite(value)) throw py::value_error(std::string(what) + " is " + std::to_string(value) + ", not a finite number");
  return value;
}

model::Vector6 vector6(const VectorIn& v, const char* what) {
  if (v.size() != 6) throw py::value_error(std::string(what) + ": " + std::to_string(v.size()) + " values, not 6");
  require_finite(v, what);
  return v;
}

model::Jacobian jacobian_matrix(const MatrixIn& m, const char* what) {
  check_joints(m.cols(), what);
  require_shape(m, 6, m.cols(), what);
  return m;
}

py::object to_python(const nlohmann::json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

}  // namespace flex::python
