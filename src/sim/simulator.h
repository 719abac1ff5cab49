#pragma once

// The simulator: a subject moving in a room in front of a simulated Kinect v1, written as a
// bodies-seq/1 folder with ground truth (DESIGN.md "Synthetic sequences and the sensor model",
// "On-disk sequence format"). Frames are rendered and written one at a time (streamed), so memory
// does not grow with the sequence length.
//
// Frames: the model frame (Y up, person faces +Z) is placed in the world by world_from_model
// (soles on the floor y = 0, at the origin); the camera stands on the +Z side looking back at the
// person. Ground-truth poses are expressed in the CAMERA frame: posing the subject's model with
// gt frames[i].pose gives vertices in camera coordinates, as the tracker estimates them.

#include <cstdint>
#include <functional>
#include <string>

#include "core/camera.h"
#include "model/body_model.h"
#include "sim/clothing.h"
#include "sim/kinect_noise.h"
#include "sim/motion.h"
#include "sim/scene.h"
#include "sim/subject.h"
#include "sim/tracker_sim.h"

namespace bodies {

struct SimulatorOptions {
  std::uint64_t seed = 1;
  // The subject's own seed, so that several sequences (other seeds: camera, noise, tracker) can
  // show the same person (the repeatability of paper Table 1). 0: derived from `seed`.
  std::uint64_t subject_seed = 0;
  int frames = 300;
  double fps = 30.0;
  std::string motion = "turn";             // turn | walk | arms | tpose | apose | psi | bvh:FILE
  ProceduralMotionOptions motion_options;  // of turn, walk and arms
  SubjectOptions subject;
  bool noise = true;  // Kinect v1 model; false = ideal depth rounded to mm
  bool rgb = true;
  bool landmarks = true;
  PinholeCamera camera;  // 640x480, Kinect v1 intrinsics (core/camera.h)
  // Camera placement, each drawn uniformly from [min, max] with the seed (a tripod at chest
  // height, 2.2-2.8 m from the person: the whole body fits the 43 degree vertical field of view).
  double camera_distance_min_m = 2.3;
  double camera_distance_max_m = 2.7;
  double camera_height_min_m = 0.9;
  double camera_height_max_m = 1.2;
  double look_at_height_m = 0.95;  // the camera aims at this height on the person's axis
  // A subject too tall for the drawn distance steps back (in 1 cm steps) until the top of the
  // rest body is at least this many pixels below the image's top edge and the soles as far
  // above its bottom edge, as a scanning protocol would ask: at 2.5 m the image ends about
  // 1.95 m above the floor, and a 2.1 m MakeHuman subject lost its head (stature fitted 4-10 cm
  // short without landmarks). 0 = the drawn distance whatever the subject.
  double min_edge_margin_px = 10;
  SceneOptions scene;  // scene.wall_distance_m (from the axis), scene.furniture_count
  KinectNoiseOptions kinect;
  TrackerSimOptions tracker;  // its seed is replaced by one derived from `seed`

  // --- situations of real recordings (DESIGN.md "Real recordings"), all off by default ---
  // The wall must stand behind the subject's back (about 0.15 m behind their axis).
  static constexpr double kMinWallDistanceM = 0.15;
  // > 0 (--wall-distance): the wall stands this far behind the farthest the subject's surface
  // reaches towards it over the motion (arms swept round in a turn reach 0.6-0.8 m behind the
  // axis), replacing scene.wall_distance_m: a body never passes through the wall.
  double wall_clearance_m = 0;
  // A second person: another seeded random subject of the model, walking in place, facing a
  // seeded direction, second_person_*_behind_m behind the subject and second_person_*_side_m to
  // their left or right (uniform, seeded). The wall steps back to stand at least
  // second_person_wall_clearance_m behind them. Landmarks and gt stay the subject's.
  bool second_person = false;
  double second_person_min_behind_m = 1.0;
  double second_person_max_behind_m = 2.0;
  double second_person_min_side_m = 0.4;
  double second_person_max_side_m = 1.0;
  double second_person_wall_clearance_m = 0.4;
  // Background removal as a sensor SDK does it (its user map): after the sensor model, a pixel
  // reads 0 unless the ideal render shows the subject there and the reading lies within
  // background_tolerance_m of it (a reading jittered onto the background is no user pixel).
  bool remove_background = false;
  double background_tolerance_m = 0.1;
  // "full": the whole body (camera_distance_*, camera_height_*, stepping back as above).
  // "upper": the upper body, cut by the image's bottom edge: the camera stands
  // upper_distance_*_m from the person's axis (their chest ~0.1 m nearer, above the Kinect's
  // 0.5 m minimum range) at upper_height_*_fraction of the stature (chest to eyes), tilted so
  // that the top of the head is min_edge_margin_px below the image's top edge.
  std::string framing = "full";
  double upper_distance_min_m = 0.7;
  double upper_distance_max_m = 1.2;
  double upper_height_min_fraction = 0.75;
  double upper_height_max_fraction = 0.9;
  // "none" or "loose": the rendered surface is the loose layer of sim/clothing.h (seeded); gt
  // adds measurements_outer_cm, the layer's own measurements, beside the body's.
  std::string clothing = "none";
  ClothingOptions clothing_options;

