#include "io/tag_cloud.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/markup.h"

namespace bodies {
namespace {

// Word colours by rank, cycled (Tableau 10's first six: distinct, readable on white).
constexpr std::array<const char*, 6> kPalette = {"#4e79a7", "#f28e2b", "#e15759",
                                                 "#76b7b2", "#59a14f", "#b07aa1"};
constexpr int kCoordinateDecimals = 1;
constexpr int kWeightDecimals = 3;
// Size of the SVG holding only the "nothing above the threshold" note.
constexpr double kEmptyWidthPx = 320;
constexpr double kEmptyHeightPx = 60;
constexpr double kNoteFontPx = 14;

std::string Number(double value, int decimals) {
  char buffer[64];
  const auto result =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, decimals);
  return std::string(buffer, result.ptr);
}

bool Overlap(const TagBox& a, const TagBox& b, double padding) {
  return std::abs(a.center_x - b.center_x) < (a.width + b.width) / 2 + padding &&
         std::abs(a.center_y - b.center_y) < (a.height + b.height) / 2 + padding;
}

}  // namespace

void TagCloudOptions::Check() const {
  const char* source = "tag cloud options";
  if (!(threshold >= 0 && threshold < 1)) ThrowInputError(source, "threshold is outside [0, 1)");
  if (!(min_font_px > 0 && max_font_px >= min_font_px)) {
    ThrowInputError(source, "font sizes must satisfy 0 < min_font_px <= max_font_px");
  }
  if (!(char_width_em > 0 && line_height_em > 0 && padding_px >= 0 && margin_px >= 0)) {
    ThrowInputError(source, "box estimate, padding and margin must be positive");
  }
  if (!(spiral_spacing_px > 0 && spiral_step_rad > 0 && spiral_aspect > 0)) {
    ThrowInputError(source, "spiral spacing, step and aspect must be positive");
  }
}

std::vector<TagBox> LayoutTagCloud(std::span<const std::pair<std::string, double>> weights,
                                   const TagCloudOptions& options) {
  options.Check();
  std::vector<TagBox> words;
  for (const auto& [name, weight] : weights) {
    if (!std::isfinite(weight)) {
      ThrowInputError("tag cloud weights", "the weight of '" + name + "' is not finite");
    }
    if (weight <= options.threshold) continue;
    TagBox box;
    box.name = name;
    box.weight = weight;
    const double t = std::min(1.0, (weight - options.threshold) / (1.0 - options.threshold));
    box.font_px = options.min_font_px + t * (options.max_font_px - options.min_font_px);
    box.width = options.char_width_em * box.font_px * static_cast<double>(name.size());
    box.height = options.line_height_em * box.font_px;
    words.push_back(std::move(box));
  }
  std::sort(words.begin(), words.end(), [](const TagBox& a, const TagBox& b) {
    return a.weight != b.weight ? a.weight > b.weight : a.name < b.name;
  });

  // Walk the spiral from the centre until the padded box is free. It always ends: once the
  // radius passes every placed box, nothing can overlap.
  const double spacing_per_rad = options.spiral_spacing_px / (2 * M_PI);
  for (std::size_t i = 0; i < words.size(); ++i) {
    TagBox& word = words[i];
    for (double angle = 0;; angle += options.spiral_step_rad) {
      const double radius = spacing_per_rad * angle;
      word.center_x = radius * std::cos(angle);
      word.center_y = options.spiral_aspect * radius * std::sin(angle);
      const bool free = std::none_of(
          words.begin(), words.begin() + static_cast<long>(i),
          [&](const TagBox& placed) { return Overlap(placed, word, options.padding_px); });
      if (free) break;
    }
  }
  return words;
}

std::string TagCloudSvg(std::span<const std::pair<std::string, double>> weights,
                        const TagCloudOptions& options) {
  const std::vector<TagBox> words = LayoutTagCloud(weights, options);
  std::string svg = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  if (words.empty()) {
    svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" +
           Number(kEmptyWidthPx, 0) + "\" height=\"" + Number(kEmptyHeightPx, 0) +
           "\" viewBox=\"0 0 " + Number(kEmptyWidthPx, 0) + " " + Number(kEmptyHeightPx, 0) +
           "\">\n<title>Semantic body tags</title>\n<text class=\"note\" x=\"" +
           Number(kEmptyWidthPx / 2, kCoordinateDecimals) + "\" y=\"" +
           Number(kEmptyHeightPx / 2, kCoordinateDecimals) + "\" font-family=\"" +
           EscapeMarkup(options.font_family) + "\" font-size=\"" + Number(kNoteFontPx, 0) +
           "\" text-anchor=\"middle\" dominant-baseline=\"central\" fill=\"#666666\">" +
           "No blendshape weight above " + Number(options.threshold, kWeightDecimals) +
           "</text>\n</svg>\n";
    return svg;
  }
  double min_x = std::numeric_limits<double>::infinity();
  double min_y = min_x;
  double max_x = -min_x;
  double max_y = -min_x;
  for (const TagBox& w : words) {
    min_x = std::min(min_x, w.center_x - w.width / 2);
    max_x = std::max(max_x, w.center_x + w.width / 2);
    min_y = std::min(min_y, w.center_y - w.height / 2);
    max_y = std::max(max_y, w.center_y + w.height / 2);
  }
  min_x -= options.margin_px;
  min_y -= options.margin_px;
  const double width = max_x - min_x + options.margin_px;
  const double height = max_y - min_y + options.margin_px;
  const int d = kCoordinateDecimals;
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + Number(width, d) +
         "\" height=\"" + Number(height, d) + "\" viewBox=\"" + Number(min_x, d) + " " +
         Number(min_y, d) + " " + Number(width, d) + " " + Number(height, d) + "\">\n";
  svg += "<title>Semantic body tags</title>\n";
  svg += "<g font-family=\"" + EscapeMarkup(options.font_family) +
         "\" text-anchor=\"middle\" dominant-baseline=\"central\">\n";
  for (std::size_t i = 0; i < words.size(); ++i) {
    const TagBox& w = words[i];
    const std::string name = EscapeMarkup(w.name);
    svg += "<text class=\"tag\" x=\"" + Number(w.center_x, d) + "\" y=\"" + Number(w.center_y, d) +
           "\" font-size=\"" + Number(w.font_px, d) + "\" fill=\"" + kPalette[i % kPalette.size()] +
           "\"><title>" + name + ": " + Number(w.weight, kWeightDecimals) + "</title>" + name +
           "</text>\n";
  }
  svg += "</g>\n</svg>\n";
  return svg;
}

void WriteTagCloudSvg(const std::string& path,
                      std::span<const std::pair<std::string, double>> weights,
                      const TagCloudOptions& options) {
  WriteFileAtomically(path, TagCloudSvg(weights, options));
}

}  // namespace bodies
