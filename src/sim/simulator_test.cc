#include "sim/simulator.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "core/error.h"
#include "io/sequence.h"
#include "model/default_model.h"
#include "model/primitive_models.h"
#include "model/skinning.h"
#include "testing/skinning_checks.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("bodies_sim_test_" + name);
  fs::remove_all(dir);
  return dir;
}

// A small, fast sequence: quarter-resolution camera (intrinsics scaled with the image).
SimulatorOptions SmallOptions() {
  SimulatorOptions o;
  o.frames = 4;
  o.camera.width = 160;
  o.camera.height = 120;
  o.camera.fx = o.camera.fy = 570.3 / 4;
  o.camera.cx = 79.5;
  o.camera.cy = 59.5;
  return o;
}

// SmallOptions, one frame of ideal depth alone (no RGB, no landmarks) of the mean subject.
SimulatorOptions OneIdealFrameOptions() {
  SimulatorOptions o = SmallOptions();
  o.frames = 1;
  o.rgb = false;
  o.landmarks = false;
  o.noise = false;
  o.subject.kind = "mean";
  return o;
}

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Simulator, PoseInCameraEqualsRigidTransformOfModelPose) {
  CylinderModelOptions co;
  co.with_branch = true;
  const BodyModel model = MakeCylinderModel(co);
  std::mt19937 rng(5);
  Skinner skinner(model);
  const Eigen::VectorXd shape = testing::RandomShape(model, rng);
  skinner.SetShape(shape);
  const Eigen::VectorXd pose = testing::RandomPose(model, rng, 1.0);
  skinner.SetPose(pose);
  Eigen::VectorXd in_model;
  skinner.PoseVertices(in_model);

  const Eigen::Isometry3d camera_from_model =
      Eigen::Translation3d(0.2, -0.4, 2.5) *
      Eigen::AngleAxisd(2.9, Eigen::Vector3d(0.1, 1, 0.2).normalized());
  skinner.SetPose(PoseInCamera(pose, camera_from_model, skinner.rest_joints().head<3>()));
  Eigen::VectorXd in_camera;
  skinner.PoseVertices(in_camera);
  double worst = 0;
  for (int i = 0; i < model.num_vertices(); ++i) {
    const Eigen::Vector3d expected =
        camera_from_model * Eigen::Vector3d(in_model.segment<3>(3 * i));
    worst = std::max(worst, (in_camera.segment<3>(3 * i) - expected).norm());
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Simulator, WritesAReadableSequenceWithGroundTruth) {
  const fs::path dir = FreshDir("basic");
  SimulateSequence(DefaultBodyModel(), "default", SmallOptions(), dir.string());

  SequenceReader reader(dir.string());
  ASSERT_EQ(reader.num_frames(), 4);
  EXPECT_TRUE(reader.info().has_rgb());
  ASSERT_TRUE(reader.info().has_landmarks());
  EXPECT_EQ(reader.landmarks().frames.size(), 4u);
  Image<std::uint16_t> depth;
  reader.ReadDepth(0, depth);
  int valid = 0;
  for (std::size_t i = 0; i < depth.size(); ++i) valid += depth.data()[i] > 0 ? 1 : 0;
  EXPECT_GT(valid, static_cast<int>(depth.size() / 2));  // wall, floor and person

  std::ifstream in(dir / "gt" / "gt.json");
  const nlohmann::json gt = nlohmann::json::parse(in);
  EXPECT_EQ(gt["format"], "bodies-gt/1");
  EXPECT_EQ(gt["model"], "default");
  EXPECT_EQ(gt["shape"].size(), static_cast<std::size_t>(DefaultBodyModel().num_shapes()));
  for (const char* key : {"upper_arm", "thigh", "chest", "waist", "hips", "height"}) {
    EXPECT_GT(gt["measurements_cm"][key].get<double>(), 20.0) << key;
  }
  ASSERT_EQ(gt["frames"].size(), 4u);
  const auto& frame = gt["frames"][0];
  EXPECT_EQ(frame["joints_camera"].size(), 15u);
  EXPECT_EQ(frame["pose"].size(), static_cast<std::size_t>(DefaultBodyModel().pose_size()));
  // The person stands in front of the camera: the torso joint projects inside the image and the
  // depth there is the person's (within the Kinect noise and quantization at ~2.5 m).
  const auto torso = frame["joints_camera"]["torso"];
  const Eigen::Vector3d p(torso[0].get<double>(), torso[1].get<double>(), torso[2].get<double>());
  const Eigen::Vector2d uv = reader.info().camera.Project(p);
  ASSERT_TRUE(reader.info().camera.Contains(uv.x(), uv.y()));
  const double z = 0.001 * depth(static_cast<int>(uv.x()), static_cast<int>(uv.y()));
  EXPECT_GT(z, p.z() - 0.25);
  EXPECT_LT(z, p.z());
  EXPECT_TRUE(fs::exists(dir / "gt" / "body_rest.obj"));
}

TEST(Simulator, SameSeedSameBytesDifferentSeedDifferentNoise) {
  const fs::path a = FreshDir("seed_a");
  const fs::path b = FreshDir("seed_b");
  const fs::path c = FreshDir("seed_c");
  SimulatorOptions o = SmallOptions();
  o.frames = 2;
  SimulateSequence(DefaultBodyModel(), "default", o, a.string());
  SimulateSequence(DefaultBodyModel(), "default", o, b.string());
  o.seed = 2;
  SimulateSequence(DefaultBodyModel(), "default", o, c.string());
  EXPECT_EQ(ReadBytes(a / "depth" / "000001.png"), ReadBytes(b / "depth" / "000001.png"));
  EXPECT_EQ(ReadBytes(a / "landmarks.json"), ReadBytes(b / "landmarks.json"));
  EXPECT_EQ(ReadBytes(a / "gt" / "gt.json"), ReadBytes(b / "gt" / "gt.json"));
  EXPECT_NE(ReadBytes(a / "depth" / "000001.png"), ReadBytes(c / "depth" / "000001.png"));
}

TEST(Simulator, OptionsSwitchOutputsOff) {
  const fs::path dir = FreshDir("off");
  SimulatorOptions o = OneIdealFrameOptions();
  SimulateSequence(DefaultBodyModel(), "default", o, dir.string());
  SequenceReader reader(dir.string());
  EXPECT_FALSE(reader.info().has_rgb());
  EXPECT_FALSE(reader.info().has_landmarks());
  EXPECT_FALSE(fs::exists(dir / "rgb"));
  std::ifstream in(dir / "gt" / "gt.json");
  const nlohmann::json gt = nlohmann::json::parse(in);
  for (const auto& [name, weight] : gt["shape"].items())
    EXPECT_EQ(weight.get<double>(), 0.0) << name;
  EXPECT_EQ(gt["noise"]["model"], "none");
}

// The topmost image row showing the person (depth within 0.6 m of the camera's distance: the
// wall stands 1.5 m behind them) in the first frame, and the camera's distance from gt.json.
std::pair<int, double> TopRowOfPerson(const SimulatorOptions& o, const std::string& name) {
  const fs::path dir = FreshDir(name);
  SimulateSequence(DefaultBodyModel(), "default", o, dir.string());
  std::ifstream in(dir / "gt" / "gt.json");
  const double distance = nlohmann::json::parse(in)["camera"]["distance_m"].get<double>();
  SequenceReader reader(dir.string());
  Image<std::uint16_t> depth;
  reader.ReadDepth(0, depth);
  for (int y = 0; y < depth.height(); ++y)
    for (int x = 0; x < depth.width(); ++x)
      if (depth(x, y) > 0 && std::abs(depth(x, y) * reader.info().depth_scale - distance) < 0.6)
        return {y, distance};
  return {-1, distance};
}

// A subject too tall for the view steps back until the whole body is in it.
TEST(Simulator, ATallSubjectStepsBackUntilTheHeadIsInView) {
  SimulatorOptions o = OneIdealFrameOptions();
  o.camera.fy *= 1.6;  // a narrower vertical field of view: the head leaves it at 2.3-2.7 m
  o.min_edge_margin_px = 0;
  const auto [cut_row, drawn] = TopRowOfPerson(o, "tall_cut");
  o.min_edge_margin_px = 5;
  const auto [row, distance] = TopRowOfPerson(o, "tall_back");
  std::printf("top row of the person: %d at the drawn %.2f m, %d at %.2f m\n", cut_row, drawn, row,
              distance);
  EXPECT_EQ(cut_row, 0);
  EXPECT_LE(drawn, o.camera_distance_max_m);
  EXPECT_GT(distance, drawn + 0.1);
  EXPECT_GE(row, 4);  // the margin is for the top of the rest mesh, the head rounds it off
}

TEST(Simulator, RefusesToReplaceAFolderThatIsNotASequence) {
  const fs::path dir = FreshDir("foreign");
  fs::create_directories(dir);
  std::ofstream(dir / "precious.txt") << "keep me";
  EXPECT_THROW(SimulateSequence(DefaultBodyModel(), "default", SmallOptions(), dir.string()),
               InputError);
  EXPECT_TRUE(fs::exists(dir / "precious.txt"));
  EXPECT_FALSE(fs::exists(dir / "sequence.json"));
}

TEST(Simulator, BadOptionsAreInputErrorsAndWriteNothing) {
  const fs::path dir = FreshDir("bad");
  SimulatorOptions o = SmallOptions();
  o.frames = 0;
  EXPECT_THROW(SimulateSequence(DefaultBodyModel(), "default", o, dir.string()), InputError);
  o = SmallOptions();
  o.motion = "bvh:/nonexistent/clip.bvh";
  EXPECT_THROW(SimulateSequence(DefaultBodyModel(), "default", o, dir.string()), InputError);
  EXPECT_FALSE(fs::exists(dir));
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path())) {
    EXPECT_EQ(e.path().filename().string().find(".bodies_sim_test_bad.partial"), std::string::npos);
  }
}

}  // namespace
}  // namespace bodies
