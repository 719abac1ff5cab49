// One linearization of the tracking energy and its parts, the call LM makes once per accepted
// step (~10 per frame, paper §4.2):
//   build/bench/solve_bench [--benchmark_filter=...]
// The body is a synthetic humanoid built here (19 bones, 18 tracked: a 60-value pose; 13,300
// vertices with 2 influences each), so that the benchmark needs no data files. MakeHuman's
// vertices carry up to 4+ influences, which makes Skinner's share of the time larger there.

#include <benchmark/benchmark.h>

#include <random>

#include "energy/pose_problem.h"
#include "model/skinning.h"

namespace bodies {
namespace {

constexpr int kVerticesPerBone = 700;
constexpr int kCorrespondences = 3000;

struct BoneSpec {
  const char* name;
  int parent;
  Eigen::Vector3d head;
  Eigen::Vector3d tail;
  double radius;
};

BodyModel MakeBenchBody() {
  const std::vector<BoneSpec> specs = {
      {"pelvis", -1, {0, 1.0, 0}, {0, 1.15, 0}, 0.15},
      {"spine", 0, {0, 1.15, 0}, {0, 1.35, 0}, 0.14},
      {"chest", 1, {0, 1.35, 0}, {0, 1.5, 0}, 0.15},
      {"neck", 2, {0, 1.5, 0}, {0, 1.6, 0}, 0.05},
      {"head", 3, {0, 1.6, 0}, {0, 1.8, 0}, 0.09},
      {"l_clavicle", 2, {0.03, 1.45, 0}, {0.18, 1.45, 0}, 0.05},
      {"l_upperarm", 5, {0.18, 1.45, 0}, {0.45, 1.3, 0}, 0.05},
      {"l_forearm", 6, {0.45, 1.3, 0}, {0.68, 1.15, 0}, 0.04},
      {"l_hand", 7, {0.68, 1.15, 0}, {0.78, 1.08, 0}, 0.03},
      {"r_clavicle", 2, {-0.03, 1.45, 0}, {-0.18, 1.45, 0}, 0.05},
      {"r_upperarm", 9, {-0.18, 1.45, 0}, {-0.45, 1.3, 0}, 0.05},
      {"r_forearm", 10, {-0.45, 1.3, 0}, {-0.68, 1.15, 0}, 0.04},
      {"r_hand", 11, {-0.68, 1.15, 0}, {-0.78, 1.08, 0}, 0.03},
      {"l_thigh", 0, {0.1, 1.0, 0}, {0.12, 0.55, 0}, 0.08},
      {"l_calf", 13, {0.12, 0.55, 0}, {0.13, 0.1, 0}, 0.06},
      {"l_foot", 14, {0.13, 0.1, 0}, {0.13, 0.02, 0.15}, 0.04},
      {"r_thigh", 0, {-0.1, 1.0, 0}, {-0.12, 0.55, 0}, 0.08},
      {"r_calf", 16, {-0.12, 0.55, 0}, {-0.13, 0.1, 0}, 0.06},
      {"r_foot", 17, {-0.13, 0.1, 0}, {-0.13, 0.02, 0.15}, 0.04},
  };
  BodyModel model;
  model.name = "bench-humanoid";
  const int nb = static_cast<int>(specs.size());
  model.joint_mean.resize(3 * nb);
  for (int j = 0; j < nb; ++j) {
    model.skeleton.bone_names.push_back(specs[j].name);
    model.skeleton.parent.push_back(specs[j].parent);
    model.skeleton.rest_rotation.push_back(
        BoneFrameFromHeadTailRoll(specs[j].head, specs[j].tail, 0));
    model.skeleton.tail_mean.push_back(specs[j].tail);
    model.joint_mean.segment<3>(3 * j) = specs[j].head;
    if (j > 0) model.tracked_bones.push_back(j);
  }
  std::vector<Eigen::Vector3d> vertices;
  for (int j = 0; j < nb; ++j) {
    const BoneSpec& b = specs[j];
    const Eigen::Matrix3d frame = model.skeleton.rest_rotation[j];  // +Y along the bone
    for (int i = 0; i < kVerticesPerBone; ++i) {
      const double f = (i + 0.5) / kVerticesPerBone;
      const double a = 2.399963 * i;  // golden angle: an even spiral around the bone
      vertices.push_back(b.head + f * (b.tail - b.head) +
                         b.radius * (std::cos(a) * frame.col(0) + std::sin(a) * frame.col(2)));
      model.weight_offset.push_back(static_cast<int>(model.weight_bone.size()));
      // Blend with the parent over the first 20 % of the bone.
      const double own = b.parent < 0 ? 1.0 : std::min(1.0, 0.5 + 2.5 * f);
      model.weight_bone.push_back(j);
      model.weight_value.push_back(own);
      if (own < 1.0) {
        model.weight_bone.push_back(b.parent);
        model.weight_value.push_back(1.0 - own);
      }
    }
  }
  model.weight_offset.push_back(static_cast<int>(model.weight_bone.size()));
  model.vertex_mean.resize(3 * static_cast<Eigen::Index>(vertices.size()));
  for (std::size_t i = 0; i < vertices.size(); ++i)
    model.vertex_mean.segment<3>(3 * i) = vertices[i];
  for (const int j : {4, 3, 2, 6, 7, 8, 10, 11, 12, 13, 14, 15, 16, 17, 18}) {
    Landmark l;
    l.name = specs[j].name;
    l.bone = j;
    l.mean = specs[j].head;
    model.landmarks.push_back(l);
  }
  model.CheckConsistent();
  return model;
}

const BodyModel& BenchBody() {
  static const BodyModel model = MakeBenchBody();
  return model;
}

Eigen::VectorXd BenchPose(const BodyModel& model) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-0.4, 0.4);
  Eigen::VectorXd pose(model.pose_size());
  for (int i = 0; i < pose.size(); ++i) pose[i] = angle(rng);
  return pose;
}

