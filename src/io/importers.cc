#include "io/importers.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string_view>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_file.h"
#include "core/text_scan.h"
#include "io/realdepth.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kDefaultFps = 30.0;
constexpr double kMillimetre = 0.001;
// TUM RGB-D: "the depth images are scaled by a factor of 5000", and ROS's default intrinsics
// for its registered 640x480 frames.
constexpr double kTumUnitsPerMetre = 5000.0;
constexpr double kTumFocal = 525.0;
constexpr double kTumCx = 319.5;
constexpr double kTumCy = 239.5;
// libfreenect's depth frames.
constexpr int kRawWidth = 640;
constexpr int kRawHeight = 480;
// The default camera's focal length is for 480 rows (Kinect v1); 320x240 modes and column crops
// of them keep the ratio to the height.
constexpr double kDefaultCameraRows = 480.0;

struct FrameFiles {
  std::string depth;
  std::string rgb;  // empty: no colour frame
};

struct SourceFrames {
  std::vector<FrameFiles> frames;
  int dropped = 0;
  std::optional<double> fps;  // from timestamps
};

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// Regular, non-hidden files of `folder` sorted by name, whose extension (lower case) is one of
// `extensions` (all files when empty). InputError for a missing folder or no such file.
std::vector<std::string> SortedFiles(const std::string& folder,
                                     const std::vector<std::string>& extensions,
                                     const std::string& what) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) ThrowInputError(folder, "missing folder");
  std::vector<std::string> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name[0] == '.' || !entry.is_regular_file(ec)) continue;
    const std::string extension = Lower(entry.path().extension().string());
    if (!extensions.empty() &&
        std::find(extensions.begin(), extensions.end(), extension) == extensions.end())
      continue;
    files.push_back(entry.path().string());
  }
  if (ec) ThrowInputError(folder, "cannot list folder: " + ec.message());
  if (files.empty()) ThrowInputError(folder, "no " + what + " files in the folder");
  std::sort(files.begin(), files.end());
  return files;
}

// A file itself, or the sorted files of a folder.
std::vector<std::string> FileOrFolder(const std::string& source,
                                      const std::vector<std::string>& extensions,
                                      const std::string& what) {
  std::error_code ec;
  if (fs::is_regular_file(source, ec)) return {source};
  if (!fs::exists(source, ec)) ThrowInputError(source, "missing file or folder");
  return SortedFiles(source, extensions, what);
}

struct TumEntry {
  double time_s = 0;
  std::string file;
};

// "timestamp filename" lines, # comments; files relative to the list's folder.
std::vector<TumEntry> ReadTumList(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) ThrowInputError(path, "missing TUM file list");
  const std::string text = ReadWholeFile(path);
  std::vector<TumEntry> entries;
  std::string_view rest(text);
  long line_number = 0;
  while (!rest.empty()) {
    const std::size_t end = rest.find('\n');
    std::string_view line = rest.substr(0, end);
    rest.remove_prefix(end == std::string_view::npos ? rest.size() : end + 1);
    ++line_number;
    const std::string_view first = NextToken(line);
    if (first.empty() || first[0] == '#') continue;
    TumEntry entry;
    if (!ParseDouble(first, entry.time_s))
      ThrowInputError(path, "'" + std::string(first) + "' is not a timestamp", line_number);
    const std::string_view file = NextToken(line);
    if (file.empty()) ThrowInputError(path, "expected \"timestamp filename\"", line_number);
    entry.file = (fs::path(path).parent_path() / std::string(file)).string();
    entries.push_back(std::move(entry));
  }
  if (entries.empty()) ThrowInputError(path, "lists no frames");
  std::stable_sort(entries.begin(), entries.end(),
                   [](const TumEntry& a, const TumEntry& b) { return a.time_s < b.time_s; });
  return entries;
}

