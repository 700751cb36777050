// Static equilibrium of the flexible joints under gravity: the link position q at which the
// springs carry gravity for a given motor position theta,  K (theta - q) = g(q).
//
// Solved by the contraction  q <- theta - K^-1 g(q)  (Albu-Schaeffer, Ott, Hirzinger, Part I),
// which converges when the joint stiffness dominates the gravity stiffness dg/dq (true for real
// arms). This is qbar(theta) of the controller's gravity term gbar(theta) = g(qbar(theta)).
#pragma once

#include <algorithm>
#include <cmath>

#include "flex/model/data.hpp"
#include "flex/model/model.hpp"

namespace flex::model {

struct EquilibriumResult {
  int iterations = 0;
  bool converged = false;
  double step_norm = 0.0;  // max |q_k+1 - q_k| of the last iteration (rad)
};

// The contraction on any gravity model: gravity(q) returns g(q) (a VectorJ, or a reference to
// one). link_equilibrium below is it on flex::model; the node-cycle benchmark runs it on KDL's.
template <class Gravity>
EquilibriumResult contract_equilibrium(Gravity&& gravity, const VectorJ& stiffness_Nm_per_rad, const VectorJ& theta, VectorJ& q,
                                       double tolerance_rad, int max_iterations) {
  EquilibriumResult result;
  for (result.iterations = 1; result.iterations <= max_iterations; ++result.iterations) {
    const VectorJ& g = gravity(q);
    double step = 0.0;
    for (Eigen::Index i = 0; i < q.size(); ++i) {
      const double next = theta[i] - g[i] / stiffness_Nm_per_rad[i];
      step = std::max(step, std::abs(next - q[i]));
      q[i] = next;
    }
    result.step_norm = step;
    if (step <= tolerance_rad) {
      result.converged = true;
      return result;
    }
  }
  result.iterations = max_iterations;
  return result;
}

// Iterates from the value in `q` (warm start) until a step is below tolerance_rad or
// max_iterations is reached; `q` holds the last iterate. Allocation-free.
EquilibriumResult link_equilibrium(const Model& model, Data& data, const VectorJ& stiffness_Nm_per_rad,
                                   const VectorJ& theta, VectorJ& q, double tolerance_rad = 1e-12,
                                   int max_iterations = 50);

}  // namespace flex::model
