#include "report/svg_plot.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "report/markup.h"

namespace bodies {
namespace {

// Margins of the plot area inside the drawing, pixels: room for the title above, the y tick
// labels on the left and the x tick labels below.
constexpr double kLeft = 58;
constexpr double kRight = 12;
constexpr double kTop = 24;
constexpr double kBottom = 26;
constexpr int kTickCount = 5;

std::string TickLabel(double value, double step) {
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  return Printf("%.*f", decimals, value == 0 ? 0.0 : value);
}

}  // namespace

std::vector<double> NiceTicks(double low, double high, int count) {
  BODIES_CHECK(std::isfinite(low) && std::isfinite(high) && low <= high && count >= 1,
               "NiceTicks needs a finite range and a positive count");
  const double range = high - low;
  const double raw = range > 0 ? range / count : std::max(std::abs(low), 1.0) / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (const double factor : {1.0, 2.0, 5.0, 10.0}) {
    step = factor * power;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double k = std::floor(low / step); k * step <= high + 1e-9 * step; ++k)
    ticks.push_back(k * step);
  if (ticks.empty() || ticks.front() > low) ticks.insert(ticks.begin(), ticks.front() - step);
  if (ticks.back() < high || ticks.size() < 2) ticks.push_back(ticks.back() + step);
  return ticks;
}

std::string LinePlotSvg(const LinePlot& plot, const SvgPlotOptions& options) {
  BODIES_CHECK(plot.y.size() == plot.x.size(), "LinePlot: x and y differ in size");
  BODIES_CHECK(plot.marked.empty() || plot.marked.size() == plot.x.size(),
               "LinePlot: marked and x differ in size");
  const double width = options.width;
  const double height = options.height;
  const std::string id = EscapeMarkup(plot.id);
  std::string svg = Printf(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" id=\"%s\" data-series=\"%s\" "
      "width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\" role=\"img\">",
      id.c_str(), id.c_str(), options.width, options.height, options.width, options.height);
  const std::string title =
      EscapeMarkup(plot.unit.empty() ? plot.title : plot.title + " (" + plot.unit + ")");
  svg += "<title>" + title + "</title>";
  svg += Printf("<text x=\"%g\" y=\"15\" class=\"plot-title\">%s</text>", kLeft, title.c_str());

  double y_low = INFINITY;
  double y_high = -INFINITY;
  int finite = 0;
  for (const double y : plot.y) {
    if (!std::isfinite(y)) continue;
    y_low = std::min(y_low, y);
    y_high = std::max(y_high, y);
    ++finite;
  }
  if (finite == 0 || plot.x.empty()) {
    svg += Printf("<text x=\"%g\" y=\"%g\" class=\"plot-empty\">no values</text></svg>", kLeft,
                  height / 2);
    return svg;
  }
  const std::vector<double> y_ticks = NiceTicks(y_low, y_high, kTickCount);
  const double x_first = plot.x.front();
  const double x_last = std::max(plot.x.back(), x_first + 1);
  const std::vector<double> x_ticks = NiceTicks(x_first, x_last, kTickCount);
  const double y_min = y_ticks.front();
  const double y_max = y_ticks.back();
  const double plot_width = width - kLeft - kRight;
  const double plot_height = height - kTop - kBottom;
  const auto px = [&](double x) { return kLeft + (x - x_first) / (x_last - x_first) * plot_width; };
  const auto py = [&](double y) { return kTop + (y_max - y) / (y_max - y_min) * plot_height; };

  // Shaded bands, one frame wide, under everything else.
  if (!plot.marked.empty()) {
    const double band = std::max(plot_width / std::max<double>(plot.x.size(), 1.0), 1.0);
    for (std::size_t i = 0; i < plot.x.size(); ++i) {
      if (!plot.marked[i]) continue;
      svg +=
          Printf("<rect class=\"plot-marked\" x=\"%.1f\" y=\"%g\" width=\"%.1f\" height=\"%g\"/>",
                 px(plot.x[i]) - band / 2, kTop, band, plot_height);
    }
  }
  // Grid and tick labels.
  for (const double t : y_ticks) {
    svg += Printf(
        "<line class=\"plot-grid\" x1=\"%g\" x2=\"%g\" y1=\"%.1f\" y2=\"%.1f\"/>"
        "<text class=\"plot-tick\" x=\"%g\" y=\"%.1f\" text-anchor=\"end\">%s</text>",
        kLeft, width - kRight, py(t), py(t), kLeft - 6, py(t) + 4,
        TickLabel(t, y_ticks.size() > 1 ? y_ticks[1] - y_ticks[0] : 1).c_str());
  }
  for (const double t : x_ticks) {
    if (t < x_first - 1e-9 || t > x_last + 1e-9) continue;
    svg += Printf("<text class=\"plot-tick\" x=\"%.1f\" y=\"%g\" text-anchor=\"middle\">%s</text>",
                  px(t), height - 8, TickLabel(t, 1).c_str());
  }
  svg += Printf("<rect class=\"plot-frame\" x=\"%g\" y=\"%g\" width=\"%g\" height=\"%g\"/>", kLeft,
                kTop, plot_width, plot_height);
  // The series: one polyline per run of finite values; a lone value is a dot.
  std::string points;
  int run = 0;
  const auto flush = [&](std::size_t last) {
    if (run == 1) {
      svg += Printf("<circle class=\"plot-line\" cx=\"%.1f\" cy=\"%.1f\" r=\"1.5\"/>",
                    px(plot.x[last]), py(plot.y[last]));
    } else if (run > 1) {
      svg += "<polyline class=\"plot-line\" points=\"" + points + "\"/>";
    }
    points.clear();
    run = 0;
  };
  for (std::size_t i = 0; i < plot.x.size(); ++i) {
    if (!std::isfinite(plot.y[i])) {
      if (run > 0) flush(i - 1);
      continue;
    }
    points += Printf("%s%.1f,%.1f", points.empty() ? "" : " ", px(plot.x[i]), py(plot.y[i]));
    ++run;
  }
  if (run > 0) flush(plot.x.size() - 1);
  if (!plot.marked.empty() && std::count(plot.marked.begin(), plot.marked.end(), true) > 0) {
    svg += Printf(
        "<text class=\"plot-legend\" x=\"%g\" y=\"15\" text-anchor=\"end\">shaded: %s</text>",
        width - kRight, EscapeMarkup(plot.marked_label).c_str());
  }
  svg += "</svg>";
  return svg;
}

}  // namespace bodies
