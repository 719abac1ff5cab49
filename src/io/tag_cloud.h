#pragma once

// The semantic tags of a fitted body as a word cloud (paper §4, Fig. 11; DESIGN.md `tags.svg`):
// the blendshape names whose weight is above a threshold, the font growing with the weight, laid
// out without overlaps on a spiral from the centre, largest weight first. The L1 fit (Eq. 16)
// leaves most weights at zero, so its cloud is compact; the L2 fit spreads small weights over
// every blendshape, which the threshold hides.
//
// Word boxes are estimated from the font size and the character count (no font metrics: the SVG
// is drawn by whatever browser opens it); the estimate is generous so that real glyphs fit.

#include <span>
#include <string>
#include <utility>
#include <vector>

namespace bodies {

struct TagCloudOptions {
  // Weights at or below this are not shown: in [0, 1], 5 % of a blendshape is a change nobody sees.
  double threshold = 0.05;
  // Font size in px, linear in the weight: min_font_px just above the threshold, max_font_px at
  // weight 1 (and above). Absolute rather than relative to the largest weight, so that clouds of
  // two fits (L1 and L2, Fig. 11 a/b) compare at a glance.
  double min_font_px = 12.0;
  double max_font_px = 56.0;
  // Estimated box of a word: characters x char_width_em x font size wide, line_height_em x font
  // size tall. 0.62 em is about the mean advance of lower-case sans-serif letters plus hyphens.
  double char_width_em = 0.62;
  double line_height_em = 1.2;
  double padding_px = 4.0;  // free space kept around every box
  // Archimedean spiral r = spiral_spacing_px * turns, sampled every spiral_step_rad; its y is
  // squashed by spiral_aspect, so the cloud comes out wider than tall like a line of text.
  double spiral_spacing_px = 6.0;
  double spiral_step_rad = 0.1;
  double spiral_aspect = 0.6;
  double margin_px = 10.0;  // around the whole cloud in the SVG
  std::string font_family = "Helvetica, Arial, sans-serif";
  // InputError for a threshold outside [0, 1), non-positive sizes, min above max, or a
  // non-positive step, spacing or aspect.
  void Check() const;
};

// One placed word: its box centre and size in SVG px (y down), font size, weight.
struct TagBox {
  std::string name;
  double weight = 0;
  double font_px = 0;
  double center_x = 0, center_y = 0;
  double width = 0, height = 0;  // the estimated box, without padding
};

// The words above the threshold in drawing order (weight descending, ties by name), each at the
// first point of the spiral where its padded box overlaps no earlier one. Deterministic.
// InputError for a non-finite weight (naming the blendshape).
std::vector<TagBox> LayoutTagCloud(std::span<const std::pair<std::string, double>> weights,
                                   const TagCloudOptions& options = {});

// A standalone SVG 1.1 document: one <text class="tag"> per word of LayoutTagCloud (names XML-
// escaped, the weight in a data-weight attribute and a <title>), the viewBox fitted to the words.
// With no word above the threshold, a valid SVG holding one <text class="note"> that says so.
std::string TagCloudSvg(std::span<const std::pair<std::string, double>> weights,
                        const TagCloudOptions& options = {});

// TagCloudSvg written through WriteFileAtomically; InputError naming `path` when it cannot be.
void WriteTagCloudSvg(const std::string& path,
                      std::span<const std::pair<std::string, double>> weights,
                      const TagCloudOptions& options = {});

}  // namespace bodies
