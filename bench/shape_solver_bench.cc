// The modelling stage's solve once the frame is accumulated (paper §2.7, Eq. 12-16), S = 30
// blendshapes (the paper used 18 and reports 3 ms of modelling per frame, most of it building the
// constraints; the solve itself should take microseconds):
//   build/bench/shape_solver_bench [--benchmark_filter=...]
// Two problems of 30 weights: "overlapping" blendshapes that each move a region overlapping its
// neighbours' (banded, condition ~1e4) and "common" ones that share one dominant component
// (condition ~1e3). Weights are drawn so that the L1 optimum has weights on both bounds.

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "solve/shape_accumulator.h"
#include "solve/shape_solver.h"

namespace bodies {
namespace {

constexpr int kShapes = 30;
constexpr int kSamplesPerShape = 4;

ShapeQuadratic MakeProblem(bool overlapping) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> weight(-0.3, 1.3);
  const int rows = kSamplesPerShape * kShapes;
  Eigen::MatrixXd j(rows, kShapes);
  const Eigen::VectorXd common = Eigen::VectorXd::NullaryExpr(rows, [&] { return normal(rng); });
  for (int k = 0; k < kShapes; ++k) {
    for (int i = 0; i < rows; ++i) {
      const double x = static_cast<double>(i) / kSamplesPerShape - k;
      j(i, k) = overlapping ? std::exp(-x * x / 2) : 0.9 * common[i] + 0.1 * normal(rng);
    }
  }
  const Eigen::VectorXd truth = Eigen::VectorXd::NullaryExpr(kShapes, [&] { return weight(rng); });
  const Eigen::VectorXd y =
      j * truth + 0.01 * Eigen::VectorXd::NullaryExpr(rows, [&] { return normal(rng); });
  return {j.transpose() * j, j.transpose() * y, y.squaredNorm()};
}

// Solves from the mean shape 0.5 every iteration (a cold start; the online Modeler warm-starts
// from the previous frame's shape, which is faster still).
void RunSolve(benchmark::State& state, ShapeSolverOptions options) {
  const ShapeQuadratic energy = MakeProblem(state.range(0) != 0);
  options.regularization_weight = 1e-3 * energy.A.diagonal().mean();
  ShapeSolver solver(options);
  Eigen::VectorXd s(kShapes);
  ShapeSolverSummary summary;
  for (auto _ : state) {
    s.setConstant(0.5);
    summary = solver.Solve(energy, s);
    benchmark::DoNotOptimize(s.data());
  }
  state.counters["iterations"] = summary.iterations;
  state.counters["converged"] = summary.termination == ShapeTermination::kConverged;
  state.counters["at_bounds"] = summary.num_at_lower_bound + summary.num_at_upper_bound;
}

ShapeSolverOptions Options(ShapeRegularization regularization, ShapeSolverMethod method) {
  ShapeSolverOptions options;
  options.regularization = regularization;
  options.method = method;
  return options;
}

void BM_L2GaussNewton(benchmark::State& state) {
  RunSolve(state, Options(ShapeRegularization::kL2, ShapeSolverMethod::kGaussNewton));
}

void BM_L2BoundedSor(benchmark::State& state) {
  RunSolve(state, Options(ShapeRegularization::kL2, ShapeSolverMethod::kProjectedSor));
}

void BM_L1Sor(benchmark::State& state) {
  RunSolve(state, Options(ShapeRegularization::kL1, ShapeSolverMethod::kProjectedSor));
}

// The paper's method alone: SOR without the exact active-set step.
void BM_L1PlainSor(benchmark::State& state) {
  ShapeSolverOptions options = Options(ShapeRegularization::kL1, ShapeSolverMethod::kProjectedSor);
  options.active_set_interval = 0;
  options.max_sweeps = 100000;
  RunSolve(state, options);
}

void BM_L1PlainGaussSeidel(benchmark::State& state) {
  ShapeSolverOptions options = Options(ShapeRegularization::kL1, ShapeSolverMethod::kProjectedSor);
  options.active_set_interval = 0;
  options.relaxation = 1;
  options.max_sweeps = 100000;
  RunSolve(state, options);
}

void BM_L1Irls(benchmark::State& state) {
  RunSolve(state, Options(ShapeRegularization::kL1, ShapeSolverMethod::kReweightedGaussNewton));
}

// One frame into the accumulator (Eq. 12-14).
void BM_AccumulateFrame(benchmark::State& state) {
  const ShapeQuadratic frame = MakeProblem(true);
  ShapeAccumulator accumulator(kShapes);
  for (auto _ : state) {
    accumulator.AddFrame(frame.A, frame.r, frame.c);
    benchmark::DoNotOptimize(accumulator.quadratic().A.data());
  }
}

// Argument: 1 overlapping blendshapes, 0 a dominant common component.
BENCHMARK(BM_L2GaussNewton)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_L2BoundedSor)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_L1Sor)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_L1PlainSor)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_L1PlainGaussSeidel)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_L1Irls)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AccumulateFrame)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace bodies

BENCHMARK_MAIN();
