#include "pipeline/fit_session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "core/error.h"
#include "io/frame_loss.h"
#include "measure/measurements.h"
#include "model/skinning.h"
#include "pipeline/modeler.h"
#include "pipeline/site_visibility.h"
#include "solve/shape_solver.h"
#include "vision/depth_contour.h"
#include "vision/floor_plane.h"
#include "vision/organized_points.h"
#include "vision/person_segmentation.h"
#include "vision/static_background.h"

namespace bodies {
namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// What describes one tracking pass of a fit (the rest accumulates over the passes): offline, the
// last complete pass is kept this way when a later one is interrupted.
void CopyPass(const FitResult& from, FitResult& to) {
  to.frames = from.frames;
  to.frames_used = from.frames_used;
  to.frames_top_cut = from.frames_top_cut;
  to.frames_unreadable = from.frames_unreadable;
  to.preprocess_ms = from.preprocess_ms;
  to.ik_ms = from.ik_ms;
  to.correspondences_ms = from.correspondences_ms;
  to.solve_ms = from.solve_ms;
  to.track_ms = from.track_ms;
}

// Skeleton scaling: Gauss-Newton steps on the landmark distances, and the L2 pull towards the
// mean shape (per squared metre of length error: 1e-3 lets a weight of 1 cost like 3 cm of
// error, so a length the data does not determine stays near the mean). 12 lengths for 14-30
// weights: with 1e-4 the MakeHuman start shapes had opposite pairs both near 1 (gender-female 1
// with gender-male's partner, height-max 1 with height-min 0.58); with 1e-3 none, and the fitted
// errors of two subjects dropped (height -5.8 -> -2.8 cm, chest -5.5 -> -4.7 cm; subject 12
// every girth by 0.3-1 cm).
constexpr int kSkeletonIterations = 5;
constexpr double kSkeletonRegularization = 1e-3;

// §2.7: why a frame gives no modelling constraints. A frame is judged by what the current shape
// explains: the first warmup_frames frames that overlap well are used whatever their depth
// discrepancy (they fit the shape of a subject far from the start shape: loose clothes, a
// heavy body), later ones against max_frame_discrepancy_m or, when the recent used frames
// (median `recent_m`) score higher, against failure_ratio times their median.
std::string RejectionReason(const TrackerSummary& s, const FitOptions& fit, int used,
                            double recent_m, double failure_ratio) {
  if (!s.person_found) return "no person found";
  if (s.overlap < fit.min_frame_overlap) return "overlap below min_frame_overlap";
  if (s.explained < fit.min_frame_explained)
    return "the model explains less of the person than min_frame_explained";
  if (used >= fit.warmup_frames &&
      s.discrepancy_m > std::max(fit.max_frame_discrepancy_m, failure_ratio * recent_m))
    return "depth discrepancy above max_frame_discrepancy_m and the recent frames'";
  if (s.recovery_attempted && !s.recovered) return "tracking failed: " + s.failure_reason;
  return "";
}

// The median of the last `window` values added (0 before the first).
class RecentMedian {
 public:
  explicit RecentMedian(int window) : ring_(static_cast<std::size_t>(std::max(window, 1))) {}
  void Add(double value) { ring_[count_++ % ring_.size()] = value; }
  double Median() {
    const std::size_t n = std::min(count_, ring_.size());
    if (n == 0) return 0;
    sorted_.assign(ring_.begin(), ring_.begin() + static_cast<std::ptrdiff_t>(n));
    std::nth_element(sorted_.begin(), sorted_.begin() + static_cast<std::ptrdiff_t>(n / 2),
                     sorted_.end());
    return sorted_[n / 2];
  }

