// Which region of a frame the seedless start takes for the person, and why: every region scored
// (pixels, extent, border cuts, moving share, body IoU, score), and an overlay PNG per frame
// (depth in grey, the chosen region in green, the other scored regions in red).
//   build/bench/person_probe SEQ_DIR OUT_DIR [--model SPEC] [--frames F1,F2,...] [--no-background]
// Not a test and not a timed benchmark: a report for a person (the numbers of
// docs/2026-12-19-person-detection.md).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "io/sequence.h"
#include "model/model_spec.h"
#include "model/skinning.h"
#include "pipeline/tracker.h"
#include "vision/organized_points.h"
#include "vision/person_segmentation.h"
#include "vision/static_background.h"

namespace bodies {
namespace {

int Run(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: person_probe SEQ_DIR OUT_DIR [--model SPEC] [--frames A,B] "
                 "[--no-background]\n");
    return 2;
  }
  const std::string folder = argv[1];
  const std::string out = argv[2];
  std::string spec = "default";
  std::vector<int> frames;
  bool use_background = true;
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--model" && i + 1 < argc) {
      spec = argv[++i];
    } else if (arg == "--frames" && i + 1 < argc) {
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');) frames.push_back(std::stoi(item));
    } else if (arg == "--no-background") {
      use_background = false;
    }
  }
  std::filesystem::create_directories(out);
  SequenceReader reader(folder);
  const SequenceInfo& info = reader.info();
  if (frames.empty()) frames.push_back(0);
  const BodyModel model = LoadModel(spec, "");
  Image<std::uint16_t> depth;
  StaticBackground background;
  const int count = reader.num_frames();
  const int samples = std::min(count, 20);
  using Clock = std::chrono::steady_clock;
  const auto ms_since = [](Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  };
  if (use_background && samples >= 5) {
    double add_ms = 0;
    background.Start(info.camera.width, info.camera.height, samples);
    for (int k = 0; k < samples; ++k) {
      reader.ReadDepth(static_cast<int>((static_cast<long>(k) * count) / samples), depth);
      const Clock::time_point t0 = Clock::now();
      background.Add(depth, info.depth_scale);
      add_ms += ms_since(t0);
    }
    const Clock::time_point t0 = Clock::now();
    background.Finish();
    std::printf(
        "static background: %d frames, %.1f ms to add them (decoding aside), %.1f ms to "
        "finish\n",
        samples, add_ms, ms_since(t0));
  }
  for (const int f : frames) {
    Tracker tracker(model, Eigen::VectorXd());
    if (background.samples() > 0) tracker.SetBackground(background.depth_m());
    reader.ReadDepth(f, depth);
    Clock::time_point t0 = Clock::now();
    const Tracker::PersonStart start = tracker.FindPerson(depth, info.depth_scale, info.camera);
    const double search_ms = ms_since(t0);
    // What detection costs a frame after the first: the mask grown from the found pose's
    // vertices, with the static background's motion test and without it (median of 21).
    double mask_ms[2] = {0, 0};
    if (start.found) {
      OrganizedPoints points;
      points.Compute(depth, info.depth_scale, info.camera);
      Skinner skinner(model);
      skinner.SetPose(start.pose);
      Eigen::VectorXd posed;
      skinner.PoseVertices(posed);
      std::vector<Eigen::Vector3f> seeds;
      for (int i = 0; i < model.num_vertices(); i += 16)  // seed_vertex_stride
        seeds.push_back(posed.segment<3>(3 * i).cast<float>());
      PersonSegmenter segmenter;
      Image<std::uint8_t> mask;
      const FloorPlane* floor = tracker.floor().found() ? &tracker.floor() : nullptr;
      for (int with = 0; with < 2; ++with) {
        std::vector<double> times;
        for (int r = 0; r < 21; ++r) {
          t0 = Clock::now();
          segmenter.SegmentFromSeeds(
              points, floor, seeds, &mask,
              with != 0 && background.samples() > 0 ? &background.depth_m() : nullptr);
          times.push_back(ms_since(t0));
        }
        std::nth_element(times.begin(), times.begin() + 10, times.end());
        mask_ms[with] = times[10];
      }
    }
    std::printf(
        "frame %d: person search %.1f ms; mask from the pose %.2f ms, %.2f ms with the "
        "background\n",
        f, search_ms, mask_ms[0], mask_ms[1]);
    std::printf("frame %d: floor %s, %s (score %.3f, iou %.3f, stature %.2f m)\n", f,
                tracker.floor().found() ? "found" : "none", start.found ? "person" : "NO PERSON",
                start.score, start.iou, start.stature_m);
    for (const Tracker::PersonStart::Region& r : start.regions) {
      const PersonBlob& b = r.blob;
      std::printf(
          "  region %3d: %6d px at (%4.0f, %4.0f) z %.2f m, heights %.2f..%.2f m, width %.2f m, "
          "cut t%d b%d l%d r%d, moving %.2f, iou %.3f, score %.3f%s\n",
          b.label, b.pixels, b.centroid_px.x(), b.centroid_px.y(), b.median_depth_m, b.min_height_m,
          b.max_height_m, b.lateral_extent(), b.on_top > 0, b.on_bottom > 0, b.on_left > 0,
          b.on_right > 0, b.moving_fraction(), r.iou, r.score,
          start.found && b.label == start.blob.label ? "  <- chosen" : "");
    }
    // Overlay: the depth in grey, the chosen region green, the other scored regions red.
    cv::Mat image(info.camera.height, info.camera.width, CV_8UC3);
    const Image<float>& z = tracker.points().depth_m();
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        const float d = z(x, y);
        const auto grey =
            static_cast<std::uint8_t>(d > 0 ? std::clamp(255 - d * 45, 30.0f, 255.0f) : 0);
        cv::Vec3b c(grey, grey, grey);
        if (start.found && tracker.person_mask()(x, y) != 0) c = cv::Vec3b(0, grey, 0);
        image.at<cv::Vec3b>(y, x) = c;
      }
    }
    char name[64];
    std::snprintf(name, sizeof(name), "/probe_%06d.png", f);
    cv::imwrite(out + name, image);
  }
  return 0;
}

}  // namespace
}  // namespace bodies

int main(int argc, char** argv) {
  try {
    return bodies::Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "person_probe: %s\n", e.what());
    return 2;
  }
}
