#include "sim/simulator.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>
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

// --- situations of real recordings ---

// One simulated sequence read back: the depth of frame 0 (metres, 0 = none) and gt.json.
struct Simulated {
  Image<float> depth_m;
  nlohmann::json gt;
  PinholeCamera camera;

  float operator()(int x, int y) const { return depth_m(x, y); }
  Eigen::Vector3d Joint(const char* name) const {
    const auto j = gt["frames"][0]["joints_camera"][name];
    return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
  }
  // The world point seen at pixel (x, y) (gt's camera_from_world).
  Eigen::Vector3d WorldPoint(int x, int y) const {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = gt["camera"]["camera_from_world"][r][c].get<double>();
    const double z = depth_m(x, y);
    const Eigen::Vector3d in_camera((x - camera.cx) / camera.fx * z,
                                    (y - camera.cy) / camera.fy * z, z);
    return (m.inverse() * in_camera.homogeneous()).head<3>();
  }
};

Simulated Simulate(const SimulatorOptions& o, const std::string& name) {
  const fs::path dir = FreshDir(name);
  SimulateSequence(DefaultBodyModel(), "default", o, dir.string());
  SequenceReader reader(dir.string());
  Image<std::uint16_t> depth;
  reader.ReadDepth(0, depth);
  Simulated out;
  out.camera = reader.info().camera;
  out.depth_m = Image<float>(depth.width(), depth.height());
  for (int y = 0; y < depth.height(); ++y)
    for (int x = 0; x < depth.width(); ++x)
      out.depth_m(x, y) = static_cast<float>(depth(x, y) * reader.info().depth_scale);
  std::ifstream in(dir / "gt" / "gt.json");
  out.gt = nlohmann::json::parse(in);
  return out;
}

// Pixels whose depth differs between two renders of the same camera.
std::vector<Eigen::Vector2i> ChangedPixels(const Simulated& a, const Simulated& b) {
  std::vector<Eigen::Vector2i> changed;
  for (int y = 0; y < a.depth_m.height(); ++y)
    for (int x = 0; x < a.depth_m.width(); ++x)
      if (std::abs(a(x, y) - b(x, y)) > 1e-3f) changed.emplace_back(x, y);
  return changed;
}

TEST(Simulator, ANearWallStandsThatFarBehindTheSubject) {
  SimulatorOptions o = OneIdealFrameOptions();
  o.scene.clutter_count = 0;  // clutter stands between the person and the wall: it would move
  const Simulated far = Simulate(o, "wall_far");
  o.wall_clearance_m = 0.3;
  const Simulated near = Simulate(o, "wall_near");
  // 0.3 m behind the farthest the body reaches: its back, 0.1-0.2 m behind its axis at rest.
  const double axis_to_wall = near.gt["scene"]["wall_distance_m"].get<double>();
  EXPECT_NEAR(near.gt["scene"]["wall_clearance_m"].get<double>(), 0.3, 1e-9);
  EXPECT_GT(axis_to_wall, 0.3 + 0.1);
  EXPECT_LT(axis_to_wall, 0.3 + 0.2);
  // The pixels that changed are the near wall's (it hides the far wall and the floor behind
  // it); the torso joint lies near the body's axis, the tilted camera spreads the wall's depth.
  const std::vector<Eigen::Vector2i> wall = ChangedPixels(far, near);
  const double torso_z = near.Joint("torso").z();
  double sum = 0, lo = INFINITY, hi = -INFINITY;
  for (const Eigen::Vector2i& p : wall) {
    const double behind = near(p.x(), p.y()) - torso_z;
    sum += behind;
    lo = std::min(lo, behind);
    hi = std::max(hi, behind);
  }
  const double mean = sum / static_cast<double>(wall.size());
  std::printf("%zu wall pixels, %.2f-%.2f m (mean %.2f) behind the torso joint\n", wall.size(), lo,
              hi, mean);
  EXPECT_GT(wall.size(), near.depth_m.size() / 4);
  EXPECT_GT(lo, axis_to_wall - 0.15);
  EXPECT_LT(hi, axis_to_wall + 0.2);
  EXPECT_NEAR(mean, axis_to_wall, 0.05);
}

