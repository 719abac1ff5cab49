#pragma once

// Per-frame line plots as inline SVG for report.html: one series over frame indices, with gaps
// where a frame has no value and shaded bands over marked frames (lost or rejected ones).

#include <string>
#include <vector>

namespace bodies {

struct LinePlot {
  std::string id;         // the SVG's id and data-series (letters, digits, '-', '_')
  std::string title;      // above the plot, e.g. "overlap"
  std::string unit;       // of the y axis, e.g. "mm"; may be empty
  std::vector<double> x;  // frame indices, increasing
  std::vector<double> y;  // one per x; NaN: no value, a gap in the line
  // Empty, or one per x: true shades that frame's band.
  std::vector<bool> marked;
  std::string marked_label;  // what a shaded band means, for the legend
};

struct SvgPlotOptions {
  // Drawing size in CSS pixels: wide and short, one plot per row of the page.
  int width = 720;
  int height = 170;
};

// The plot as an <svg> element (no XML prolog). x and y (and marked, when given) must have the
// same size: BODIES_CHECK. A plot with no finite value shows its title and "no values".
std::string LinePlotSvg(const LinePlot& plot, const SvgPlotOptions& options = {});

// Tick positions that a person reads easily: multiples of 1, 2 or 5 times a power of ten that
// cover [low, high] in about `count` steps; low <= high, both finite.
std::vector<double> NiceTicks(double low, double high, int count);

}  // namespace bodies
