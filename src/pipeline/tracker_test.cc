#include "pipeline/tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "model/default_model.h"
#include "model/skinning.h"
#include "pipeline/fit_session.h"
#include "pipeline/session.h"
#include "sim/motion.h"
#include "sim/simulator.h"
#include "testing/shared_data.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

// Simulates the default model with `o` into a temporary folder named after `name`, removed at
// exit.
std::string Simulated(const std::string& name, const SimulatorOptions& o) {
  static std::vector<fs::path> folders;
  const fs::path dir = fs::temp_directory_path() /
                       ("bodies_tracker_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  if (folders.empty()) {
    std::atexit([] {
      for (const fs::path& folder : folders) fs::remove_all(folder);
    });
  }
  folders.push_back(dir);
  SimulateSequence(DefaultBodyModel(), "default", o, dir.string());
  return dir.string();
}

// A short, quarter-area sequence (320x240, intrinsics halved), simulated once per test binary.
std::string QuarterSequence(const std::string& name, const std::string& motion, std::uint64_t seed,
                            int frames) {
  SimulatorOptions o;
  o.seed = seed;
  o.frames = frames;
  o.motion = motion;
  o.rgb = false;
  o.camera.width = 320;
  o.camera.height = 240;
  o.camera.fx = o.camera.fy = 570.3 / 2;
  o.camera.cx = 159.5;
  o.camera.cy = 119.5;
  return Simulated(name, o);
}

// Half a second of "arms": the default model raising an arm.
constexpr int kFrames = 16;
const std::string& SmallSequence() {
  static const std::string folder = QuarterSequence("arms", "arms", 3, kFrames);
  return folder;
}

// Over the tracked frames, against gt.json: the mean 3D error (metres) of the 15 tracker joints,
// the mean overlap, and the frames whose mean joint error is above 5 cm (scripts/eval_tracking.sh's
// lost frames).
struct TrackingResult {
  double mean_joint_error_m = 0;
  double mean_overlap = 0;
  int lost_frames = 0;
};

TrackingResult TrackAndScore(const TrackingSessionOptions& options,
                             const std::string& folder = SmallSequence()) {
  const BodyModel& model = DefaultBodyModel();
  SequenceReader reader(folder);
  const Eigen::VectorXd shape = ShapeFromGroundTruth(model, folder);
  std::ifstream in(fs::path(folder) / "gt" / "gt.json");
  const nlohmann::json gt = nlohmann::json::parse(in);
  TrackingResult result;
  int count = 0;
  int frames = 0;
  TrackSequence(model, shape, reader, options, [&](const TrackedFrame& frame) {
    const nlohmann::json& joints = gt["frames"][frame.index]["joints_camera"];
    double frame_error = 0;
    for (std::size_t j = 0; j < model.landmarks.size(); ++j) {
      const auto truth = joints[model.landmarks[j].name].get<std::vector<double>>();
      frame_error +=
          (frame.joints_camera[j] - Eigen::Vector3d(truth[0], truth[1], truth[2])).norm();
      ++count;
    }
    result.mean_joint_error_m += frame_error;
    result.lost_frames += frame_error / static_cast<double>(model.landmarks.size()) > 0.05;
    result.mean_overlap += frame.summary.overlap;
    ++frames;
  });
  EXPECT_EQ(frames, reader.num_frames());
  result.mean_joint_error_m /= count;
  result.mean_overlap /= frames;
  return result;
}

// The default options' result, shared by the tests that need it (tracking takes most of a second).
const TrackingResult& DefaultResult() {
  static const TrackingResult result = TrackAndScore({});
  return result;
}

TEST(Tracker, TracksMovingBodyWithLandmarksWithinThreeCentimetres) {
  const TrackingResult& result = DefaultResult();
  std::printf("with landmarks: mean joint error %.1f mm, overlap %.3f\n",
              1000 * result.mean_joint_error_m, result.mean_overlap);
  EXPECT_LT(result.mean_joint_error_m, 0.03);
  EXPECT_GT(result.mean_overlap, 0.9);
}