// --start-yaw 180: the turn starts with the subject's back to the camera, the left shoulder on
// the image's left.
TEST(Simulator, AStartYawOfHalfATurnFacesAway) {
  SimulatorOptions o = OneIdealFrameOptions();
  const Simulated facing = Simulate(o, "yaw_0");
  o.motion_options.turn_start_rad = std::numbers::pi;
  const Simulated away = Simulate(o, "yaw_180");
  EXPECT_FALSE(facing.gt["frames"][0]["faces_away"].get<bool>());
  EXPECT_TRUE(away.gt["frames"][0]["faces_away"].get<bool>());
  EXPECT_GT(facing.Joint("left_shoulder").x(), facing.Joint("right_shoulder").x());
  EXPECT_LT(away.Joint("left_shoulder").x(), away.Joint("right_shoulder").x());
}

TEST(Simulator, FurnitureStandsBesideTheSubjectAndLeavesTheTruthAlone) {
  SimulatorOptions o = OneIdealFrameOptions();
  o.scene.clutter_count = 0;  // clutter keeps clear of furniture: only the furniture changes
  const Simulated bare = Simulate(o, "furniture_none");
  o.scene.furniture_count = 2;
  const Simulated furnished = Simulate(o, "furniture_two");
  ASSERT_EQ(furnished.gt["scene"]["furniture"].size(), 2u);
  EXPECT_EQ(furnished.gt["scene"]["furniture"][0]["kind"], "chair");
  for (const auto& piece : furnished.gt["scene"]["furniture"]) {
    EXPECT_GE(piece["gap_m"].get<double>(), 0.3);
    EXPECT_LE(piece["gap_m"].get<double>(), 1.0);
  }
  const std::vector<Eigen::Vector2i> changed = ChangedPixels(bare, furnished);
  double nearest = INFINITY, farthest = 0, top = 0;
  for (const Eigen::Vector2i& p : changed) {
    const Eigen::Vector3d w = furnished.WorldPoint(p.x(), p.y());
    nearest = std::min(nearest, std::hypot(w.x(), w.z()));
    farthest = std::max(farthest, std::hypot(w.x(), w.z()));
    top = std::max(top, w.y());
  }
  std::printf("%zu furniture pixels, %.2f-%.2f m from the subject's axis, up to %.2f m high\n",
              changed.size(), nearest, farthest, top);
  EXPECT_GT(changed.size(), 100u);
  EXPECT_GT(nearest, 0.3 - 0.02);             // the depth is rounded to mm, the pixel spans ~1.5 cm
  EXPECT_LT(farthest, 1.0 + 2 * 0.5 + 0.05);  // the gap and a table's diameter at most
  EXPECT_LT(top, 1.0);                        // a chair's back, a table's top
  for (const char* key : {"shape", "measurements_cm", "frames"})
    EXPECT_EQ(bare.gt[key], furnished.gt[key]) << key;
}

TEST(Simulator, ASecondPersonStandsFartherThanTheSubject) {
  SimulatorOptions o = OneIdealFrameOptions();
  o.scene.clutter_count = 0;  // clutter would move with the wall that steps back
  const Simulated alone = Simulate(o, "second_none");
  o.second_person = true;
  const Simulated two = Simulate(o, "second_person");
  const nlohmann::json& second = two.gt["scene"]["second_person"];
  ASSERT_TRUE(second.is_object());
  const double behind = second["behind_m"].get<double>();
  EXPECT_GE(behind, 1.0);
  EXPECT_LE(behind, 2.0);
  EXPECT_GE(two.gt["scene"]["wall_distance_m"].get<double>(), behind + 0.4 - 1e-9);
  const std::vector<Eigen::Vector2i> changed = ChangedPixels(alone, two);
  const double torso_z = two.Joint("torso").z();
  double nearest = INFINITY;
  int person_pixels = 0;
  for (const Eigen::Vector2i& p : changed) {
    // The second person, or the wall that stepped back behind them.
    if (two(p.x(), p.y()) < alone(p.x(), p.y()) || alone(p.x(), p.y()) == 0) {
      nearest = std::min(nearest, two(p.x(), p.y()) - torso_z);
      ++person_pixels;
    }
  }
  // The subject's farthest pixel: the subject alone stands within 0.4 m of the torso joint.
  double subject_farthest = 0;
  for (int y = 0; y < alone.depth_m.height(); ++y)
    for (int x = 0; x < alone.depth_m.width(); ++x)
      if (alone(x, y) > 0 && std::abs(alone(x, y) - torso_z) < 0.4)
        subject_farthest = std::max(subject_farthest, alone(x, y) - torso_z);
  std::printf(
      "%d second-person pixels, the nearest %.2f m behind the torso joint (they stand "
      "%.2f m behind; the subject's farthest pixel %.2f m)\n",
      person_pixels, nearest, behind, subject_farthest);
  EXPECT_GT(person_pixels, 50);
  EXPECT_GT(nearest, subject_farthest);
  EXPECT_GT(nearest, behind - 0.6);  // a walking person's hands and feet swing ~0.5 m forward
  for (const char* key : {"shape", "measurements_cm", "frames"})
    EXPECT_EQ(alone.gt[key], two.gt[key]) << key;
}

