// Eigen -> JSON: matrices as a list of rows, vectors as a list.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace flex::scenarios {

template <typename Matrix>
nlohmann::json json_rows(const Eigen::MatrixBase<Matrix>& m) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    out.push_back(row);
  }
  return out;
}

template <typename Vector>
nlohmann::json json_vector(const Eigen::MatrixBase<Vector>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

}  // namespace flex::scenarios