  // The subject walks out of view and back (-1 = never): from frame leave_at_frame they walk
  // sideways (to a seeded side) at walk_speed_mps until their axis is leave_margin_m beyond the
  // image's edge at their distance (no part of them in view), stay there away_s seconds and
  // walk back to where they stood; their own motion goes on meanwhile. Landmarks follow what a
  // skeleton tracker sees (below).
  int leave_at_frame = -1;
  double walk_speed_mps = 1.4;
  double away_s = 1.0;
  double leave_margin_m = 1.0;
  // A second person crosses between the camera and the subject (-1 = never): from frame
  // cross_at_frame another seeded random subject walks across, crossing_front_m in front of the
  // subject's axis, at walk_speed_mps, from leave_margin_m beyond one edge of the image to as far
  // beyond the other.
  int cross_at_frame = -1;
  double crossing_front_m = 1.5;
  // With leaving or crossing, the landmarks are those a skeleton tracker sees: a joint outside
  // the image, or behind another object by more than landmark_occlusion_m at its pixel, is
  // missing, and with fewer than min_landmarks_seen_fraction of the joints left the tracker has
  // lost the user (no joint at all). gt frames[] add subject_pixels (the subject's pixels) and
  // subject_visible (the share of their vertices in the image and not hidden by another object).
  double landmark_occlusion_m = 0.3;
  double min_landmarks_seen_fraction = 0.5;
  bool leaves_or_is_crossed() const { return leave_at_frame >= 0 || cross_at_frame >= 0; }

  void Check() const;  // InputError on a non-positive frame count, fps or range, bad situations
};

// Writes the sequence to `folder` (created; an existing folder is replaced only when it holds a
// previous bodies-seq, otherwise InputError). Everything is written to a sibling temporary folder
// first and renamed at the end, so a failure leaves no half-written sequence.
// `model_spec` is recorded in gt.json. `progress(done, total)` is called after each frame.
// `stop` is polled before each frame: true ends the sequence there, a valid bodies-seq/1 of the
// frames written (sequence.json and gt.json say how many; gt.json has "interrupted": true), or
// InputError before the first frame.
void SimulateSequence(const BodyModel& model, const std::string& model_spec,
                      const SimulatorOptions& options, const std::string& folder,
                      const std::function<void(int, int)>& progress = {},
                      const std::function<bool()>& stop = {});

// The seed of one random process of a simulation with seed `seed` (streams are independent: a
// new one never changes the draws of another), and the subject's seed of `options`, for the
// other writers of simulated data (sim/fused_scan.h) to show the same person as a sequence.
std::uint64_t SimulatorSubSeed(std::uint64_t seed, std::uint64_t stream);
std::uint64_t SimulatedSubjectSeed(const SimulatorOptions& options);

// The sensor model of options.kinect, or with every effect off when options.noise is false
// (ideal depth, rounded to mm).
KinectNoiseOptions SensorNoiseOptions(const SimulatorOptions& options);

// The camera-frame pose equivalent to a model-frame pose: posing with the result gives
// camera_from_model applied to the vertices posed with `pose_in_model` (root rotation and
// translation absorb the rigid transform). `root_rest_head` is the root bone's rest head at the
// subject's shape.
Eigen::VectorXd PoseInCamera(const Eigen::VectorXd& pose_in_model,
                             const Eigen::Isometry3d& camera_from_model,
                             const Eigen::Vector3d& root_rest_head);

}  // namespace bodies
