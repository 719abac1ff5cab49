// Posing and posing-plus-Jacobians, the calls tracking makes ~40 times per frame.
//   build/bench/skinning_bench [--benchmark_filter=...]
// Uses the MakeHuman model from ../shared/makehuman when present (the paper's 13,380-vertex mesh),
// else the embedded default model.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>

#include "model/model_spec.h"
#include "model/skinning.h"

namespace bodies {
namespace {

const BodyModel& BenchModel() {
  static const BodyModel model = [] {
    const char* env = std::getenv("BODIES_SHARED_DIR");
    const std::string shared = env != nullptr ? env : BODIES_DEFAULT_SHARED_DIR;
    const std::string dir = shared + "/makehuman";
    if (std::filesystem::exists(dir + "/base/base.obj"))
      return LoadModel("makehuman:" + dir, "macro+measure");
    return LoadModel("default", "");
  }();
  return model;
}

Eigen::VectorXd BenchPose(const BodyModel& model) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-0.5, 0.5);
  Eigen::VectorXd pose(model.pose_size());
  for (int i = 0; i < pose.size(); ++i) pose[i] = angle(rng);
  return pose;
}

std::vector<int> EveryNth(const BodyModel& model, int count) {
  std::vector<int> ids;
  const int stride = std::max(1, model.num_vertices() / count);
  for (int i = 0; i < model.num_vertices() && static_cast<int>(ids.size()) < count; i += stride)
    ids.push_back(i);
  return ids;
}

void BM_SetPose(benchmark::State& state) {
  const BodyModel& model = BenchModel();
  Skinner skinner(model);
  const Eigen::VectorXd pose = BenchPose(model);
  for (auto _ : state) {
    skinner.SetPose(pose);
    benchmark::ClobberMemory();
  }
  state.SetLabel(model.name);
}
BENCHMARK(BM_SetPose)->Unit(benchmark::kMicrosecond);

void BM_PoseAllVertices(benchmark::State& state) {
  const BodyModel& model = BenchModel();
  Skinner skinner(model);
  skinner.SetPose(BenchPose(model));
  Eigen::VectorXd out;
  for (auto _ : state) {
    skinner.PoseVertices(out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetLabel(model.name + " V=" + std::to_string(model.num_vertices()));
}
BENCHMARK(BM_PoseAllVertices)->Unit(benchmark::kMillisecond);

void BM_PoseJacobians3000(benchmark::State& state) {
  const BodyModel& model = BenchModel();
  Skinner skinner(model);
  skinner.SetPose(BenchPose(model));
  const std::vector<int> ids = EveryNth(model, 3000);
  Eigen::VectorXd positions;
  JacobianMatrix d_pose;
  JacobianMatrix d_shape;
  const bool with_shape = state.range(0) != 0;
  for (auto _ : state) {
    skinner.VertexJacobians(ids, positions, &d_pose, with_shape ? &d_shape : nullptr);
    benchmark::DoNotOptimize(d_pose.data());
  }
  state.SetLabel(model.name + (with_shape ? " pose+shape" : " pose") + " P=" +
                 std::to_string(model.pose_size()) + " S=" + std::to_string(model.num_shapes()));
}
BENCHMARK(BM_PoseJacobians3000)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bodies

BENCHMARK_MAIN();