 private:
  std::vector<double> ring_, sorted_;
  std::size_t count_ = 0;
};

// The static scene behind the person (StaticBackground) from up to kBackgroundSamples frames
// spread evenly over the first `count`; empty for sequences too short to show motion.
constexpr int kBackgroundSamples = 20;
constexpr int kMinBackgroundSamples = 5;
Image<float> SequenceBackground(SequenceReader& reader, int count) {
  const int samples = std::min(count, kBackgroundSamples);
  if (samples < kMinBackgroundSamples) return {};
  const SequenceInfo& info = reader.info();
  StaticBackground background;
  background.Start(info.camera.width, info.camera.height, samples);
  Image<std::uint16_t> depth;
  for (int k = 0; k < samples; ++k) {
    // An unreadable frame is one sample fewer (the main loop reports it).
    try {
      reader.ReadDepth(static_cast<int>((static_cast<long>(k) * count) / samples), depth);
    } catch (const InputError&) {
      continue;
    }
    background.Add(depth, info.depth_scale);
  }
  background.Finish();
  return background.depth_m();
}

// The skeleton lengths (SkeletonLengthPairs) of the model at `shape`, in the rest pose.
std::vector<double> SkeletonLengthsOf(const BodyModel& model, const Eigen::VectorXd& shape) {
  Skinner skinner(model);
  skinner.SetShape(shape);
  skinner.SetPose(Eigen::VectorXd::Zero(model.pose_size()));
  Eigen::VectorXd positions;
  skinner.LandmarkJacobians(positions, nullptr, nullptr);
  std::vector<double> lengths;
  for (const auto& [a, b] : SkeletonLengthPairs(model))
    lengths.push_back((positions.segment<3>(3 * a) - positions.segment<3>(3 * b)).norm());
  return lengths;
}

// The first readable depth frame of the first `count` into `depth`: its index, -1 when none.
int ReadFirstReadableFrame(SequenceReader& reader, int count, Image<std::uint16_t>& depth) {
  for (int f = 0; f < count; ++f) {
    try {
      reader.ReadDepth(f, depth);
      return f;
    } catch (const InputError&) {
    }
  }
  return -1;
}

// The pose and joints of each unreadable frame (FitFrame::read_error): interpolated linearly
// between the tracked frames around it, those of the nearest tracked frame at either end (a
// frame of a turn is some 10 degrees at 30 fps: the angles interpolate like the motion).
void FillLostFrames(std::span<FitFrame> frames) {
  const auto tracked = [&](std::size_t f) { return frames[f].read_error.empty(); };
  const std::size_t n = frames.size();
  for (std::size_t f = 0; f < n; ++f) {
    if (tracked(f)) continue;
    std::size_t before = f, after = f;
    while (before > 0 && !tracked(before)) --before;
    while (after < n && !tracked(after)) ++after;
    const bool has_before = tracked(before), has_after = after < n;
    if (!has_before && !has_after) return;  // nothing tracked (FitSequence refuses this)
    const FitFrame& a = has_before ? frames[before] : frames[after];
    const FitFrame& b = has_after ? frames[after] : frames[before];
    const double t = has_before && has_after
                         ? static_cast<double>(f - before) / static_cast<double>(after - before)
                         : 0.0;
    frames[f].pose = (1 - t) * a.pose + t * b.pose;
    frames[f].joints_camera.resize(a.joints_camera.size());
    for (std::size_t j = 0; j < a.joints_camera.size(); ++j)
      frames[f].joints_camera[j] = (1 - t) * a.joints_camera[j] + t * b.joints_camera[j];
  }
}

// "N of M frames ..." warnings: the first few problems, joined (one line).
constexpr std::size_t kProblemsListed = 3;
std::string ListProblems(const std::vector<std::string>& problems) {
  std::string text;
  for (std::size_t k = 0; k < std::min(problems.size(), kProblemsListed); ++k)
    text += (k > 0 ? "; " : "") + problems[k];
  if (problems.size() > kProblemsListed) text += "; ...";
  return text;
}

}  // namespace

void OutlineContourMatches(const Image<std::uint8_t>& mask,
                           std::span<const ContourCorrespondence> matches,
                           std::vector<ContourCorrespondence>* outline) {
  outline->clear();
  for (const ContourCorrespondence& c : matches) {
    const int x = static_cast<int>(std::lround(c.pixel.x()));
    const int y = static_cast<int>(std::lround(c.pixel.y()));
    if (OnMaskOutline(mask, x, y)) outline->push_back(c);
  }
}

