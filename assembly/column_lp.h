// A linear program built column by column and solved by COIN-OR Clp, for the hover LPs of assembly/ (an internal header).
#pragma once

#include <span>
#include <stdexcept>
#include <utility>
#include <vector>

#include <coin/ClpSimplex.hpp>
#include <coin/CoinPackedMatrix.hpp>

#include "assembly/hover_feasibility.h"

namespace ftasim::assembly::detail {

// An LP built column by column: each column its (row, value) entries, bounds and cost.
struct ColumnLp {
  int rows = 0;
  std::vector<CoinBigIndex> starts{0};
  std::vector<int> row_index;
  std::vector<double> values, lower, upper, cost, row_lower, row_upper;

  void add_row(double lo, double hi) {
    row_lower.push_back(lo);
    row_upper.push_back(hi);
    ++rows;
  }
  void add_column(const std::vector<std::pair<int, double>>& entries, double lo, double hi, double c) {
    for (const auto& [r, v] : entries) {
      if (v == 0.0) continue;
      row_index.push_back(r);
      values.push_back(v);
    }
    starts.push_back(static_cast<CoinBigIndex>(row_index.size()));
    lower.push_back(lo);
    upper.push_back(hi);
    cost.push_back(c);
  }
  // Clp's initialSolve (presolve and the method Clp picks: primal() alone, from the slack basis,
  // stopped with status 0 short of the optimum on the reserves' maximisations, which the closed
  // form test found) with its geometric scaling (row scales differ: newtons against newton
  // metres of a few centimetres' arm) and its default primal tolerance of 1e-7 on the scaled
  // rows; single-threaded, so the same input gives the same answer. The columns' values when
  // optimal, else empty.
  std::vector<double> solve() const {
    const int cols = static_cast<int>(lower.size());
    std::vector<int> lengths(static_cast<std::size_t>(cols));
    for (int j = 0; j < cols; ++j) lengths[static_cast<std::size_t>(j)] = static_cast<int>(starts[static_cast<std::size_t>(j) + 1] - starts[static_cast<std::size_t>(j)]);
    const CoinPackedMatrix matrix(true, rows, cols, static_cast<CoinBigIndex>(values.size()), values.data(), row_index.data(),
                                  starts.data(), lengths.data());
    ClpSimplex model;
    model.setLogLevel(0);
    model.loadProblem(matrix, lower.data(), upper.data(), cost.data(), row_lower.data(), row_upper.data());
    model.scaling(2);
    model.initialSolve();
    if (model.status() != 0 || !model.primalFeasible()) return {};
    const double* x = model.primalColumnSolution();
    return std::vector<double>(x, x + cols);
  }
};

// Each rotor's upper thrust bound with the rotors of `failed` (indices, any order, repeats
// allowed) at 0.
inline std::vector<double> live_upper(const HoverProblem& p, std::span<const int> failed) {
  std::vector<double> upper(p.max_thrust_N);
  for (const int j : failed) {
    if (j < 0 || j >= static_cast<int>(upper.size())) throw std::invalid_argument("hover LP: a failed rotor index outside the rotor set");
    upper[static_cast<std::size_t>(j)] = 0.0;
  }
  return upper;
}

}  // namespace ftasim::assembly::detail
