#include "io/realdepth.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <string_view>
#include <utility>

#include <Eigen/Dense>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/text_scan.h"

namespace bodies {
namespace {
constexpr int kBytesPerValue = 2;
constexpr int kSkeletonFieldsPerLine = 4;  // x y z confidence

// MsrJointNames() indices used by the camera fit.
constexpr int kMsrRightShoulder = 0;
constexpr int kMsrLeftShoulder = 1;
constexpr int kMsrNeck = 2;
constexpr int kMsrSpine = 3;
constexpr int kMsrHipCentre = 6;
constexpr int kMsrRightAnkle = 15;
constexpr int kMsrLeftAnkle = 16;
constexpr int kMsrHead = 19;

double Median(std::vector<double> values) {
  BODIES_CHECK(!values.empty(), "median of nothing");
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// Rows [top, bottom] of the valid pixels, false when the frame has none.
bool ValidRows(const Image<std::uint16_t>& depth, int& top, int& bottom) {
  top = -1;
  bottom = -1;
  for (int y = 0; y < depth.height(); ++y) {
    const std::uint16_t* row = depth.row(y);
    if (std::any_of(row, row + depth.width(), [](std::uint16_t d) { return d != 0; })) {
      if (top < 0) top = y;
      bottom = y;
    }
  }
  return top >= 0;
}

// Median column of the valid pixels in rows [top, bottom], or -1 when there are none.
double MedianColumn(const Image<std::uint16_t>& depth, int top, int bottom) {
  std::vector<double> columns;
  for (int y = std::max(top, 0); y <= std::min(bottom, depth.height() - 1); ++y) {
    for (int x = 0; x < depth.width(); ++x)
      if (depth(x, y) != 0) columns.push_back(x);
  }
  return columns.empty() ? -1.0 : Median(std::move(columns));
}

}  // namespace

void SkeletonCameraFitOptions::Check() const {
  if (!(head_centre_to_crown_m >= 0 && ankle_to_sole_m >= 0 && joint_behind_surface_m >= 0))
    ThrowInputError("SkeletonCameraFitOptions", "distances must be >= 0");
  if (!(min_confidence >= 0 && min_confidence <= 1))
    ThrowInputError("SkeletonCameraFitOptions", "min_confidence must be in [0, 1]");
}

Eigen::Vector3d SkeletonToCamera(const Eigen::Vector3d& position_in_file, bool mirror_x) {
  return {mirror_x ? -position_in_file.x() : position_in_file.x(), -position_in_file.y(),
          position_in_file.z()};
}

SkeletonCameraFit FitCameraToSkeleton(const std::vector<Image<std::uint16_t>>& depth,
                                      const SkeletonSequence& skeleton, const std::string& source,
                                      const SkeletonCameraFitOptions& options) {
  options.Check();
  const std::size_t frames = std::min(depth.size(), skeleton.frames.size());
  if (frames == 0) ThrowInputError(source, "no frames to fit a camera to");
  if (skeleton.joints_per_frame != kMsrJointCount)
    ThrowInputError(source, "the camera fit needs the 20 MSR joints per frame");
  SkeletonCameraFit fit;
  fit.camera.width = depth[0].width();
  fit.camera.height = depth[0].height();

  // Rows: v = f * y / z + cy (y down) for the crown above the head joint (top row) and the sole
  // below the lower ankle (bottom row); linear in (f, cy).
  std::vector<Eigen::Vector2d> rows_a;  // (y / z, 1)
  std::vector<double> rows_v;
  for (std::size_t f = 0; f < frames; ++f) {
    const Image<std::uint16_t>& frame = depth[f];
    if (frame.width() != fit.camera.width || frame.height() != fit.camera.height)
      ThrowInputError(source, "frame " + std::to_string(f) + " differs in size from frame 0");
    int top = 0;
    int bottom = 0;
    if (!ValidRows(frame, top, bottom) || top == 0 || bottom == frame.height() - 1) continue;
    const std::vector<SkeletonJoint>& joints = skeleton.frames[f];
    const Eigen::Vector3d head = SkeletonToCamera(joints[kMsrHead].position, false);
    const Eigen::Vector3d left = SkeletonToCamera(joints[kMsrLeftAnkle].position, false);
    const Eigen::Vector3d right = SkeletonToCamera(joints[kMsrRightAnkle].position, false);
    const Eigen::Vector3d& ankle = left.y() > right.y() ? left : right;
    rows_a.emplace_back((head.y() - options.head_centre_to_crown_m) / head.z(), 1.0);
    rows_v.push_back(top);
    rows_a.emplace_back((ankle.y() + options.ankle_to_sole_m) / ankle.z(), 1.0);
    rows_v.push_back(bottom);
    ++fit.frames_used;
  }
  if (fit.frames_used < 2)
    ThrowInputError(source, "fewer than two frames show the whole person (crown to soles)");
  Eigen::MatrixXd a(static_cast<Eigen::Index>(rows_a.size()), 2);
  Eigen::VectorXd v(static_cast<Eigen::Index>(rows_v.size()));
  for (std::size_t i = 0; i < rows_a.size(); ++i) {
    a.row(static_cast<Eigen::Index>(i)) = rows_a[i].transpose();
    v[static_cast<Eigen::Index>(i)] = rows_v[i];
  }
  const Eigen::Vector2d focal_cy = a.colPivHouseholderQr().solve(v);
  if (!(focal_cy.x() > 0) || !std::isfinite(focal_cy.y()))
    ThrowInputError(source, "the skeleton does not fit the silhouettes (focal length <= 0)");
  fit.camera.fx = fit.camera.fy = focal_cy.x();
  fit.camera.cy = focal_cy.y();

  // Columns: the torso's middle column (rows from the neck to the hip centre, where the arms
  // hang symmetrically or are raised out of the band) is the spine joint's column.
  const auto row_of = [&](const Eigen::Vector3d& p) {
    return fit.camera.fy * p.y() / p.z() + fit.camera.cy;
  };
  double best_score = -1;
  for (const bool mirror : {false, true}) {
    std::vector<double> offsets;
    for (std::size_t f = 0; f < frames; ++f) {
      const std::vector<SkeletonJoint>& joints = skeleton.frames[f];
      const Eigen::Vector3d neck = SkeletonToCamera(joints[kMsrNeck].position, mirror);
      const Eigen::Vector3d hips = SkeletonToCamera(joints[kMsrHipCentre].position, mirror);
      const Eigen::Vector3d spine = SkeletonToCamera(joints[kMsrSpine].position, mirror);
      const double column = MedianColumn(depth[f], static_cast<int>(std::lround(row_of(neck))),
                                         static_cast<int>(std::lround(row_of(hips))));
      if (column >= 0) offsets.push_back(column - fit.camera.fx * spine.x() / spine.z());
    }
    if (offsets.empty()) continue;
    PinholeCamera camera = fit.camera;
    camera.cx = Median(offsets);
    int on_person = 0;
    int confident = 0;
    std::vector<double> scales;
    int left_on_plus_x = 0;
    for (std::size_t f = 0; f < frames; ++f) {
      const std::vector<SkeletonJoint>& joints = skeleton.frames[f];
      for (int j = 0; j < kMsrJointCount; ++j) {
        if (joints[static_cast<std::size_t>(j)].confidence < options.min_confidence) continue;
        ++confident;
        const Eigen::Vector3d p =
            SkeletonToCamera(joints[static_cast<std::size_t>(j)].position, mirror);
        const Eigen::Vector2d uv = camera.Project(p);
        const int x = static_cast<int>(std::lround(uv.x()));
        const int y = static_cast<int>(std::lround(uv.y()));
        if (!depth[f].InBounds(x, y) || depth[f](x, y) == 0) continue;
        ++on_person;
        if (j == kMsrNeck || j == kMsrSpine || j == kMsrLeftShoulder || j == kMsrRightShoulder)
          scales.push_back((p.z() - options.joint_behind_surface_m) / depth[f](x, y));
      }
      const Eigen::Vector3d left = SkeletonToCamera(joints[kMsrLeftShoulder].position, mirror);
      const Eigen::Vector3d right = SkeletonToCamera(joints[kMsrRightShoulder].position, mirror);
      if (left.x() > right.x()) ++left_on_plus_x;
    }
    const double score = confident > 0 ? static_cast<double>(on_person) / confident : 0.0;
    (mirror ? fit.joints_on_person_mirrored : fit.joints_on_person_unmirrored) = score;
    if (score > best_score && !scales.empty()) {
      best_score = score;
      fit.camera.cx = camera.cx;
      fit.mirror_x = mirror;
      fit.joints_on_person = score;
      fit.depth_scale = Median(scales);
      // Facing the camera (x right, y down), the person's left is the camera's +x.
      fit.swap_sides = 2 * left_on_plus_x < static_cast<int>(frames);
    }
  }
  if (best_score < 0 || !(fit.depth_scale > 0))
    ThrowInputError(source, "no torso joint of the skeleton lands on the person");
  return fit;
}

void ReadRawDepth16(const std::string& path, int width, int height, Image<std::uint16_t>& depth) {
  BODIES_CHECK(width > 0 && height > 0, "raw depth size must be positive");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) ThrowInputError(path, "missing or unreadable raw depth file");
  const std::streamoff size = in.tellg();
  const std::streamoff expected = static_cast<std::streamoff>(width) * height * kBytesPerValue;
  if (size != expected) {
    ThrowInputError(path, "raw depth file has " + std::to_string(size) + " bytes, " +
                              std::to_string(width) + "x" + std::to_string(height) +
                              " uint16 needs " + std::to_string(expected));
  }
  in.seekg(0);
  depth.Resize(width, height);
  // Little-endian on disk whatever the host: assemble each value from its two bytes.
  std::vector<unsigned char> row(static_cast<std::size_t>(width) * kBytesPerValue);
  for (int y = 0; y < height; ++y) {
    if (!in.read(reinterpret_cast<char*>(row.data()), static_cast<std::streamsize>(row.size())))
      ThrowInputError(path, "cannot read raw depth row " + std::to_string(y));
    std::uint16_t* out = depth.row(y);
    for (int x = 0; x < width; ++x) {
      const std::size_t i = static_cast<std::size_t>(x) * kBytesPerValue;
      out[x] = static_cast<std::uint16_t>(row[i] | (row[i + 1] << 8));
    }
  }
}

void ReadDepthPng16(const std::string& path, Image<std::uint16_t>& depth) {
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty()) ThrowInputError(path, "missing or not a readable image");
  if (image.depth() != CV_16U || image.channels() != 1) {
    ThrowInputError(path, "not a 16-bit single-channel image (" + std::to_string(image.channels()) +
                              " channels, OpenCV depth " + std::to_string(image.depth()) + ")");
  }
  depth.Resize(image.cols, image.rows);
  for (int y = 0; y < image.rows; ++y) {
    const std::uint16_t* in = image.ptr<std::uint16_t>(y);
    std::copy(in, in + image.cols, depth.row(y));
  }
}

