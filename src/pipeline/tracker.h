#pragma once
// The per-frame tracker (paper §2.2-2.7, §3 "tracking"): with the body shape held fixed, the
// skeleton pose of one depth frame, starting from the previous frame's pose.
//
//   depth -> organized points -> floor plane (fitted once, then reused) -> person mask grown from
//   the previous pose's vertices (and the landmarks) -> depth contour;
//   IK on the features alone (Eq. 1 + the prior), then `outer_iterations` times:
//     projective point-to-plane correspondences (Eq. 2), contour correspondences (Eq. 3),
//     Levenberg-Marquardt over features (FeatureWeightSchedule), surface, contour, prior
//     (Eq. 4-6, or Eq. 7), smoothness (Eq. 8).
//
// Poses are in the CAMERA frame (layout in model/skinning.h): posing the model with them gives
// camera-frame vertices, so every term runs with camera_from_model = identity. The tracker owns
// every per-frame buffer and reuses it: after the first frame no loop allocates.
#include <cstdint>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/camera.h"
#include "core/image.h"
#include "energy/pose_problem.h"
#include "model/skinning.h"
#include "sim/rasterizer.h"
#include "vision/depth_contour.h"
#include "vision/depth_normals.h"
#include "vision/floor_plane.h"
#include "vision/mesh_silhouette.h"
#include "vision/organized_points.h"
#include "vision/person_segmentation.h"

