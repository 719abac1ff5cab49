#pragma once
// Tracking a whole bodies-seq/1 sequence with the shape held fixed (`bodies fit --track-only`):
// frames are read, tracked and handed to the caller one at a time (streamed: memory does not grow
// with the sequence length).
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/sequence.h"
#include "pipeline/tracker.h"

namespace bodies {

struct TrackingSessionOptions {
  TrackerOptions tracker;
  bool use_landmarks = true;  // false: track from depth alone (initialise from a standing pose)
  int max_frames = 0;         // track only the first max_frames frames (0 = all)
};

struct TrackedFrame {
  int index = 0;
  Eigen::VectorXd pose;                        // camera frame (model/skinning.h layout)
  std::vector<Eigen::Vector3d> joints_camera;  // the 15 tracker joints, model.landmarks order
  TrackerSummary summary;
};

// The "shape" of SEQ/gt/gt.json (weights by blendshape name) as a weight vector of `model`;
// InputError naming the file when it is missing, corrupt, or names an unknown blendshape.
Eigen::VectorXd ShapeFromGroundTruth(const BodyModel& model, const std::string& sequence_folder);
// The "model" spec of SEQ/gt/gt.json, or "" when the sequence has no gt.json.
std::string ModelSpecFromGroundTruth(const std::string& sequence_folder);

// Landmarks of one frame reordered to model.landmarks (by joint name); all missing when the file
// has no entry for the frame.
FeatureObservations FeaturesOfFrame(const BodyModel& model, const LandmarksFile& landmarks,
                                    int index);

// Tracks every frame of `reader`; calls on_frame after each. model and prior (null = neutral)
// must outlive the call.
void TrackSequence(const BodyModel& model, const Eigen::VectorXd& shape, SequenceReader& reader,
                   const TrackingSessionOptions& options,
                   const std::function<void(const TrackedFrame&)>& on_frame,
                   const PosePrior* prior = nullptr);

}  // namespace bodies
