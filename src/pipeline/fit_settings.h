#pragma once
// Every energy weight and solver setting of `bodies fit`, and the `--config FILE` that sets them.
//
// The config file is JSON with one object per section; every key is optional and a missing key
// keeps its default (the defaults, and what each means, are documented where the option is
// declared: TrackerOptions, PoseProblemOptions and its terms, ModelerOptions, FitOptions).
// `bodies fit --print-config` prints every key with its default. Unknown sections or keys, and
// values of the wrong type, are an InputError naming the file and the key, so a typo never
// silently runs the defaults.
//
//   {"tracker": {"outer_iterations": 3, "prediction_gain": 0.8, ...},
//    "weights": {"surface": 1, "contour": 1.9e-5, "smoothness": 0.01, ...},
//    "modeler": {"temporal_decay": 0.9, "regularization_weight": 0.0, ...},
//    "fit": {"offline_passes": 2, "max_frame_discrepancy_m": 0.04, ...}}
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "pipeline/modeler.h"
#include "pipeline/texture_baker.h"
#include "pipeline/tracker.h"

namespace bodies {

enum class FitMode {
  kOnline,   // Eq. 12-14 with gamma < 1: the shape is updated after every tracked frame
  kOffline,  // gamma = 1: solve after the whole sequence, re-track with the new shape, repeat
};

// The sequence-level choices of the fit (the per-frame ones are in TrackerOptions).
struct FitOptions {
  FitMode mode = FitMode::kOnline;
  // Offline: at most this many passes (track + solve); fewer when the shape stops changing.
  int offline_passes = 3;
  // Offline: stop when no weight changed by more than this in a pass.
  double shape_tolerance = 1e-3;
  // §2.7: frames whose tracking failed give no modelling constraints: overlap below this (the
  // paper's 45 %) or a depth discrepancy (TrackerSummary) above max_frame_discrepancy_m.
  double min_frame_overlap = 0.45;
  // ... or that explains less than this share of the person mask (TrackerSummary::explained;
  // FitQualityOptions::min_explained, the same half): a body crouched or fallen to the floor,
  // or a track on something else. Simulated frames explain 0.84-0.95.
  double min_frame_explained = 0.5;
  double max_frame_discrepancy_m = 0.04;
  // Online: the first frames only track (the shape is not solved before this many frames were
  // accumulated, so one noisy frame does not set it).
  int warmup_frames = 5;
  // Online: the shape reported at the end minimises the modelling energy over every used frame
  // (gamma = 1, Modeler::SolveOverAllFrames), not only the last ~1 / (1 - gamma) frames the
  // tracked shape follows.
  bool final_shape_from_all_frames = true;
  // The shape fit uses only the contour matches on the person's outline (OutlineContourMatches),
  // not inner depth edges.
  bool outline_contour_only = true;
  // With outline_contour_only: the shape fit's contour matches are made again against the outer
  // outline alone (Tracker::OutlineMatches) instead of dropping the tracker's matches to inner
  // edges (OutlineContourMatches). Dropping leaves a body too thin, whose outline vertices find
  // inner edges first, with nothing pulling it out: at the poses tracked with such a shape the
  // shape fit came back as thin (bench/shape_bias --track-with).
  bool outline_rematch = true;
  // §3: scale the skeleton from the median distances between the features over the sequence
  // (only with landmarks): the start shape is the one whose landmark distances match them best.
  bool skeleton_scaling = true;
  // Frames of the final texture pass (every texture_stride-th frame with RGB).
  int texture_stride = 5;
  void Check() const;  // InputError naming "FitOptions"
};

struct FitSettings {
  TrackerOptions tracker;
  // The fit's modelling defaults (errors of chest / waist / hips / thigh / upper arm / height in
  // cm on the MakeHuman macro+measure turns of subjects 12 and 11, 300 frames, Kinect v1 noise,
  // six non-blendshape bumps; online, landmarks):
  //  - gamma3 = 3e-4 (L1): 0 left near-opposite incr/decr blendshape pairs both high (an
  //    ill-posed A). 0.003 kept about 10 of the 30 weights above 0.05 but pulled every subject
  //    towards the mean shape: at the true poses of an ideal sequence of a 145 cm subject
  //    (bench/shape_bias, no noise, no bumps) chest / hips / thigh / waist came out +1.1 / +1.4 /
  //    +0.9 / +0.4 cm at 0.003, +0.1 / +0.2 / +0.1 / +0.2 at 0 (with the rim offset), and about
  //    16 weights stay above 0.05 at 3e-4 (scripts/eval_shape.sh).
  //  - contour weight 1e-4 per px^2 (five times the tracker's): the surface term cannot see
  //    where the body's outline is (every correspondence is a model vertex projected onto the
  //    data, so data outside a too-thin model is never matched) and only the contour widens it.
  //    At the tracker's weight / 5 (the old default, 5e-6): -1.2 / -3.5 / -9.0 / -3.4 / -1.6 /
  //    0.0 and -4.1 / -4.0 / +1.7 / +1.8 / -0.2 / -2.7; at 1e-4, with the soles kept off the
  //    floor cut (TrackerOptions::floor_contour_margin_m): -1.0 / -3.7 / -3.0 / -1.6 / +1.6 / -0.3
  //    and -1.4 / -0.7 / +1.9 / +1.3 / +3.4 / -1.8.
  ModelerOptions modeler = [] {
    ModelerOptions o;
    o.solver.regularization_weight = 3e-4;
    o.contour_weight = 1e-4;
    return o;
  }();
  FitOptions fit;
  TextureBakerOptions texture;
  void Check() const;
};

// Applies the JSON config at `path` over `settings` (InputError naming the file and key).
void LoadFitConfig(const std::string& path, FitSettings* settings);
// Applies an already parsed config; `source` names it in errors.
void ApplyFitConfig(const nlohmann::json& config, const std::string& source, FitSettings* settings);
// Every configurable value, in the config file's layout (for --print-config and result.json).
nlohmann::json FitConfigJson(const FitSettings& settings);

}  // namespace bodies
