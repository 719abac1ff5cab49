#include "io/skeleton_files.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string_view>
#include <utility>

#include <Eigen/Geometry>

#include "core/error.h"
#include "core/text_scan.h"
#include "model/body_model.h"

namespace bodies {
namespace {

constexpr double kMetresPerMillimetre = 0.001;
constexpr int kTrackerJoints = 15;

// CAD-60 line: the frame number, 11 joints of (9 orientation + 1 confidence + 3 position +
// 1 confidence) values, 4 joints of (3 position + 1 confidence).
constexpr int kNiteOrientedJoints = 11;
constexpr int kNiteOrientedValues = 14;
constexpr int kNitePositionValues = 4;
constexpr int kNiteValuesPerLine = 1 + kNiteOrientedJoints * kNiteOrientedValues +
                                   (kTrackerJoints - kNiteOrientedJoints) * kNitePositionValues;
// The file's joint order, as tracker names.
constexpr std::array<const char*, kTrackerJoints> kNiteJoints = {
    "head",           "neck",        "torso",      "left_shoulder", "left_elbow",
    "right_shoulder", "right_elbow", "left_hip",   "left_knee",     "right_hip",
    "right_knee",     "left_hand",   "right_hand", "left_foot",     "right_foot"};

// NTU RGB+D body line and joint line lengths; Kinect v2's joint indices that stand for ours
// (our neck is the base of the neck, Kinect's SpineShoulder; our hand the wrist, our foot the
// ankle; our torso its SpineMid).
constexpr int kKinect2BodyValues = 10;
constexpr int kKinect2JointValues = 12;
constexpr int kKinect2Joints = 25;
constexpr std::array<std::pair<const char*, int>, kTrackerJoints> kKinect2ForTracker = {{
    {"head", 3},
    {"neck", 20},
    {"torso", 1},
    {"left_shoulder", 4},
    {"left_elbow", 5},
    {"left_hand", 6},
    {"right_shoulder", 8},
    {"right_elbow", 9},
    {"right_hand", 10},
    {"left_hip", 12},
    {"left_knee", 13},
    {"left_foot", 14},
    {"right_hip", 16},
    {"right_knee", 17},
    {"right_foot", 18},
}};
constexpr double kKinect2Tracked = 2;

int TrackerIndex(std::string_view name) {
  const std::vector<std::string>& names = TrackerJointNames();
  for (std::size_t j = 0; j < names.size(); ++j)
    if (names[j] == name) return static_cast<int>(j);
  BODIES_CHECK(false, "not a tracker joint name");
  return -1;
}

// The tracker joint that the file's other side labels: left_x <-> right_x, others themselves.
int OtherSide(int joint) {
  const std::string_view name = TrackerJointNames()[static_cast<std::size_t>(joint)];
  const std::string_view left = "left_";
  const std::string_view right = "right_";
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string.
  std::string other;
  if (name.substr(0, left.size()) == left) {
    other.append(right).append(name.substr(left.size()));
  } else if (name.substr(0, right.size()) == right) {
    other.append(left).append(name.substr(right.size()));
  } else {
    return joint;
  }
  return TrackerIndex(other);
}

// 'token' (built by appending: GCC 12 warns falsely, -Wrestrict, on "literal" + std::string).
std::string Quoted(std::string_view token) {
  std::string quoted(1, '\'');
  return quoted.append(token).append(1, '\'');
}

// Lines of a text file, one at a time, with their 1-based numbers.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), text_(ReadWholeFile(path)) {
    rest_ = text_;
  }
  // The next line that is not blank, false at the end of the file.
  bool Next(std::string_view& line) {
    while (!rest_.empty()) {
      const std::size_t end = rest_.find('\n');
      line = rest_.substr(0, end);
      rest_.remove_prefix(end == std::string_view::npos ? rest_.size() : end + 1);
      ++number_;
      std::string_view probe = line;
      if (!NextToken(probe).empty()) return true;
    }
    return false;
  }
  // The next line's whitespace-separated numbers; InputError when the file ends or the line does
  // not hold exactly `count` numbers (`what` says what the line is).
  void Numbers(int count, const char* what, double* values) {
    std::string_view line;
    if (!Next(line)) Fail(std::string("file ends where ") + what + " was expected");
    int n = 0;
    for (std::string_view t = NextToken(line); !t.empty(); t = NextToken(line)) {
      if (n == count)
        Fail(std::string("more than ") + std::to_string(count) + " numbers on " + what);
      if (!ParseDouble(t, values[n++])) Fail(Quoted(t) + " is not a finite number (" + what + ")");
    }
    if (n < count) {
      Fail(std::to_string(n) + " numbers on " + what + ", expected " + std::to_string(count));
    }
  }
  int Count(const char* what) {
    double value = 0;
    Numbers(1, what, &value);
    // Compared as doubles before the cast: a count beyond int's range is not converted (UB).
    if (!(value >= 0 && value <= std::numeric_limits<int>::max()) || value != std::floor(value))
      Fail(std::string(what) + " must be a count");
    return static_cast<int>(value);
  }
  [[noreturn]] void Fail(const std::string& problem) const {
    ThrowInputError(path_, problem, number_);
  }
  long number() const { return number_; }

