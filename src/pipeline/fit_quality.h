#pragma once
// How much to trust a fit (DESIGN.md "Real recordings": every result says so): a verdict with
// reasons, from the per-frame results of the fit's last pass alone (FitFrame: the tracker's
// summary, the §2.7 rejection, the edge cuts), so that it is computed, and tested, without a fit.
//
//  - failed: the result describes no person; `fit` writes nothing. Too few frames were tracked,
//    or the model explains only a small part of the mask it was tracked on (a track on a chair,
//    a wall, or a person the segmentation did not find).
//  - doubtful: a result, with each reason printed as a warning: a noticeable share of frames lost
//    or not used for the shape, the person cut by the image's side or bottom edge, or the mask
//    only partly explained.
//  - good: none of these.
// The stature warning of a person cut by the top edge stays in FitResult::warnings.
#include <map>
#include <span>
#include <string>
#include <vector>

#include "pipeline/fit_session.h"

namespace bodies {

enum class FitVerdict { kGood, kDoubtful, kFailed };
const char* ToString(FitVerdict verdict);  // "good", "doubtful", "failed"

// Thresholds on the shares of frames and on TrackerSummary::explained (the share of the person
// mask the model explains). A well tracked simulated frame explains 0.84-0.95 of its mask (median
// 0.92-0.94 over a turn), a frame without the person 0, the track on a chair 0.14: half
// the mask separates them with a wide margin on both sides. The tracker's own "failed, not
// recovered" flag is no loss by itself: on simulated turns it marks 7-17 % of the frames, which
// explain 0.84-0.95 and whose joints are within 1-2 cm of the truth. The measurements and the
// commands are in docs/2026-12-19-fit-quality.md.
struct FitQualityOptions {
  // A frame whose tracking failed and was not recovered is lost when the model explains less
  // than this share of its mask; failed when the median over the tracked frames is below it.
  double min_explained = 0.5;
  // Failed when fewer than this share of the frames is tracked (not lost): no person followed.
  double min_tracked_fraction = 0.25;
  // Doubtful when the median explained share is below this (middling): well tracked frames
  // explain 0.84 and more, so a part of the mask is then not the fitted body.
  double good_explained = 0.8;
  // Doubtful when more than this share of the frames is lost (0 on the simulated turns).
  double max_lost_fraction = 0.1;
  // Doubtful when more than this share of the frames gave no modelling constraints (a full fit;
  // 7-13 % on 30-frame simulated turns, the tracker's unrecovered frames).
  double max_rejected_fraction = 0.25;
  // Doubtful when more than this share of the frames has the person cut by the image's left,
  // right or bottom edge (as kTopCutWarningFraction for the top edge).
  double max_border_cut_fraction = 0.05;

  void Check() const;  // InputError naming the option when a share is outside [0, 1]
};

struct FitQuality {
  FitVerdict verdict = FitVerdict::kFailed;
  std::vector<std::string> reasons;  // one sentence each; empty when good
  int frames = 0;
  int frames_tracked = 0;      // frames - frames_lost
  int frames_lost = 0;         // tracking failed, not recovered, the mask not explained
  int frames_unrecovered = 0;  // tracking failed and not recovered (the tracker's flag)
  // Frames not used for the shape, and how many of each FitFrame::reason (0 and empty when the
  // shape was fixed: --track-only uses no frame for the shape by design).
  int frames_rejected = 0;
  std::map<std::string, int> rejected_reasons;
  // Medians over the tracked frames (0 when none) of TrackerSummary::explained and ::overlap.
  double explained_median = 0;
  double overlap_median = 0;
  int frames_border_cut = 0;  // FitFrame::border_cut

  // One line: "good (12 of 12 frames tracked, 95 % of the person explained)", "doubtful: ...".
  std::string BriefReport() const;
};

// The verdict on `frames` (the last pass of FitSequence). shape_fitted: false for a track with
// a fixed shape, whose frames are all "rejected" by design.
FitQuality AssessFitQuality(std::span<const FitFrame> frames, bool shape_fitted,
                            const FitQualityOptions& options = {});

}  // namespace bodies
