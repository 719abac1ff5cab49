// Per-frame depth preprocessing at 640x480 on one thread (OpenCV's own threads off), stage by
// stage and all together:
//   build/bench/vision_bench [--benchmark_filter=...]
// The frame is an analytic scene (src/vision/test_scenes.h): a person made of boxes,
// cylinders and spheres standing in front of a wall, with floor clutter, under Kinect v1
// quantization and axial noise.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/core.hpp>

#include "vision/depth_contour.h"
#include "vision/depth_normals.h"
#include "vision/floor_plane.h"
#include "vision/mesh_silhouette.h"
#include "vision/organized_points.h"
#include "vision/person_segmentation.h"
#include "vision/test_scenes.h"

namespace bodies {
namespace {

namespace ts = testing_scenes;

constexpr double kCameraHeight = 1.1;
constexpr double kTilt = 0.15;
constexpr int kNormalPixels = 3000;  // projected template vertices per outer iteration
constexpr int kGridStepPx = 4;       // the fake mesh for the silhouette stage

struct Frame {
  PinholeCamera camera = ts::DefaultCamera();
  ts::Rendered rendered;
  OrganizedPoints points;
  FloorPlane floor;
  std::vector<Eigen::Vector3f> seeds;  // joint-like points on the person
  Image<std::uint8_t> mask;
  std::vector<Eigen::Vector2i> person_pixels;  // kNormalPixels of them
  // A grid mesh over the mask, rasterized: the silhouette stage's input.
  Image<std::int32_t> triangle_ids;
  Image<Eigen::Vector2f> barycentrics;
  std::vector<Eigen::Vector3i> triangles;
};

const Frame& BenchFrame() {
  static const Frame frame = [] {
    Frame f;
    const Eigen::Vector3d up = ts::UpVector(kTilt);
    const Eigen::Vector3d forward = up.cross(Eigen::Vector3d::UnitX());
    Eigen::Matrix3d axes;
    axes << Eigen::Vector3d::UnitX(), up, forward;
    const auto at = [&](double right, double ahead, double height) -> Eigen::Vector3d {
      return axes * Eigen::Vector3d(right, height - kCameraHeight, ahead);
    };
    ts::Scene scene;
    scene.planes.push_back(ts::FloorPlane(kCameraHeight, kTilt));
    scene.planes.push_back({-forward, 3.6});
    const double d = 2.4;  // the person's distance
    scene.boxes.push_back({at(0.0, d, 1.15), axes, Eigen::Vector3d(0.18, 0.3, 0.11)});  // torso
    scene.spheres.push_back({at(0.0, d, 1.62), 0.11});                                  // head
    for (const double side : {-1.0, 1.0}) {
      scene.cylinders.push_back({at(0.1 * side, d, 0.0), up, 0.07, 0.85});    // leg
      scene.cylinders.push_back({at(0.25 * side, d, 0.85), up, 0.045, 0.6});  // arm
    }
    scene.boxes.push_back({at(-0.9, 2.9, 0.25), axes, Eigen::Vector3d(0.3, 0.25, 0.25)});  // crate
    scene.spheres.push_back({at(0.8, 2.0, 0.15), 0.15});                                   // ball
    ts::NoiseOptions noise;
    noise.axial_sigma_scale = 1.0;
    f.rendered = ts::Render(scene, f.camera, noise);
    f.points.Compute(f.rendered.depth, noise.depth_scale, f.camera);
    FloorPlaneFinder finder;
    f.floor = finder.Find(f.points);
    for (const double h : {0.1, 0.5, 0.9, 1.2, 1.5, 1.65})
      f.seeds.push_back((at(0.0, d - 0.12, h)).cast<float>());
    PersonSegmenter segmenter;
    segmenter.SegmentFromSeeds(f.points, &f.floor, f.seeds, &f.mask);
    std::vector<Eigen::Vector2i> all;
    for (int y = 0; y < f.camera.height; ++y) {
      for (int x = 0; x < f.camera.width; ++x) {
        if (f.mask(x, y) != 0) all.emplace_back(x, y);
      }
    }
    std::mt19937 rng(5);
    std::shuffle(all.begin(), all.end(), rng);
    all.resize(std::min<std::size_t>(all.size(), kNormalPixels));
    f.person_pixels = all;
    // Grid mesh: vertex (i, j) at pixel (i, j) * step; cell triangles {a, b, c} and {b, d, c}.
    const int columns = f.camera.width / kGridStepPx + 1;
    f.triangle_ids.Resize(f.camera.width, f.camera.height, -1);
    f.barycentrics.Resize(f.camera.width, f.camera.height, Eigen::Vector2f::Zero());
    const int cells_x = columns - 1;
    const int cells_y = f.camera.height / kGridStepPx;
    for (int j = 0; j < cells_y; ++j) {
      for (int i = 0; i < cells_x; ++i) {
        const int a = j * columns + i, b = a + 1, c = a + columns, e = c + 1;
        f.triangles.emplace_back(a, b, c);
        f.triangles.emplace_back(b, e, c);
      }
    }
    for (int y = 0; y < cells_y * kGridStepPx; ++y) {
      for (int x = 0; x < cells_x * kGridStepPx; ++x) {
        if (f.mask(x, y) == 0) continue;
        const float s = static_cast<float>(x % kGridStepPx) / kGridStepPx;
        const float t = static_cast<float>(y % kGridStepPx) / kGridStepPx;
        const int cell = (y / kGridStepPx) * cells_x + x / kGridStepPx;
        if (s + t <= 1.0f) {  // triangle (a, b, c): p = a + s (b - a) + t (c - a)
          f.triangle_ids(x, y) = 2 * cell;
          f.barycentrics(x, y) = Eigen::Vector2f(1.0f - s - t, s);
        } else {  // triangle (b, e, c): p = e + (1 - t)(b - e) + (1 - s)(c - e)
          f.triangle_ids(x, y) = 2 * cell + 1;
          f.barycentrics(x, y) = Eigen::Vector2f(1.0f - t, s + t - 1.0f);
        }
      }
    }
    return f;
  }();
  return frame;
}

void BM_OrganizedPoints(benchmark::State& state) {
  const Frame& f = BenchFrame();
  OrganizedPoints points;
  for (auto _ : state) {
    points.Compute(f.rendered.depth, 0.001, f.camera);
    benchmark::DoNotOptimize(points.points().data());
  }
}
BENCHMARK(BM_OrganizedPoints)->Unit(benchmark::kMillisecond);

void BM_NormalsFullFrame(benchmark::State& state) {
  const Frame& f = BenchFrame();
  NormalEstimator estimator;
  Image<Eigen::Vector3f> normals;
  for (auto _ : state) {
    estimator.ComputeAll(f.points, &normals);
    benchmark::DoNotOptimize(normals.data());
  }
}
BENCHMARK(BM_NormalsFullFrame)->Unit(benchmark::kMillisecond);

void BM_Normals3000Pixels(benchmark::State& state) {
  const Frame& f = BenchFrame();
  const NormalEstimator estimator;
  std::vector<Eigen::Vector3f> normals;
  for (auto _ : state) {
    estimator.ComputeAt(f.points, f.person_pixels, &normals);
    benchmark::DoNotOptimize(normals.data());
  }
  state.counters["pixels"] = static_cast<double>(f.person_pixels.size());
}
BENCHMARK(BM_Normals3000Pixels)->Unit(benchmark::kMillisecond);

void BM_FloorPlane(benchmark::State& state) {
  const Frame& f = BenchFrame();
  FloorPlaneFinder finder;
  for (auto _ : state) benchmark::DoNotOptimize(finder.Find(f.points));
}
BENCHMARK(BM_FloorPlane)->Unit(benchmark::kMillisecond);

void BM_SegmentFromSeeds(benchmark::State& state) {
  const Frame& f = BenchFrame();
  PersonSegmenter segmenter;
  Image<std::uint8_t> mask;
  int count = 0;
  for (auto _ : state) count = segmenter.SegmentFromSeeds(f.points, &f.floor, f.seeds, &mask);
  state.counters["mask_pixels"] = count;
}
BENCHMARK(BM_SegmentFromSeeds)->Unit(benchmark::kMillisecond);

void BM_SegmentStandingPerson(benchmark::State& state) {
  const Frame& f = BenchFrame();
  PersonSegmenter segmenter;
  Image<std::uint8_t> mask;
  int count = 0;
  for (auto _ : state) count = segmenter.SegmentStandingPerson(f.points, &f.floor, &mask);
  state.counters["mask_pixels"] = count;
}
BENCHMARK(BM_SegmentStandingPerson)->Unit(benchmark::kMillisecond);

void BM_DepthContour(benchmark::State& state) {
  const Frame& f = BenchFrame();
  DepthContourExtractor extractor;
  std::vector<ContourPixel> contour;
  for (auto _ : state) extractor.Extract(f.points.depth_m(), f.mask, &contour);
  state.counters["contour_pixels"] = static_cast<double>(contour.size());
}
BENCHMARK(BM_DepthContour)->Unit(benchmark::kMillisecond);

void BM_MeshSilhouette(benchmark::State& state) {
  const Frame& f = BenchFrame();
  MeshSilhouetteExtractor extractor;
  std::vector<SilhouetteVertex> silhouette;
  for (auto _ : state) extractor.Extract(f.triangle_ids, f.barycentrics, f.triangles, &silhouette);
  state.counters["vertices"] = static_cast<double>(silhouette.size());
}
BENCHMARK(BM_MeshSilhouette)->Unit(benchmark::kMillisecond);

// One frame of tracking preprocessing: points, floor, person from seeds, normals at the
// projected vertices, depth contour (the mesh silhouette runs per outer iteration, apart).
void BM_WholeFrame(benchmark::State& state) {
  const Frame& f = BenchFrame();
  OrganizedPoints points;
  FloorPlaneFinder finder;
  PersonSegmenter segmenter;
  const NormalEstimator estimator;
  DepthContourExtractor extractor;
  Image<std::uint8_t> mask;
  std::vector<Eigen::Vector3f> normals;
  std::vector<ContourPixel> contour;
  for (auto _ : state) {
    points.Compute(f.rendered.depth, 0.001, f.camera);
    const FloorPlane floor = finder.Find(points);
    segmenter.SegmentFromSeeds(points, &floor, f.seeds, &mask);
    estimator.ComputeAt(points, f.person_pixels, &normals);
    extractor.Extract(points.depth_m(), mask, &contour);
    benchmark::DoNotOptimize(contour.data());
  }
}
BENCHMARK(BM_WholeFrame)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bodies

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one thread, as the per-stage numbers are reported
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
