#include "pipeline/session.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "core/error.h"
#include "model/default_model.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

// A sequence-like folder with gt/ inside the test's TempFolder (removed when the test ends).
fs::path ScratchFolder(const testing::TempFolder& temp, const std::string& name) {
  const fs::path dir = temp.path() / name;
  fs::create_directories(dir / "gt");
  return dir;
}

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(Session, ShapeFromGroundTruthReadsWeightsByName) {
  const BodyModel& model = DefaultBodyModel();
  ASSERT_GE(model.num_shapes(), 2);
  const testing::TempFolder temp;
  const fs::path dir = ScratchFolder(temp, "shape");
  WriteText(dir / "gt" / "gt.json",
            "{\"model\": \"default\", \"shape\": {\"" + model.blendshape_names[1] + "\": 0.25}}");
  const Eigen::VectorXd shape = ShapeFromGroundTruth(model, dir.string());
  ASSERT_EQ(shape.size(), model.num_shapes());
  EXPECT_DOUBLE_EQ(shape[1], 0.25);
  EXPECT_DOUBLE_EQ(shape[0], 0.0);
  EXPECT_EQ(ModelSpecFromGroundTruth(dir.string()), "default");
  fs::remove_all(dir);
}

TEST(Session, UnknownBlendshapeOrMissingFileIsInputErrorNamingTheFile) {
  const BodyModel& model = DefaultBodyModel();
  const testing::TempFolder temp;
  const fs::path dir = ScratchFolder(temp, "bad");
  EXPECT_THROW(ShapeFromGroundTruth(model, dir.string()), InputError);
  EXPECT_EQ(ModelSpecFromGroundTruth(dir.string()), "");
  WriteText(dir / "gt" / "gt.json", "{\"model\": \"default\", \"shape\": {\"no-such\": 0.5}}");
  try {
    ShapeFromGroundTruth(model, dir.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gt.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no-such"), std::string::npos) << e.what();
  }
  WriteText(dir / "gt" / "gt.json", "{not json");
  EXPECT_THROW(ShapeFromGroundTruth(model, dir.string()), InputError);
  fs::remove_all(dir);
}

TEST(Session, FeaturesOfFrameReordersLandmarksByJointName) {
  const BodyModel& model = DefaultBodyModel();
  LandmarksFile file;
  file.joints = {"left_hand", "head"};
  LandmarksFrame frame;
  frame.index = 4;
  frame.positions = {Eigen::Vector3d(1, 2, 3), std::nullopt};
  frame.confidence = {0.5, 0.0};
  file.frames.push_back(frame);
  const FeatureObservations features = FeaturesOfFrame(model, file, 4);
  const int hand = model.FindLandmark("left_hand");
  const int head = model.FindLandmark("head");
  ASSERT_TRUE(features.positions_in_camera[hand].has_value());
  EXPECT_EQ(*features.positions_in_camera[hand], Eigen::Vector3d(1, 2, 3));
  EXPECT_DOUBLE_EQ(features.confidence[hand], 0.5);
  EXPECT_FALSE(features.positions_in_camera[head].has_value());
  int present = 0;
  for (const auto& p : features.positions_in_camera) present += p.has_value();
  EXPECT_EQ(present, 1);
  // A frame the tracker reported nothing for: every feature missing.
  const FeatureObservations none = FeaturesOfFrame(model, file, 5);
  for (const auto& p : none.positions_in_camera) EXPECT_FALSE(p.has_value());
}

}  // namespace
}  // namespace bodies
