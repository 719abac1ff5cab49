// The tracker on real depth frames (../shared/realdepth, its README describes the data):
//  - skeltrack_upperbody: 12 independent Kinect v1 captures of a man's upper body (640x480 mm,
//    background removed), each started seedlessly and tracked by a few TrackFrame calls, with
//    fx = fy = 570.3 and 525, once from the tracker's InitialPose as it is and once with the
//    model moved down so that its crown meets the person's (InitialPose centres a whole body on
//    an upper body's blob: the model's crown starts ~0.3 m above the person's);
//  - msr_action3d_a01_s01_e01: 54 frames (160x240 crop, units and intrinsics not stated) of a
//    high arm wave with a 3D skeleton: the camera fitted to the skeleton (io/realdepth.h), then
//    TrackNext over the sequence with the skeleton as features and without, and the 3D distance
//    of our joints to the skeleton's.
// Prints per frame: overlap, depth discrepancy, mask pixels, contour correspondences; writes the
// Fig. 10 contour overlays of the final poses into OUT_DIR.
//   build/bench/realdepth_eval [OUT_DIR=/tmp/realdepth_overlays] [SHARED_DIR]
// Not a timed benchmark and not a test: a report for a person (the test is
// pipeline/realdepth_tracking_test.cc).

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/realdepth.h"
#include "model/default_model.h"
#include "pipeline/tracker.h"
#include "sim/rasterizer.h"
#include "vision/contour_overlay.h"
#include "vision/mesh_silhouette.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

constexpr int kSkeltrackWidth = 640;
constexpr int kSkeltrackHeight = 480;
constexpr double kSkeltrackDepthScale = 0.001;  // millimetres
constexpr int kSkeltrackTrackCalls = 4;         // TrackFrame calls per capture
constexpr int kMsrFrames = 54;
// An upper body (head to hips) is about 0.8 m tall: below SegmentationOptions' 1.0 m standing
// person minimum.
constexpr float kUpperBodyMinHeightM = 0.5f;
// At 160x240 a third of the person's pixels are within a few pixels of its outline, where the
// truncated error dominates: a good MSR frame scores 4.3-4.5 cm, not the 2-2.5 cm of a 640x480
// Kinect frame that TrackerOptions::max_discrepancy_m (4.5 cm) was tuned on; at 4.5 cm half the
// frames were "failures" and a recovery hypothesis (the mirrored features) turned the body round.
constexpr double kMsrMaxDiscrepancyM = 0.06;

// The background is removed from these frames, so there is no floor; left on, RANSAC fits a
// "floor" to raised forearms or shoulders (4 of the 12 Skeltrack captures), the seedless start
// then measures the person's height from it and finds no standing person. More inliers than
// the frame has pixels turns the floor off.
void DisableFloor(const PinholeCamera& camera, TrackerOptions& options) {
  options.floor.min_inliers = camera.width * camera.height + 1;
}

// The final pose's render and silhouette (the tracker's silhouette() is the last outer
// iteration's, one solve before the final pose) and its landmarks.
class PoseView {
 public:
  explicit PoseView(const BodyModel& model) : model_(model), skinner_(model) {}
  void Set(const Eigen::VectorXd& pose, const PinholeCamera& camera) {
    skinner_.SetPose(pose);
    skinner_.PoseVertices(posed_);
    skinner_.LandmarkJacobians(landmarks_, nullptr, nullptr);
    MeshView view;
    view.vertices = std::span<const double>(posed_.data(), static_cast<std::size_t>(posed_.size()));
    view.triangles = model_.triangles;
    rasterizer_.Render(camera, Eigen::Isometry3d::Identity(), std::span<const MeshView>(&view, 1),
                       render_);
    extractor_.Extract(render_.triangle_id, render_.barycentric, model_.triangles, &silhouette_);
  }
  Eigen::Vector3d Landmark(const std::string& name) const {
    const int j = model_.FindLandmark(name);
    BODIES_CHECK(j >= 0, "unknown landmark " + name);
    return landmarks_.segment<3>(3 * j);
  }
  const std::vector<SilhouetteVertex>& silhouette() const { return silhouette_; }
  // The converse of TrackerSummary::overlap: the fraction of the person mask the render covers
  // (a model that covers half the person still has overlap 1).
  double Coverage(const Image<std::uint8_t>& mask) const {
    int person = 0;
    int covered = 0;
    for (int y = 0; y < mask.height(); ++y) {
      for (int x = 0; x < mask.width(); ++x) {
        if (mask(x, y) == 0) continue;
        ++person;
        if (render_.triangle_id(x, y) >= 0) ++covered;
      }
    }
    return person > 0 ? static_cast<double>(covered) / person : 0.0;
  }
  // Highest posed vertex along -y (camera up without a floor).
  double TopY() const {
    double top = posed_[1];
    for (int i = 0; i < model_.num_vertices(); ++i) top = std::min(top, posed_[3 * i + 1]);
    return top;
  }

