#pragma once

// One-to-one assignment of markers to reconstructed points (issue 8: identities never swap).
// A greedy nearest-point match lets two markers claim one point, or hands a point to the wrong
// marker when predictions cross; the minimum-cost assignment over all pairs cannot.

#include <Eigen/Core>
#include <span>
#include <vector>

namespace facecap {

// Minimum-cost assignment of every row to a distinct column (rows <= columns), by the Hungarian
// method in its shortest-augmenting-path form (Kuhn-Munkres with potentials, O(rows^2 columns)).
// Written here because neither Eigen nor OpenCV exposes one; the matrices are small (about 60 x
// 120). Returns column_of_row. Preconditions: rows <= columns, all costs finite.
std::vector<int> SolveMinCostAssignment(const Eigen::MatrixXd& cost);

// Gated assignment: row r may take column c only when cost(r, c) <= gate_cost, or stay
// unassigned (-1); the total cost, with gate_cost for every unassigned row, is minimal. Costs
// above the gate (or infinite) mark forbidden pairs. Any rows and columns counts.
std::vector<int> SolveGatedAssignment(const Eigen::MatrixXd& cost, double gate_cost);
// The same with a gate per row (gate_cost_of_row.size() == cost.rows()).
std::vector<int> SolveGatedAssignment(const Eigen::MatrixXd& cost,
                                      std::span<const double> gate_cost_of_row);

}  // namespace facecap