TEST(Tracker, SurfaceTermImprovesJointError) {
  const TrackingResult& with_surface = DefaultResult();
  TrackingSessionOptions ablated;
  ablated.tracker.use_surface = false;
  const TrackingResult without = TrackAndScore(ablated);
  std::printf("surface on %.1f mm, off %.1f mm\n", 1000 * with_surface.mean_joint_error_m,
              1000 * without.mean_joint_error_m);
  EXPECT_LT(with_surface.mean_joint_error_m, without.mean_joint_error_m);
}

TEST(Tracker, TracksFromDepthAloneWithinThreeCentimetres) {
  TrackingSessionOptions options;
  options.use_landmarks = false;
  const TrackingResult result = TrackAndScore(options);
  std::printf("without landmarks: mean joint error %.1f mm, overlap %.3f\n",
              1000 * result.mean_joint_error_m, result.mean_overlap);
  EXPECT_LT(result.mean_joint_error_m, 0.03);
  EXPECT_GT(result.mean_overlap, 0.9);
}

// Mean 3D error (metres) of the tracker's posed joints against gt.json's frame `index`.
double FrameJointError(const Tracker& tracker, int index,
                       const std::string& folder = SmallSequence()) {
  const BodyModel& model = DefaultBodyModel();
  std::ifstream in(fs::path(folder) / "gt" / "gt.json");
  const nlohmann::json joints = nlohmann::json::parse(in)["frames"][index]["joints_camera"];
  Eigen::VectorXd positions;
  tracker.skinner().LandmarkJacobians(positions, nullptr, nullptr);
  double error = 0;
  for (std::size_t j = 0; j < model.landmarks.size(); ++j) {
    const auto truth = joints[model.landmarks[j].name].get<std::vector<double>>();
    error += (positions.segment<3>(3 * static_cast<int>(j)) -
              Eigen::Vector3d(truth[0], truth[1], truth[2]))
                 .norm();
  }
  return error / static_cast<double>(model.landmarks.size());
}

TEST(Tracker, UndoesLeftRightSwappedLandmarks) {
  const BodyModel& model = DefaultBodyModel();
  SequenceReader reader(SmallSequence());
  const SequenceInfo& info = reader.info();
  Tracker tracker(model, ShapeFromGroundTruth(model, SmallSequence()));
  Image<std::uint16_t> depth;
  reader.ReadDepth(0, depth);
  const FeatureObservations first = FeaturesOfFrame(model, reader.landmarks(), 0);
  Eigen::VectorXd pose = tracker.InitialPose(depth, info.depth_scale, info.camera, &first);
  pose = tracker.TrackFrame(depth, info.depth_scale, info.camera, &first, pose, false);
  EXPECT_FALSE(tracker.summary().swapped_landmarks);

  // Frame 1 with every left_* label exchanged with its right_* partner.
  reader.ReadDepth(1, depth);
  const FeatureObservations second = FeaturesOfFrame(model, reader.landmarks(), 1);
  FeatureObservations swapped = second;
  for (std::size_t j = 0; j < model.landmarks.size(); ++j) {
    const std::string& name = model.landmarks[j].name;
    if (name.rfind("left_", 0) != 0) continue;
    const int partner = model.FindLandmark("right_" + name.substr(5));
    ASSERT_GE(partner, 0);
    std::swap(swapped.positions_in_camera[j], swapped.positions_in_camera[partner]);
    std::swap(swapped.confidence[j], swapped.confidence[partner]);
  }
  tracker.TrackFrame(depth, info.depth_scale, info.camera, &swapped, pose, true);
  EXPECT_TRUE(tracker.summary().swapped_landmarks);
  EXPECT_LT(FrameJointError(tracker, 1), 0.03);
}