 private:
  const BodyModel& model_;
  Skinner skinner_;
  Eigen::VectorXd posed_;
  Eigen::VectorXd landmarks_;
  Rasterizer rasterizer_;
  RenderBuffers render_;
  MeshSilhouetteExtractor extractor_;
  std::vector<SilhouetteVertex> silhouette_;
};

void WriteOverlay(const std::string& path, const Tracker& tracker, const PoseView& view) {
  WriteOverlayPng(path, RenderContourOverlay(tracker.points().depth_m(), tracker.depth_contour(),
                                             view.silhouette()));
}

// Topmost point of the person mask along -y (metres, camera frame).
double MaskTopY(const Tracker& tracker) {
  double top = 0;
  bool any = false;
  const Image<std::uint8_t>& mask = tracker.person_mask();
  for (int y = 0; y < mask.height(); ++y) {
    for (int x = 0; x < mask.width(); ++x) {
      if (mask(x, y) == 0) continue;
      const double py = tracker.points().points()(x, y).y();
      top = any ? std::min(top, py) : py;
      any = true;
    }
  }
  return top;
}

// How far each foot is below its hip along the camera's down (+y): about a leg's length (0.8 m)
// when the legs hang as in the rest pose, near 0 when they were pulled up into the torso.
double LegDrop(const PoseView& view, const char* side) {
  const std::string s(side);
  return view.Landmark(s + "_foot").y() - view.Landmark(s + "_hip").y();
}

void PrintSummaryRow(const char* label, const TrackerSummary& s, double coverage) {
  std::printf(
      "%-28s overlap %.3f  coverage %.3f  discrepancy %.4f m  mask %6d px  contour %4d  "
      "surface %5d%s\n",
      label, s.overlap, coverage, s.discrepancy_m, s.mask_pixels, s.contour_correspondences,
      s.surface_correspondences, s.recovery_attempted ? "  (recovery)" : "");
}