Eigen::VectorXd ShapeFromStature(const BodyModel& model, double stature_m) {
  const double mean_height =
      MeasureBody(model, Eigen::VectorXd::Zero(model.num_shapes())).height_cm / 100;
  if (!(stature_m > 0) || !(mean_height > 0)) return Eigen::VectorXd::Zero(model.num_shapes());
  std::vector<double> lengths = SkeletonLengthsOf(model, Eigen::VectorXd::Zero(model.num_shapes()));
  for (double& length : lengths) length *= stature_m / mean_height;
  return ShapeFromSkeletonLengths(model, lengths);
}

std::vector<std::pair<int, int>> SkeletonLengthPairs(const BodyModel& model) {
  static const char* const kPairs[][2] = {
      {"left_shoulder", "left_elbow"},
      {"left_elbow", "left_hand"},
      {"right_shoulder", "right_elbow"},
      {"right_elbow", "right_hand"},
      {"left_hip", "left_knee"},
      {"left_knee", "left_foot"},
      {"right_hip", "right_knee"},
      {"right_knee", "right_foot"},
      {"left_shoulder", "right_shoulder"},
      {"left_hip", "right_hip"},
      {"neck", "torso"},
      {"head", "neck"},
  };
  std::vector<std::pair<int, int>> pairs;
  for (const auto& pair : kPairs) {
    const int a = model.FindLandmark(pair[0]);
    const int b = model.FindLandmark(pair[1]);
    if (a >= 0 && b >= 0) pairs.emplace_back(a, b);
  }
  return pairs;
}

std::vector<double> MedianFeatureLengths(const BodyModel& model, const LandmarksFile& landmarks) {
  const std::vector<std::pair<int, int>> pairs = SkeletonLengthPairs(model);
  std::vector<double> medians(pairs.size(), -1.0);
  std::vector<double> lengths;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const int a = landmarks.FindJoint(model.landmarks[pairs[p].first].name);
    const int b = landmarks.FindJoint(model.landmarks[pairs[p].second].name);
    if (a < 0 || b < 0) continue;
    lengths.clear();
    for (const LandmarksFrame& frame : landmarks.frames) {
      const auto& pa = frame.positions[a];
      const auto& pb = frame.positions[b];
      if (!pa || !pb || frame.confidence[a] <= 0 || frame.confidence[b] <= 0) continue;
      lengths.push_back((*pa - *pb).norm());
    }
    if (lengths.empty()) continue;
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    medians[p] = lengths[lengths.size() / 2];
  }
  return medians;
}

Eigen::VectorXd ShapeFromSkeletonLengths(const BodyModel& model,
                                         const std::vector<double>& lengths) {
  const std::vector<std::pair<int, int>> pairs = SkeletonLengthPairs(model);
  BODIES_CHECK(lengths.size() == pairs.size(), "one length per skeleton pair");
  const int shapes = model.num_shapes();
  Eigen::VectorXd shape = Eigen::VectorXd::Zero(shapes);
  if (std::none_of(lengths.begin(), lengths.end(), [](double l) { return l > 0; })) return shape;
  Skinner skinner(model);
  ShapeSolverOptions solver_options;
  solver_options.regularization = ShapeRegularization::kL2;
  solver_options.method = ShapeSolverMethod::kProjectedSor;
  solver_options.regularization_weight = kSkeletonRegularization;
  ShapeSolver solver(solver_options);
  Eigen::VectorXd positions;
  JacobianMatrix d_shape;
  for (int iteration = 0; iteration < kSkeletonIterations; ++iteration) {
    skinner.SetShape(shape);
    skinner.SetPose(Eigen::VectorXd::Zero(model.pose_size()));
    skinner.LandmarkJacobians(positions, nullptr, &d_shape);
    ShapeQuadratic quadratic;
    quadratic.A = Eigen::MatrixXd::Zero(shapes, shapes);
    quadratic.r = Eigen::VectorXd::Zero(shapes);
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      if (lengths[p] <= 0) continue;
      const int a = pairs[p].first;
      const int b = pairs[p].second;
      const Eigen::Vector3d span = positions.segment<3>(3 * a) - positions.segment<3>(3 * b);
      const double distance = span.norm();
      if (distance <= 0) continue;
      const Eigen::RowVectorXd row = (span / distance).transpose() *
                                     (d_shape.middleRows<3>(3 * a) - d_shape.middleRows<3>(3 * b));
      // Residual distance(s) - length ~ row s - y, y = length - distance + row shape.
      const double y = lengths[p] - distance + row.dot(shape);
      quadratic.A += row.transpose() * row;
      quadratic.r += row.transpose() * y;
      quadratic.c += y * y;
    }
    solver.Solve(quadratic, shape);
  }
  return shape;
}

