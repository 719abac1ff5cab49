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
  double max_frame_discrepancy_m = 0.04;
  // Online: the first frames only track (the shape is not solved before this many frames were
  // accumulated, so one noisy frame does not set it).
  int warmup_frames = 5;
  // §3: scale the skeleton from the median distances between the features over the sequence
  // (only with landmarks): the start shape is the one whose landmark distances match them best.
  bool skeleton_scaling = true;
  // Frames of the final texture pass (every texture_stride-th frame with RGB).
  int texture_stride = 5;
  void Check() const;  // InputError naming "FitOptions"
};

struct FitSettings {
  TrackerOptions tracker;
  // The fit's modelling defaults, from the default-model turn of seed 7 (300 frames, Kinect v1
  // noise; errors of chest / waist / hips / thigh / upper arm / height in cm):
  //  - gamma3 = 0.003 (L1): 0 left the near-opposite incr/decr blendshape pairs of the default
  //    model both at 1 (an ill-posed A) and the girths 3-6 cm off; 0.003 keeps 3 tags.
  //  - contour weight 0.5e-5 per px^2 (a quarter of the tracker's): the Kinect's depth edges lose
  //    a pixel or two at grazing angles, so the depth contour sits inside the true outline and a
  //    full contour weight shrinks every girth (-2.2 / -4.9 / -2.1 / -1.1 / -1.4 / -1.5); without
  //    the contour the height is free (+3.5); at a quarter: -1.1 / -5.2 / -0.5 / -0.6 / -1.9 /
  //    +1.4.
  ModelerOptions modeler = [] {
    ModelerOptions o;
    o.solver.regularization_weight = 0.003;
    o.contour_weight = 0.5e-5;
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
