#pragma once
// `bodies fit`: track a whole sequence and fit the semantic shape (paper §2.7, §3).
//
// Online (FitMode::kOnline, Eq. 12-14 with gamma < 1): after every tracked frame that passes the
// §2.7 checks, its modelling constraints (Modeler::AddFrame, linearised at the current shape) are
// accumulated and the shape is solved again; the tracker continues with the new shape.
// Offline (kOffline, gamma = 1): a pass tracks the whole sequence with the shape fixed and
// accumulates every usable frame; the shape is solved once at the end; the next pass re-tracks
// with it, until the shape stops changing (FitOptions::shape_tolerance) or offline_passes.
// Before the first frame, with landmarks, §3's skeleton scaling picks the start shape whose
// landmark distances match the median feature distances of the sequence.
//
// Frames are streamed from disk (one depth frame in memory at a time, each pass re-reads them);
// only the per-frame results (poses, joints, summaries: ~1 KB a frame) are kept.
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/sequence.h"
#include "pipeline/fit_settings.h"
#include "pipeline/session.h"

namespace bodies {

struct FitFrame {
  int index = 0;
  Eigen::VectorXd pose;                        // camera frame
  std::vector<Eigen::Vector3d> joints_camera;  // model.landmarks order
  TrackerSummary summary;
  bool used_for_shape = false;
  std::string reason;  // why the frame gave no modelling constraints ("" when used)
  // The person mask reached the image's top edge (ReachesTopEdge): the top of the head may
  // have been out of view.
  bool top_cut = false;
  // The person mask reached the image's left, right or bottom edge (ReachesSideOrBottomEdge): a
  // part of the body (a hand, the feet) may have been out of view.
  bool border_cut = false;
  // Why the depth frame could not be read (missing, truncated, corrupt, of the wrong size or
  // type: the InputError message naming the file); "" when it was read. An unreadable frame is
  // lost (io/frame_loss.h): not tracked (summary.person_found false), its pose and joints
  // interpolated between the tracked frames around it (the nearest one's at either end).
  std::string read_error;
  // The problem of the frame's landmarks entry, which ReadLandmarksFile skipped: the frame was
  // tracked without landmarks; "" otherwise.
  std::string landmarks_error;
  // Wall time of the frame (ms; the last pass): reading and decoding its depth, modelling
  // (AddFrame, and the online Solve), and the whole frame with FitSessionOptions::on_frame
  // (texture and overlay work in `bodies fit`). Tracking's stages: summary's *_ms.
  double read_ms = 0, modeling_ms = 0, total_ms = 0;
};

struct FitResult {
  Eigen::VectorXd shape;
  Eigen::VectorXd start_shape;  // after skeleton scaling (zeros without)
  // Without landmarks: the standing person's top above the floor in frame 0 that scaled the
  // start shape (0 when not measured).
  double start_stature_m = 0;
  std::vector<FitFrame> frames;  // of the last pass
  int passes = 0;
  int frames_used = 0;
  double modeling_ms = 0;  // mean per frame of AddFrame + Solve
  // Mean ms per frame of each tracking stage over the last pass, and the whole fit's wall time.
  double preprocess_ms = 0, ik_ms = 0, correspondences_ms = 0, solve_ms = 0, track_ms = 0;
  double seconds = 0;
  int frames_processed = 0;  // over all passes
  // Offline: the largest weight change of each pass.
  std::vector<double> pass_changes;
  // The floor normal and offset of the first frame (camera frame), when found.
  bool floor_found = false;
  Eigen::Vector3d floor_normal_in_camera{0, -1, 0};
  double floor_offset = 0;
  int frames_top_cut = 0;     // of the last pass (FitFrame::top_cut)
  int frames_unreadable = 0;  // of the last pass (FitFrame::read_error)
  // FitSessionOptions::stop_requested stopped the fit: `frames` holds the frames done (offline,
  // after the first pass: the last complete pass), and the shape is fitted to them.
  bool interrupted = false;
  // What the user should know about the result's reliability (one sentence each): the person
  // cut by the image's top edge in more than kTopCutWarningFraction of the frames, unreadable
  // frames, malformed landmarks entries.
  std::vector<std::string> warnings;
  // Measurements (MeasurementsToJson's names) whose site no frame showed, with the reason
  // (SiteVisibility): reported unavailable, not extrapolated.
  std::map<std::string, std::string> unavailable;
};

inline constexpr double kTopCutWarningFraction = 0.05;

// Whether at least `min_fraction` of the image's width in the top row of `mask` is set: the
// person is cut by the image's top edge, so the top of their head (and their stature) may not
// be seen. A cut head fills some 30 px of the row at 640 wide; a pixel or two of edge bleed
// does not count. A head whose top only reaches the edge still does: the 209 cm subject at
// 2.84 m (eval_shape.sh seed 11_2, head top within about 2 px of the edge) is flagged in 24
// of its first 60 frames.
bool ReachesTopEdge(const Image<std::uint8_t>& mask, double min_fraction = 0.02);
// The same test on the left and right columns (min_fraction of the height) and the bottom row
// (of the width): true when any of the three is reached.
bool ReachesSideOrBottomEdge(const Image<std::uint8_t>& mask, double min_fraction = 0.02);

struct FitSessionOptions {
  FitSettings settings;
  bool use_landmarks = true;
  int max_frames = 0;  // first N frames only (0 = all)
  // Track only (no modelling, no skeleton scaling) with this shape when set (S weights).
  std::optional<Eigen::VectorXd> fixed_shape;
  // Called after every frame, with the tracker still holding that frame's data (non-const:
  // Tracker::OutlineMatches re-extracts the silhouette); for an unreadable frame
  // (FitFrame::read_error) the tracker still holds the frame before.
  std::function<void(int pass, const FitFrame& frame, Tracker& tracker)> on_frame;
  // Polled before every frame: true stops the fit (FitResult::interrupted), e.g. on SIGINT or
  // SIGTERM (core/interrupt.h).
  std::function<bool()> stop_requested;
};

// Throws InputError naming the sequence when it has no frames, when more than
// kMaxUnreadableFramePercent of its frames are unreadable (naming the first), when no frame
// could be tracked well enough to fit the shape, and when stopped before the first frame.
FitResult FitSequence(const BodyModel& model, SequenceReader& reader,
                      const FitSessionOptions& options, const PosePrior* prior = nullptr);

// A live stream's next depth frame (in info's size and depth units), blocking until it is
// there; false when the stream ended.
using DepthStream = std::function<bool(Image<std::uint16_t>& depth)>;

// FitSequence on a live stream (`bodies fit --live`): one online pass over the frames as they
// come (FitSessionOptions::max_frames bounds them, 0: until the stream ends or stop_requested),
// without landmarks and without the sequence's static background (its frames are not known
// ahead); the first frame scales the start shape and is tracked too. `name` stands for the
// folder in messages and frame sources ("NAME frame 7"). InputError for offline mode, and as
// FitSequence when no frame came or none could be tracked.
FitResult FitStream(const BodyModel& model, const SequenceInfo& info, const std::string& name,
                    const DepthStream& stream, const FitSessionOptions& options,
                    const PosePrior* prior = nullptr);

// §3 skeleton scaling: the shape in [0, 1]^S whose rest landmark distances (shoulder-elbow,
// elbow-hand, hip-knee, knee-foot, shoulder and hip widths, neck-torso, head-neck) best match
// `lengths` (metres, same pairs as SkeletonLengthPairs, <= 0 = unknown) in least squares, with
// a small L2 pull to the mean shape. Returns zeros when no pair is known.
std::vector<std::pair<int, int>> SkeletonLengthPairs(const BodyModel& model);
Eigen::VectorXd ShapeFromSkeletonLengths(const BodyModel& model,
                                         const std::vector<double>& lengths);
// The contour matches whose depth-contour pixel lies on the person's outline (a pixel of its
// 8-neighbourhood off the mask, or off the image); the mesh silhouette is the outer outline only,
// and a match to an inner depth edge (an arm in front of the chest) pulls the outline inwards.
void OutlineContourMatches(const Image<std::uint8_t>& mask,
                           std::span<const ContourCorrespondence> matches,
                           std::vector<ContourCorrespondence>* outline);
// The mean skeleton scaled so that the body is stature_m tall, fitted like the skeleton lengths
// (zeros for a stature <= 0).
Eigen::VectorXd ShapeFromStature(const BodyModel& model, double stature_m);
// The median over the landmark frames of each SkeletonLengthPairs distance (-1 where never seen).
std::vector<double> MedianFeatureLengths(const BodyModel& model, const LandmarksFile& landmarks);

}  // namespace bodies
