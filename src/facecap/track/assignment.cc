#include "facecap/track/assignment.h"

#include <algorithm>
#include <limits>

namespace facecap {

std::vector<int> SolveMinCostAssignment(const Eigen::MatrixXd& cost) {
  const int rows = static_cast<int>(cost.rows());
  const int columns = static_cast<int>(cost.cols());
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  // Potentials u (rows) and v (columns), 1-based with column 0 as the virtual start; row_of[c]
  // is the row holding column c.
  std::vector<double> u(rows + 1, 0.0), v(columns + 1, 0.0);
  std::vector<int> row_of(columns + 1, 0), way(columns + 1, 0);
  std::vector<double> min_to(columns + 1);
  std::vector<char> used(columns + 1);
  for (int r = 1; r <= rows; ++r) {
    row_of[0] = r;
    int c0 = 0;
    std::fill(min_to.begin(), min_to.end(), kInfinity);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[c0] = 1;
      const int r0 = row_of[c0];
      double delta = kInfinity;
      int c1 = 0;
      for (int c = 1; c <= columns; ++c) {
        if (used[c]) continue;
        const double reduced = cost(r0 - 1, c - 1) - u[r0] - v[c];
        if (reduced < min_to[c]) {
          min_to[c] = reduced;
          way[c] = c0;
        }
        if (min_to[c] < delta) {
          delta = min_to[c];
          c1 = c;
        }
      }
      for (int c = 0; c <= columns; ++c) {
        if (used[c]) {
          u[row_of[c]] += delta;
          v[c] -= delta;
        } else {
          min_to[c] -= delta;
        }
      }
      c0 = c1;
    } while (row_of[c0] != 0);
    do {
      const int c1 = way[c0];
      row_of[c0] = row_of[c1];
      c0 = c1;
    } while (c0 != 0);
  }
  std::vector<int> column_of_row(rows, -1);
  for (int c = 1; c <= columns; ++c) {
    if (row_of[c] != 0) column_of_row[row_of[c] - 1] = c - 1;
  }
  return column_of_row;
}

std::vector<int> SolveGatedAssignment(const Eigen::MatrixXd& cost, double gate_cost) {
  return SolveGatedAssignment(cost, std::vector<double>(cost.rows(), gate_cost));
}

std::vector<int> SolveGatedAssignment(const Eigen::MatrixXd& cost,
                                      std::span<const double> gate_cost_of_row) {
  const int rows = static_cast<int>(cost.rows());
  const int columns = static_cast<int>(cost.cols());
  if (rows == 0) return {};
  // One private "unassigned" column per row at its gate cost; forbidden pairs cost more than
  // leaving every row unassigned, so they are never chosen.
  double forbidden = 1.0;
  for (const double gate : gate_cost_of_row) forbidden += gate;
  Eigen::MatrixXd extended = Eigen::MatrixXd::Constant(rows, columns + rows, forbidden);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      if (cost(r, c) <= gate_cost_of_row[r]) extended(r, c) = cost(r, c);
    }
    extended(r, columns + r) = gate_cost_of_row[r];
  }
  std::vector<int> column_of_row = SolveMinCostAssignment(extended);
  for (int r = 0; r < rows; ++r) {
    if (column_of_row[r] >= columns || cost(r, column_of_row[r]) > gate_cost_of_row[r]) {
      column_of_row[r] = -1;
    }
  }
  return column_of_row;
}

}  // namespace facecap