double Median(std::vector<double> values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

SourceFrames ListTum(const ImportOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(options.source, ec)) ThrowInputError(options.source, "missing folder");
  const std::vector<TumEntry> depth =
      ReadTumList((fs::path(options.source) / "depth.txt").string());
  const std::string rgb_list = (fs::path(options.source) / "rgb.txt").string();
  std::vector<TumEntry> rgb;
  if (fs::exists(rgb_list, ec)) rgb = ReadTumList(rgb_list);
  SourceFrames source;
  std::vector<double> kept_times;
  for (const TumEntry& d : depth) {
    FrameFiles files{d.file, ""};
    if (!rgb.empty()) {
      // The nearest rgb timestamp: the first at or after d, or the one before it.
      const auto after = std::lower_bound(rgb.begin(), rgb.end(), d.time_s,
                                          [](const TumEntry& e, double t) { return e.time_s < t; });
      auto best = rgb.end();
      if (after != rgb.end()) best = after;
      if (after != rgb.begin() &&
          (best == rgb.end() || d.time_s - std::prev(after)->time_s < best->time_s - d.time_s))
        best = std::prev(after);
      if (std::abs(best->time_s - d.time_s) > options.max_rgb_offset_s) {
        ++source.dropped;
        continue;
      }
      files.rgb = best->file;
    }
    source.frames.push_back(std::move(files));
    kept_times.push_back(d.time_s);
  }
  if (source.frames.empty()) {
    ThrowInputError(options.source, "no depth frame of depth.txt has an rgb.txt frame within " +
                                        std::to_string(options.max_rgb_offset_s) + " s");
  }
  std::vector<double> steps;
  for (std::size_t k = 1; k < kept_times.size(); ++k)
    if (kept_times[k] > kept_times[k - 1]) steps.push_back(kept_times[k] - kept_times[k - 1]);
  if (!steps.empty()) source.fps = 1.0 / Median(std::move(steps));
  return source;
}

SourceFrames ListSource(const ImportOptions& options, std::vector<std::string>& warnings) {
  SourceFrames source;
  std::vector<std::string> depth;
  switch (options.format) {
    case ImportFormat::kTum:
      return ListTum(options);
    case ImportFormat::kPng:
      depth = SortedFiles(options.source, {".png"}, "PNG");
      break;
    case ImportFormat::kRaw:
      depth = FileOrFolder(options.source, {}, "raw depth");
      break;
    case ImportFormat::kPcd:
      depth = FileOrFolder(options.source, {".pcd"}, "PCD");
      break;
  }
  for (const std::string& file : depth) source.frames.push_back({file, ""});
  if (!options.rgb_folder.empty()) {
    const std::vector<std::string> rgb =
        SortedFiles(options.rgb_folder, {".png", ".jpg", ".jpeg"}, "PNG or JPG");
    if (rgb.size() != depth.size()) {
      warnings.push_back(std::to_string(depth.size()) + " depth and " + std::to_string(rgb.size()) +
                         " colour frames: using the first " +
                         std::to_string(std::min(rgb.size(), depth.size())));
      source.frames.resize(std::min(rgb.size(), depth.size()));
    }
    for (std::size_t k = 0; k < source.frames.size(); ++k) source.frames[k].rgb = rgb[k];
  }
  return source;
}

void ReadColour(const std::string& path, Image<Rgb8>& rgb) {
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty()) ThrowInputError(path, "missing or not a readable image");
  if (image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 4)) {
    ThrowInputError(path, "not an 8-bit colour image (" + std::to_string(image.channels()) +
                              " channels, OpenCV depth " + std::to_string(image.depth()) + ")");
  }
  rgb.Resize(image.cols, image.rows);
  const int step = image.channels();
  for (int y = 0; y < image.rows; ++y) {
    const std::uint8_t* bgr = image.ptr<std::uint8_t>(y);
    Rgb8* out = rgb.row(y);
    for (int x = 0; x < image.cols; ++x)
      out[x] = {bgr[step * x + 2], bgr[step * x + 1], bgr[step * x]};
  }
}