 private:
  std::string path_;
  std::string text_;
  std::string_view rest_;
  long number_ = 0;
};

double ConfidenceOrFail(LineReader& lines, double value) {
  if (!(value >= 0 && value <= 1)) lines.Fail("confidence outside [0, 1]");
  return value;
}

}  // namespace

SkeletonFormat ParseSkeletonFormat(const std::string& name, const std::string& source) {
  if (name == "msr20") return SkeletonFormat::kMsr20;
  if (name == "nite15") return SkeletonFormat::kNite15;
  if (name == "kinect2") return SkeletonFormat::kKinect2;
  ThrowInputError(source, "unknown skeleton format '" + name + "' (msr20, nite15 or kinect2)");
}

const char* SkeletonFormatName(SkeletonFormat format) {
  switch (format) {
    case SkeletonFormat::kMsr20:
      return "msr20";
    case SkeletonFormat::kNite15:
      return "nite15";
    case SkeletonFormat::kKinect2:
      return "kinect2";
  }
  return "?";
}

TrackerSkeleton ReadTrackerSkeleton(const std::string& path, SkeletonFormat format) {
  switch (format) {
    case SkeletonFormat::kMsr20:
      return TrackerSkeletonFromMsr(ReadMsrSkeleton(path));
    case SkeletonFormat::kNite15:
      return ReadNite15Skeleton(path);
    case SkeletonFormat::kKinect2:
      return ReadKinect2Skeleton(path);
  }
  BODIES_CHECK(false, "unknown skeleton format");
  return {};
}

TrackerSkeleton ReadNite15Skeleton(const std::string& path) {
  LineReader lines(path);
  TrackerSkeleton skeleton;
  std::string_view line;
  std::vector<double> values;
  while (lines.Next(line)) {
    std::string_view probe = line;
    if (NextToken(probe) == "END") break;
    values.clear();
    // Comma-separated; a line ends with a comma, so the last field is empty.
    while (!line.empty()) {
      const std::size_t comma = line.find(',');
      std::string_view field = line.substr(0, comma);
      line.remove_prefix(comma == std::string_view::npos ? line.size() : comma + 1);
      const std::string_view token = NextToken(field);
      if (token.empty()) {
        if (comma == std::string_view::npos) break;
        lines.Fail("empty value between commas");
      }
      double value = 0;
      if (!ParseDouble(token, value)) lines.Fail(Quoted(token) + " is not a finite number");
      values.push_back(value);
    }
    if (static_cast<int>(values.size()) != kNiteValuesPerLine) {
      lines.Fail(std::to_string(values.size()) + " values, a CAD-60 frame line has " +
                 std::to_string(kNiteValuesPerLine));
    }
    std::vector<SkeletonJoint> frame(kTrackerJoints);
    std::size_t at = 1;  // past the frame number
    for (int k = 0; k < kTrackerJoints; ++k) {
      if (k < kNiteOrientedJoints) at += 10;  // orientation and its confidence
      SkeletonJoint& joint = frame[static_cast<std::size_t>(TrackerIndex(kNiteJoints[k]))];
      joint.position =
          kMetresPerMillimetre * Eigen::Vector3d(values[at], values[at + 1], values[at + 2]);
      joint.confidence = ConfidenceOrFail(lines, values[at + 3]);
      at += 4;
    }
    skeleton.frames.push_back(std::move(frame));
  }
  if (skeleton.frames.empty()) ThrowInputError(path, "no skeleton frames");
  return skeleton;
}