namespace {

// Where the fit's frames come from: a sequence on disk (any frame, any number of passes) or a
// live stream (each frame once, in order; FitStream).
struct FrameInput {
  const SequenceInfo& info;
  std::string folder;          // the sequence folder, or the stream's name
  SequenceReader* reader;      // null for a stream
  const DepthStream* stream;   // null for a sequence
  Image<std::uint16_t> first;  // a stream's first frame, read ahead for the start shape
  bool first_pending = false;

  // Frame f into `depth`; false when a stream ended. InputError for an unreadable frame.
  bool Read(int f, Image<std::uint16_t>& depth) {
    if (reader != nullptr) {
      reader->ReadDepth(f, depth);
      return true;
    }
    if (first_pending) {
      first_pending = false;
      std::swap(depth, first);
      return true;
    }
    return (*stream)(depth);
  }
  std::string Source(int f) const {
    return reader != nullptr ? FramePath(folder, info.depth_pattern, f)
                             : folder + " frame " + std::to_string(f);
  }
};

FitResult FitFrames(const BodyModel& model, FrameInput& input, int count,
                    const FitSessionOptions& options, const PosePrior* prior);

}  // namespace

FitResult FitSequence(const BodyModel& model, SequenceReader& reader,
                      const FitSessionOptions& options, const PosePrior* prior) {
  const int count = options.max_frames > 0 ? std::min(options.max_frames, reader.num_frames())
                                           : reader.num_frames();
  if (count == 0) ThrowInputError(reader.folder(), "the sequence has no frames");
  FrameInput input{reader.info(), reader.folder(), &reader, nullptr, {}, false};
  return FitFrames(model, input, count, options, prior);
}

FitResult FitStream(const BodyModel& model, const SequenceInfo& info, const std::string& name,
                    const DepthStream& stream, const FitSessionOptions& options,
                    const PosePrior* prior) {
  if (options.settings.fit.mode == FitMode::kOffline && !options.fixed_shape)
    ThrowInputError(name, "a live stream is fitted online only (no second pass over it)");
  FrameInput input{info, name, nullptr, &stream, {}, false};
  const int count = options.max_frames > 0 ? options.max_frames : std::numeric_limits<int>::max();
  return FitFrames(model, input, count, options, prior);
}

