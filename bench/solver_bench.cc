// The per-frame solves, each beside its baseline in the same run:
// - the muscle solve (bounded least squares, M 150 x 19, about a third of the bounds active)
//   by facecap's active-set method, cold and warm-started, against Ceres with bounds;
// - Horn's closed-form alignment of 40 markers against Eigen::umeyama.

#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "facecap/face/bounded_least_squares.h"
#include "facecap/geometry/horn_alignment.h"

namespace {

struct Problem {
  Eigen::MatrixXd design;
  std::vector<Eigen::VectorXd> targets;  // One per "frame".
  Eigen::VectorXd lower, upper;
};

const Problem& BenchProblem() {
  static const Problem problem = [] {
    std::mt19937 rng(1);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_real_distribution<double> spread(-0.8, 1.6);
    Problem p;
    p.design = Eigen::MatrixXd::NullaryExpr(150, 19, [&] { return 3.0 * normal(rng); });
    p.lower = Eigen::VectorXd::Constant(19, -0.25);
    p.upper = Eigen::VectorXd::Constant(19, 1.0);
    p.lower(18) = -0.01;
    for (int frame = 0; frame < 64; ++frame) {
      const Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(19, [&] { return spread(rng); });
      p.targets.push_back(p.design * x +
                          Eigen::VectorXd::NullaryExpr(150, [&] { return normal(rng); }));
    }
    return p;
  }();
  return problem;
}

void BM_ActiveSetBoundedLeastSquares(benchmark::State& state) {
  const Problem& problem = BenchProblem();
  const facecap::BoundedLeastSquares solver(problem.design, problem.lower, problem.upper);
  size_t frame = 0;
  long iterations = 0;
  for (auto _ : state) {
    const facecap::BoundedLeastSquaresSummary summary =
        solver.Solve(problem.targets[frame++ % problem.targets.size()]);
    iterations += summary.iterations;
    benchmark::DoNotOptimize(summary.solution.data());
  }
  state.counters["subproblems"] =
      benchmark::Counter(static_cast<double>(iterations) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_ActiveSetBoundedLeastSquares)->Unit(benchmark::kMicrosecond);

// A tracked take: consecutive frames differ slightly, the previous solution seeds the next.
void BM_ActiveSetBoundedLeastSquaresWarm(benchmark::State& state) {
  const Problem& problem = BenchProblem();
  const facecap::BoundedLeastSquares solver(problem.design, problem.lower, problem.upper);
  std::mt19937 rng(2);
  std::normal_distribution<double> small(0.0, 0.05);
  std::vector<Eigen::VectorXd> frames;
  for (int frame = 0; frame < 64; ++frame) {
    frames.push_back(problem.targets[0] +
                     Eigen::VectorXd::NullaryExpr(150, [&] { return small(rng); }));
  }
  Eigen::VectorXd previous = solver.Solve(frames[0]).solution;
  size_t frame = 0;
  long iterations = 0;
  for (auto _ : state) {
    const facecap::BoundedLeastSquaresSummary summary =
        solver.Solve(frames[frame++ % frames.size()], std::span<const double>(),
                     std::span<const double>(previous.data(), 19));
    iterations += summary.iterations;
    previous = summary.solution;
    benchmark::DoNotOptimize(previous.data());
  }
  state.counters["subproblems"] =
      benchmark::Counter(static_cast<double>(iterations) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_ActiveSetBoundedLeastSquaresWarm)->Unit(benchmark::kMicrosecond);

struct LinearResidual : ceres::CostFunction {
  LinearResidual(const Eigen::MatrixXd& design, const Eigen::VectorXd& target)
      : design(design), target(target) {
    set_num_residuals(static_cast<int>(design.rows()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(design.cols()));
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::VectorXd> x(parameters[0], design.cols());
    Eigen::Map<Eigen::VectorXd>(residuals, design.rows()) = design * x - target;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[0], design.rows(), design.cols()) = design;
    }
    return true;
  }
  const Eigen::MatrixXd& design;
  const Eigen::VectorXd& target;
};

// The baseline: Ceres with parameter bounds and an analytic Jacobian, default tolerances,
// DENSE_QR, single-threaded, problem built per frame as a caller would.
void BM_CeresBoundedBaseline(benchmark::State& state) {
  const Problem& problem = BenchProblem();
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  size_t frame = 0;
  for (auto _ : state) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(19);
    ceres::Problem ceres_problem;
    ceres_problem.AddResidualBlock(
        new LinearResidual(problem.design, problem.targets[frame++ % problem.targets.size()]),
        nullptr, x.data());
    for (int i = 0; i < 19; ++i) {
      ceres_problem.SetParameterLowerBound(x.data(), i, problem.lower(i));
      ceres_problem.SetParameterUpperBound(x.data(), i, problem.upper(i));
    }
    ceres::Solver::Summary summary;
    ceres::Solve(options, &ceres_problem, &summary);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_CeresBoundedBaseline)->Unit(benchmark::kMicrosecond);

struct Clouds {
  std::vector<Eigen::Vector3d> p, q;
  Eigen::Matrix3Xd p_matrix, q_matrix;
};

const Clouds& BenchClouds() {
  static const Clouds clouds = [] {
    std::mt19937 rng(3);
    std::normal_distribution<double> normal(0.0, 1.0);
    Clouds c;
    const Eigen::Matrix3d rotation =
        Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).matrix();
    c.p_matrix.resize(3, 40);
    c.q_matrix.resize(3, 40);
    for (int n = 0; n < 40; ++n) {
      const Eigen::Vector3d point(60 * normal(rng), 60 * normal(rng), 30 * normal(rng));
      c.p.push_back(point);
      c.q.push_back(rotation * point + Eigen::Vector3d(5, -20, 700) +
                    0.2 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)));
      c.p_matrix.col(n) = c.p.back();
      c.q_matrix.col(n) = c.q.back();
    }
    return c;
  }();
  return clouds;
}

void BM_HornAlignment(benchmark::State& state) {
  const Clouds& clouds = BenchClouds();
  for (auto _ : state) {
    const facecap::HornAlignment result = facecap::AlignHorn(clouds.p, clouds.q);
    benchmark::DoNotOptimize(result.q_from_p.rotation.data());
  }
}
BENCHMARK(BM_HornAlignment);

void BM_EigenUmeyamaBaseline(benchmark::State& state) {
  const Clouds& clouds = BenchClouds();
  for (auto _ : state) {
    const Eigen::Matrix4d result = Eigen::umeyama(clouds.p_matrix, clouds.q_matrix, false);
    benchmark::DoNotOptimize(result.data());
  }
}
BENCHMARK(BM_EigenUmeyamaBaseline);

}  // namespace

BENCHMARK_MAIN();