TrackerSkeleton ReadKinect2Skeleton(const std::string& path) {
  LineReader lines(path);
  TrackerSkeleton skeleton;
  const int frames = lines.Count("the frame count");
  std::array<double, kKinect2JointValues> values{};
  for (int f = 0; f < frames; ++f) {
    const int bodies = lines.Count("a body count");
    std::vector<SkeletonJoint> frame(kTrackerJoints);  // confidence 0: nobody seen
    for (int b = 0; b < bodies; ++b) {
      lines.Numbers(kKinect2BodyValues, "a body line", values.data());
      const int joints = lines.Count("a joint count");
      if (joints != kKinect2Joints) {
        lines.Fail("joint count " + std::to_string(joints) + ", Kinect v2 has " +
                   std::to_string(kKinect2Joints));
      }
      std::array<SkeletonJoint, kKinect2Joints> body;
      for (SkeletonJoint& joint : body) {
        lines.Numbers(kKinect2JointValues, "a joint line", values.data());
        const double state = values[kKinect2JointValues - 1];
        if (state != 0 && state != 1 && state != kKinect2Tracked)
          lines.Fail("trackingState must be 0, 1 or 2");
        joint.position = Eigen::Vector3d(values[0], values[1], values[2]);
        joint.confidence = state / kKinect2Tracked;
      }
      if (b > 0) continue;
      for (const auto& [name, index] : kKinect2ForTracker)
        frame[static_cast<std::size_t>(TrackerIndex(name))] = body[static_cast<std::size_t>(index)];
    }
    skeleton.frames.push_back(std::move(frame));
  }
  if (skeleton.frames.empty()) ThrowInputError(path, "no skeleton frames");
  return skeleton;
}

TrackerSkeleton TrackerSkeletonFromMsr(const SkeletonSequence& msr) {
  BODIES_CHECK(msr.joints_per_frame == kMsrJointCount, "MSR skeletons have 20 joints");
  TrackerSkeleton skeleton;
  const std::vector<std::string>& names = TrackerJointNames();
  for (const std::vector<SkeletonJoint>& joints : msr.frames) {
    std::vector<SkeletonJoint> frame(kTrackerJoints);
    for (std::size_t j = 0; j < names.size(); ++j)
      frame[j] = joints[static_cast<std::size_t>(MsrJointForTrackerJoint(names[j]))];
    skeleton.frames.push_back(std::move(frame));
  }
  return skeleton;
}

void SkeletonConventionOptions::Check() const {
  if (!(min_confidence >= 0 && min_confidence <= 1))
    ThrowInputError("SkeletonConventionOptions", "min_confidence must be in [0, 1]");
  if (!(joint_behind_surface_m >= 0 && depth_tolerance_m > 0))
    ThrowInputError("SkeletonConventionOptions", "distances must be positive");
}

SkeletonConventionDetector::SkeletonConventionDetector(const PinholeCamera& camera,
                                                       double depth_scale,
                                                       const SkeletonConventionOptions& options)
    : camera_(camera), depth_scale_(depth_scale), options_(options) {
  options_.Check();
  BODIES_CHECK(depth_scale > 0, "depth scale must be positive");
}