namespace {

FitResult FitFrames(const BodyModel& model, FrameInput& input, int count,
                    const FitSessionOptions& options, const PosePrior* prior) {
  const FitSettings& settings = options.settings;
  settings.Check();
  const FitOptions& fit = settings.fit;
  const SequenceInfo& info = input.info;
  SequenceReader* reader = input.reader;
  const bool landmarks = reader != nullptr && options.use_landmarks && info.has_landmarks();
  const Clock::time_point start = Clock::now();

  FitResult result;
  result.start_shape = Eigen::VectorXd::Zero(model.num_shapes());
  // Without landmarks the person is found with what moves over the sequence, too (a stream's
  // frames are not known ahead: none).
  const Image<float> background =
      landmarks || reader == nullptr ? Image<float>() : SequenceBackground(*reader, count);
  // The mean shape until the start shape is known (the person search below uses it).
  Tracker tracker(model, Eigen::VectorXd(), settings.tracker, prior);
  tracker.SetBackground(background);
  const bool track_only = options.fixed_shape.has_value();
  if (track_only) {
    BODIES_CHECK(options.fixed_shape->size() == model.num_shapes(), "fixed shape of wrong size");
    result.start_shape = *options.fixed_shape;
  } else if (landmarks && fit.skeleton_scaling) {
    result.start_shape =
        ShapeFromSkeletonLengths(model, MedianFeatureLengths(model, reader->landmarks()));
  } else if (fit.skeleton_scaling) {
    // Without landmarks the bones are unknown, but the first frame shows the person standing:
    // the mean skeleton scaled to the top of their blob above the floor. Tracking a 2.1 m person
    // with the 1.7 m mean shape failed on every frame.
    Image<std::uint16_t>& first = input.first;
    int first_index = -1;
    if (reader != nullptr) {
      first_index = ReadFirstReadableFrame(*reader, count, first);
    } else if ((*input.stream)(first)) {
      first_index = 0;  // and tracked as frame 0 (FrameInput::Read)
      input.first_pending = true;
    }
    if (first_index >= 0) {
      result.start_stature_m =
          tracker.FindPerson(first, info.depth_scale, info.camera, input.Source(first_index))
              .stature_m;
    }
    if (result.start_stature_m > 0)
      result.start_shape = ShapeFromStature(model, result.start_stature_m);
  }
  ModelerOptions modeler_options = settings.modeler;
  const bool offline = fit.mode == FitMode::kOffline && !track_only;
  if (offline) modeler_options.accumulation.temporal_decay = 1.0;
  Modeler modeler(model, modeler_options);
  modeler.SetShape(result.start_shape);
  Eigen::VectorXd shape = result.start_shape;
  tracker.SetShape(shape);

  Image<std::uint16_t> depth;
  Eigen::VectorXd joints;
  Eigen::VectorXd posed;
  // Which measurement sites the frames show, on the start shape's body (a site's vertices hardly
  // change with the shape).
  SiteVisibility sites(model, result.start_shape, MeasureBody(model, result.start_shape));
  std::vector<ContourCorrespondence> outline_matches;
  // The landmarks entries ReadLandmarksFile skipped, by frame: those frames have no features.
  std::map<int, std::string> landmarks_errors;
  if (landmarks) {
    for (const SkippedLandmarksFrame& skipped : reader->landmarks().skipped)
      if (skipped.index >= 0) landmarks_errors.emplace(skipped.index, skipped.problem);
  }
  const int passes = offline ? fit.offline_passes : 1;
  double modeling_ms = 0;
  bool floor_taken = false;
  FitResult completed;  // offline: the last complete pass, kept when a later one is interrupted
  std::vector<std::string> read_errors, completed_read_errors;
  bool stream_ended = false;  // a stream sent its last frame
  for (int pass = 0; pass < passes; ++pass) {
    tracker.StartSequence();
    tracker.SetShape(shape);
    modeler.Reset();
    // Grown frame by frame: a stream's count is only a bound.
    result.frames.clear();
    RecentMedian used_discrepancies(settings.tracker.discrepancy_window);
    result.frames_used = 0;
    result.frames_top_cut = 0;
    result.frames_unreadable = 0;
    read_errors.clear();
    result.preprocess_ms = result.ik_ms = result.correspondences_ms = result.solve_ms =
        result.track_ms = 0;
    int done = 0;  // frames of this pass done (all, unless interrupted)
    for (int f = 0; f < count; ++f, done = f) {
      if (options.stop_requested && options.stop_requested()) {
        result.interrupted = true;
        break;
      }
      const Clock::time_point frame_start = Clock::now();
      FitFrame& frame = result.frames.emplace_back();
      frame.index = f;
      try {
        if (!input.Read(f, depth)) {
          result.frames.pop_back();
          stream_ended = true;
          break;
        }
        frame.read_ms = MillisecondsSince(frame_start);
      } catch (const InputError& e) {
        // A lost frame (io/frame_loss.h).
        frame.read_ms = MillisecondsSince(frame_start);
        frame.read_error = e.what();
        read_errors.push_back(frame.read_error);
        if (TooManyUnreadableFrames(++result.frames_unreadable, count)) {
          ThrowInputError(input.folder, "more than " + std::to_string(kMaxUnreadableFramePercent) +
                                            " % of the " + std::to_string(count) +
                                            " frames are unreadable (" +
                                            std::to_string(result.frames_unreadable) +
                                            " so far): " + ListProblems(read_errors));
        }
        frame.summary.person_found = false;
        frame.reason = "unreadable frame";  // its pose: FillLostFrames, after the pass
        ++result.frames_processed;
        if (options.on_frame) options.on_frame(pass, frame, tracker);
        frame.total_ms = MillisecondsSince(frame_start);
        continue;
      }
      const std::string source = input.Source(f);
      FeatureObservations features;
      if (landmarks) features = FeaturesOfFrame(model, reader->landmarks(), f);
      if (const auto it = landmarks_errors.find(f); it != landmarks_errors.end())
        frame.landmarks_error = it->second;
      frame.pose = tracker.TrackNext(depth, info.depth_scale, info.camera,
                                     landmarks ? &features : nullptr, source);
      frame.summary = tracker.summary();
      frame.top_cut = frame.summary.person_found && ReachesTopEdge(tracker.person_mask());
      if (frame.summary.person_found && !sites.AllSeen()) {
        tracker.skinner().PoseVertices(posed);
        sites.AddFrame(posed, info.camera);
      }
      result.frames_top_cut += frame.top_cut;
      frame.border_cut = ReachesSideOrBottomEdge(tracker.person_mask());
      tracker.skinner().LandmarkJacobians(joints, nullptr, nullptr);
      frame.joints_camera.resize(model.landmarks.size());
      for (std::size_t j = 0; j < frame.joints_camera.size(); ++j)
        frame.joints_camera[j] = joints.segment<3>(3 * static_cast<int>(j));
      // The floor of the first frame read.
      if (pass == 0 && !floor_taken) {
        floor_taken = true;
        if (tracker.floor().found()) {
          result.floor_found = true;
          result.floor_normal_in_camera = tracker.floor().normal_in_camera.cast<double>();
          result.floor_offset = tracker.floor().offset;
        }
      }

      // --- modelling (§2.7): the frame's constraints at the shape it was tracked with ---
      const Clock::time_point modeling_start = Clock::now();
      frame.reason = !track_only ? RejectionReason(frame.summary, fit, result.frames_used,
                                                   used_discrepancies.Median(),
                                                   settings.tracker.failure_discrepancy_ratio)
                     : frame.summary.person_found ? "track only"
                                                  : "no person found";
      if (frame.reason.empty()) {
        std::span<const ContourCorrespondence> contour = tracker.contour_matches();
        if (fit.outline_contour_only) {
          if (fit.outline_rematch)
            tracker.OutlineMatches(&outline_matches);
          else
            OutlineContourMatches(tracker.person_mask(), contour, &outline_matches);
          contour = outline_matches;
        }
        frame.used_for_shape = modeler.AddFrame(tracker.skinner(), tracker.surface_matches(),
                                                contour, tracker.camera());
        if (!frame.used_for_shape) frame.reason = "no usable modelling constraints";
      }
      if (frame.used_for_shape) {
        ++result.frames_used;
        used_discrepancies.Add(frame.summary.discrepancy_m);
      }
      if (!offline && frame.used_for_shape && modeler.num_frames() >= fit.warmup_frames) {
        shape = modeler.Solve();
        tracker.SetShape(shape);
      }
      frame.modeling_ms = MillisecondsSince(modeling_start);
      modeling_ms += frame.modeling_ms;

      const TrackerSummary& s = frame.summary;
      result.preprocess_ms += s.preprocess_ms;
      result.ik_ms += s.ik_ms;
      result.correspondences_ms += s.correspondences_ms;
      result.solve_ms += s.solve_ms;
      result.track_ms += s.total_ms;
      ++result.frames_processed;
      if (options.on_frame) options.on_frame(pass, frame, tracker);
      frame.total_ms = MillisecondsSince(frame_start);
    }
    FillLostFrames(std::span<FitFrame>(result.frames.data(), static_cast<std::size_t>(done)));
    if (result.interrupted) {
      if (pass > 0) {
        // The last complete pass (tracked with the shape before its solve, as a finished fit).
        CopyPass(completed, result);
        read_errors = completed_read_errors;
      } else {
        if (done == result.frames_unreadable)
          ThrowInputError(input.folder, "interrupted before a frame was tracked: nothing written");
        result.frames.resize(static_cast<std::size_t>(done));
        result.passes = 1;
        if (offline && modeler.num_frames() > 0) shape = modeler.Solve();
      }
      break;
    }
    result.passes = pass + 1;
    if (stream_ended && done == result.frames_unreadable)
      ThrowInputError(input.folder,
                      done == 0 ? "the stream sent no frame" : "the stream sent no readable frame");
    if (!offline || stream_ended) break;
    CopyPass(result, completed);
    completed_read_errors = read_errors;
    const Clock::time_point modeling_start = Clock::now();
    const Eigen::VectorXd previous = shape;
    if (modeler.num_frames() > 0) shape = modeler.Solve();
    modeling_ms += MillisecondsSince(modeling_start);
    const double change = (shape - previous).cwiseAbs().maxCoeff();
    result.pass_changes.push_back(change);
    if (change <= fit.shape_tolerance) break;
  }
  if (result.frames_used == 0 && !track_only)
    ThrowInputError(input.folder, "no frame could be tracked well enough to fit the shape");
  // Online, the tracked shape followed the last ~1 / (1 - gamma) frames; the shape reported is
  // the one every used frame supports (FitOptions::final_shape_from_all_frames).
  if (!offline && !track_only && fit.final_shape_from_all_frames && modeler.num_frames() > 0)
    shape = modeler.SolveOverAllFrames();
  result.shape = shape;
  for (const char* name : {"upper_arm", "thigh", "chest", "waist", "hips", "height"}) {
    const std::string reason = sites.UnavailableReason(name);
    if (!reason.empty()) result.unavailable[name] = reason;
  }
  const int frames = static_cast<int>(result.frames.size());  // count, or those done
  if (result.frames_unreadable > 0) {
    result.warnings.push_back(std::to_string(result.frames_unreadable) + " of " +
                              std::to_string(frames) +
                              " frames could not be read and are lost (their pose interpolated "
                              "from the frames around them): " +
                              ListProblems(read_errors));
  }
  if (landmarks && !reader->landmarks().skipped.empty()) {
    std::vector<std::string> problems;
    for (const SkippedLandmarksFrame& skipped : reader->landmarks().skipped)
      problems.push_back(skipped.problem);
    result.warnings.push_back(std::to_string(problems.size()) +
                              " malformed frame entries in the landmarks file were skipped (those "
                              "frames are tracked without landmarks): " +
                              ListProblems(problems));
  }
  if (result.frames_top_cut > kTopCutWarningFraction * frames) {
    char text[256];
    std::snprintf(text, sizeof(text),
                  "the person reaches the top edge of the image in %d of %d frames: the top of "
                  "the head may be out of view and the stature too short (step back from the "
                  "camera)",
                  result.frames_top_cut, frames);
    result.warnings.emplace_back(text);
  }
  const int tracked = std::max(frames - result.frames_unreadable, 1);
  for (double* stage : {&result.preprocess_ms, &result.ik_ms, &result.correspondences_ms,
                        &result.solve_ms, &result.track_ms})
    *stage /= tracked;
  result.modeling_ms = modeling_ms / result.frames_processed;
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

// Whether at least min_fraction of the `length` pixels from (x0, y0) in steps (dx, dy) are set
// (and at least one).
bool EdgeReached(const Image<std::uint8_t>& mask, int x0, int y0, int dx, int dy, int length,
                 double min_fraction) {
  int set = 0;
  for (int k = 0; k < length; ++k) set += mask(x0 + k * dx, y0 + k * dy) != 0;
  return set > 0 && set >= min_fraction * length;
}

}  // namespace

bool ReachesTopEdge(const Image<std::uint8_t>& mask, double min_fraction) {
  if (mask.height() == 0) return false;
  return EdgeReached(mask, 0, 0, 1, 0, mask.width(), min_fraction);
}

bool ReachesSideOrBottomEdge(const Image<std::uint8_t>& mask, double min_fraction) {
  const int w = mask.width();
  const int h = mask.height();
  if (w == 0 || h == 0) return false;
  return EdgeReached(mask, 0, 0, 0, 1, h, min_fraction) ||
         EdgeReached(mask, w - 1, 0, 0, 1, h, min_fraction) ||
         EdgeReached(mask, 0, h - 1, 1, 0, w, min_fraction);
}

}  // namespace bodies