namespace bodies {

// The seedless start (Tracker::FindPerson): which depth region of the frame is the person. Each
// region of a plausible size (PersonSegmenter::LabelBlobs) is explained by the body, placed
// upright on it in a few arm poses (the best also moved sideways) and rendered; a render's fit
// ("iou" below) is the mean of its silhouette IoU with the region and of its share on the region,
// and a region's score is its best fit times 1 + motion_weight times its share of pixels in
// front of the static background (what moved over the sequence; the moving arm of a person
// standing still explains little and stays below their body). Chairs, walls and boxes explain
// badly and never move; docs/2026-12-19-person-detection.md has the measurements.
struct PersonSearchOptions {
  // Regions smaller than this share of the image are not scored (600 px at 640x480; a person
  // 4.5 m away covers about 8000).
  double min_pixel_fraction = 0.002;
  // Regions taller or wider than any body pose are not scored: the Psi pose's hands are 2.3 m
  // high and the T-pose spans 1.9 m.
  float max_extent_m = 2.6f;
  // At most this many regions (the largest plausible ones) are scored with the body.
  int max_candidates = 8;
  // The rest pose, and both upper arms at these elevations above horizontal (frontal plane):
  // hanging at ease, the A-pose, the T-pose, raised in a V (the Psi pose's upper arms are level,
  // as the T-pose's).
  std::vector<double> arm_elevations_rad = {-1.396, -0.785, 0.0, 0.785};
  double motion_weight = 1.0;
  // No region scoring below this is a person (a body explains a person's region with an IoU of
  // 0.4-0.8 before any tracking; a chair's or a box's stays below 0.3).
  double min_score = 0.35;
  // A region whose lowest point is within this of the floor stands on it (the segmentation cuts
  // the floor's noise band and the soles with it; a far floor is noisy).
  float on_floor_m = 0.3f;
  // Among regions within this of the best score, the nearest is the person: a second person
  // behind the first explains about as well.
  double tie_score = 0.1;
  void Check() const;  // throws InputError
};

struct TrackerOptions {
  PoseProblemOptions problem;              // term weights (surface 1, contour 1.9e-5, ...)
  FeatureWeightSchedule feature_schedule;  // 100, 25, 6.25, ... per outer iteration (§4.1)
  // Outer iterations (new correspondences each); the paper averaged ~3.5 (Table 2).
  int outer_iterations = 3;
  // LM iterations of the initial IK on the features (the paper's 24.1) and of each outer
  // iteration's full solve (the paper's 10.4).
  int ik_iterations = 25;
  int inner_iterations = 10;
  // Ablation switches: the surface (Eq. 2) and contour (Eq. 3) terms.
  bool use_surface = true;
  bool use_contour = true;
  // Projective association (§2.3): a vertex and its depth point farther apart than this, or with
  // normals more than max_normal_angle_rad apart, are no correspondence.
  double max_surface_distance_m = 0.10;
  double max_normal_angle_rad = 1.0471975511965976;  // 60 degrees
  // A projected vertex is visible when the render of the posed mesh at its pixel is within this
  // of its depth (it is the surface the camera sees there, not one behind it).
  double visibility_tolerance_m = 0.02;
  // Every surface_vertex_stride-th template vertex is associated (1 = all).
  int surface_vertex_stride = 2;
  // Contour matching (§2.4): nearest depth-contour pixel within this distance whose 2D normal is
  // within this angle of the silhouette vertex's.
  double max_contour_distance_px = 20.0;
  // OutlineMatches: gaps of missing data up to about twice this wide (pixels) inside the person
  // mask are closed before its outline is found.
  int outline_closing_px = 2;
  // Where a depth sensor puts a body's outer outline, against the outline of the body (pixels,
  // outwards): edge bleeding spreads the near depth into the background, and a surface seen at
  // more than outline_edge_grazing_rad from its normal returns nothing, which moves the outline
  // in by about a pixel per grazing pixel (Kinect v1: 75 degrees). Each OutlineMatches target
  // moves by (outline_edge_bleed_px - grazing pixels) inwards (GrazingBand); the tracker's own
  // matches do not. 0 = no prediction. Calibration (bench/edge_response): see
  // docs/2026-12-19-tracker-options.md.
  double outline_edge_bleed_px = 1.2;
  // Added to outline_edge_bleed_px on the arms' vertices (BodyPartOfVertices): an arm's edges
  // run diagonally more often than the trunk's, and the sensor's square bleed window reaches
  // farther across a diagonal edge. See docs/2026-12-19-tracker-options.md.
  double outline_arm_extra_bleed_px = 0.1;
  double outline_edge_grazing_rad = 75.0 * std::numbers::pi / 180;
  double max_contour_normal_angle_rad = 0.78539816339744831;  // 45 degrees
  // Outlier gate (the simulated and real skeleton trackers jump now and then): a feature farther
  // than this from the previous pose's joint is dropped for the frame. 0 = keep every feature.
  double max_feature_jump_m = 0.25;
  // Mask seeds: every seed_vertex_stride-th posed vertex of the previous pose.
  int seed_vertex_stride = 16;
  // §3: a frame whose rendered model overlaps the person mask by less than this is unreliable.
  double min_overlap = 0.45;
  // Seedless start: the visible surface is in front of the body's centre by about this much.
  double surface_to_centre_depth_m = 0.1;
  // ... and its rest pose's soles on the floor plane, when there is one (the centroid alone
  // leaves the body a few cm high; see docs/2026-12-19-tracker-options.md).
  bool start_on_floor = true;
  // Without landmarks, the first frame is also tracked from the start turned half a turn, the
  // better by depth discrepancy kept: a person may start facing away.
  bool start_facing_away = true;
  // TrackNext's constant-velocity prediction: a frame starts from the previous pose plus this
  // fraction of the root's last frame-to-frame change (a person turning in place moves ~1 degree
  // per frame; starting from the previous pose, the smoothness term holds the solve back and the
  // lag grows). 0 = start from the previous pose (the paper).
  double prediction_gain = 0.8;
  // An arm the previous frame saw fewer than hidden_arm_max_matches surface matches on (hidden
  // behind the body in a side view) starts from, is held by the smoothness term towards, and if
  // the final pose still does not see it is set to, the mirror image of the other arm when that
  // one was seen more recently (recovery hypotheses are scored with it mirrored too): nothing
  // else says where a hidden arm is. Assumes the scanning protocol's symmetric arms. An arm that
  // at least two of the frame's landmarks place follows them instead (ArmHeldByFeatures). See
  // docs/2026-12-19-tracker-options.md.
  bool mirror_hidden_arm = true;
  int hidden_arm_max_matches = 10;
  // The smoothness weight on the joint angles of an arm the previous frame did not see (behind
  // the body, or pointing at the camera: no data on it), and of a bone it put outside the image,
  // is multiplied by this, else the neutral prior, as strong as the smoothness term, moves it
  // halfway to rest in every frame. 1 = no change. See docs/2026-12-19-tracker-options.md.
  double hidden_arm_smoothness_scale = 30;
  // The features of an arm the previous frame did not see keep at least this weight through
  // the outer iterations, where the schedule (feature_schedule) lowers the others: with no depth
  // data the tracker's joints are the arm's only evidence. 0 = the schedule for every joint.
  // See docs/2026-12-19-tracker-options.md.
  double hidden_arm_feature_weight = 10;
  // Tracking failure (TrackNext): the overlap below min_overlap, or the frame's depth
  // discrepancy (DepthDiscrepancy) above max_discrepancy_m or above failure_discrepancy_ratio
  // times the median of the last discrepancy_window frames: a limb lost adds only a few
  // millimetres to a frame's 2-3 cm, which the relative test sees and an absolute one cannot.
  double max_discrepancy_m = 0.045;
  double failure_discrepancy_ratio = 1.25;
  int discrepancy_window = 30;
  // The depth discrepancy truncates each pixel's error here, and charges it to pixels that only
  // the render or only the person mask covers.
  double discrepancy_truncation_m = 0.10;
  // A limb the model lost (an arm raised while the model's hangs) hardly moves the discrepancy
  // but leaves its pixels of the person mask uncovered: a failure too when the uncovered
  // fraction of the mask is above min_uncovered_fraction and failure_uncovered_ratio times the
  // recent median.
  double failure_uncovered_ratio = 1.5;
  double min_uncovered_fraction = 0.08;
  // Recovery from a failure: the frame is re-tracked from the previous pose turned about the
  // floor normal by each of these (radians), each once as it was and once with every joint
  // angle back at the rest pose (a limb lost while hidden is found again from the rest pose);
  // with features, from the features' pose (as labelled and mirrored) too. The hypothesis with
  // the lowest discrepancy + recovery_yaw_penalty_m per radian of turn wins (a body seen from the
  // side looks almost the same turned by 180 degrees; continuity decides).
  std::vector<double> recovery_yaw_offsets_rad = {0.0, 0.4363323129985824, -0.4363323129985824};
  double recovery_yaw_penalty_m = 0.01;
  // ... plus this much per metre of the arm joints' motion from the previous frame (summed over
  // the elbows, hands and shoulders, divided by the number of all joints; the failed pose is
  // charged for its own motion too): in a side view both arms raised end-on to the camera and
  // both arms hanging explain the depth about equally well. See
  // docs/2026-12-19-tracker-options.md.
  double recovery_motion_penalty = 0.05;
  // Recovery of a lost arm (one hanging in front of the torso while the person holds it up, or
  // hidden behind the body where nothing pulls it out): from the best hypothesis, each upper arm
  // in turn is set to these elevations above horizontal in the body's frontal plane and to these
  // forward swings from its rest direction, the forearm straight. Each is only rendered and
  // scored by the fraction of the person mask it covers within recovery_arm_screen_tolerance_m
  // of the measured depth; the best, when that is recovery_arm_min_explained_gain above the pose
  // as it is, is tracked as one more hypothesis. The screening tolerance is loose because a
  // hypothesis is up to half a grid step off (docs/2026-12-19-tracker-options.md). Empty lists
  // disable it.
  std::vector<double> recovery_arm_elevations_rad = {-1.309, -1.047, -0.785, -0.524, -0.262, 0.0,
                                                     0.262,  0.524,  0.785,  1.047,  1.309};
  std::vector<double> recovery_arm_forward_rad = {0.873, 1.571};
  double recovery_arm_screen_tolerance_m = 0.15;
  // A tracked arm hypothesis wins only when its discrepancy plus this much per metre of the
  // joints' mean motion from the previous frame beats the best other hypothesis: in a side view
  // either arm can explain the near arm's data, and a swapped pair scores about the same. Low
  // enough to take an arm found again, which moves a long way for a little less discrepancy
  // (docs/2026-12-19-tracker-options.md).
  double recovery_arm_motion_penalty = 0.02;
  // ... and only when it explains at least this much more of the person mask (TrackerSummary::
  // explained; the screening above uses the same gain): the point is to find the data of a lost
  // arm, and an arm moved out of sight behind the torso lowers the discrepancy too, with nothing
  // to say that it is there.
  double recovery_arm_min_explained_gain = 0.02;
  // A failed frame that no hypothesis recovered does not enter the recent discrepancy and
  // uncovered-fraction medians (else a limb lost for a few frames becomes the new normal and is
  // never looked for again), for at most this many frames in a row, after which the medians
  // follow the data again (a lasting change of the scene is not a failure). 0 = every frame
  // enters.
  int max_unrecovered_frames = 30;
  // Losing the person (they walked out of view, or someone passing in front hides them): after
  // lost_after_frames frames that failed with the overlap below min_overlap, unrecovered and with
  // no tracked frame between them, the tracker forgets
  // the pose and looks for the person afresh in each following frame (the features' start, or
  // the seedless search), which reports the frame lost (person_found false) until it finds them.
  // For the first reacquire_near_frames frames of the search, only a region within
  // reacquire_radius_m (along the floor) of where the person was last tracked is taken, unless
  // they were last seen at the image's side edge (they walked out): whoever hid them by passing
  // in front is not them. lost_after_frames 0 = never lost.
  int lost_after_frames = 5;
  int reacquire_near_frames = 30;
  double reacquire_radius_m = 0.6;
  // Every this many frames without a failure, while more than min_uncovered_fraction of the
  // person mask is uncovered, the arm hypotheses are tried as well (an arm drifting off slowly,
  // or hidden for a while and seen again, never makes the uncovered fraction jump). 0 = only on
  // a failure.
  int arm_check_interval = 5;
  // The first frame is tracked a second time from the root the first solve found with every
  // joint at rest, and the better of the two by depth discrepancy is kept: from the standing
  // blob's centroid the first solve bends the limbs while it moves the root
  // (docs/2026-12-19-tracker-options.md).
  bool first_frame_rest_retrack = true;
  // Robust weights (Cauchy) of the correspondences: w = 1 / (1 + (d / scale)^2) for a contour
  // match d pixels away and a surface match d metres from its plane, so that a few far matches
  // (a limb matched to the wrong edge) cannot outweigh the prior and the rest of the body.
  double contour_robust_scale_px = 5.0;
  double surface_robust_scale_m = 0.03;
  // Free space: a silhouette vertex rendered farther than this off the person mask (where the
  // camera sees no person) is pulled to the nearest mask pixel with this weight (relative to
  // the contour weight). Without it a limb that left the data by more than
  // max_contour_distance_px is held by nothing but the prior and never comes back.
  double free_space_min_px = 3.0;
  double free_space_weight = 0.1;
  // Silhouette vertices this close to the image border are not matched to the depth contour:
  // where the body leaves the image the render's edge is the border, not the person's outline.
  int border_margin_px = 4;
  // Silhouette vertices lower than this above the floor plane get no contour or free-space
  // match: segmentation removes the floor's noise band (SegmentationOptions::floor_distance_m),
  // so the person's outline there is the cut, not the body, and matching the soles to it pulls
  // the feet up (docs/2026-12-19-tracker-options.md). 0 disables.
  double floor_contour_margin_m = 0.08;
  PersonSearchOptions search;
  NormalOptions normals;
  // The seedless start must accept a person in the model's rest A-pose: the default model's
  // fingertips span about 1.3 m, beyond SegmentationOptions' 1.2 m width limit.
  SegmentationOptions segmentation = [] {
    SegmentationOptions o;
    o.max_person_width_m = 1.8f;
    return o;
  }();
  ContourOptions contour;
  SilhouetteOptions silhouette;
  FloorPlaneOptions floor;
  void Check() const;  // throws InputError
};

// What happened in one TrackFrame.
struct TrackerSummary {
  double energy = 0;      // final total energy of the last LM solve
  double overlap = 0;     // fraction of rendered model pixels on the person mask
  double coverage = 0;    // fraction of person-mask pixels the rendered model covers
  bool reliable = false;  // overlap >= min_overlap (the paper's 45 % rule)
  int iterations = 0;     // LM trial steps over all solves
  SolverTermination termination = SolverTermination::kMaxIterations;  // of the last solve
  int mask_pixels = 0;
  // The seedless start found no person in the frame (nothing else in the summary is set).
  bool person_found = true;
  bool swapped_landmarks = false;  // the features' left/right labels were swapped (facing away)
  // Mean truncated depth error over the pixels the render or the person mask covers (metres).
  double discrepancy_m = 0;
  // Fraction of the person mask the render covers within half the discrepancy truncation of
  // the measured depth.
  double explained = 0;
  // TrackNext: the frame failed (discrepancy or overlap) and was re-tracked from hypotheses;
  // failure_reason says why it failed (empty when it did not), recovered whether the best
  // hypothesis passed.
  bool recovery_attempted = false;
  bool recovered = false;
  std::string failure_reason;
  // A periodic arm check (TrackerOptions::arm_check_interval) found a lost arm this frame.
  bool arm_found = false;
  // The person was lost (lost_after_frames) and this frame found them again.
  bool reacquired = false;
  // The frame's pose is the person's: they were found, and the frame was tracked or recovered.
  bool tracked() const { return person_found && !(recovery_attempted && !recovered); }
  int surface_correspondences = 0;  // of the last outer iteration
  int contour_correspondences = 0;
  // Per-stage wall time (ms).
  double preprocess_ms = 0;  // points, floor, segmentation, contour
  double ik_ms = 0;
  double correspondences_ms = 0;  // render, association, normals, silhouette (all outer its.)
  double solve_ms = 0;            // LM of the outer iterations
  // The whole call: of TrackNext, every attempt with the scoring and bookkeeping between them
  // (the stages above are the kept attempt's); of TrackFrame, that one attempt.
  double total_ms = 0;
};

class Tracker {
 public:
  // model and prior (may be null: neutral prior Eq. 7) must outlive the tracker. shape: S weights
  // (empty = mean shape), fixed for the whole sequence.
  Tracker(const BodyModel& model, const Eigen::VectorXd& shape, const TrackerOptions& options = {},
          const PosePrior* prior = nullptr);

