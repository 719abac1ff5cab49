#include "vision/person_segmentation.h"

#include <gtest/gtest.h>

#include "vision/test_scenes.h"

namespace bodies {
namespace {

namespace ts = testing_scenes;

constexpr double kCameraHeight = 1.2;
constexpr double kTilt = 0.2;

struct Room {
  ts::Scene scene;
  Eigen::Matrix3d axes;  // columns: right, up, forward
  int person = -1;
};

Eigen::Vector3d OnFloor(const Room& room, double right, double ahead, double up) {
  return room.axes * Eigen::Vector3d(right, up - kCameraHeight, ahead);
}

// Floor, a back wall 3.2 m ahead, a person-sized box (0.45 x 1.75 x 0.3 m) standing on the floor
// with its back against the wall, a low crate and a ball on the floor beside it, and (with
// `furniture`) a 1.6 m wide cabinet and a 2.6 m tall column, human-high but not human-sized.
Room MakeRoom(bool furniture) {
  Room room;
  const Eigen::Vector3d up = ts::UpVector(kTilt);
  const Eigen::Vector3d forward = up.cross(Eigen::Vector3d::UnitX());  // horizontal, into the view
  room.axes << Eigen::Vector3d::UnitX(), up, forward;
  room.scene.planes.push_back(ts::FloorPlane(kCameraHeight, kTilt));
  room.scene.planes.push_back({-forward, 3.2});
  room.scene.boxes.push_back(
      {OnFloor(room, 0.15, 3.05, 0.875), room.axes, Eigen::Vector3d(0.225, 0.875, 0.15)});
  room.scene.boxes.push_back(
      {OnFloor(room, -0.5, 2.6, 0.2), room.axes, Eigen::Vector3d(0.2, 0.2, 0.2)});
  room.scene.spheres.push_back({OnFloor(room, 0.7, 2.4, 0.12), 0.12});
  if (furniture) {
    room.scene.boxes.push_back(
        {OnFloor(room, -1.5, 2.9, 0.9), room.axes, Eigen::Vector3d(0.8, 0.9, 0.25)});
    room.scene.cylinders.push_back({OnFloor(room, 1.2, 2.7, 0.0), up, 0.1, 2.6});
  }
  room.person = ts::BoxId(room.scene, 0);  // ids count all planes, spheres and cylinders first
  return room;
}

struct Frame {
  ts::Rendered rendered;
  OrganizedPoints points;
  FloorPlane floor;
};

Frame RenderRoom(const Room& room) {
  Frame frame;
  ts::NoiseOptions noise;
  noise.axial_sigma_scale = 1.0;
  const PinholeCamera camera = ts::DefaultCamera();
  frame.rendered = ts::Render(room.scene, camera, noise);
  frame.points.Compute(frame.rendered.depth, noise.depth_scale, camera);
  FloorPlaneFinder finder;
  frame.floor = finder.Find(frame.points);
  return frame;
}

struct Overlap {
  int true_pixels = 0;   // person pixels with data
  int hits = 0;          // mask pixels on the person
  int false_pixels = 0;  // mask pixels elsewhere
};

Overlap Compare(const Frame& frame, int person, const Image<std::uint8_t>& mask) {
  Overlap overlap;
  for (int y = 0; y < mask.height(); ++y) {
    for (int x = 0; x < mask.width(); ++x) {
      const bool is_person =
          frame.rendered.object(x, y) == person && frame.rendered.depth(x, y) > 0;
      overlap.true_pixels += is_person ? 1 : 0;
      if (mask(x, y) == 0) continue;
      (is_person ? overlap.hits : overlap.false_pixels) += 1;
    }
  }
  return overlap;
}

// Landmark-like seeds: points on the person box's front face.
std::vector<Eigen::Vector3f> FrontFaceSeeds(const Room& room) {
  std::vector<Eigen::Vector3f> seeds;
  for (const double up : {0.2, 0.6, 1.0, 1.4, 1.65}) {
    for (const double right : {0.0, 0.15, 0.3})
      seeds.push_back(OnFloor(room, right, 2.9, up).cast<float>());
  }
  return seeds;
}

TEST(PersonSegmentation, SeedsSeparateThePersonFromATouchingWallAndFloorClutter) {
  const Room room = MakeRoom(false);
  const Frame frame = RenderRoom(room);
  ASSERT_TRUE(frame.floor.found());
  PersonSegmenter segmenter;
  Image<std::uint8_t> mask;
  const int count =
      segmenter.SegmentFromSeeds(frame.points, &frame.floor, FrontFaceSeeds(room), &mask);
  const Overlap overlap = Compare(frame, room.person, mask);
  std::printf("[segmentation] seeded: %d of %d person pixels, %d others\n", overlap.hits,
              overlap.true_pixels, overlap.false_pixels);
  EXPECT_EQ(count, overlap.hits + overlap.false_pixels);
  // The floor band costs the bottom 4 cm of the 1.75 m box (about 2.3 % of its pixels).
  EXPECT_GT(overlap.hits, 0.95 * overlap.true_pixels);
  EXPECT_LT(overlap.false_pixels, 0.005 * overlap.true_pixels);
}

TEST(PersonSegmentation, SeedsOnTheBackgroundAreIgnored) {
  const Room room = MakeRoom(false);
  const Frame frame = RenderRoom(room);
  PersonSegmenter segmenter;
  Image<std::uint8_t> mask;
  // Where the wall is seen, but 1.5 m nearer than the wall: a vertex of a wrong pose.
  const std::vector<Eigen::Vector3f> seeds = {OnFloor(room, -1.0, 1.7, 1.5).cast<float>()};
  EXPECT_EQ(segmenter.SegmentFromSeeds(frame.points, &frame.floor, seeds, &mask), 0);
  EXPECT_EQ(mask.width(), frame.points.width());
}

TEST(PersonSegmentation, TheSeedBoxBoundsGrowthIntoConnectedSurfaces) {
  // Without the floor removed, the floor connects everything; the box keeps the region to the
  // seeds' neighbourhood.
  const Room room = MakeRoom(false);
  const Frame frame = RenderRoom(room);
  PersonSegmenter segmenter;
  Image<std::uint8_t> mask;
  const std::vector<Eigen::Vector3f> seeds = FrontFaceSeeds(room);
  segmenter.SegmentFromSeeds(frame.points, nullptr, seeds, &mask);
  Eigen::Vector3f box_min = Eigen::Vector3f::Constant(1e9f),
                  box_max = Eigen::Vector3f::Constant(-1e9f);
  for (const Eigen::Vector3f& s : seeds) {
    box_min = box_min.cwiseMin(s);
    box_max = box_max.cwiseMax(s);
  }
  const float margin = SegmentationOptions{}.seed_box_margin_m + 1e-4f;
  int outside = 0, inside = 0;
  for (int y = 0; y < mask.height(); ++y) {
    for (int x = 0; x < mask.width(); ++x) {
      if (mask(x, y) == 0) continue;
      const Eigen::Vector3f& p = frame.points.points()(x, y);
      const bool in = (p.array() >= box_min.array() - margin).all() &&
                      (p.array() <= box_max.array() + margin).all();
      (in ? inside : outside) += 1;
    }
  }
  EXPECT_EQ(outside, 0);
  EXPECT_GT(inside, 10000);
}

// A hand-made 160 x 120 depth map (mm): background wall at 4 m, a torso block at 2.5 m in
// columns 60-89, and three patches each beyond a 6 px strip with no data: an arm 0.35 m behind
// the torso (columns 96-119, rows 20-34: it reaches out from behind the torso), a hand 0.4 m in
// front of it (columns 40-53, rows 50-59) and, past the arm, a strip and then the wall again.
TEST(PersonSegmentation, BridgesMissingDataOnlyTowardsAFartherPartNearInDepth) {
  constexpr int kWidth = 160, kHeight = 120;
  Image<std::uint16_t> depth(kWidth, kHeight, 4000);
  for (int y = 10; y < 110; ++y)
    for (int x = 60; x < 90; ++x) depth(x, y) = 2500;
  for (int y = 20; y < 35; ++y) {
    for (int x = 90; x < 96; ++x) depth(x, y) = 0;      // the strip hiding the shoulder
    for (int x = 96; x < 120; ++x) depth(x, y) = 2850;  // the arm behind
    for (int x = 120; x < 126; ++x) depth(x, y) = 0;    // its shadow on the wall
  }
  for (int y = 50; y < 60; ++y) {
    for (int x = 40; x < 54; ++x) depth(x, y) = 2100;  // a hand in front
    for (int x = 54; x < 60; ++x) depth(x, y) = 0;
  }
  PinholeCamera camera;
  camera.width = kWidth;
  camera.height = kHeight;
  camera.fx = camera.fy = 145;
  camera.cx = 79.5;
  camera.cy = 59.5;
  OrganizedPoints points;
  points.Compute(depth, 0.001, camera);
  const Eigen::Vector3f seed = points.points()(75, 60);
  const auto in_mask = [](const Image<std::uint8_t>& mask, int x, int y) {
    return mask(x, y) != 0;
  };

  SegmentationOptions options;
  options.seed_box_margin_m = 0;  // no box: only continuity decides
  PersonSegmenter bridging(options);
  Image<std::uint8_t> mask;
  bridging.SegmentFromSeeds(points, nullptr, std::span<const Eigen::Vector3f>(&seed, 1), &mask);
  EXPECT_TRUE(in_mask(mask, 75, 60));
  EXPECT_TRUE(in_mask(mask, 110, 27)) << "the arm behind the torso";
  EXPECT_FALSE(in_mask(mask, 45, 55)) << "the hand in front, towards a nearer surface";
  EXPECT_FALSE(in_mask(mask, 130, 27)) << "the wall, 1.15 m behind the arm";
  EXPECT_FALSE(in_mask(mask, 92, 27)) << "no data";

  options.bridge_gap_px = 0;
  PersonSegmenter strict(options);
  strict.SegmentFromSeeds(points, nullptr, std::span<const Eigen::Vector3f>(&seed, 1), &mask);
  EXPECT_TRUE(in_mask(mask, 75, 60));
  EXPECT_FALSE(in_mask(mask, 110, 27));

  options.bridge_gap_px = 4;  // narrower than the strip
  PersonSegmenter short_reach(options);
  short_reach.SegmentFromSeeds(points, nullptr, std::span<const Eigen::Vector3f>(&seed, 1), &mask);
  EXPECT_FALSE(in_mask(mask, 110, 27));
}

TEST(PersonSegmentation, WithoutSeedsFindsTheStandingPersonAmongFurniture) {
  const Room room = MakeRoom(true);
  const Frame frame = RenderRoom(room);
  ASSERT_TRUE(frame.floor.found());
  PersonSegmenter segmenter;
  Image<std::uint8_t> mask;
  const int count = segmenter.SegmentStandingPerson(frame.points, &frame.floor, &mask);
  const Overlap overlap = Compare(frame, room.person, mask);
  std::printf("[segmentation] seedless: %d of %d person pixels, %d others\n", overlap.hits,
              overlap.true_pixels, overlap.false_pixels);
  EXPECT_EQ(count, overlap.hits + overlap.false_pixels);
  EXPECT_GT(overlap.hits, 0.95 * overlap.true_pixels);
  EXPECT_LT(overlap.false_pixels, 0.005 * overlap.true_pixels);
}

TEST(PersonSegmentation, WithoutSeedsAnEmptyRoomHasNoPerson) {
  Room room;
  const Eigen::Vector3d up = ts::UpVector(kTilt);
  const Eigen::Vector3d forward = up.cross(Eigen::Vector3d::UnitX());  // horizontal, into the view
  room.axes << Eigen::Vector3d::UnitX(), up, forward;
  room.scene.planes.push_back(ts::FloorPlane(kCameraHeight, kTilt));
  room.scene.planes.push_back({-forward, 3.2});
  room.scene.boxes.push_back(
      {OnFloor(room, -0.5, 2.6, 0.2), room.axes, Eigen::Vector3d(0.2, 0.2, 0.2)});
  const Frame frame = RenderRoom(room);
  PersonSegmenter segmenter;
  Image<std::uint8_t> mask;
  EXPECT_EQ(segmenter.SegmentStandingPerson(frame.points, &frame.floor, &mask), 0);
}

}  // namespace
}  // namespace bodies