void RunSkeltrack(const BodyModel& model, const std::string& folder, const std::string& out_dir,
                  bool top_align) {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(folder)) files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  Image<std::uint16_t> depth;
  PoseView view(model);
  std::printf("\n== skeltrack_upperbody (%s start) ==\n", top_align ? "top-aligned" : "tracker");
  for (const double focal : {570.3, 525.0}) {
    PinholeCamera camera;
    camera.width = kSkeltrackWidth;
    camera.height = kSkeltrackHeight;
    camera.fx = camera.fy = focal;
    double sum_overlap = 0;
    double sum_discrepancy = 0;
    double sum_coverage = 0;
    int tracked = 0;
    for (const std::string& path : files) {
      ReadRawDepth16(path, kSkeltrackWidth, kSkeltrackHeight, depth);
      TrackerOptions options;
      options.segmentation.min_person_height_m = kUpperBodyMinHeightM;
      DisableFloor(camera, options);
      Tracker tracker(model, Eigen::VectorXd(), options);
      const std::string name = fs::path(path).filename().string();
      Eigen::VectorXd pose;
      try {
        pose = tracker.InitialPose(depth, kSkeltrackDepthScale, camera, nullptr, path);
      } catch (const InputError& e) {
        std::printf("%s f=%.1f: no start (floor %s): %s\n", name.c_str(), focal,
                    tracker.floor().found() ? "found" : "none", e.what());
        continue;
      }
      view.Set(pose, camera);
      const double start_gap = view.TopY() - MaskTopY(tracker);
      if (top_align) pose[1] -= start_gap;  // the model's crown on the person's crown
      for (int k = 0; k < kSkeltrackTrackCalls; ++k)
        pose = tracker.TrackFrame(depth, kSkeltrackDepthScale, camera, nullptr, pose, false, path);
      view.Set(pose, camera);
      const TrackerSummary& s = tracker.summary();
      char label[96];
      std::snprintf(label, sizeof(label), "%s f=%.1f", name.c_str(), focal);
      PrintSummaryRow(label, s, view.Coverage(tracker.person_mask()));
      std::printf("%-28s start crown gap %.3f m, leg drop L %.2f R %.2f m, head (%.2f %.2f %.2f)\n",
                  "", start_gap, LegDrop(view, "left"), LegDrop(view, "right"),
                  view.Landmark("head").x(), view.Landmark("head").y(), view.Landmark("head").z());
      sum_overlap += s.overlap;
      sum_discrepancy += s.discrepancy_m;
      sum_coverage += view.Coverage(tracker.person_mask());
      ++tracked;
      char file[160];
      std::snprintf(file, sizeof(file), "/skeltrack_%s_f%.0f%s.png", name.c_str(), focal,
                    top_align ? "" : "_plain");
      WriteOverlay(out_dir + file, tracker, view);
    }
    if (tracked > 0)
      std::printf("f=%.1f: mean overlap %.3f, coverage %.3f, discrepancy %.4f m over %d captures\n",
                  focal, sum_overlap / tracked, sum_coverage / tracked, sum_discrepancy / tracked,
                  tracked);
  }
}

