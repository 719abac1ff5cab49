#pragma once

// Training the PCA pose prior of §2.5 (energy/pose_prior.h) from motion capture: every BVH clip
// under a folder is retargeted onto the model's skeleton (sim/bvh_retarget.h), and its frames,
// subsampled, form the training set D of Eq. (4)-(5).
//
// Licences of the staged clips (../shared/mocap/README.md): cmu/ may be used for any purpose with
// an acknowledgement; bandai/ is CC BY-NC, so a prior meant to ship must not be trained on it.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "energy/pose_prior.h"
#include "model/body_model.h"
#include "sim/bvh_retarget.h"

namespace bodies {

struct PriorTrainingOptions {
  // Keep every frame_stride-th clip frame: 4 takes CMU's 120 Hz captures to 30 Hz, so that their
  // near-duplicate consecutive frames do not outweigh the clips captured at 30 Hz.
  int frame_stride = 4;
  // A clip that cannot be read or retargeted fails the training (false) or is skipped and listed
  // in PriorTrainingSummary::skipped (true).
  bool skip_bad_files = false;
  // From frame 1 on, past the CMU T-pose of frame 0, but with the converter's blend out of it
  // (FirstRetargetedFrame): the prior models poses, not motion, and the blend's are the clips'
  // only arms raised sideways, as in the scanning turn. Depth-only frames lost over the 12 turns
  // of scripts/eval_turns.sh with a prior trained on ../shared/mocap/cmu: 13 with them, 80
  // without.
  BvhRetargetOptions retarget = [] {
    BvhRetargetOptions o;
    o.max_lead_in_rate_rad_s = 0;
    return o;
  }();
  PosePriorTrainingOptions pca;  // variance fraction of the kept modes (the paper: 12 for 91 %)

  void Check() const;  // InputError for a stride below 1 or bad nested options
};

struct PriorTrainingSummary {
  std::vector<std::string> clips;    // the clips used, sorted
  std::vector<std::string> skipped;  // "FILE: problem" of each skipped clip
  int poses = 0;                     // training poses
};

// Every *.bvh (any case) under `folder`, recursively, sorted. InputError naming the folder when it
// is missing or holds none. Cheap: callers may use it to fail fast before loading a model.
std::vector<std::string> FindBvhClips(const std::string& folder);

// Called with (clips read so far, clips) after each clip, from the worker threads one at a time
// (serialised by the caller of the callback, so it may draw a progress bar).
using ClipProgress = std::function<void(int clips_done, int clips)>;

// The subsampled, retargeted poses (model.pose_size() each) of every *.bvh under `folder`
// (recursively), clips in sorted path order and frames in time order, so the result is the same
// on every machine. InputError naming the folder when it is missing or holds no BVH file (or no
// readable one); naming the clip when it fails to parse or retarget, unless skip_bad_files.
// summary may be null.
std::vector<Eigen::VectorXd> PosesFromBvhFolder(const BodyModel& model, const std::string& folder,
                                                const PriorTrainingOptions& options = {},
                                                PriorTrainingSummary* summary = nullptr,
                                                const ClipProgress& progress = {});

// PosePrior::Train on PosesFromBvhFolder's poses, with bone_names set to the names of
// model.tracked_bones so that the prior is only used with the rig it was trained for.
PosePrior TrainPriorFromBvh(const BodyModel& model, const std::string& folder,
                            const PriorTrainingOptions& options = {},
                            PriorTrainingSummary* summary = nullptr,
                            const ClipProgress& progress = {});

// The names of model.tracked_bones, in pose order (PosePrior::bone_names).
std::vector<std::string> TrackedBoneNames(const BodyModel& model);

}  // namespace bodies
