#include "facecap/track/assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

namespace facecap {
namespace {

// Brute force over every injective map of rows to columns, with "unassigned" (-1) at the row's
// gate cost where `gates` holds one per row (empty: every row assigned).
double BruteForce(const Eigen::MatrixXd& cost, const std::vector<double>& gates, int row,
                  std::vector<char>& used) {
  if (row == cost.rows()) return 0.0;
  const bool gated = !gates.empty();
  double best = gated ? gates[row] + BruteForce(cost, gates, row + 1, used)
                      : std::numeric_limits<double>::infinity();
  for (int c = 0; c < cost.cols(); ++c) {
    if (used[c] || (gated && cost(row, c) > gates[row])) continue;
    used[c] = 1;
    best = std::min(best, cost(row, c) + BruteForce(cost, gates, row + 1, used));
    used[c] = 0;
  }
  return best;
}

double TotalCost(const Eigen::MatrixXd& cost, const std::vector<int>& column_of_row,
                 double gate_cost) {
  double total = 0.0;
  for (int r = 0; r < cost.rows(); ++r) {
    total += column_of_row[r] < 0 ? gate_cost : cost(r, column_of_row[r]);
  }
  return total;
}

// Costs uniform in [0, 10), row by row.
Eigen::MatrixXd RandomCost(int rows, int columns, std::mt19937& random) {
  std::uniform_real_distribution<double> value(0.0, 10.0);
  Eigen::MatrixXd cost(rows, columns);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) cost(r, c) = value(random);
  }
  return cost;
}

void ExpectOneToOne(const std::vector<int>& column_of_row) {
  std::vector<int> assigned;
  for (const int c : column_of_row) {
    if (c >= 0) assigned.push_back(c);
  }
  std::sort(assigned.begin(), assigned.end());
  EXPECT_EQ(std::adjacent_find(assigned.begin(), assigned.end()), assigned.end());
}

TEST(AssignmentTest, MinCostMatchesBruteForceOnRandomRectangularMatrices) {
  std::mt19937 random(3);
  for (int trial = 0; trial < 200; ++trial) {
    const int rows = 1 + trial % 6;
    const int columns = rows + trial % 3;
    const Eigen::MatrixXd cost = RandomCost(rows, columns, random);
    const std::vector<int> column_of_row = SolveMinCostAssignment(cost);
    ASSERT_EQ(column_of_row.size(), static_cast<size_t>(rows));
    for (const int c : column_of_row) ASSERT_GE(c, 0);
    ExpectOneToOne(column_of_row);
    std::vector<char> used(columns, 0);
    EXPECT_NEAR(TotalCost(cost, column_of_row, 0.0), BruteForce(cost, {}, 0, used), 1e-9);
  }
}

// The gated assignment of `cost` is one to one, within the gate, and as cheap as brute force's.
void ExpectGatedOptimum(const Eigen::MatrixXd& cost, double gate) {
  const std::vector<int> column_of_row = SolveGatedAssignment(cost, gate);
  ExpectOneToOne(column_of_row);
  for (int r = 0; r < cost.rows(); ++r) {
    if (column_of_row[r] >= 0) {
      EXPECT_LE(cost(r, column_of_row[r]), gate);
    }
  }
  std::vector<char> used(cost.cols(), 0);
  EXPECT_NEAR(TotalCost(cost, column_of_row, gate),
              BruteForce(cost, std::vector<double>(cost.rows(), gate), 0, used), 1e-9);
}

TEST(AssignmentTest, GatedMatchesBruteForceAndRespectsTheGate) {
  std::mt19937 random(5);
  const double gate = 4.0;
  for (int trial = 0; trial < 200; ++trial) {
    const int rows = 1 + trial % 6;
    const int columns = 1 + (trial / 6) % 6;  // More rows than columns too.
    const Eigen::MatrixXd cost = RandomCost(rows, columns, random);
    ExpectGatedOptimum(cost, gate);
  }
}

// As the tracker's problems are: few allowed pairs, so that the rows and columns fall apart into
// parts (single pairs, small clusters, rows with no column) that are solved one by one.
TEST(AssignmentTest, GatedMatchesBruteForceWhereFewPairsAreAllowed) {
  std::mt19937 random(11);
  const double gate = 1.5;
  int mixed = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const int rows = 2 + trial % 7;
    const int columns = 2 + (trial / 7) % 7;
    const Eigen::MatrixXd cost = RandomCost(rows, columns, random);
    // Trials where two or more rows have an allowed column and some row has none.
    int allowed_rows = 0;
    for (int r = 0; r < rows; ++r) allowed_rows += (cost.row(r).array() <= gate).any();
    mixed += allowed_rows >= 2 && allowed_rows < rows;
    ExpectGatedOptimum(cost, gate);
  }
  EXPECT_GT(mixed, 30);
}

// Rows of different gates competing for one column (a part of one column and several rows), for
// several columns (one row), and in larger parts.
TEST(AssignmentTest, GatedPerRowMatchesBruteForce) {
  std::mt19937 random(17);
  std::uniform_real_distribution<double> gate(1.0, 4.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int rows = 1 + trial % 6;
    const int columns = 1 + (trial / 6) % 6;
    const Eigen::MatrixXd cost = RandomCost(rows, columns, random);
    std::vector<double> gates(rows);
    for (double& g : gates) g = gate(random);
    const std::vector<int> column_of_row = SolveGatedAssignment(cost, gates);
    ExpectOneToOne(column_of_row);
    double total = 0.0;
    for (int r = 0; r < rows; ++r) {
      if (column_of_row[r] >= 0) EXPECT_LE(cost(r, column_of_row[r]), gates[r]);
      total += column_of_row[r] < 0 ? gates[r] : cost(r, column_of_row[r]);
    }
    std::vector<char> used(columns, 0);
    EXPECT_NEAR(total, BruteForce(cost, gates, 0, used), 1e-9) << "trial " << trial;
  }
}

TEST(AssignmentTest, TwoMarkersNeverShareTheirNearestPoint) {
  // Both rows are nearest column 0; greedy matching would give it to both.
  Eigen::MatrixXd cost(2, 2);
  cost << 1.0, 3.0,  //
      1.5, 9.0;
  const std::vector<int> column_of_row = SolveGatedAssignment(cost, 16.0);
  EXPECT_EQ(column_of_row, (std::vector<int>{1, 0}));
}

}  // namespace
}  // namespace facecap