void RunMsr(const BodyModel& model, const std::string& folder, const std::string& out_dir) {
  std::vector<Image<std::uint16_t>> depth(kMsrFrames);
  for (int f = 0; f < kMsrFrames; ++f) {
    char name[32];
    std::snprintf(name, sizeof(name), "/depth/%03d.png", f + 1);
    ReadDepthPng16(folder + name, depth[static_cast<std::size_t>(f)]);
  }
  const std::string skeleton_path = folder + "/a01_s01_e01_skeleton3D.txt";
  const SkeletonSequence skeleton = ReadMsrSkeleton(skeleton_path);
  const SkeletonCameraFit fit = FitCameraToSkeleton(depth, skeleton, skeleton_path);
  std::printf(
      "\n== msr_action3d_a01_s01_e01 ==\ncamera fit: %dx%d f=%.1f cx=%.1f cy=%.1f "
      "mirror_x=%d (joints on person %.3f unmirrored, %.3f mirrored) swap_sides=%d "
      "depth_scale=%.5f m/unit (%d frames)\n",
      fit.camera.width, fit.camera.height, fit.camera.fx, fit.camera.cx, fit.camera.cy,
      fit.mirror_x, fit.joints_on_person_unmirrored, fit.joints_on_person_mirrored, fit.swap_sides,
      fit.depth_scale, fit.frames_used);

  // Per tracker joint (model.landmarks order), the skeleton joint standing for it.
  std::vector<int> msr_of(model.landmarks.size(), -1);
  for (std::size_t j = 0; j < model.landmarks.size(); ++j) {
    std::string name = model.landmarks[j].name;
    if (fit.swap_sides) {
      if (name.rfind("left_", 0) == 0)
        name = "right_" + name.substr(5);
      else if (name.rfind("right_", 0) == 0)
        name = "left_" + name.substr(6);
    }
    msr_of[j] = MsrJointForTrackerJoint(name);
  }
  const std::vector<std::string> compared = {
      "head",       "left_shoulder", "right_shoulder", "left_elbow", "right_elbow",
      "left_hand",  "right_hand",    "left_hip",       "right_hip",  "left_knee",
      "right_knee", "left_foot",     "right_foot"};
  PoseView view(model);
  for (const bool use_features : {true, false}) {
    std::printf("-- TrackNext %s the skeleton as features --\n", use_features ? "with" : "without");
    TrackerOptions options;
    options.max_discrepancy_m = kMsrMaxDiscrepancyM;
    DisableFloor(fit.camera, options);
    Tracker tracker(model, Eigen::VectorXd(), options);
    std::vector<double> error_sum(compared.size(), 0.0);
    double sum_overlap = 0;
    int recoveries = 0;
    FeatureObservations features;
    for (int f = 0; f < kMsrFrames; ++f) {
      const std::vector<SkeletonJoint>& joints = skeleton.frames[static_cast<std::size_t>(f)];
      features.positions_in_camera.assign(model.landmarks.size(), std::nullopt);
      features.confidence.assign(model.landmarks.size(), 0.0);
      for (std::size_t j = 0; j < model.landmarks.size(); ++j) {
        const SkeletonJoint& joint = joints[static_cast<std::size_t>(msr_of[j])];
        features.positions_in_camera[j] = SkeletonToCamera(joint.position, fit.mirror_x);
        features.confidence[j] = joint.confidence;
      }
      const std::string source = folder + "/depth/" + std::to_string(f + 1);
      Eigen::VectorXd pose;
      try {
        pose = tracker.TrackNext(depth[static_cast<std::size_t>(f)], fit.depth_scale, fit.camera,
                                 use_features ? &features : nullptr, source);
      } catch (const InputError& e) {
        std::printf("frame %2d: %s\n", f + 1, e.what());
        break;
      }
      view.Set(pose, fit.camera);
      const TrackerSummary& s = tracker.summary();
      sum_overlap += s.overlap;
      recoveries += s.recovery_attempted ? 1 : 0;
      double head_error = 0;
      double hand_error = 0;
      for (std::size_t c = 0; c < compared.size(); ++c) {
        const int j = model.FindLandmark(compared[c]);
        const double error = (view.Landmark(compared[c]) -
                              *features.positions_in_camera[static_cast<std::size_t>(j)])
                                 .norm();
        error_sum[c] += error;
        if (compared[c] == "head") head_error = error;
        if (compared[c] == "right_hand" || compared[c] == "left_hand")
          hand_error = std::max(hand_error, error);
      }
      char label[64];
      std::snprintf(label, sizeof(label), "frame %2d", f + 1);
      PrintSummaryRow(label, s, view.Coverage(tracker.person_mask()));
      std::printf("%-28s head %.3f m, worse hand %.3f m\n", "", head_error, hand_error);
      char file[96];
      std::snprintf(file, sizeof(file), "/msr_%s_%03d.png", use_features ? "features" : "depth",
                    f + 1);
      WriteOverlay(out_dir + file, tracker, view);
    }
    std::printf("mean overlap %.3f, %d recoveries; mean 3D distance to the skeleton (m):\n",
                sum_overlap / kMsrFrames, recoveries);
    for (std::size_t c = 0; c < compared.size(); ++c)
      std::printf("  %-15s %.3f\n", compared[c].c_str(), error_sum[c] / kMsrFrames);
  }
}

int Run(int argc, char** argv) {
  const std::string out_dir = argc > 1 ? argv[1] : "/tmp/realdepth_overlays";
  const char* env = std::getenv("BODIES_SHARED_DIR");
  const std::string shared = argc > 2 ? argv[2] : (env ? env : BODIES_DEFAULT_SHARED_DIR);
  const std::string realdepth = shared + "/realdepth";
  if (!fs::is_directory(realdepth)) {
    std::fprintf(stderr, "%s: missing (shared data from outside the project)\n", realdepth.c_str());
    return 2;
  }
  fs::create_directories(out_dir);
  const BodyModel& model = DefaultBodyModel();
  RunSkeltrack(model, realdepth + "/skeltrack_upperbody", out_dir, /*top_align=*/false);
  RunSkeltrack(model, realdepth + "/skeltrack_upperbody", out_dir, /*top_align=*/true);
  RunMsr(model, realdepth + "/msr_action3d_a01_s01_e01", out_dir);
  return 0;
}

}  // namespace
}  // namespace bodies

int main(int argc, char** argv) {
  try {
    return bodies::Run(argc, argv);
  } catch (const bodies::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
}