  // A first pose for a frame without a previous one: an upright body (up = the floor normal, or
  // -y without a floor), facing along the shoulders' normal (or facing the camera without
  // features), its torso landmark on the observed torso (or its centre behind the seedless
  // person blob's centroid). Throws InputError naming `source` when there is no person to start
  // from.
  // Seedless, the soles go on the floor plane with start_on_floor.
  Eigen::VectorXd InitialPose(const Image<std::uint16_t>& depth, double depth_scale,
                              const PinholeCamera& camera, const FeatureObservations* features,
                              const std::string& source = "depth image");

  // The seedless start's choice in a frame (PersonSearchOptions): the region, its score, and a
  // first pose on it; found = false when no region scores min_score. stature_m: the region's
  // top above the floor scaled by the body's own crown-to-top ratio in the chosen pose, when the
  // region stands on the floor and is not cut by the image's top; else 0. Leaves
  // person_mask() at the region.
  struct PersonStart {
    bool found = false;
    Eigen::VectorXd pose;
    PersonBlob blob;
    double score = 0, iou = 0;
    double stature_m = 0;
    // Every region scored, in LabelBlobs' order (largest first): its score and IoU.
    struct Region {
      PersonBlob blob;
      double score = 0, iou = 0;
    };
    std::vector<Region> regions;
  };
  PersonStart FindPerson(const Image<std::uint16_t>& depth, double depth_scale,
                         const PinholeCamera& camera, const std::string& source = "depth image");
  // The static scene of the sequence (StaticBackground::depth_m) for FindPerson's motion
  // evidence; an empty image forgets it.
  void SetBackground(const Image<float>& background_m) { background_m_ = background_m; }