TEST(Simulator, BackgroundRemovalLeavesOnlyTheSubject) {
  SimulatorOptions o = OneIdealFrameOptions();
  o.remove_background = true;
  const Simulated ideal = Simulate(o, "nobg_ideal");  // exactly the subject's pixels
  o.noise = true;
  const Simulated noisy = Simulate(o, "nobg_noisy");
  o.remove_background = false;
  const Simulated full = Simulate(o, "nobg_full");
  EXPECT_TRUE(noisy.gt["scene"]["remove_background"].get<bool>());
  const int w = ideal.depth_m.width(), h = ideal.depth_m.height();
  constexpr int kDilation = 2;  // lateral noise and edge bleeding move an outline by 1-2 px
  const auto near_subject = [&](int x, int y) {
    for (int dy = -kDilation; dy <= kDilation; ++dy)
      for (int dx = -kDilation; dx <= kDilation; ++dx) {
        const int u = x + dx, v = y + dy;
        if (u >= 0 && v >= 0 && u < w && v < h && ideal(u, v) > 0) return true;
      }
    return false;
  };
  int subject = 0, kept = 0, outside = 0, before = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      subject += ideal(x, y) > 0;
      kept += noisy(x, y) > 0;
      outside += noisy(x, y) > 0 && !near_subject(x, y);
      before += full(x, y) > 0;
    }
  std::printf(
      "subject %d px, kept after noise %d, outside the dilated subject %d, without "
      "removal %d\n",
      subject, kept, outside, before);
  EXPECT_GT(subject, 300);
  EXPECT_GT(kept, subject * 8 / 10);
  EXPECT_EQ(outside, 0);
  EXPECT_GT(before, 4 * kept);  // the floor and the wall were there
}

TEST(Simulator, UpperFramingCutsTheBodyAtTheBottomAndKeepsTheHead) {
  SimulatorOptions o = OneIdealFrameOptions();
  o.framing = "upper";
  const Simulated upper = Simulate(o, "upper");
  const double distance = upper.gt["camera"]["distance_m"].get<double>();
  EXPECT_GE(distance, o.upper_distance_min_m);
  EXPECT_LE(distance, o.upper_distance_max_m);
  // The subject's pixels: within 0.5 m of their axis' distance (the wall stands 1.5 m behind).
  const auto is_subject = [&](int x, int y) {
    return upper(x, y) > 0 && upper(x, y) < distance + 0.5;
  };
  const int w = upper.depth_m.width(), h = upper.depth_m.height();
  int bottom = 0, top_row = -1;
  for (int x = 0; x < w; ++x) bottom += is_subject(x, h - 1);
  for (int y = 0; y < h && top_row < 0; ++y)
    for (int x = 0; x < w; ++x)
      if (is_subject(x, y)) top_row = y;
  const nlohmann::json& sites = upper.gt["scene"]["sites_in_view"];
  std::printf(
      "at %.2f m: %d subject pixels on the bottom row, the head's top at row %d; sites "
      "in view %s\n",
      distance, bottom, top_row, sites.dump().c_str());
  EXPECT_GT(bottom, w / 10);  // the body is cut by the bottom edge
  EXPECT_GT(top_row, 0);      // the whole head is in view
  EXPECT_LT(top_row, static_cast<int>(o.min_edge_margin_px) + 10);
  EXPECT_FALSE(sites["height"].get<bool>());
  EXPECT_TRUE(sites["chest"].get<bool>());
  // Held in a variable: a range-for over a temporary's member reads freed memory.
  const Simulated full = Simulate(OneIdealFrameOptions(), "full");
  for (const auto& [site, in_view] : full.gt["scene"]["sites_in_view"].items())
    EXPECT_TRUE(in_view.get<bool>()) << site << " out of view in full framing";
}

