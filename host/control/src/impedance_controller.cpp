#include "flex/control/impedance_controller.hpp"

#include <Eigen/Cholesky>

#include "flex/control/impedance_law.hpp"
#include "flex/design/small_spd6.hpp"
#include "flex/model/algorithms.hpp"

namespace flex::control {

ControllerData::ControllerData(const model::Model& model) : model_data(model) {
  qbar.setZero(model.n);
  u.setZero(model.n);
  u_unlimited.setZero(model.n);
  gbar.setZero(model.n);
  joint_damping.setZero(model.n, model.n);
}

model::MatrixJ nullspace_projector(const model::Jacobian& J) {
  const auto n = J.cols();
  if (n <= 6) return model::MatrixJ::Zero(n, n);
  // With J J^T = L L^T: N = I - J^T (J J^T)^-1 J = I - Y^T Y, Y = L^-1 J (forward substitutions
  // only; plain loops at these sizes beat the general, blocked matrix paths).
  model::Matrix6 JJt, L;
  for (int r = 0; r < 6; ++r) {
    for (int c = r; c < 6; ++c) JJt(r, c) = JJt(c, r) = J.row(r).dot(J.row(c));
  }
  if (!design::cholesky_lower6(JJt, L)) return model::MatrixJ::Zero(n, n);  // singular: no null space defined
  model::Jacobian Y(6, n);
  for (int r = 0; r < 6; ++r) {
    const double inv = 1.0 / L(r, r);
    for (Eigen::Index c = 0; c < n; ++c) {
      double s = J(r, c);
      for (int k = 0; k < r; ++k) s -= L(r, k) * Y(k, c);
      Y(r, c) = s * inv;
    }
  }
  model::MatrixJ N(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i; j < n; ++j) {
      const double v = (i == j ? 1.0 : 0.0) - Y.col(i).dot(Y.col(j));
      N(i, j) = N(j, i) = v;
    }
  }
  return N;
}

void set_reference(const model::Model& model, model::Data& data, ImpedanceParams& params, const model::VectorJ& reference_rad) {
  params.reference_rad = reference_rad;
  params.reference_projector = nullspace_projector(model::jacobian(model, data, reference_rad));
}

model::MatrixJ joint_damping(const model::Jacobian& J, const model::Matrix6& Dx, double nullspace_damping_Nms_per_rad,
                             const model::MatrixJ& N) {
  const model::Jacobian DJ = Dx * J;
  return J.transpose().lazyProduct(DJ) + nullspace_damping_Nms_per_rad * N;
}

namespace {

// flex::model as the law's Dynamics (impedance_law.hpp).
struct ModelDynamics {
  const model::Model& model;
  model::Data& data;
  const model::VectorJ& gravity(const model::VectorJ& q) { return model::gravity(model, data, q); }
  double potential(const model::VectorJ& q) { return model::potential_energy(model, data, q); }
  const model::Jacobian& jacobian(const model::VectorJ& q) { return model::jacobian(model, data, q); }
  const Eigen::Isometry3d& tip() const { return data.tip; }
  const model::MatrixJ& mass(const model::VectorJ& q) { return model::crba(model, data, q); }
};

}  // namespace

Status compute(const model::Model& model, const ImpedanceParams& p, ControllerData& d, const model::VectorJ& theta,
               const model::VectorJ& theta_dot) {
  ModelDynamics dynamics{model, d.model_data};
  return compute_with(dynamics, p, d, theta, theta_dot);
}

}  // namespace flex::control