void SkeletonConventionDetector::AddFrame(const std::vector<SkeletonJoint>& joints,
                                          const Image<std::uint16_t>& depth) {
  BODIES_CHECK(joints.size() == kTrackerJoints, "a frame has the 15 tracker joints");
  const auto confident = [&](int j) {
    return joints[static_cast<std::size_t>(j)].confidence >= options_.min_confidence;
  };
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].confidence < options_.min_confidence || !(joints[j].position.z() > 0)) continue;
    ++confident_;
    for (const bool mirror : {false, true}) {
      const Eigen::Vector3d p = SkeletonToCamera(joints[j].position, mirror);
      const Eigen::Vector2d uv = camera_.Project(p);
      const int x = static_cast<int>(std::lround(uv.x()));
      const int y = static_cast<int>(std::lround(uv.y()));
      if (!depth.InBounds(x, y) || depth(x, y) == 0) continue;
      const double surface_m = depth(x, y) * depth_scale_;
      if (std::abs(p.z() - options_.joint_behind_surface_m - surface_m) <=
          options_.depth_tolerance_m)
        ++on_depth_[mirror];
    }
  }
  // Forward = (left shoulder - right shoulder) x up, with up along the trunk (from the hips'
  // midpoint to the shoulders', else from the shoulders' to the head), so that a person lying
  // down still has a forward. Only the limb joints are asked for: MSR Action3D, for one, gives
  // its neck, spine and hip centre confidence 0.
  static const int left_shoulder = TrackerIndex("left_shoulder");
  static const int right_shoulder = TrackerIndex("right_shoulder");
  static const int head = TrackerIndex("head");
  static const int left_hip = TrackerIndex("left_hip");
  static const int right_hip = TrackerIndex("right_hip");
  if (!confident(left_shoulder) || !confident(right_shoulder)) return;
  const bool hips = confident(left_hip) && confident(right_hip);
  if (!hips && !confident(head)) return;
  const auto at = [&](int j, bool mirror) {
    return SkeletonToCamera(joints[static_cast<std::size_t>(j)].position, mirror);
  };
  for (const bool mirror : {false, true}) {
    const Eigen::Vector3d shoulders =
        0.5 * (at(left_shoulder, mirror) + at(right_shoulder, mirror));
    const Eigen::Vector3d up =
        hips ? Eigen::Vector3d(shoulders - 0.5 * (at(left_hip, mirror) + at(right_hip, mirror)))
             : Eigen::Vector3d(at(head, mirror) - shoulders);
    const Eigen::Vector3d forward =
        (at(left_shoulder, mirror) - at(right_shoulder, mirror)).cross(up);
    // The camera looks along +z: a forward with negative z points back at it.
    if (forward.z() < 0) ++facing_camera_[mirror];
    if (forward.z() > 0) ++facing_away_[mirror];
  }
}

SkeletonConvention SkeletonConventionDetector::Result() const {
  SkeletonConvention result;
  result.confident_joints = confident_;
  if (confident_ > 0) {
    result.on_depth_unmirrored = static_cast<double>(on_depth_[0]) / confident_;
    result.on_depth_mirrored = static_cast<double>(on_depth_[1]) / confident_;
  }
  result.mirror_x = on_depth_[1] > on_depth_[0];
  result.frames_facing_camera = facing_camera_[result.mirror_x];
  result.frames_facing_away = facing_away_[result.mirror_x];
  result.swap_sides = result.frames_facing_away > result.frames_facing_camera;
  return result;
}

LandmarksFile ToLandmarks(const TrackerSkeleton& skeleton, int frames,
                          const SkeletonConvention& convention) {
  BODIES_CHECK(frames >= 0 && frames <= static_cast<int>(skeleton.frames.size()),
               "more landmark frames than the skeleton has");
  LandmarksFile landmarks;
  landmarks.joints = TrackerJointNames();
  for (int f = 0; f < frames; ++f) {
    const std::vector<SkeletonJoint>& joints = skeleton.frames[static_cast<std::size_t>(f)];
    LandmarksFrame frame;
    frame.index = f;
    for (int j = 0; j < kTrackerJoints; ++j) {
      const SkeletonJoint& joint =
          joints[static_cast<std::size_t>(convention.swap_sides ? OtherSide(j) : j)];
      if (joint.confidence > 0) {
        frame.positions.emplace_back(SkeletonToCamera(joint.position, convention.mirror_x));
      } else {
        frame.positions.emplace_back();
      }
      frame.confidence.push_back(joint.confidence);
    }
    landmarks.frames.push_back(std::move(frame));
  }
  return landmarks;
}

}  // namespace bodies
