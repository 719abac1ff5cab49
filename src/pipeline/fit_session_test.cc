#include "pipeline/fit_session.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "io/sequence.h"
#include "measure/measurements.h"
#include "model/default_model.h"
#include "sim/simulator.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

// The depth-only start: the mean skeleton scaled to a measured stature, then fitted like the
// landmark skeleton lengths. The stature comes out near the target, on both sides of the mean.
TEST(FitSession, ShapeFromStatureScalesTheBodyToTheGivenHeight) {
  const BodyModel& model = DefaultBodyModel();
  const double mean_cm = MeasureBody(model, Eigen::VectorXd::Zero(model.num_shapes())).height_cm;
  for (const double target_cm : {mean_cm - 20, mean_cm + 20}) {
    const Eigen::VectorXd shape = ShapeFromStature(model, target_cm / 100);
    const double height_cm = MeasureBody(model, shape).height_cm;
    std::printf("mean %.1f cm, target %.1f cm: start shape %.1f cm\n", mean_cm, target_cm,
                height_cm);
    // Skeleton lengths leave the head and the soles to the pull towards the mean: a few cm.
    EXPECT_NEAR(height_cm, target_cm, 5.0);
    EXPECT_GT(std::abs(height_cm - mean_cm), 12.0);
  }
  EXPECT_EQ(ShapeFromStature(model, 0.0), Eigen::VectorXd::Zero(model.num_shapes()));
}

TEST(FitSession, OnlyOutlineContourMatchesConstrainTheShape) {
  Image<std::uint8_t> mask(20, 20, 0);
  for (int y = 5; y < 15; ++y)
    for (int x = 5; x < 15; ++x) mask(x, y) = 255;
  const std::vector<ContourCorrespondence> matches = {
      {1, {5, 9}, {-1, 0}, 1.0},   // left outline
      {2, {10, 10}, {1, 0}, 1.0},  // an inner depth edge
      {3, {14, 14}, {1, 1}, 1.0},  // a corner of the outline
      {4, {12, 9}, {0, 1}, 1.0},   // inner
  };
  std::vector<ContourCorrespondence> outline;
  OutlineContourMatches(mask, matches, &outline);
  ASSERT_EQ(outline.size(), 2u);
  EXPECT_EQ(outline[0].vertex, 1);
  EXPECT_EQ(outline[1].vertex, 3);
}

TEST(FitSession, ReachesTopEdgeNeedsAPartOfTheTopRow) {
  Image<std::uint8_t> mask(100, 8, 0);
  for (int x = 10; x < 30; ++x) mask(x, 1) = 255;  // below the top row
  EXPECT_FALSE(ReachesTopEdge(mask));
  mask(50, 0) = 255;  // a pixel of bleed
  EXPECT_FALSE(ReachesTopEdge(mask));
  EXPECT_TRUE(ReachesTopEdge(mask, 0.01));
  mask(51, 0) = 255;
  EXPECT_TRUE(ReachesTopEdge(mask));  // 2 % of 100
  EXPECT_FALSE(ReachesTopEdge(Image<std::uint8_t>(100, 8, 0), 0.0));
}

// Frames whose person reaches the image's top edge are counted, and warned about: a camera
// too narrow for the subject (the simulator's step back switched off) against the same subject
// stepping back.
TEST(FitSession, APersonCutAtTheTopOfTheImageIsWarnedAbout) {
  const testing::TempFolder folder;
  const BodyModel& model = DefaultBodyModel();
  SimulatorOptions o;
  o.frames = 3;
  o.rgb = false;
  o.camera.width = 160;
  o.camera.height = 120;
  o.camera.fx = 570.3 / 4;
  o.camera.fy = 1.6 * 570.3 / 4;
  o.camera.cx = 79.5;
  o.camera.cy = 59.5;
  FitSessionOptions options;
  options.fixed_shape = Eigen::VectorXd::Zero(model.num_shapes());
  int cut[2];
  std::size_t warnings[2];
  for (const int margin : {0, 10}) {
    o.min_edge_margin_px = margin;
    const std::string dir = folder.File("margin_" + std::to_string(margin));
    SimulateSequence(model, "default", o, dir);
    SequenceReader reader(dir);
    const FitResult fit = FitSequence(model, reader, options);
    cut[margin > 0] = fit.frames_top_cut;
    warnings[margin > 0] = fit.warnings.size();
    for (const FitFrame& frame : fit.frames) EXPECT_EQ(frame.top_cut, margin == 0);
  }
  EXPECT_EQ(cut[0], 3);
  EXPECT_EQ(warnings[0], 1u);
  EXPECT_EQ(cut[1], 0);
  EXPECT_EQ(warnings[1], 0u);
}

}  // namespace
}  // namespace bodies