// Tracks frames 0..7 from depth alone, then continues frame 8 from a contorted pose (every joint
// angle 0.5 rad off the good one, alternating signs) and returns the joint error of frame 8.
// *far_fraction: the fraction of the surface matches the tracker hands out whose point-to-plane
// distance at the pose it returned exceeds 3 cm (3 sigma of the sensor noise at this range):
// near zero only when the matches belong to that pose.
double ErrorAfterContortion(const TrackerOptions& options, TrackerSummary* summary,
                            double* far_fraction = nullptr) {
  const BodyModel& model = DefaultBodyModel();
  SequenceReader reader(SmallSequence());
  const SequenceInfo& info = reader.info();
  Tracker tracker(model, ShapeFromGroundTruth(model, SmallSequence()), options);
  Image<std::uint16_t> depth;
  Eigen::VectorXd pose;
  for (int f = 0; f < 8; ++f) {
    reader.ReadDepth(f, depth);
    pose = tracker.TrackNext(depth, info.depth_scale, info.camera, nullptr);
  }
  for (int k = 6; k < pose.size(); ++k) pose[k] += (k % 2 == 0 ? 0.5 : -0.5);
  tracker.ContinueFrom(pose);
  reader.ReadDepth(8, depth);
  tracker.TrackNext(depth, info.depth_scale, info.camera, nullptr);
  *summary = tracker.summary();
  if (far_fraction) {
    Eigen::VectorXd posed;
    tracker.skinner().PoseVertices(posed);
    int far = 0;
    for (const SurfaceCorrespondence& c : tracker.surface_matches())
      far += std::abs(c.normal_in_camera.dot(posed.segment<3>(3 * c.vertex) - c.point_in_camera)) >
             0.03;
    const std::size_t n = tracker.surface_matches().size();
    *far_fraction = n > 0 ? far / static_cast<double>(n) : 1.0;
  }
  return FrameJointError(tracker, 8);
}

TEST(Tracker, DetectsALostPoseAndRecoversFromTheRestPoseHypothesis) {
  TrackerSummary with;
  double far = 0;
  const double recovered = ErrorAfterContortion(TrackerOptions{}, &with, &far);
  TrackerOptions no_recovery;
  no_recovery.max_discrepancy_m = 1e3;
  no_recovery.failure_discrepancy_ratio = 1e3;
  no_recovery.min_overlap = 0;
  no_recovery.min_uncovered_fraction = 1;
  TrackerSummary without;
  const double stuck = ErrorAfterContortion(no_recovery, &without);
  std::printf("contorted start: %.1f mm with recovery (%s), %.1f mm without\n", 1000 * recovered,
              with.failure_reason.c_str(), 1000 * stuck);
  EXPECT_TRUE(with.recovery_attempted);
  EXPECT_TRUE(with.recovered);
  EXPECT_FALSE(without.recovery_attempted);
  EXPECT_LT(recovered, 0.03);
  EXPECT_GT(stuck, recovered + 0.02);
  // The correspondences the shape fit reads are those of the kept hypothesis, not of the last
  // one tried.
  std::printf("surface matches over 3 cm off the kept pose: %.1f %%\n", 100 * far);
  EXPECT_LT(far, 0.05);  // 2.7 % now; 8.8 % with the last hypothesis's matches
}

