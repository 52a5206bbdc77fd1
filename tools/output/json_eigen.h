// Eigen vectors and matrices as JSON arrays (row-major nested lists).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace ftasim::output {

inline nlohmann::json vector_json(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

template <typename Derived>
nlohmann::json matrix_json(const Eigen::MatrixBase<Derived>& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace ftasim::output
