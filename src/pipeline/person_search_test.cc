// The seedless start (Tracker::FindPerson, tracker_start.cc) on simulated scenes with ground
// truth: the region it takes holds the subject among furniture, in front of a second person,
// cut by the image's bottom (upper-body framing) and with no floor (background removed); an
// empty room has no person; and a fit reports the measurements whose sites it never saw.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/sequence.h"
#include "model/default_model.h"
#include "model/skinning.h"
#include "pipeline/fit_session.h"
#include "pipeline/tracker.h"
#include "sim/simulator.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

// A quarter-area (320x240) sequence of the default model, removed at exit.
std::string Simulated(const std::string& name, SimulatorOptions o) {
  static std::vector<fs::path> folders;
  const fs::path dir = fs::temp_directory_path() /
                       ("bodies_person_search_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  if (folders.empty()) {
    std::atexit([] {
      for (const fs::path& folder : folders) fs::remove_all(folder);
    });
  }
  folders.push_back(dir);
  o.rgb = false;
  o.camera.width = 320;
  o.camera.height = 240;
  o.camera.fx = o.camera.fy = 570.3 / 2;
  o.camera.cx = 159.5;
  o.camera.cy = 119.5;
  SimulateSequence(DefaultBodyModel(), "default", o, dir.string());
  return dir.string();
}

SimulatorOptions OneFrame(std::uint64_t seed) {
  SimulatorOptions o;
  o.seed = seed;
  o.frames = 1;
  return o;
}

nlohmann::json GroundTruth(const std::string& folder) {
  std::ifstream in(fs::path(folder) / "gt" / "gt.json");
  return nlohmann::json::parse(in);
}

struct Search {
  Tracker::PersonStart start;
  bool floor = false;
  bool torso_on_mask = false;  // the true torso joint's pixel is in the chosen region (3 px)
  double top_error_m = 0;      // the start pose's highest point against the true pose's (up -y)
};

double TopY(const Eigen::VectorXd& pose) {
  Skinner skinner(DefaultBodyModel());
  skinner.SetPose(pose);
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  double top = posed[1];
  for (Eigen::Index i = 1; 3 * i < posed.size(); ++i) top = std::min(top, posed[3 * i + 1]);
  return top;
}

Search SearchFrameZero(const std::string& folder) {
  SequenceReader reader(folder);
  Image<std::uint16_t> depth;
  reader.ReadDepth(0, depth);
  Tracker tracker(DefaultBodyModel(), Eigen::VectorXd());
  Search s;
  s.start = tracker.FindPerson(depth, reader.info().depth_scale, reader.info().camera);
  s.floor = tracker.floor().found();
  if (!s.start.found) return s;
  const nlohmann::json gt = GroundTruth(folder);
  const auto torso = gt["frames"][0]["joints_camera"]["torso"].get<std::vector<double>>();
  const Eigen::Vector2d uv =
      reader.info().camera.Project(Eigen::Vector3d(torso[0], torso[1], torso[2]));
  const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
  // Within 3 px (a sensor hole at the joint's own pixel is no miss).
  for (int dv = -3; dv <= 3; ++dv)
    for (int du = -3; du <= 3; ++du)
      s.torso_on_mask |= tracker.person_mask().InBounds(u + du, v + dv) &&
                         tracker.person_mask()(u + du, v + dv) != 0;
  const auto pose = gt["frames"][0]["pose"].get<std::vector<double>>();
  s.top_error_m =
      TopY(s.start.pose) - TopY(Eigen::Map<const Eigen::VectorXd>(pose.data(), pose.size()));
  std::printf("score %.3f (iou %.3f) of %zu regions, floor %s, top %+.3f m\n", s.start.score,
              s.start.iou, s.start.regions.size(), s.floor ? "found" : "none", s.top_error_m);
  return s;
}

TEST(PersonSearch, TakesTheSubjectAmongFurniture) {
  SimulatorOptions o = OneFrame(7);
  o.scene.furniture_count = 2;
  const Search s = SearchFrameZero(Simulated("furniture", o));
  ASSERT_TRUE(s.start.found);
  EXPECT_TRUE(s.torso_on_mask);
  EXPECT_GE(s.start.regions.size(), 2u);  // the furniture was scored, and lost
  // The chair beside the subject joins their region; the body moved sideways onto the subject
  // explains it (0.60; 0.39 at the region's centroid, where a far table's 0.41 was as good).
  EXPECT_GT(s.start.iou, 0.5);
}

TEST(PersonSearch, TakesTheFrontPersonWhenASecondStandsBehind) {
  SimulatorOptions o = OneFrame(7);
  o.second_person = true;
  const Search s = SearchFrameZero(Simulated("second", o));
  ASSERT_TRUE(s.start.found);
  EXPECT_TRUE(s.torso_on_mask);
}

TEST(PersonSearch, PutsTheTopOfAnUpperBodyCutByTheImageBottomAtItsTop) {
  SimulatorOptions o = OneFrame(7);
  o.framing = "upper";
  const Search s = SearchFrameZero(Simulated("upper", o));
  ASSERT_TRUE(s.start.found);
  EXPECT_TRUE(s.start.blob.cut_at_bottom());
  EXPECT_TRUE(s.torso_on_mask);
  EXPECT_LT(std::abs(s.top_error_m), 0.1);
  EXPECT_EQ(s.start.stature_m, 0);  // not standing on a floor in view
}

TEST(PersonSearch, FindsAPersonWhoseBackgroundWasRemoved) {
  SimulatorOptions o = OneFrame(7);
  o.remove_background = true;
  const Search s = SearchFrameZero(Simulated("no_background", o));
  EXPECT_FALSE(s.floor);  // no plane of the body passes for a floor
  ASSERT_TRUE(s.start.found);
  EXPECT_TRUE(s.torso_on_mask);
}

TEST(PersonSearch, AWallAloneIsNoPerson) {
  PinholeCamera camera;
  camera.width = 320;
  camera.height = 240;
  camera.fx = camera.fy = 570.3 / 2;
  camera.cx = 159.5;
  camera.cy = 119.5;
  const Image<std::uint16_t> wall(camera.width, camera.height, 3000);  // 3 m, mm
  Tracker tracker(DefaultBodyModel(), Eigen::VectorXd());
  EXPECT_FALSE(tracker.FindPerson(wall, 0.001, camera).found);
  EXPECT_THROW(tracker.InitialPose(wall, 0.001, camera, nullptr), InputError);
}

// Track only, two frames: the measurement sites an upper-body framing never shows are
// unavailable (the stature among them), a whole body in view leaves none out.
std::map<std::string, std::string> Unavailable(const std::string& folder) {
  SequenceReader reader(folder);
  FitSessionOptions options;
  options.use_landmarks = false;
  options.fixed_shape = Eigen::VectorXd::Zero(DefaultBodyModel().num_shapes());
  return FitSequence(DefaultBodyModel(), reader, options).unavailable;
}

TEST(PersonSearch, AFitReportsTheSitesItNeverSaw) {
  SimulatorOptions o = OneFrame(7);
  o.frames = 2;
  EXPECT_TRUE(Unavailable(Simulated("whole", o)).empty());
  o.framing = "upper";
  const std::map<std::string, std::string> upper = Unavailable(Simulated("upper2", o));
  for (const auto& [name, reason] : upper) std::printf("%s: %s\n", name.c_str(), reason.c_str());
  ASSERT_EQ(upper.count("height"), 1u);
  EXPECT_NE(upper.at("height").find("soles"), std::string::npos);
  EXPECT_EQ(upper.count("chest"), 0u);
}

}  // namespace
}  // namespace bodies