  // The pose of this frame. features: in model.landmarks order, or null. previous_pose: the
  // previous frame's pose (or InitialPose); with_smoothness: apply Eq. (8) towards it.
  Eigen::VectorXd TrackFrame(const Image<std::uint16_t>& depth, double depth_scale,
                             const PinholeCamera& camera, const FeatureObservations* features,
                             const Eigen::VectorXd& previous_pose, bool with_smoothness,
                             const std::string& source = "depth image");

  // Tracks the next frame of a sequence: the first call starts from InitialPose; later ones from
  // the constant-velocity prediction of the last two poses (prediction_gain), with Eq. (8)
  // towards that prediction. A frame that fails (max_discrepancy_m, min_overlap) is re-tracked
  // from hypotheses (recovery_yaw_offsets_rad, and the features' pose when there are features)
  // and the best kept. StartSequence() forgets the history.
  Eigen::VectorXd TrackNext(const Image<std::uint16_t>& depth, double depth_scale,
                            const PinholeCamera& camera, const FeatureObservations* features,
                            const std::string& source = "depth image");
  void StartSequence() {
    history_ = 0;
    lost_ = false;
    lost_frames_ = 0;
    failed_run_ = 0;
    has_last_centre_ = false;
    discrepancy_count_ = 0;
    unrecovered_run_ = 0;
    frames_since_arm_check_ = 0;
    arm_unseen_frames_[0] = arm_unseen_frames_[1] = 0;
  }
  // Continues the sequence from `pose` as the previous frame's pose (no velocity), keeping the
  // recent discrepancies: resuming after a gap, or a test of the failure handling.
  void ContinueFrom(const Eigen::VectorXd& pose) {
    previous_ = pose;
    history_ = 1;
  }

