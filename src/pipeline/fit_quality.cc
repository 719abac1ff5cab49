#include "pipeline/fit_quality.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "core/error.h"

namespace bodies {
namespace {

// The median of `values` (0 when empty); reorders them.
double Median(std::vector<double>& values) {
  if (values.empty()) return 0;
  const auto middle = values.begin() + static_cast<long>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

int Percent(double fraction) { return static_cast<int>(std::lround(100 * fraction)); }

[[gnu::format(printf, 1, 2)]] std::string Sentence(const char* format, ...) {
  char text[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(text, sizeof(text), format, args);
  va_end(args);
  return text;
}

// "3 overlap below min_frame_overlap, 2 track only" in the map's (alphabetical) order.
std::string CountsByKind(const std::map<std::string, int>& counts) {
  std::string text;
  for (const auto& [kind, count] : counts) {
    if (!text.empty()) text += ", ";
    text += std::to_string(count) + " " + kind;
  }
  return text;
}

}  // namespace

const char* ToString(FitVerdict verdict) {
  switch (verdict) {
    case FitVerdict::kGood:
      return "good";
    case FitVerdict::kDoubtful:
      return "doubtful";
    case FitVerdict::kFailed:
      return "failed";
  }
  return "?";
}

void FitQualityOptions::Check() const {
  const std::pair<const char*, double> shares[] = {
      {"min_explained", min_explained},
      {"min_tracked_fraction", min_tracked_fraction},
      {"good_explained", good_explained},
      {"max_lost_fraction", max_lost_fraction},
      {"max_rejected_fraction", max_rejected_fraction},
      {"max_border_cut_fraction", max_border_cut_fraction}};
  for (const auto& [name, value] : shares) {
    if (!(value >= 0 && value <= 1))
      ThrowInputError("FitQualityOptions", std::string(name) + " must be in [0, 1]");
  }
  if (min_explained > good_explained)
    ThrowInputError("FitQualityOptions", "min_explained must be <= good_explained");
}

std::string FitQuality::BriefReport() const {
  std::string text = Sentence("%s: %d of %d frames tracked, %d %% of the person explained",
                              ToString(verdict), frames_tracked, frames, Percent(explained_median));
  if (verdict != FitVerdict::kGood)
    text += Sentence(" (%zu reason%s)", reasons.size(), reasons.size() == 1 ? "" : "s");
  return text;
}

FitQuality AssessFitQuality(std::span<const FitFrame> frames, bool shape_fitted,
                            const FitQualityOptions& options) {
  options.Check();
  FitQuality quality;
  quality.frames = static_cast<int>(frames.size());
  std::vector<double> explained;
  std::vector<double> overlap;
  for (const FitFrame& frame : frames) {
    const TrackerSummary& s = frame.summary;
    const bool unrecovered = s.recovery_attempted && !s.recovered;
    // Nobody in view is lost too (the person search found no one to start from).
    const bool lost = !s.person_found || (unrecovered && s.explained < options.min_explained);
    quality.frames_unrecovered += unrecovered;
    quality.frames_lost += lost;
    if (!lost) {
      explained.push_back(s.explained);
      overlap.push_back(s.overlap);
    }
    if (shape_fitted && !frame.used_for_shape) {
      ++quality.frames_rejected;
      ++quality.rejected_reasons[frame.reason];
    }
    quality.frames_border_cut += frame.border_cut;
  }
  quality.frames_tracked = quality.frames - quality.frames_lost;
  quality.explained_median = Median(explained);
  quality.overlap_median = Median(overlap);

  const double n = std::max(quality.frames, 1);
  std::vector<std::string>& reasons = quality.reasons;
  // --- failed: the result describes no person ---
  if (quality.frames_tracked < options.min_tracked_fraction * n || quality.frames == 0) {
    reasons.push_back(Sentence(
        "only %d of %d frames were tracked (the others were lost: tracking failed and the model "
        "explains too little of the mask)",
        quality.frames_tracked, quality.frames));
  }
  if (quality.frames_tracked > 0 && quality.explained_median < options.min_explained) {
    reasons.push_back(Sentence(
        "the model explains only %d %% of the person mask's pixels (median over the tracked "
        "frames): what was tracked is not a whole person",
        Percent(quality.explained_median)));
  }
  if (!reasons.empty()) {
    quality.verdict = FitVerdict::kFailed;
    return quality;
  }
  // --- doubtful: a result, with warnings ---
  if (quality.frames_lost > options.max_lost_fraction * n) {
    reasons.push_back(Sentence(
        "%d of %d frames were lost (tracking failed, and the model explains less than %d %% of "
        "the person mask)",
        quality.frames_lost, quality.frames, Percent(options.min_explained)));
  }
  if (quality.frames_rejected > options.max_rejected_fraction * n) {
    reasons.push_back(Sentence("%d of %d frames were not used for the shape (%s)",
                               quality.frames_rejected, quality.frames,
                               CountsByKind(quality.rejected_reasons).c_str()));
  }
  if (quality.frames_border_cut > options.max_border_cut_fraction * n) {
    reasons.push_back(Sentence(
        "the person reaches the left, right or bottom edge of the image in %d of %d frames: a "
        "part of the body may be out of view",
        quality.frames_border_cut, quality.frames));
  }
  if (quality.explained_median < options.good_explained) {
    reasons.push_back(Sentence(
        "the model explains only %d %% of the person mask's pixels (median over the tracked "
        "frames): a part of the mask is not the fitted body",
        Percent(quality.explained_median)));
  }
  quality.verdict = reasons.empty() ? FitVerdict::kGood : FitVerdict::kDoubtful;
  return quality;
}

}  // namespace bodies
