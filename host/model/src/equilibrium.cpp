#include "flex/model/equilibrium.hpp"

#include "flex/model/algorithms.hpp"

namespace flex::model {

EquilibriumResult link_equilibrium(const Model& model, Data& data, const VectorJ& stiffness,
                                   const VectorJ& theta, VectorJ& q, double tolerance_rad,
                                   int max_iterations) {
  return contract_equilibrium([&](const VectorJ& at) -> const VectorJ& { return gravity(model, data, at); }, stiffness, theta, q,
                              tolerance_rad, max_iterations);
}

}  // namespace flex::model