  const TrackerSummary& summary() const { return summary_; }
  const TrackerOptions& options() const { return options_; }
  const Skinner& skinner() const { return skinner_; }
  const Image<std::uint8_t>& person_mask() const { return mask_; }
  // The last frame's data, for the Modeler (Eq. 9 uses the tracking correspondences) and the
  // contour overlays (Fig. 10): correspondences of the last outer iteration, the depth contour,
  // the mesh silhouette of the last render, the organized points of the frame.
  std::span<const SurfaceCorrespondence> surface_matches() const { return surface_matches_; }
  std::span<const ContourCorrespondence> contour_matches() const { return contour_matches_; }
  std::span<const ContourPixel> depth_contour() const { return depth_contour_; }
  std::span<const SilhouetteVertex> silhouette() const { return silhouette_; }
  const OrganizedPoints& points() const { return points_; }
  const PinholeCamera& camera() const { return camera_; }
  // The floor found in the first frame (status kNoFloor when there was none).
  const FloorPlane& floor() const { return floor_; }
  // The shape fit's contour matches of the frame just tracked: every silhouette vertex of the
  // pose TrackNext returned, paired (as the tracker's own matches) with the nearest depth-contour
  // pixel on the person's OUTER outline only: a match to an inner depth edge (an arm before the
  // chest, a grazing gap inside the rim) would pull the outline inwards. The silhouette is then
  // that of the returned pose. See docs/2026-12-19-tracker-options.md.
  void OutlineMatches(std::vector<ContourCorrespondence>* matches);
  // A new fixed shape (the Modeler's latest); the pose history is kept.
  void SetShape(const Eigen::VectorXd& shape) { skinner_.SetShape(shape); }

