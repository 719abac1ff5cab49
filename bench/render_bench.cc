// Rendering a 640x480 frame of a person in a room, and the Kinect v1 sensor model on it.
//   build/bench/render_bench [--benchmark_filter=...] [--depth_png=FILE.png]
// The person is a 13,402-vertex, 26,800-triangle skinned cylinder (the size of the paper's
// 13,380-vertex MakeHuman mesh) and, when ../shared/makehuman loads, the MakeHuman mesh itself.
// Each benchmark runs with 1 and 2 threads (the argument). --depth_png writes a false-colour
// image of the noisy depth of the cylinder scene (black = no measurement), for a person to look at.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/parallel.h"
#include "model/makehuman.h"
#include "model/primitive_models.h"
#include "sim/kinect_noise.h"
#include "sim/rasterizer.h"
#include "sim/scene.h"

namespace bodies {
namespace {

constexpr double kCameraHeightM = 1.0;
constexpr double kCameraDistanceM = 2.5;
constexpr double kLookAtHeightM = 0.9;
constexpr std::uint64_t kSceneSeed = 7;

// A person-sized elliptic cylinder: 100 rings x 134 segments.
BodyModel CylinderPerson() {
  CylinderModelOptions options;
  options.radius_x_m = 0.20;
  options.radius_z_m = 0.13;
  options.length_m = 1.70;
  options.rings = 100;
  options.segments = 134;
  return MakeCylinderModel(options);
}

struct Person {
  std::vector<double> vertices;  // rest pose, standing on y = 0
  std::vector<Eigen::Vector3i> triangles;
};

Person FromModel(const BodyModel& model) {
  Person person;
  const Eigen::VectorXd rest = model.RestVertices(Eigen::VectorXd());
  person.vertices.assign(rest.data(), rest.data() + rest.size());
  double min_y = 1e9;
  for (std::size_t i = 1; i < person.vertices.size(); i += 3)
    min_y = std::min(min_y, person.vertices[i]);
  for (std::size_t i = 1; i < person.vertices.size(); i += 3) person.vertices[i] -= min_y;
  person.triangles = model.triangles;
  return person;
}

const Person& CylinderMesh() {
  static const Person person = FromModel(CylinderPerson());
  return person;
}

// The MakeHuman body, or an empty person when ../shared/makehuman is missing or does not load.
const Person& MakeHumanMesh() {
  static const Person person = [] {
    const char* env = std::getenv("BODIES_SHARED_DIR");
    const std::string dir =
        std::string(env != nullptr ? env : BODIES_DEFAULT_SHARED_DIR) + "/makehuman";
    if (!std::filesystem::exists(dir + "/base/base.obj")) return Person{};
    try {
      return FromModel(LoadMakeHumanModel(dir));
    } catch (const std::exception& e) {
      std::cerr << "render_bench: MakeHuman model not used: " << e.what() << "\n";
      return Person{};
    }
  }();
  return person;
}

struct Setup {
  PinholeCamera camera;
  Eigen::Isometry3d camera_from_world;
  Scene scene;
  std::vector<MeshView> views;
};

Setup MakeSetup(const Person& person) {
  Setup s;
  s.camera_from_world =
      CameraFromWorldAtHeight(kCameraHeightM, kCameraDistanceM,
                              TiltToLookAt(kCameraHeightM, kCameraDistanceM, kLookAtHeightM));
  s.scene = MakeScene(SceneOptions{}, kSceneSeed);
  MeshView body;
  body.vertices = person.vertices;
  body.triangles = person.triangles;
  body.object_id = 0;
  s.views.push_back(body);
  s.scene.AppendViews(s.views);
  return s;
}

void RenderFrame(benchmark::State& state, const Person& person, const RasterizerOptions& options) {
  if (person.triangles.empty()) {
    state.SkipWithError("model not available");
    return;
  }
  ThreadLimit limit(static_cast<int>(state.range(0)));
  const Setup s = MakeSetup(person);
  Rasterizer rasterizer(options);
  RenderBuffers out;
  for (auto _ : state) {
    rasterizer.Render(s.camera, s.camera_from_world, s.views, out);
    benchmark::DoNotOptimize(out.depth_m.data());
  }
  state.counters["triangles"] = static_cast<double>(person.triangles.size());
}

void BM_RenderDepthCylinderPerson(benchmark::State& state) {
  RenderFrame(state, CylinderMesh(), {});
}
void BM_RenderDepthMakeHuman(benchmark::State& state) { RenderFrame(state, MakeHumanMesh(), {}); }
void BM_RenderDepthNormalsRgbCylinderPerson(benchmark::State& state) {
  RasterizerOptions options;
  options.render_normals = true;
  options.render_rgb = true;
  RenderFrame(state, CylinderMesh(), options);
}

void BM_KinectNoise(benchmark::State& state) {
  ThreadLimit limit(static_cast<int>(state.range(0)));
  const Setup s = MakeSetup(CylinderMesh());
  RasterizerOptions options;
  options.render_normals = true;
  Rasterizer rasterizer(options);
  RenderBuffers ideal;
  rasterizer.Render(s.camera, s.camera_from_world, s.views, ideal);
  KinectNoise noise;
  Image<std::uint16_t> mm;
  std::uint64_t seed = 0;
  for (auto _ : state) {
    noise.Apply(ideal, s.camera, ++seed, mm);
    benchmark::DoNotOptimize(mm.data());
  }
}

BENCHMARK(BM_RenderDepthCylinderPerson)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderDepthMakeHuman)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderDepthNormalsRgbCylinderPerson)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KinectNoise)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// False colour: 0.5 m (blue) to 4.5 m (red), black where the sensor has no measurement.
void WriteDepthPng(const std::string& path) {
  constexpr double kNearMm = 500;
  constexpr double kFarMm = 4500;
  const Setup s = MakeSetup(CylinderMesh());
  RasterizerOptions options;
  options.render_normals = true;
  RenderBuffers ideal;
  Rasterizer(options).Render(s.camera, s.camera_from_world, s.views, ideal);
  Image<std::uint16_t> mm;
  KinectNoise().Apply(ideal, s.camera, kSceneSeed, mm);
  cv::Mat grey(s.camera.height, s.camera.width, CV_8UC1);
  for (int y = 0; y < s.camera.height; ++y) {
    for (int x = 0; x < s.camera.width; ++x) {
      const double t = (mm(x, y) - kNearMm) / (kFarMm - kNearMm);
      grey.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(255 * t);
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_JET);
  for (int y = 0; y < s.camera.height; ++y) {
    for (int x = 0; x < s.camera.width; ++x) {
      if (mm(x, y) == 0) colour.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 0, 0);
    }
  }
  std::vector<std::uint8_t> png;
  cv::imencode(".png", colour, png);
  WriteFileAtomically(path, std::string(png.begin(), png.end()));
  std::cout << "wrote " << path << "\n";
}

}  // namespace
}  // namespace bodies

int main(int argc, char** argv) {
  constexpr const char* kPngFlag = "--depth_png=";
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], kPngFlag, std::strlen(kPngFlag)) == 0) {
      bodies::WriteDepthPng(argv[i] + std::strlen(kPngFlag));
    } else {
      rest.push_back(argv[i]);
    }
  }
  int rest_argc = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_argc, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