const std::array<const char*, kMsrJointCount>& MsrJointNames() {
  static const std::array<const char*, kMsrJointCount> names = {
      "right_shoulder", "left_shoulder", "neck",        "spine",      "right_hip",
      "left_hip",       "hip_center",    "right_elbow", "left_elbow", "right_wrist",
      "left_wrist",     "right_hand",    "left_hand",   "right_knee", "left_knee",
      "right_ankle",    "left_ankle",    "right_foot",  "left_foot",  "head"};
  return names;
}

int MsrJointForTrackerJoint(const std::string& tracker_joint) {
  // Our hand is the wrist and our foot the ankle (DESIGN.md), so the MSR wrist and ankle stand
  // for them, not its hand and foot tips; our torso (mid-spine) is its spine joint.
  static const std::array<std::pair<const char*, const char*>, 15> map = {{
      {"head", "head"},
      {"neck", "neck"},
      {"torso", "spine"},
      {"left_shoulder", "left_shoulder"},
      {"left_elbow", "left_elbow"},
      {"left_hand", "left_wrist"},
      {"right_shoulder", "right_shoulder"},
      {"right_elbow", "right_elbow"},
      {"right_hand", "right_wrist"},
      {"left_hip", "left_hip"},
      {"left_knee", "left_knee"},
      {"left_foot", "left_ankle"},
      {"right_hip", "right_hip"},
      {"right_knee", "right_knee"},
      {"right_foot", "right_ankle"},
  }};
  for (const auto& [ours, theirs] : map) {
    if (tracker_joint != ours) continue;
    const auto& names = MsrJointNames();
    for (int j = 0; j < kMsrJointCount; ++j)
      if (std::string_view(names[static_cast<std::size_t>(j)]) == theirs) return j;
  }
  return -1;
}

