#include "measure/polygon.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace bodies {
namespace {

using Points = std::vector<Eigen::Vector2d>;

TEST(ConvexHullPerimeter, IgnoresInteriorCollinearAndRepeatedPoints) {
  const Points square = {{0, 0},   {1, 0},    {1, 1}, {0, 1},     {0.5, 0.5},
                         {0.5, 0}, {1, 0.25}, {0, 0}, {0.2, 0.9}, {1, 1}};
  EXPECT_NEAR(ConvexHullPerimeter(square), 4.0, 1e-12);
}

TEST(ConvexHullPerimeter, SpansConcavitiesLikeATape) {
  // An L shape: the hull cuts across the notch, (1,1)-(2,0.5)... is replaced by one chord.
  const Points l_shape = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  EXPECT_NEAR(ConvexHullPerimeter(l_shape), 2 + 1 + std::sqrt(2.0) + 1 + 2, 1e-12);
}

TEST(ConvexHullPerimeter, DegenerateSetsFollowTheTape) {
  EXPECT_EQ(ConvexHullPerimeter(Points{}), 0.0);
  EXPECT_EQ(ConvexHullPerimeter(Points{{3, 4}}), 0.0);
  EXPECT_NEAR(ConvexHullPerimeter(Points{{0, 0}, {3, 4}, {1.5, 2}}), 10.0, 1e-12);
  EXPECT_NEAR(ConvexHullPerimeter(Points{{1, 1}, {1, 1}, {1, 1}}), 0.0, 1e-12);
}

TEST(ConvexHullPerimeter, ScratchBufferGivesTheSameResultWhenReused) {
  std::vector<Eigen::Vector2d> scratch;
  const Points big = {{0, 0}, {4, 0}, {4, 3}, {0, 3}};
  const Points small = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_NEAR(ConvexHullPerimeter(big, scratch), 14.0, 1e-12);
  EXPECT_NEAR(ConvexHullPerimeter(small, scratch), 2 + std::sqrt(2.0), 1e-12);
}

TEST(Polygon, LengthAreaAndContainmentOfAConcaveShape) {
  const Points l_shape = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  EXPECT_NEAR(PolylineLength(l_shape, true), 8.0, 1e-12);
  EXPECT_NEAR(PolylineLength(l_shape, false), 6.0, 1e-12);
  EXPECT_NEAR(PolygonArea(l_shape), 3.0, 1e-12);
  EXPECT_TRUE(PolygonContains(l_shape, {0.5, 1.5}));
  EXPECT_TRUE(PolygonContains(l_shape, {1.5, 0.5}));
  EXPECT_FALSE(PolygonContains(l_shape, {1.5, 1.5}));  // in the notch
  EXPECT_FALSE(PolygonContains(l_shape, {-0.1, 0.5}));
  EXPECT_FALSE(PolygonContains(Points{}, {0, 0}));
}

}  // namespace
}  // namespace bodies