// Reads frame `files` into depth (and rgb when the frame has colour); `has_rgb` says whether it
// did. The cloud buffer is reused across PCD frames.
bool ReadFrame(ImportFormat format, const FrameFiles& files, double depth_scale,
               Image<std::uint16_t>& depth, Image<Rgb8>& rgb, PointCloud* cloud) {
  switch (format) {
    case ImportFormat::kTum:
    case ImportFormat::kPng:
      ReadDepthPng16(files.depth, depth);
      break;
    case ImportFormat::kRaw:
      ReadRawDepth16(files.depth, kRawWidth, kRawHeight, depth);
      break;
    case ImportFormat::kPcd: {
      PointCloud local;
      PointCloud& c = cloud != nullptr ? *cloud : local;
      c = ReadPcd(files.depth);
      if (!c.organized())
        ThrowInputError(files.depth, "cloud is not organized (HEIGHT 1): not a depth image");
      CloudToDepth(c, depth_scale, depth, &rgb);
      return c.has_colour();
    }
  }
  if (files.rgb.empty()) return false;
  ReadColour(files.rgb, rgb);
  if (rgb.width() != depth.width() || rgb.height() != depth.height()) {
    ThrowInputError(files.rgb, "colour frame is " + std::to_string(rgb.width()) + "x" +
                                   std::to_string(rgb.height()) + ", its depth frame " +
                                   std::to_string(depth.width()) + "x" +
                                   std::to_string(depth.height()));
  }
  return true;
}

void CheckFrameSize(const std::string& path, const Image<std::uint16_t>& depth,
                    const PinholeCamera& first) {
  if (depth.width() != first.width || depth.height() != first.height) {
    ThrowInputError(path, "frame is " + std::to_string(depth.width()) + "x" +
                              std::to_string(depth.height()) + ", the first frame " +
                              std::to_string(first.width) + "x" + std::to_string(first.height));
  }
}

json IntrinsicsJson(const PinholeCamera& camera) {
  return {{"fx", camera.fx}, {"fy", camera.fy}, {"cx", camera.cx}, {"cy", camera.cy}};
}

}  // namespace

ImportFormat ParseImportFormat(const std::string& name, const std::string& source) {
  if (name == "tum") return ImportFormat::kTum;
  if (name == "png") return ImportFormat::kPng;
  if (name == "raw") return ImportFormat::kRaw;
  if (name == "pcd") return ImportFormat::kPcd;
  ThrowInputError(source, "unknown format '" + name + "' (tum, png, raw or pcd)");
}

const char* ImportFormatName(ImportFormat format) {
  switch (format) {
    case ImportFormat::kTum:
      return "tum";
    case ImportFormat::kPng:
      return "png";
    case ImportFormat::kRaw:
      return "raw";
    case ImportFormat::kPcd:
      return "pcd";
  }
  return "?";
}

std::array<double, 4> ParseIntrinsics(const std::string& text, const std::string& source) {
  std::array<double, 4> values{};
  std::string_view rest(text);
  for (std::size_t k = 0; k < values.size(); ++k) {
    const std::size_t comma = rest.find(',');
    if ((comma == std::string_view::npos) != (k + 1 == values.size()) ||
        !ParseDouble(rest.substr(0, comma), values[k]))
      ThrowInputError(source, "'" + text + "' is not four numbers fx,fy,cx,cy");
    rest.remove_prefix(comma == std::string_view::npos ? rest.size() : comma + 1);
  }
  if (!(values[0] > 0 && values[1] > 0))
    ThrowInputError(source, "'" + text + "': focal lengths must be positive");
  return values;
}

void ImportOptions::Check() const {
  if (depth_scale && !(*depth_scale > 0 && std::isfinite(*depth_scale)))
    ThrowInputError("--depth-scale", "must be a positive number of metres per unit");
  if (fps && !(*fps > 0 && std::isfinite(*fps))) ThrowInputError("--fps", "must be positive");
  if (!(max_rgb_offset_s > 0)) ThrowInputError("ImportOptions", "max_rgb_offset_s must be > 0");
  if (!rgb_folder.empty() && format != ImportFormat::kPng)
    ThrowInputError("--rgb", "only the png format takes a colour folder");
  convention.Check();
}