SkeletonSequence ReadMsrSkeleton(const std::string& path, int joints_per_frame) {
  BODIES_CHECK(joints_per_frame > 0, "joints_per_frame must be positive");
  const std::string text = ReadWholeFile(path);
  SkeletonSequence sequence;
  sequence.joints_per_frame = joints_per_frame;
  std::vector<SkeletonJoint> joints;
  std::string_view rest(text);
  long line_number = 0;
  while (!rest.empty()) {
    const std::size_t end = rest.find('\n');
    std::string_view line = rest.substr(0, end);
    rest.remove_prefix(end == std::string_view::npos ? rest.size() : end + 1);
    ++line_number;
    std::string_view fields = line;
    std::string_view token = NextToken(fields);
    if (token.empty()) continue;
    double values[kSkeletonFieldsPerLine];
    for (int k = 0; k < kSkeletonFieldsPerLine; ++k) {
      if (k > 0) token = NextToken(fields);
      if (!ParseDouble(token, values[k]))
        ThrowInputError(path, "expected 4 finite numbers: x y z confidence", line_number);
    }
    if (!NextToken(fields).empty())
      ThrowInputError(path, "more than 4 numbers on a line", line_number);
    if (values[3] < 0 || values[3] > 1)
      ThrowInputError(path, "confidence outside [0, 1]", line_number);
    joints.push_back({Eigen::Vector3d(values[0], values[1], values[2]), values[3]});
  }
  const std::size_t per_frame = static_cast<std::size_t>(joints_per_frame);
  if (joints.empty() || joints.size() % per_frame != 0) {
    ThrowInputError(path, std::to_string(joints.size()) +
                              " joint lines are not a positive multiple of " +
                              std::to_string(joints_per_frame) + " joints per frame");
  }
  for (std::size_t begin = 0; begin < joints.size(); begin += per_frame) {
    sequence.frames.emplace_back(joints.begin() + static_cast<std::ptrdiff_t>(begin),
                                 joints.begin() + static_cast<std::ptrdiff_t>(begin + per_frame));
  }
  return sequence;
}

}  // namespace bodies