TEST(Simulator, LooseClothingRendersTheLayerAndRecordsItsMeasurements) {
  SimulatorOptions o = OneIdealFrameOptions();
  const Simulated skin = Simulate(o, "clothing_none");
  o.clothing = "loose";
  const Simulated loose = Simulate(o, "clothing_loose");
  EXPECT_FALSE(skin.gt.contains("measurements_outer_cm"));
  ASSERT_TRUE(loose.gt.contains("measurements_outer_cm"));
  EXPECT_EQ(skin.gt["measurements_cm"], loose.gt["measurements_cm"]);
  const double grown = loose.gt["measurements_outer_cm"]["hips"].get<double>() -
                       loose.gt["measurements_cm"]["hips"].get<double>();
  EXPECT_GT(grown, 2 * M_PI * 1 * 0.8);
  EXPECT_LT(grown, 2 * M_PI * 4 * 1.1);
  // The torso's surface came nearer by the layer's thickness.
  const Eigen::Vector2d uv = skin.camera.Project(skin.Joint("torso"));
  const int x = static_cast<int>(uv.x()), y = static_cast<int>(uv.y());
  const double nearer = skin(x, y) - loose(x, y);
  std::printf("hips girth +%.1f cm, the torso's surface %.1f cm nearer\n", grown, 100 * nearer);
  EXPECT_GT(nearer, 0.005);
  EXPECT_LT(nearer, 0.045);
}

TEST(Simulator, EverySituationIsSeededSameSeedSameBytes) {
  SimulatorOptions near = SmallOptions();
  near.frames = 2;
  near.wall_clearance_m = 0.3;
  near.scene.furniture_count = 2;
  near.remove_background = true;
  near.framing = "upper";
  near.clothing = "loose";
  near.motion = "psi";
  SimulatorOptions crowded = SmallOptions();
  crowded.frames = 2;
  crowded.second_person = true;
  crowded.scene.furniture_count = 3;
  crowded.motion = "tpose";
  for (const auto& [name, o] : {std::pair{"near", near}, std::pair{"crowded", crowded}}) {
    const fs::path a = FreshDir(std::string("bytes_a_") + name);
    const fs::path b = FreshDir(std::string("bytes_b_") + name);
    SimulateSequence(DefaultBodyModel(), "default", o, a.string());
    SimulateSequence(DefaultBodyModel(), "default", o, b.string());
    for (const char* file : {"depth/000001.png", "rgb/000001.png", "landmarks.json", "gt/gt.json"})
      EXPECT_EQ(ReadBytes(a / file), ReadBytes(b / file)) << name << " " << file;
  }
}

TEST(Simulator, BadSituationsAreInputErrors) {
  const auto rejects = [](const std::function<void(SimulatorOptions&)>& change) {
    SimulatorOptions o = SmallOptions();
    change(o);
    EXPECT_THROW(o.Check(), InputError);
  };
  rejects([](SimulatorOptions& o) { o.scene.wall_distance_m = 0.1; });  // cuts the body
  rejects([](SimulatorOptions& o) { o.wall_clearance_m = -0.3; });
  rejects([](SimulatorOptions& o) { o.scene.furniture_count = -1; });
  rejects([](SimulatorOptions& o) { o.framing = "side"; });
  rejects([](SimulatorOptions& o) { o.clothing = "tight"; });
  rejects([](SimulatorOptions& o) { o.motion_options.sway_rad = -0.1; });
  rejects([](SimulatorOptions& o) {  // no room for a second person 1-2 m behind
    o.second_person = true;
    o.scene.wall_distance_m = 0.5;
  });
  SimulatorOptions o = SmallOptions();
  o.motion = "lotus";
  EXPECT_THROW(SimulateSequence(DefaultBodyModel(), "default", o, FreshDir("lotus").string()),
               InputError);
}

}  // namespace
}  // namespace bodies