// Exact-position correspondences on every n-th vertex (values do not change the timing), and
// features at the landmarks.
void SetData(PoseProblem& problem, Skinner& skinner) {
  const BodyModel& model = skinner.model();
  Eigen::VectorXd positions;
  skinner.PoseVertices(positions);
  std::vector<SurfaceCorrespondence> surface;
  const int stride = model.num_vertices() / kCorrespondences;
  for (int v = 0; static_cast<int>(surface.size()) < kCorrespondences; v += stride) {
    surface.push_back({v, positions.segment<3>(3 * v) + Eigen::Vector3d(0, 0, 0.01),
                       Eigen::Vector3d(0, 0, 1), 1.0});
  }
  problem.surface().SetCorrespondences(surface, model, Eigen::Isometry3d::Identity());
  Eigen::VectorXd landmarks;
  skinner.LandmarkJacobians(landmarks, nullptr, nullptr);
  FeatureObservations features;
  for (std::size_t j = 0; j < model.landmarks.size(); ++j) {
    features.positions_in_camera.emplace_back(landmarks.segment<3>(3 * j));
    features.confidence.push_back(1.0);
  }
  problem.features().SetObservations(model, features, Eigen::Isometry3d::Identity());
}

// Arg 0: dense rank update; 1: sparse accumulation.
void BM_LinearizeSurfaceAndFeatures(benchmark::State& state) {
  const BodyModel& model = BenchBody();
  Skinner skinner(model);
  const Eigen::VectorXd pose = BenchPose(model);
  skinner.SetPose(pose);
  PoseProblemOptions options;
  options.surface.sparse_accumulation = state.range(0) != 0;
  PoseProblem problem(skinner, options);
  SetData(problem, skinner);
  NormalEquations equations(model.pose_size());
  for (auto _ : state) {
    equations.Reset(model.pose_size());
    problem.Linearize(pose, equations);
    benchmark::DoNotOptimize(equations.JtJ.data());
  }
  state.SetLabel(std::string(state.range(0) ? "sparse" : "dense") + " P=" +
                 std::to_string(model.pose_size()) + " n=" + std::to_string(kCorrespondences));
}
BENCHMARK(BM_LinearizeSurfaceAndFeatures)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_CostSurfaceAndFeatures(benchmark::State& state) {
  const BodyModel& model = BenchBody();
  Skinner skinner(model);
  const Eigen::VectorXd pose = BenchPose(model);
  skinner.SetPose(pose);
  PoseProblem problem(skinner);
  SetData(problem, skinner);
  for (auto _ : state) benchmark::DoNotOptimize(problem.Cost(pose));
}
BENCHMARK(BM_CostSurfaceAndFeatures)->Unit(benchmark::kMicrosecond);

