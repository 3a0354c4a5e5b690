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
  std::vector<int> column_of_row(rows, -1);
  if (rows == 0) return column_of_row;
  // The allowed pairs split the problem: rows and columns that no chain of allowed pairs joins
  // are independent, and each part is solved on its own (the tracker's markers are mostly one
  // marker and its point; the whole problem in one took the Hungarian method O(rows^2 columns)).
  // Nodes: row r is r, column c is rows + c.
  std::vector<int> parent(rows + columns);
  for (int i = 0; i < rows + columns; ++i) parent[i] = i;
  const auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      if (cost(r, c) <= gate_cost_of_row[r]) parent[find(rows + c)] = find(r);
    }
  }
  // The parts' rows and columns side by side, part after part (a counting sort by root): two
  // arrays where a list per node cost an allocation each, most of the Hungarian method's time.
  std::vector<int> root(rows + columns), begin(rows + columns + 1, 0), members(rows + columns);
  for (int i = 0; i < rows + columns; ++i) ++begin[(root[i] = find(i)) + 1];
  for (int i = 0; i < rows + columns; ++i) begin[i + 1] += begin[i];
  std::vector<int> fill(begin.begin(), begin.end() - 1);
  for (int i = 0; i < rows + columns; ++i) members[fill[root[i]]++] = i;
  std::vector<int> in_rows, in_columns;
  for (int part = 0; part < rows + columns; ++part) {
    in_rows.clear();
    in_columns.clear();
    for (int k = begin[part]; k < begin[part + 1]; ++k) {
      if (members[k] < rows) {
        in_rows.push_back(members[k]);
      } else {
        in_columns.push_back(members[k] - rows);
      }
    }
    if (in_rows.empty() || in_columns.empty()) continue;  // Rows alone stay unassigned.
    if (in_rows.size() == 1) {
      // One row: its cheapest allowed column (every column here is one).
      const int r = in_rows[0];
      int best = in_columns[0];
      for (const int c : in_columns) {
        if (cost(r, c) < cost(r, best)) best = c;
      }
      column_of_row[r] = best;
      continue;
    }
    if (in_columns.size() == 1) {
      // One column: the row that gains most by taking it rather than its gate.
      const int c = in_columns[0];
      int best = in_rows[0];
      for (const int r : in_rows) {
        if (gate_cost_of_row[r] - cost(r, c) > gate_cost_of_row[best] - cost(best, c)) best = r;
      }
      column_of_row[best] = c;
      continue;
    }
    // One private "unassigned" column per row at its gate cost; forbidden pairs cost more than
    // leaving every row unassigned, so they are never chosen.
    const int n = static_cast<int>(in_rows.size()), m = static_cast<int>(in_columns.size());
    double forbidden = 1.0;
    for (const int r : in_rows) forbidden += gate_cost_of_row[r];
    Eigen::MatrixXd extended = Eigen::MatrixXd::Constant(n, m + n, forbidden);
    for (int i = 0; i < n; ++i) {
      const int r = in_rows[i];
      for (int k = 0; k < m; ++k) {
        if (cost(r, in_columns[k]) <= gate_cost_of_row[r]) extended(i, k) = cost(r, in_columns[k]);
      }
      extended(i, m + i) = gate_cost_of_row[r];
    }
    const std::vector<int> column_of_part_row = SolveMinCostAssignment(extended);
    for (int i = 0; i < n; ++i) {
      const int k = column_of_part_row[i];
      if (k < m && cost(in_rows[i], in_columns[k]) <= gate_cost_of_row[in_rows[i]]) {
        column_of_row[in_rows[i]] = in_columns[k];
      }
    }
  }
  return column_of_row;
}

}  // namespace facecap