// Tracks frames 0..13 from depth alone (the left arm is raised by then), then continues frame 14
// from that pose with the left arm lowered back to rest, as when the model lost it, with the
// turned and rest-pose hypotheses switched off: only the arm hypotheses can find it again.
double ErrorAfterLosingTheArm(const TrackerOptions& base, TrackerSummary* summary) {
  const BodyModel& model = DefaultBodyModel();
  SequenceReader reader(SmallSequence());
  const SequenceInfo& info = reader.info();
  TrackerOptions options = base;
  options.recovery_yaw_offsets_rad.clear();
  // The lost frame's uncovered fraction does not jump above the recent frames' (the raised arm
  // was never covered in full at this resolution): the periodic arm check looks every frame.
  options.arm_check_interval = 1;
  Tracker tracker(model, ShapeFromGroundTruth(model, SmallSequence()), options);
  Image<std::uint16_t> depth;
  Eigen::VectorXd pose;
  constexpr int kLostFrame = 14;
  for (int f = 0; f < kLostFrame; ++f) {
    reader.ReadDepth(f, depth);
    pose = tracker.TrackNext(depth, info.depth_scale, info.camera, nullptr);
  }
  // Upper arm hanging straight down along the body (the person's left is +X), forearm straight.
  const auto bone_of = [&](const char* joint) {
    const int landmark = model.FindLandmark(joint);
    EXPECT_GE(landmark, 0);
    return model.landmarks[static_cast<std::size_t>(std::max(landmark, 0))].bone;
  };
  const int upper = bone_of("left_shoulder");
  const int fore = bone_of("left_elbow");
  const Eigen::Vector3d rest = RestBoneDirection(model, upper);
  const double down = -std::atan2(rest.y(), rest.x()) - M_PI / 2;
  pose.segment<3>(PoseColumn(model, upper)) = EulerForRelativeRotation(
      model, upper, Eigen::AngleAxisd(down, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  pose.segment<3>(PoseColumn(model, fore)).setZero();
  tracker.ContinueFrom(pose);
  reader.ReadDepth(kLostFrame, depth);
  tracker.TrackNext(depth, info.depth_scale, info.camera, nullptr);
  *summary = tracker.summary();
  return FrameJointError(tracker, kLostFrame);
}

TEST(Tracker, FindsALostArmAgainFromTheArmHypotheses) {
  TrackerSummary with;
  const double found = ErrorAfterLosingTheArm(TrackerOptions{}, &with);
  TrackerOptions no_arms;
  no_arms.recovery_arm_elevations_rad.clear();
  no_arms.recovery_arm_forward_rad.clear();
  TrackerSummary without;
  const double lost = ErrorAfterLosingTheArm(no_arms, &without);
  std::printf(
      "arm lowered: %.1f mm with the arm hypotheses (%s, coverage %.3f), %.1f mm without "
      "(coverage %.3f, discrepancy %.1f mm)\n",
      1000 * found, with.failure_reason.c_str(), with.coverage, 1000 * lost, without.coverage,
      1000 * without.discrepancy_m);
  EXPECT_TRUE(with.recovery_attempted || with.arm_found);
  EXPECT_LT(found, 0.03);
  EXPECT_GT(lost, found + 0.02);
}

// A one-frame, full-size simulated sequence of the default model in a temporary folder named
// after `name` (removed at exit): the frames the single-frame tests below track.
std::string OneFrameSequence(const std::string& name, std::uint64_t seed, bool noise) {
  SimulatorOptions o;
  o.seed = seed;
  o.frames = 1;
  o.noise = noise;
  o.rgb = false;
  return Simulated(name, o);
}

// The true pose (camera frame) of frame 0 of a simulated sequence, from its gt.json.
Eigen::VectorXd TruePose(const std::string& folder) {
  std::ifstream in(fs::path(folder) / "gt" / "gt.json");
  const auto values = nlohmann::json::parse(in)["frames"][0]["pose"].get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

// Two seconds of the turn's side view (full size: at quarter area the side view is not tracked
// well enough to tell): the body turns from 80 to 100 degrees away from the camera while both
// arms rise sideways from rest to 20 degrees above horizontal and fall again, one of them behind
// the body. Tracked from depth alone from the true pose of frame 0; returns
// the mean error (metres) over the frames of the hand that is farther from the camera, and in
// *lost the frames whose mean joint error is above 5 cm. With `landmarks`, the simulated
// tracker's joints are fed too.
double HiddenHandError(const TrackerOptions& options, int* lost, bool landmarks = false) {
  SimulatorOptions o;
  o.seed = 7;
  o.frames = 60;
  o.motion = "turn";
  o.motion_options.turn_start_rad = 80 * M_PI / 180;
  o.motion_options.turn_rad = 20 * M_PI / 180;
  o.motion_options.turn_arm_cycles = 1;
  o.rgb = false;
  static const std::string folder = Simulated("side", o);
  const BodyModel& model = DefaultBodyModel();
  SequenceReader reader(folder);
  const SequenceInfo& info = reader.info();
  Tracker tracker(model, ShapeFromGroundTruth(model, folder), options);
  tracker.ContinueFrom(TruePose(folder));
  std::ifstream in(fs::path(folder) / "gt" / "gt.json");
  const nlohmann::json gt = nlohmann::json::parse(in);
  Image<std::uint16_t> depth;
  Eigen::VectorXd joints;
  double error = 0;
  *lost = 0;
  for (int f = 1; f < reader.num_frames(); ++f) {
    reader.ReadDepth(f, depth);
    const FeatureObservations features =
        landmarks ? FeaturesOfFrame(model, reader.landmarks(), f) : FeatureObservations();
    tracker.TrackNext(depth, info.depth_scale, info.camera, landmarks ? &features : nullptr);
    const nlohmann::json& truth = gt["frames"][f]["joints_camera"];
    const auto left = truth["left_hand"].get<std::vector<double>>();
    const auto right = truth["right_hand"].get<std::vector<double>>();
    const bool left_far = left[2] > right[2];
    const std::vector<double>& far = left_far ? left : right;
    tracker.skinner().LandmarkJacobians(joints, nullptr, nullptr);
    const int hand = model.FindLandmark(left_far ? "left_hand" : "right_hand");
    error += (joints.segment<3>(3 * hand) - Eigen::Vector3d(far[0], far[1], far[2])).norm();
    *lost += FrameJointError(tracker, f, folder) > 0.05;
  }
  return error / (reader.num_frames() - 1);
}

TEST(Tracker, AnArmBehindTheBodyFollowsTheMirrorImageOfTheSeenOne) {
  int lost_mirrored = 0, lost_sinking = 0;
  const double mirrored = HiddenHandError(TrackerOptions{}, &lost_mirrored);
  TrackerOptions sinking;
  sinking.mirror_hidden_arm = false;
  const double sunk = HiddenHandError(sinking, &lost_sinking);
  std::printf("hand behind the body: %.1f mm mirrored (%d frames over 5 cm), %.1f mm not (%d)\n",
              1000 * mirrored, lost_mirrored, 1000 * sunk, lost_sinking);
  EXPECT_LT(mirrored, 0.35 * sunk);  // 76 mm against 303 mm
  EXPECT_LE(lost_mirrored, 2);       // 0 frames against 28
  EXPECT_LT(4 * lost_mirrored, lost_sinking);
}

// With the simulated tracker's joints, the arm behind the body keeps its joints' weight
// (hidden_arm_feature_weight) where the schedule lowers the others.
TEST(Tracker, AnArmBehindTheBodyKeepsItsFeatures) {
  int lost_held = 0, lost_scheduled = 0;
  const double held = HiddenHandError(TrackerOptions{}, &lost_held, /*landmarks=*/true);
  TrackerOptions scheduled;
  scheduled.hidden_arm_feature_weight = 0;
  const double plain = HiddenHandError(scheduled, &lost_scheduled, /*landmarks=*/true);
  std::printf(
      "hand behind the body, landmarks: %.1f mm held (%d frames over 5 cm), %.1f mm not "
      "(%d)\n",
      1000 * held, lost_held, 1000 * plain, lost_scheduled);
  // Measured 24.3 mm against 55.3 (0 lost frames each); on the default turn 7 with landmarks it
  // kept frame 230 (5.4 cm without).
  EXPECT_LT(held, plain);
  EXPECT_LE(lost_held, lost_scheduled);
  // The hidden arm that the landmarks place follows them, not the mirror image of the other
  // arm, which put the hand 66.5 mm off (docs/2026-12-19-tracker-options.md).
  EXPECT_LT(held, 0.5 * 0.0665);
}

// The mean joint error (metres) of the first frame of a depth-only sequence, tracked from the
// standing blob with `options`, and its summary.
double FirstFrameError(const std::string& folder, const TrackerOptions& options,
                       TrackerSummary* summary) {
  const BodyModel& model = DefaultBodyModel();
  SequenceReader reader(folder);
  Tracker tracker(model, ShapeFromGroundTruth(model, folder), options);
  Image<std::uint16_t> depth;
  reader.ReadDepth(0, depth);
  tracker.TrackNext(depth, reader.info().depth_scale, reader.info().camera, nullptr);
  *summary = tracker.summary();
  return FrameJointError(tracker, 0, folder);
}

// The first frame tracked with `options`, and with `switch_off` applied to them.
struct FirstFrames {
  double with = 0, without = 0;  // joint error, m
  TrackerSummary with_summary, without_summary;
};
template <typename SwitchOff>
FirstFrames FirstFrameWithAndWithout(const std::string& folder, TrackerOptions options,
                                     SwitchOff switch_off) {
  FirstFrames f;
  f.with = FirstFrameError(folder, options, &f.with_summary);
  switch_off(options);
  f.without = FirstFrameError(folder, options, &f.without_summary);
  return f;
}

// The first frame with a start, and without it: the start wins on discrepancy, the joints come
// out at least a centimetre better, and the frame is not lost.
void ExpectTheStartHelps(const char* start, const FirstFrames& f) {
  SCOPED_TRACE(start);
  std::printf("first frame: %.1f mm %s (discrepancy %.1f mm), %.1f mm without (%.1f mm)\n",
              1000 * f.with, start, 1000 * f.with_summary.discrepancy_m, 1000 * f.without,
              1000 * f.without_summary.discrepancy_m);
  EXPECT_LE(f.with_summary.discrepancy_m, f.without_summary.discrepancy_m);
  EXPECT_LT(f.with, f.without - 0.01);
  EXPECT_LT(f.with, 0.05);
}

// The first frame of a depth-only turn (seed 11: the arms at rest), with and without the second
// solve from the found root with the joints at rest (and no start with the arms hanging).
TEST(Tracker, RetracksTheFirstFrameFromTheRestJoints) {
  static const std::string folder = OneFrameSequence("start", 11, /*noise=*/true);
  TrackerOptions options;
  options.search.arm_elevations_rad.clear();  // the start in the rest pose
  const FirstFrames f = FirstFrameWithAndWithout(
      folder, options, [](TrackerOptions& o) { o.first_frame_rest_retrack = false; });
  // It took this frame from 45.6 mm to 28.0; since the floor search's and the mask bridges'
  // changes of 2026-12-20 the start alone lands (5.6 mm), and the retrack must not undo it
  // (6.1 mm). docs/2026-12-19-tracker-options.md.
  std::printf("first frame: %.1f mm retracked from the rest joints, %.1f mm without\n",
              1000 * f.with, 1000 * f.without);
  EXPECT_LE(f.with_summary.discrepancy_m, f.without_summary.discrepancy_m);
  EXPECT_LT(f.with, 0.01);
  EXPECT_LT(f.without, 0.01);
}

// A depth-only start puts the rest pose's soles on the floor. From the person mask's centroid
// alone it starts high (the floor's noise band cuts the feet out of the mask), here by 12 mm, and
// nothing but the head's outline pulls it down: the default turn 11's first frame was tracked
// 4-5 cm high.
TEST(Tracker, StartsWithTheSolesOnTheFloor) {
  static const std::string folder = OneFrameSequence("start", 11, /*noise=*/true);
  const BodyModel& model = DefaultBodyModel();
  SequenceReader reader(folder);
  Image<std::uint16_t> depth;
  reader.ReadDepth(0, depth);
  const Eigen::VectorXd shape = ShapeFromGroundTruth(model, folder);
  const auto lowest_above_floor = [&](bool on_floor) {
    TrackerOptions options;
    options.start_on_floor = on_floor;
    Tracker tracker(model, shape, options);
    const Eigen::VectorXd pose =
        tracker.InitialPose(depth, reader.info().depth_scale, reader.info().camera, nullptr);
    EXPECT_TRUE(tracker.floor().found());
    Skinner skinner(model);
    skinner.SetShape(shape);
    skinner.SetPose(pose);
    Eigen::VectorXd posed;
    skinner.PoseVertices(posed);
    double lowest = 1e9;
    for (int i = 0; i < model.num_vertices(); ++i)
      lowest = std::min(
          lowest,
          static_cast<double>(tracker.floor().HeightOf(posed.segment<3>(3 * i).cast<float>())));
    return lowest;
  };
  const double on_floor = lowest_above_floor(true);
  const double from_centroid = lowest_above_floor(false);
  std::printf("start: soles %.1f mm above the floor, %.1f mm from the centroid alone\n",
              1000 * on_floor, 1000 * from_centroid);
  EXPECT_NEAR(on_floor, 0.0, 1e-4);
  EXPECT_GT(from_centroid, 0.01);
  const FirstFrames f = FirstFrameWithAndWithout(
      folder, TrackerOptions{}, [](TrackerOptions& o) { o.start_on_floor = false; });
  std::printf("first frame: %.1f mm started on the floor, %.1f mm without\n", 1000 * f.with,
              1000 * f.without);
  // The start from the centroid alone is tracked too, and the better of the two kept.
  EXPECT_LE(f.with_summary.discrepancy_m, f.without_summary.discrepancy_m);
  EXPECT_LT(f.with, f.without);  // 28.0 mm against 38.4
}

// The CMU walk 12_02 (eval_tracking.sh's clip) starts with the arms hanging: from the rest
// pose's half-raised arms the first frame ended with the hands 16-38 cm off, depth only.
TEST(Tracker, StartsAPersonAtEaseFromHangingArms) {
  BODIES_REQUIRE_SHARED(clip, "mocap/cmu/12_02.bvh");
  SimulatorOptions o;
  o.seed = 7;
  o.frames = 1;
  o.motion = "bvh:" + clip;
  o.rgb = false;
  static const std::string folder = Simulated("at_ease", o);
  const FirstFrames f = FirstFrameWithAndWithout(folder, TrackerOptions{}, [](TrackerOptions& t) {
    t.search.arm_elevations_rad.clear();  // the person search tries only the rest pose's arms
  });
  ExpectTheStartHelps("from the arms hanging", f);  // 20.2 mm against 60.0
}

// Mean signed contour residual m^T (pi(v) - u) (pixels) of the matches found at the TRUE pose of
// a noise-free frame (one outer iteration: its matches are those of the start pose), with the
// free-space matches off: the shape fit's outline matches (outline, with the rim offset) or the
// tracker's own (Eq. 3, the vertex itself). The render and the depth map then have the same
// boundary pixels.
double MeanContourResidualAtTheTruth(bool outline) {
  const BodyModel& model = DefaultBodyModel();
  static const std::string folder = OneFrameSequence("ideal", 5, /*noise=*/false);
  SequenceReader reader(folder);
  const Eigen::VectorXd shape = ShapeFromGroundTruth(model, folder);
  const Eigen::VectorXd truth = TruePose(folder);
  TrackerOptions options;
  options.outer_iterations = 1;
  options.free_space_min_px = 1e9;
  options.outline_edge_bleed_px = 0;  // ideal data: the sensor's edge is the body's
  Tracker tracker(model, shape, options);
  Image<std::uint16_t> depth;
  reader.ReadDepth(0, depth);
  tracker.TrackFrame(depth, reader.info().depth_scale, reader.info().camera, nullptr, truth, false);
  Skinner skinner(model);
  skinner.SetShape(shape);
  skinner.SetPose(truth);
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  std::vector<ContourCorrespondence> outline_matches;
  if (outline) tracker.OutlineMatches(&outline_matches);
  const std::span<const ContourCorrespondence> matches =
      outline ? std::span<const ContourCorrespondence>(outline_matches) : tracker.contour_matches();
  double sum = 0;
  for (const ContourCorrespondence& c : matches)
    sum += c.normal.dot(reader.info().camera.Project(posed.segment<3>(3 * c.vertex)) - c.pixel);
  EXPECT_GT(matches.size(), 100u);
  return sum / static_cast<double>(std::max<std::size_t>(matches.size(), 1));
}

// A silhouette vertex lies up to half a triangle inside the render's outline, so matching the
// vertex itself to the depth contour pulls the body outwards (girths +0.5 cm at near-true poses
// on MakeHuman, bench/shape_bias); with the rim offset the residual at the truth is near zero.
TEST(Tracker, ContourMatchesCompareBoundaryPixelsNotVerticesInsideThem) {
  const double with = MeanContourResidualAtTheTruth(true);
  const double without = MeanContourResidualAtTheTruth(false);
  std::printf("mean contour residual at the true pose: %.2f px with the rim offset, %.2f without\n",
              with, without);
  // Measured (default model, 640x480): -0.16 px with, -0.36 px without.
  EXPECT_LT(std::abs(with), 0.25);
  EXPECT_LT(without, with - 0.1);
}

// The shape fit's outline matches (Tracker::OutlineMatches) on Kinect v1 data, at the true
// shape tracked from the true pose: mean term residual (px, - = the model inside its target) and
// the number of matches, with and without the sensor's predicted edge.
struct OutlineResidual {
  double mean_px = 0;
  double arms_px = 0;    // over the arms' matches alone (BodyPartOfVertices)
  double others_px = 0;  // over the other parts' matches
  std::size_t matches = 0;
  std::size_t filtered_matches = 0;  // the tracker's matches left by OutlineContourMatches
};

OutlineResidual MeanOutlineResidual(double bleed_px, double arm_extra_px = 0) {
  const BodyModel& model = DefaultBodyModel();
  static const std::string folder = OneFrameSequence("sensor", 5, /*noise=*/true);
  SequenceReader reader(folder);
  const Eigen::VectorXd shape = ShapeFromGroundTruth(model, folder);
  const Eigen::VectorXd truth = TruePose(folder);
  TrackerOptions options;
  options.outline_edge_bleed_px = bleed_px;
  options.outline_arm_extra_bleed_px = arm_extra_px;
  Tracker tracker(model, shape, options);
  Image<std::uint16_t> depth;
  reader.ReadDepth(0, depth);
  tracker.TrackFrame(depth, reader.info().depth_scale, reader.info().camera, nullptr, truth, false);
  std::vector<ContourCorrespondence> filtered;
  OutlineContourMatches(tracker.person_mask(), tracker.contour_matches(), &filtered);
  std::vector<ContourCorrespondence> matches;
  tracker.OutlineMatches(&matches);
  Eigen::VectorXd posed;
  tracker.skinner().PoseVertices(posed);
  const std::vector<BodyPart> parts = BodyPartOfVertices(model);
  double sum[2] = {0, 0}, weight[2] = {0, 0};
  for (const ContourCorrespondence& c : matches) {
    const BodyPart part = parts[static_cast<std::size_t>(c.vertex)];
    const int arm = part == BodyPart::kLeftArm || part == BodyPart::kRightArm;
    sum[arm] +=
        c.weight *
        c.normal.dot(reader.info().camera.Project(posed.segment<3>(3 * c.vertex)) - c.pixel);
    weight[arm] += c.weight;
  }
  const auto mean = [](double s, double w) { return w > 0 ? s / w : 0.0; };
  return {mean(sum[0] + sum[1], weight[0] + weight[1]), mean(sum[1], weight[1]),
          mean(sum[0], weight[0]), matches.size(), filtered.size()};
}

TEST(Tracker, OutlineMatchesExpectTheSensorsEdge) {
  const OutlineResidual plain = MeanOutlineResidual(0.0);
  const OutlineResidual predicted = MeanOutlineResidual(1.2);
  std::printf(
      "outline matches at the truth: %zu (the tracker's own, filtered: %zu); mean residual "
      "%.2f px against the data's outline, %.2f px against the predicted edge\n",
      plain.matches, plain.filtered_matches, plain.mean_px, predicted.mean_px);
  // Every outline vertex is paired again, not only those whose nearest edge was the outline.
  EXPECT_GT(plain.matches, plain.filtered_matches + plain.filtered_matches / 10);
  EXPECT_EQ(predicted.matches, plain.matches);
  // Edge bleeding puts the data's outline outside the body's (a body that matched it would be
  // too wide); the predicted edge is where the data's outline is. Measured: -0.74 / -0.00 px (1275
  // matches; 1127 filtered).
  EXPECT_LT(plain.mean_px, -0.5);
  EXPECT_LT(std::abs(predicted.mean_px), 0.3);
}

// The arms' extra edge offset moves their matches' targets alone, by that many pixels.
TEST(Tracker, TheArmsExtraEdgeBleedMovesOnlyTheArmsTargets) {
  const OutlineResidual plain = MeanOutlineResidual(1.2, 0.0);
  const OutlineResidual arms = MeanOutlineResidual(1.2, 0.5);
  std::printf(
      "outline residual at the truth: arms %+.3f px, the rest %+.3f px (arms +0.5 px: %+.3f)\n",
      plain.arms_px, plain.others_px, arms.arms_px);
  EXPECT_EQ(arms.matches, plain.matches);
  EXPECT_NEAR(arms.arms_px - plain.arms_px, 0.5, 1e-9);
  EXPECT_NEAR(arms.others_px, plain.others_px, 1e-12);
}

TEST(Tracker, RejectsInvalidOptions) {
  TrackerOptions options;
  options.max_surface_distance_m = 0;
  EXPECT_THROW(options.Check(), InputError);
  TrackerOptions arms;
  arms.search.arm_elevations_rad = {-2.0};  // below straight down
  EXPECT_THROW(arms.Check(), InputError);
}

}  // namespace
}  // namespace bodies