 private:
  void Preprocess(const Image<std::uint16_t>& depth, double depth_scale,
                  const PinholeCamera& camera, const std::string& source);
  // Poses the skinner at `pose` and renders it at the depth resolution into render_.
  void RenderPose(const Eigen::VectorXd& pose);
  // Copies the features into gated_features_, dropping those that jumped away from the previous
  // pose (max_feature_jump_m) when `gate`; all missing without features.
  void GateFeatures(const FeatureObservations* features, bool gate);
  // Sets the feature term's weight for outer iteration k (0 = the IK): the schedule's, with the
  // features of an unseen arm held at hidden_arm_feature_weight (their confidence scaled up
  // against the others', which the term's weight cannot do per joint).
  void SetFeatureWeight(int k);
  void ComputeVertexNormals();
  void FindSurfaceCorrespondences();
  void FindContourCorrespondences();
  // Pairs each silhouette_ vertex with the nearest pixel of `contour` (which grid_* must
  // bucket) whose normal agrees, or with free space (FindContourCorrespondences). Without
  // `outline` (the tracker's own matches) the target is the contour pixel, as Eq. 3 reads; with
  // it (OutlineMatches) each target moves by the offset between the vertex's boundary pixels and
  // its projection, and to where the sensor shows the outline of a body whose outline is the
  // vertex's (outline_edge_bleed_px, unless 0).
  void MatchSilhouette(std::span<const ContourPixel> contour,
                       std::vector<ContourCorrespondence>* matches, bool outline) const;
  // Grazing pixels inwards from silhouette vertex s's boundary pixel (at most 4).
  int GrazingBand(const SilhouetteVertex& s) const;
  // outside_distance_ and nearest_label_ of the current mask_.
  void ComputeFreeSpace();
  // grid_* of `contour`.
  void BuildContourGrid(std::span<const ContourPixel> contour);
  double Overlap();  // also sets summary_.coverage
  // TrackerSummary::discrepancy_m of the current render and mask; *explained: the fraction of
  // the mask rendered within explained_tolerance_m of the data (<= 0: TrackerSummary::explained's
  // half truncation).
  double DepthDiscrepancy(double* explained = nullptr, double explained_tolerance_m = 0) const;
  // failure_reason of the current summary_, or "" when the frame was tracked.
  std::string FailureReason() const;
  // previous_ turned about `up` by `yaw_rad` about its torso landmark.
  Eigen::VectorXd TurnedPose(const Eigen::VectorXd& pose, const Eigen::Vector3d& up,
                             double yaw_rad);
  // Median of the valid entries of a ring of the recent frames (0 before the first).
  double RecentMedian(const std::vector<double>& ring);

  const BodyModel& model_;
  TrackerOptions options_;
  Skinner skinner_;
  PoseProblem problem_;
  LevenbergMarquardtOptions ik_solver_;
  LevenbergMarquardtOptions inner_solver_;

  OrganizedPoints points_;
  FloorPlaneFinder floor_finder_;
  FloorPlane floor_;
  bool floor_fitted_ = false;
  PersonSegmenter segmenter_;
  NormalEstimator normal_estimator_;
  DepthContourExtractor contour_extractor_;
  MeshSilhouetteExtractor silhouette_extractor_;
  Rasterizer rasterizer_;
  RenderBuffers render_;
  PinholeCamera camera_;

