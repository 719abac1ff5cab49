// Cost of the modelling stage per frame (paper §2.7, Eq. 9-16; the paper reports 3 ms of modelling
// per frame, Table 2) on the embedded default model, with a frame of 3,000 surface and 500
// contour correspondences at a standing pose 2.5 m in front of the camera:
//   build/bench/modeler_bench [--benchmark_filter=...]
// The argument is the thread limit (1, or 0 = all hardware threads).

#include <benchmark/benchmark.h>

#include <vector>

#include "core/parallel.h"
#include "model/default_model.h"
#include "pipeline/modeler.h"

namespace bodies {
namespace {

constexpr int kSurfaceCorrespondences = 3000;
constexpr int kContourCorrespondences = 500;

struct Frame {
  Eigen::VectorXd pose;
  std::vector<SurfaceCorrespondence> surface;
  std::vector<ContourCorrespondence> contour;
};

// The default model upright in the camera frame (pitch pi: model +Y up becomes image up, and
// the body faces the camera), correspondences at evenly strided vertices, offset from them by a
// few millimetres and pixels so that no residual is zero.
Frame MakeFrame(const BodyModel& model) {
  Frame frame;
  frame.pose = Eigen::VectorXd::Zero(model.pose_size());
  frame.pose[4] = M_PI;
  const Eigen::Vector3d root = model.joint_mean.head<3>();
  frame.pose.head<3>() = Eigen::Vector3d(0, 0, 2.5) - root;
  Skinner skinner(model);
  skinner.SetPose(frame.pose);
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  const PinholeCamera camera;
  const int nv = model.num_vertices();
  for (int k = 0; k < kSurfaceCorrespondences; ++k) {
    const int v = static_cast<int>(static_cast<long>(k) * nv / kSurfaceCorrespondences);
    frame.surface.push_back({v, posed.segment<3>(3 * v) + Eigen::Vector3d(0.002, -0.001, 0.004),
                             Eigen::Vector3d(0, 0, -1), 1.0});
  }
  for (int k = 0; k < kContourCorrespondences; ++k) {
    const int v = static_cast<int>(static_cast<long>(k) * nv / kContourCorrespondences) + 1;
    frame.contour.push_back({v, camera.Project(posed.segment<3>(3 * v)) + Eigen::Vector2d(1, 0),
                             Eigen::Vector2d(1, 0), 1.0});
  }
  return frame;
}

ModelerOptions BenchOptions() {
  ModelerOptions options;  // online (gamma 0.9), L1, projected SOR + active set
  options.solver.regularization_weight = 1e-3;
  return options;
}

void BM_ModelerAddFrame(benchmark::State& state) {
  const ThreadLimit threads(static_cast<int>(state.range(0)));
  const BodyModel& model = DefaultBodyModel();
  const Frame frame = MakeFrame(model);
  Skinner skinner(model);
  skinner.SetPose(frame.pose);
  Modeler modeler(model, BenchOptions());
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        modeler.AddFrame(skinner, frame.surface, frame.contour, PinholeCamera{}));
  }
  state.counters["shapes"] = model.num_shapes();
}

// A cold solve (from the mean shape) of the accumulated quadratic.
void BM_ModelerSolveCold(benchmark::State& state) {
  const ThreadLimit threads(static_cast<int>(state.range(0)));
  const BodyModel& model = DefaultBodyModel();
  const Frame frame = MakeFrame(model);
  Skinner skinner(model);
  skinner.SetPose(frame.pose);
  Modeler modeler(model, BenchOptions());
  modeler.AddFrame(skinner, frame.surface, frame.contour, PinholeCamera{});
  const Eigen::VectorXd mean = Eigen::VectorXd::Zero(model.num_shapes());
  for (auto _ : state) {
    modeler.SetShape(mean);
    benchmark::DoNotOptimize(modeler.Solve().data());
  }
  state.counters["iterations"] = modeler.solve_summary().iterations;
  state.counters["nonzero"] = static_cast<double>((modeler.shape().array() > 0).count());
}

// The online per-frame cost: linearise at the current shape, accumulate, solve (warm start).
void BM_ModelerOnlineFrame(benchmark::State& state) {
  const ThreadLimit threads(static_cast<int>(state.range(0)));
  const BodyModel& model = DefaultBodyModel();
  const Frame frame = MakeFrame(model);
  Skinner skinner(model);
  skinner.SetPose(frame.pose);
  Modeler modeler(model, BenchOptions());
  for (auto _ : state) {
    skinner.SetShape(modeler.shape());
    modeler.AddFrame(skinner, frame.surface, frame.contour, PinholeCamera{});
    benchmark::DoNotOptimize(modeler.Solve().data());
  }
}

BENCHMARK(BM_ModelerAddFrame)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ModelerSolveCold)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ModelerOnlineFrame)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bodies

BENCHMARK_MAIN();