ImportSummary ImportSequence(const ImportOptions& options, const std::string& out_folder,
                             const std::function<void(int done, int frames)>& progress) {
  options.Check();
  ImportSummary summary;
  const SourceFrames source = ListSource(options, summary.warnings);
  summary.source_frames = static_cast<int>(source.frames.size()) + source.dropped;
  summary.dropped_frames = source.dropped;
  int frames = static_cast<int>(source.frames.size());

  TrackerSkeleton skeleton;
  SkeletonSequence msr;
  if (!options.skeleton.empty()) {
    if (options.skeleton_format == SkeletonFormat::kMsr20) {
      msr = ReadMsrSkeleton(options.skeleton);
      skeleton = TrackerSkeletonFromMsr(msr);
    } else {
      skeleton = ReadTrackerSkeleton(options.skeleton, options.skeleton_format);
    }
    summary.skeleton_frames = static_cast<int>(skeleton.frames.size());
    if (summary.skeleton_frames != frames) {
      summary.warnings.push_back(options.skeleton + ": " + std::to_string(summary.skeleton_frames) +
                                 " skeleton frames for " + std::to_string(frames) +
                                 " depth frames: using the first " +
                                 std::to_string(std::min(frames, summary.skeleton_frames)));
      frames = std::min(frames, summary.skeleton_frames);
    }
  }

  // --- camera and depth scale ---
  SequenceInfo& info = summary.info;
  info.depth_scale = options.depth_scale.value_or(
      options.format == ImportFormat::kTum ? 1.0 / kTumUnitsPerMetre : kMillimetre);
  Image<std::uint16_t> depth;
  Image<Rgb8> rgb;
  PointCloud cloud;
  const bool has_rgb =
      ReadFrame(options.format, source.frames[0], info.depth_scale, depth, rgb, &cloud);
  info.camera.width = depth.width();
  info.camera.height = depth.height();
  // An msr20 skeleton without intrinsics: the camera is fitted to it on all frames, kept here.
  std::vector<Image<std::uint16_t>> held;
  if (options.intrinsics) {
    const std::array<double, 4>& k = *options.intrinsics;
    info.camera.fx = k[0];
    info.camera.fy = k[1];
    info.camera.cx = k[2];
    info.camera.cy = k[3];
    summary.intrinsics_from = "given";
  } else if (options.format == ImportFormat::kPcd) {
    summary.estimated = EstimateIntrinsics(cloud, source.frames[0].depth);
    info.camera.fx = summary.estimated->fx;
    info.camera.fy = summary.estimated->fy;
    info.camera.cx = summary.estimated->cx;
    info.camera.cy = summary.estimated->cy;
    summary.intrinsics_from = "estimated";
  } else if (options.format == ImportFormat::kTum) {
    info.camera.fx = info.camera.fy = kTumFocal;
    info.camera.cx = kTumCx;
    info.camera.cy = kTumCy;
    summary.intrinsics_from = "default";
  } else if (!options.skeleton.empty() && options.skeleton_format == SkeletonFormat::kMsr20) {
    for (int i = 0; i < frames; ++i) {
      held.emplace_back();
      const FrameFiles& files = source.frames[static_cast<std::size_t>(i)];
      ReadFrame(options.format, files, info.depth_scale, held.back(), rgb, nullptr);
      CheckFrameSize(files.depth, held.back(), info.camera);
    }
    SkeletonSequence fitted = msr;
    fitted.frames.resize(static_cast<std::size_t>(frames));
    summary.skeleton_fit = FitCameraToSkeleton(held, fitted, options.skeleton);
    info.camera = summary.skeleton_fit->camera;
    if (!options.depth_scale) info.depth_scale = summary.skeleton_fit->depth_scale;
    summary.intrinsics_from = "fitted to the skeleton";
  } else {
    const PinholeCamera kinect;
    info.camera.fx = info.camera.fy = kinect.fx * depth.height() / kDefaultCameraRows;
    info.camera.cx = 0.5 * (depth.width() - 1);
    info.camera.cy = 0.5 * (depth.height() - 1);
    summary.intrinsics_from = "default";
  }
  info.fps = options.fps.value_or(source.fps.value_or(kDefaultFps));
  info.frames = frames;
  info.rgb_pattern = has_rgb ? "rgb/%06d.png" : "";
  info.landmarks = options.skeleton.empty() ? "" : "landmarks.json";

  // --- frames ---
  StagedFolder output(out_folder, "sequence.json");
  SequenceWriter writer(output.path().string(), info);
  std::optional<SkeletonConventionDetector> detector;
  if (!options.skeleton.empty())
    detector.emplace(info.camera, info.depth_scale, options.convention);
  for (int i = 0; i < frames; ++i) {
    const FrameFiles& files = source.frames[static_cast<std::size_t>(i)];
    const Image<std::uint16_t>* frame = &depth;
    if (!held.empty() && !has_rgb) {
      frame = &held[static_cast<std::size_t>(i)];
    } else if (ReadFrame(options.format, files, info.depth_scale, depth, rgb, &cloud) != has_rgb) {
      ThrowInputError(
          has_rgb ? files.depth : files.rgb,
          has_rgb ? "has no colour, the first frame has" : "has colour, the first frame has none");
    }
    CheckFrameSize(files.depth, *frame, info.camera);
    writer.WriteDepth(i, *frame);
    if (has_rgb) writer.WriteRgb(i, rgb);
    if (detector) detector->AddFrame(skeleton.frames[static_cast<std::size_t>(i)], *frame);
    if (progress) progress(i + 1, frames);
  }
  if (detector) {
    summary.convention = detector->Result();
    if (summary.convention->on_depth_unmirrored == 0 && summary.convention->on_depth_mirrored == 0)
      summary.warnings.push_back(options.skeleton +
                                 ": no confident joint lands on the depth under either mirroring "
                                 "(wrong intrinsics or depth scale?): kept the file's x");
    writer.WriteLandmarks(ToLandmarks(skeleton, frames, *summary.convention));
  }

  // --- provenance: what was given, estimated and detected ---
  const std::string info_path = (output.path() / "sequence.json").string();
  json root = ReadJsonFile(info_path, "sequence description");
  json record = {{"format", ImportFormatName(options.format)},
                 {"source", options.source},
                 {"source_frames", summary.source_frames},
                 {"dropped_frames", summary.dropped_frames},
                 {"intrinsics_from", summary.intrinsics_from}};
  if (summary.estimated) {
    record["estimated_intrinsics"] = IntrinsicsJson(info.camera);
    record["estimated_intrinsics"]["rms_px"] = summary.estimated->rms_px;
    record["estimated_intrinsics"]["points"] = summary.estimated->points;
  }
  if (summary.convention) {
    const SkeletonConvention& c = *summary.convention;
    record["skeleton"] = {{"file", options.skeleton},
                          {"format", SkeletonFormatName(options.skeleton_format)},
                          {"frames", summary.skeleton_frames},
                          {"mirror_x", c.mirror_x},
                          {"swap_sides", c.swap_sides},
                          {"on_depth_unmirrored", c.on_depth_unmirrored},
                          {"on_depth_mirrored", c.on_depth_mirrored},
                          {"frames_facing_camera", c.frames_facing_camera},
                          {"frames_facing_away", c.frames_facing_away}};
  }
  if (!summary.warnings.empty()) record["warnings"] = summary.warnings;
  root["import"] = record;
  WriteFileAtomically(info_path, root.dump(2) + "\n");
  output.Publish();
  return summary;
}

}  // namespace bodies
