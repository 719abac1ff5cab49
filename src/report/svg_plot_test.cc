#include "report/svg_plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace bodies {
namespace {

int Count(const std::string& text, const std::string& what) {
  int count = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    ++count;
  return count;
}

TEST(NiceTicks, CoverTheRangeInStepsOfOneTwoOrFive) {
  const std::vector<double> ticks = NiceTicks(0.13, 0.87, 5);
  ASSERT_GE(ticks.size(), 2u);
  EXPECT_LE(ticks.front(), 0.13);
  EXPECT_GE(ticks.back(), 0.87);
  EXPECT_NEAR(ticks[1] - ticks[0], 0.2, 1e-12);
  EXPECT_EQ(NiceTicks(0, 300, 5), (std::vector<double>{0, 100, 200, 300}));
}

TEST(NiceTicks, AConstantRangeStillGetsTwoTicks) {
  const std::vector<double> ticks = NiceTicks(5, 5, 5);
  ASSERT_GE(ticks.size(), 2u);
  EXPECT_LE(ticks.front(), 5);
  EXPECT_GE(ticks.back(), 5);
}

TEST(LinePlotSvg, NanSplitsTheLineAndMarkedFramesAreShaded) {
  LinePlot plot;
  plot.id = "plot-overlap";
  plot.title = "overlap <all>";
  plot.x = {0, 1, 2, 3, 4, 5, 6};
  plot.y = {0.9, 0.8, NAN, 0.7, 0.75, NAN, 0.5};
  plot.marked = {false, false, true, false, false, true, false};
  plot.marked_label = "lost";
  const std::string svg = LinePlotSvg(plot);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("data-series=\"plot-overlap\""), std::string::npos);
  // Runs {0, 1} and {3, 4} are lines, {6} a dot.
  EXPECT_EQ(Count(svg, "<polyline"), 2);
  EXPECT_EQ(Count(svg, "<circle"), 1);
  EXPECT_EQ(Count(svg, "class=\"plot-marked\""), 2);
  EXPECT_NE(svg.find("overlap &lt;all&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("<all>"), std::string::npos);
  EXPECT_NE(svg.find("shaded: lost"), std::string::npos);
}

TEST(LinePlotSvg, NoFiniteValueSaysSo) {
  LinePlot plot;
  plot.id = "empty";
  plot.title = "joint error";
  plot.x = {0, 1};
  plot.y = {NAN, NAN};
  const std::string svg = LinePlotSvg(plot);
  EXPECT_NE(svg.find("no values"), std::string::npos);
  EXPECT_EQ(svg.find("<polyline"), std::string::npos);
}

}  // namespace
}  // namespace bodies