// The parts: Skinner's Jacobians of 3,000 vertices, and accumulating a 3,000 x 60 Jacobian.
void BM_VertexJacobians(benchmark::State& state) {
  const BodyModel& model = BenchBody();
  Skinner skinner(model);
  skinner.SetPose(BenchPose(model));
  std::vector<int> ids;
  for (int v = 0; static_cast<int>(ids.size()) < kCorrespondences;
       v += model.num_vertices() / kCorrespondences)
    ids.push_back(v);
  Eigen::VectorXd positions;
  JacobianMatrix d_pose;
  for (auto _ : state) {
    skinner.VertexJacobians(ids, positions, &d_pose, nullptr);
    benchmark::DoNotOptimize(d_pose.data());
  }
}
BENCHMARK(BM_VertexJacobians)->Unit(benchmark::kMicrosecond);

// Arg 0: dense; 1: sparse. Rows of a real surface Jacobian (zeros where a vertex's chain ends).
void BM_AddResiduals(benchmark::State& state) {
  const BodyModel& model = BenchBody();
  Skinner skinner(model);
  skinner.SetPose(BenchPose(model));
  std::vector<int> ids;
  for (int v = 0; static_cast<int>(ids.size()) < kCorrespondences;
       v += model.num_vertices() / kCorrespondences)
    ids.push_back(v);
  Eigen::VectorXd positions;
  JacobianMatrix d_pose;
  skinner.VertexJacobians(ids, positions, &d_pose, nullptr);
  RowMajorMatrixXd jacobian(kCorrespondences, model.pose_size());
  for (int i = 0; i < kCorrespondences; ++i) jacobian.row(i) = d_pose.row(3 * i + 2);
  const Eigen::VectorXd r = Eigen::VectorXd::Constant(kCorrespondences, 0.01);
  NormalEquations equations(model.pose_size());
  const double zeros = (jacobian.array() == 0).cast<double>().mean();
  for (auto _ : state) {
    equations.Reset(model.pose_size());
    if (state.range(0) != 0) {
      equations.AddSparseResiduals(r, jacobian, 1.0);
    } else {
      equations.AddResiduals(r, jacobian, 1.0);
    }
    benchmark::DoNotOptimize(equations.JtJ.data());
  }
  state.SetLabel(std::string(state.range(0) ? "sparse" : "dense") + " zero entries " +
                 std::to_string(static_cast<int>(100 * zeros)) + "%");
}
BENCHMARK(BM_AddResiduals)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// A whole LM solve from a perturbed pose with exact data (iterations reported as a counter).
void BM_SolvePose(benchmark::State& state) {
  const BodyModel& model = BenchBody();
  Skinner skinner(model);
  const Eigen::VectorXd truth = BenchPose(model);
  skinner.SetPose(truth);
  PoseProblemOptions options;
  options.prior.neutral_weight = 0;
  PoseProblem problem(skinner, options);
  SetData(problem, skinner);
  int iterations = 0;
  for (auto _ : state) {
    Eigen::VectorXd pose = truth;
    pose.tail(pose.size() - 6).array() += 0.05;
    iterations = problem.Solve(pose).iterations;
    benchmark::DoNotOptimize(pose.data());
  }
  state.counters["lm_iterations"] = iterations;
}
BENCHMARK(BM_SolvePose)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bodies

BENCHMARK_MAIN();