  // Reused per-frame buffers.
  Image<std::uint8_t> mask_;
  Eigen::VectorXd posed_;                        // 3V posed vertices (camera frame)
  std::vector<Eigen::Vector3d> vertex_normals_;  // posed, area-weighted
  std::vector<Eigen::Vector3f> seeds_;
  std::vector<ContourPixel> depth_contour_;
  Image<std::uint8_t> closed_mask_;            // OutlineMatches: mask_ closed
  Image<std::uint8_t> closing_kernel_;         // its structuring element (outline_closing_px)
  std::vector<ContourPixel> outline_contour_;  // OutlineMatches: depth_contour_ on its outline
  // Distance (px) from each pixel off the mask to the nearest mask pixel, and which one
  // (index into mask_pixels_ + 1; OpenCV's distance transform labels).
  Image<std::uint8_t> outside_;
  Image<float> outside_distance_;
  Image<std::int32_t> nearest_label_;
  std::vector<Eigen::Vector2i> mask_pixels_;
  // The depth contour's pixel indices bucketed by kContourCell x kContourCell cells (CSR).
  int grid_width_ = 0;
  int grid_height_ = 0;
  std::vector<int> grid_start_;
  std::vector<int> grid_fill_;
  std::vector<int> grid_items_;
  std::vector<SilhouetteVertex> silhouette_;
  std::vector<int> candidate_vertices_;
  std::vector<Eigen::Vector2i> candidate_pixels_;
  std::vector<Eigen::Vector3f> candidate_normals_;
  std::vector<SurfaceCorrespondence> surface_matches_;
  std::vector<ContourCorrespondence> contour_matches_;
  // What a recovery keeps of its best attempt, so that the accessors above describe the pose
  // TrackNext returns and not the last hypothesis tried (the shape fit reads them).
  struct Attempt {
    Image<std::uint8_t> mask;
    std::vector<ContourPixel> depth_contour;
    std::vector<SurfaceCorrespondence> surface_matches;
    std::vector<ContourCorrespondence> contour_matches;
  };
  void SaveAttempt(Attempt& attempt) const;
  void RestoreAttempt(const Attempt& attempt);
  // Ends a choice between attempts: `attempt`'s data and `summary` (with total_ms, the time of
  // every attempt) become the frame's, the skinner and the render go back to `pose`.
  void KeepAttempt(const Attempt& attempt, const TrackerSummary& summary, double total_ms,
                   const Eigen::VectorXd& pose);
  Attempt best_attempt_;
  Attempt first_frame_attempt_;  // TrackNext's first frame: the best start's
  // `pose` is the frame's best so far (summary_, and the frame's buffers, which go to `saved`):
  // the frame tracked again by track() replaces it when its depth discrepancy is lower, else
  // `pose` and its buffers are restored from `saved`. The frame's time is the sum of both.
  template <typename Track>
  void KeepTheBetter(Attempt& saved, Eigen::VectorXd& pose, Track&& track);
  // The first frame tracked from `pose` (InitialPose), and again from the root it found with the
  // joints at rest (first_frame_rest_retrack); the better by depth discrepancy is returned, its
  // data kept.
  Eigen::VectorXd TrackFirstFrame(const Image<std::uint16_t>& depth, double depth_scale,
                                  const PinholeCamera& camera, const FeatureObservations* features,
                                  const std::string& source, Eigen::VectorXd pose);
  // InitialPose, with the rest pose's soles on the floor plane (when found) only if on_floor;
  // nullopt when no feature places the torso and FindPerson finds no person.
  std::optional<Eigen::VectorXd> StartPose(const Image<std::uint16_t>& depth, double depth_scale,
                                           const PinholeCamera& camera,
                                           const FeatureObservations* features,
                                           const std::string& source, bool on_floor);
  // Zero joint angles, the root upright (model +Y along the floor normal, or -y without a
  // floor) with the model's +X (the person's left) along `left` made horizontal.
  Eigen::VectorXd UprightPose(Eigen::Vector3d left) const;
  // FindPerson on the frame Preprocess left in points_ (floor_ set).
  PersonStart SearchPerson();
  // `pose` (upright, facing the camera) moved onto `blob`: its centroid behind the region's by
  // surface_to_centre_depth_m, its soles on the floor when the region stands on it, else its top
  // at the region's top when the image's bottom cuts the region, else its lowest point at the
  // region's. Poses the skinner there.
  void PlaceOnBlob(const PersonBlob& blob, bool use_floor, Eigen::VectorXd& pose);
  Image<float> background_m_;
  // The person was found moving against the background (most of the start region in front of
  // it): their mask is then kept apart from the static scene they walk past.
  bool track_moving_ = false;
  std::vector<PersonBlob> blobs_;
  // Hypotheses are compared on one person mask, the union of the masks their own tracking
  // segmented: each attempt segments from its own pose, and a raised arm is a depth region of
  // its own, so a pose that lost the arm leaves the arm's data out of its mask as well and is not
  // charged for it (docs/2026-12-19-tracker-options.md).
  struct Candidate {
    Eigen::VectorXd pose;
    TrackerSummary summary;
    Attempt attempt;
    double penalty = 0;    // metres, added to the discrepancy on the common mask
    double score = 0;      // discrepancy on the common mask + penalty
    double explained = 0;  // of the common mask (TrackerSummary::explained)
  };
  // The index of one more candidate slot (candidates_ grows only when it must).
  std::size_t NewCandidate();
  // Appends a candidate: `pose`, summary_ and the current attempt (SaveAttempt).
  std::size_t AddCandidate(const Eigen::VectorXd& pose, double penalty);
  // Scores the num_candidates_ candidates on the union of their masks and of `extra` (may be
  // null); returns the index of the lowest score. Leaves mask_ at that union.
  std::size_t ScoreOnCommonMask(const Image<std::uint8_t>* extra);
  std::vector<Candidate> candidates_;  // reused: the first num_candidates_ are this frame's
  std::size_t num_candidates_ = 0;
  Image<std::uint8_t> common_mask_;
  // The arm screening's person mask: grown from every arm hypothesis' vertices as well, so that
  // an arm's data that the current mask leaves out (a depth region of its own) can be found.
  Image<std::uint8_t> reach_mask_;
  Eigen::VectorXd landmarks_;
  FeatureObservations gated_features_;
  std::vector<int> mirror_;  // per landmark, its left/right counterpart, or -1
  FeatureObservations mirrored_features_;
  std::vector<double> recent_discrepancies_;  // ring of the last discrepancy_window frames
  std::vector<double> sorted_discrepancies_;
  int discrepancy_count_ = 0;
  double recent_median_ = 0;
  std::vector<double> recent_uncovered_fractions_;
  double recent_uncovered_ = 0;
  int unrecovered_run_ = 0;  // failed frames in a row that no hypothesis recovered
  // lost_after_frames: the person is lost; frames searched since; where they were last tracked
  // (the torso landmark, camera frame).
  bool lost_ = false;
  int lost_frames_ = 0;
  int failed_run_ = 0;  // unrecovered_run_ since the person was last found
  bool has_last_centre_ = false;
  Eigen::Vector3d last_centre_ = Eigen::Vector3d::Zero();
  Eigen::VectorXd last_pose_;  // the pose at last_centre_
  // Whether a region's centroid may be the lost person (reacquire_near_frames).
  bool MayBeLostPerson(const PersonBlob& blob) const;
  // Whether the person mask reaches the image's left or right edge (border_margin_px).
  bool MaskAtSideEdge() const;
  // The recovery's arm hypotheses of one side (ArmHypotheses), and arm_bones_ (upper arm,
  // forearm) per side, -1 when the model lacks them.
  void ArmHypotheses(const Eigen::VectorXd& pose, int side);
  // An upper arm direction: angle_rad above horizontal in the body's frontal plane, or (forward)
  // swung that far forward from its rest direction.
  struct ArmStart {
    double angle_rad = 0;
    bool forward = false;
  };
  // Sets arm `side` of `pose` to `arm`, the forearm straight and the bones between the upper arm
  // and the spine at rest; false (pose unchanged) when the model lacks the arm.
  bool SetArm(int side, const ArmStart& arm, Eigen::VectorXd& pose) const;
  // Tracks the best arm hypothesis of each side from `pose` (the frame's best so far, whose
  // attempt is in best_attempt_) and keeps it in pose / best_summary / best_attempt_ when it
  // wins on a common mask; true when one did. extra_ms accumulates the tracking time. Leaves
  // the frame's buffers at the last attempt: the caller's KeepAttempt restores the best.
  bool TryArmHypotheses(const Image<std::uint16_t>& depth, double depth_scale,
                        const PinholeCamera& camera, const FeatureObservations* features,
                        const std::string& source, Eigen::VectorXd& pose,
                        TrackerSummary& best_summary, double& extra_ms);
  int frames_since_arm_check_ = 0;
  std::vector<Eigen::VectorXd> arm_starts_;  // the first num_arm_starts_ are this side's
  std::size_t num_arm_starts_ = 0;
  Eigen::VectorXd previous_landmarks_;
  // Mean distance (metres) of the skinner's landmarks from previous_landmarks_; with arms_only
  // the landmarks off the arm chains count as not moved.
  double LandmarkMotion(bool arms_only = false);
  // previous_landmarks_ from previous_ (moves the skinner there).
  void RememberPreviousLandmarks();
  // recovery_motion_penalty times the skinner's arm motion; 0 on the first frame.
  double RecoveryMotionPenalty();
  std::vector<int> landmark_arm_side_;     // per landmark: the side of that arm, or -1
  FeatureObservations weighted_features_;  // gated_features_ under hidden_arm_feature_weight
  int arm_bones_[2][2] = {{-1, -1}, {-1, -1}};
  // Per side, the bones between the upper arm and the spine (a clavicle), which an arm
  // hypothesis sets to rest: a lost arm's clavicle is often turned far off, and the upper arm's
  // elevations are relative to it (docs/2026-12-19-tracker-options.md).
  std::vector<int> arm_roots_[2];
  // Per side, (bone, its mirror bone) for the arm's chain: its roots, the upper arm and every
  // bone below it; empty when a bone has no mirror. vertex_arm_side_: the side whose arm chain
  // moves each vertex most, or -1.
  std::vector<std::pair<int, int>> arm_mirror_[2];
  std::vector<int> vertex_arm_side_;
  // Per vertex, the predicted sensor edge's offset (outline_edge_bleed_px, plus
  // outline_arm_extra_bleed_px on the arms).
  std::vector<double> vertex_edge_bleed_px_;
  // Per arm, the frames in a row (up to the last tracked one) that had too few surface matches
  // on it (mirror_hidden_arm); the arm unseen longer mirrors the other.
  int arm_unseen_frames_[2] = {0, 0};
  // Each vertex's dominant bone, each bone's vertex count, and this frame's count of them the
  // previous pose put inside the image: a bone with at most kOutOfViewShare of its vertices in
  // view is held like a hidden arm (hidden_arm_smoothness_scale).
  static constexpr double kOutOfViewShare = 0.1;
  std::vector<int> vertex_bone_;
  std::vector<int> bone_vertices_, bone_in_view_;
  std::vector<std::uint8_t> bone_out_of_view_;
  Eigen::VectorXd held_pose_;  // the pose MarkBonesOutOfView looked at
  // Marks the bones `pose` puts (almost) wholly outside the image (bone_out_of_view_).
  void MarkBonesOutOfView(const PinholeCamera& camera, const Eigen::VectorXd& pose);
  // A recovery candidate, tracked without the smoothness term, keeps those bones as they were:
  // no data can say where they went.
  void HoldBonesOutOfView(Eigen::VectorXd& pose) const;
  // `features` with each joint's left and right swapped (mirror_), in mirrored_features_.
  const FeatureObservations& MirroredFeatures(const FeatureObservations& features);
  // Sets the other arm's joint angles in `pose` to the mirror image of arm `from`'s.
  void MirrorArm(int from, Eigen::VectorXd& pose) const;
  // MirrorArm from the arm seen more recently, when the other was not seen in the last frame;
  // returns the side set to the mirror image, or -1.
  int MirrorHiddenArm(Eigen::VectorXd& pose) const;
  // Whether the gated features (of the last TrackFrame) hold at least two landmarks of arm
  // `side`: such an arm is not mirrored (mirror_hidden_arm).
  bool ArmHeldByFeatures(int side) const;
  // Per pose column, the smoothness weight's multiplier (hidden_arm_smoothness_scale).
  Eigen::VectorXd smoothness_scale_;
  // TrackNext's history: the last two poses (history_ of them valid).
  Eigen::VectorXd previous_;
  Eigen::VectorXd before_;
  int history_ = 0;
  TrackerSummary summary_;
};

}  // namespace bodies
