#include "model/bvh_export.h"

#include <charconv>
#include <cmath>
#include <functional>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/rotation.h"

namespace bodies {
namespace {

// Decimals of every number in the file: 1e-6 cm and 1e-6 degrees, far below any tracking error.
constexpr int kDecimals = 6;
// Frame Time gets more: 1/30 s to 6 decimals would make players run at 30.0003 fps.
constexpr int kFrameTimeDecimals = 9;
// Values that round to zero are written as 0, not -0.000000.
constexpr double kRoundsToZero = 5e-7;
constexpr double kDegreesPerRadian = 180.0 / M_PI;

void AppendFixed(std::string& out, double value, int decimals = kDecimals) {
  if (std::abs(value) < kRoundsToZero) value = 0;
  char buffer[48];
  const auto result =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, decimals);
  out.append(buffer, result.ptr);
}

void AppendVector(std::string& out, const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k) {
    out += ' ';
    AppendFixed(out, v[k]);
  }
}

// BVH names are single tokens.
std::string BvhName(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    if (c == ' ' || c == '\t' || c == '{' || c == '}') c = '_';
  }
  return out.empty() ? "bone" : out;
}

// The angle equal to `angle` modulo 2 pi nearest to `previous`.
double Unwrap(double angle, double previous) {
  return angle + 2 * M_PI * std::round((previous - angle) / (2 * M_PI));
}

}  // namespace

void WriteBvh(const std::string& path, const BodyModel& model, const Eigen::VectorXd& shape_in,
              const std::vector<Eigen::VectorXd>& poses, double fps, const BvhOptions& options) {
  if (shape_in.size() != 0 && shape_in.size() != model.num_shapes()) {
    ThrowInputError(path, "shape has " + std::to_string(shape_in.size()) +
                              " weights, the model has " + std::to_string(model.num_shapes()));
  }
  if (!shape_in.allFinite()) ThrowInputError(path, "shape weights are not finite (NaN or inf)");
  if (!(fps > 0 && std::isfinite(fps))) {
    ThrowInputError(path, "fps must be positive, got " + std::to_string(fps));
  }
  if (!(options.units_per_metre > 0 && std::isfinite(options.units_per_metre))) {
    ThrowInputError(path, "units_per_metre must be positive");
  }
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (poses[k].size() != model.pose_size()) {
      ThrowInputError(path, "pose " + std::to_string(k) + " has " +
                                std::to_string(poses[k].size()) + " values, the model needs " +
                                std::to_string(model.pose_size()));
    }
    if (!poses[k].allFinite())
      ThrowInputError(path, "pose " + std::to_string(k) + " is not finite");
  }

  const Skeleton& skeleton = model.skeleton;
  const int nb = skeleton.size();
  const double scale = options.units_per_metre;
  const Eigen::VectorXd joints = model.RestJoints(shape_in);

  // BVH joints: the root and the tracked bones; each hangs off its nearest such ancestor.
  std::vector<int> column(nb, -1);
  for (std::size_t m = 0; m < model.tracked_bones.size(); ++m) {
    column[model.tracked_bones[m]] = 6 + 3 * static_cast<int>(m);
  }
  std::vector<int> bvh_parent(nb, -1);
  std::vector<std::vector<int>> children(nb);
  for (int j = 1; j < nb; ++j) {
    if (column[j] < 0) continue;
    int up = skeleton.parent[j];
    while (up > 0 && column[up] < 0) up = skeleton.parent[up];
    bvh_parent[j] = up;
    children[up].push_back(j);
  }

  std::string text = "HIERARCHY\n";
  std::vector<int> order;  // joints in the order their channels appear in MOTION
  std::function<void(int, int)> write_joint = [&](int j, int depth) {
    const std::string indent(2 * depth, ' ');
    order.push_back(j);
    text += indent + (j == 0 ? "ROOT " : "JOINT ") + BvhName(skeleton.bone_names[j]) + "\n";
    text += indent + "{\n";
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    if (j > 0) offset = scale * (joints.segment<3>(3 * j) - joints.segment<3>(3 * bvh_parent[j]));
    text += indent + "  OFFSET";
    AppendVector(text, offset);
    text += "\n";
    text += indent +
            (j == 0 ? "  CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n"
                    : "  CHANNELS 3 Xrotation Yrotation Zrotation\n");
    for (const int child : children[j]) write_joint(child, depth + 1);
    if (children[j].empty()) {
      // Display only: the mean-shape bone vector (tails are not part of the shape space).
      text += indent + "  End Site\n" + indent + "  {\n" + indent + "    OFFSET";
      AppendVector(text, scale * (skeleton.tail_mean[j] - model.joint_mean.segment<3>(3 * j)));
      text += "\n" + indent + "  }\n";
    }
    text += indent + "}\n";
  };
  write_joint(0, 0);

  text += "MOTION\nFrames: " + std::to_string(poses.size()) + "\nFrame Time: ";
  AppendFixed(text, 1.0 / fps, kFrameTimeDecimals);
  text += "\n";
  // Previous frame's bone angles (radians), per BVH joint in `order`, for unwrapping.
  std::vector<Eigen::Vector3d> previous(order.size(), Eigen::Vector3d::Zero());
  std::string line;
  for (const Eigen::VectorXd& pose : poses) {
    line.clear();
    const Eigen::Vector3d root_head = joints.head<3>() + pose.head<3>();
    for (std::size_t n = 0; n < order.size(); ++n) {
      const int j = order[n];
      Eigen::Vector3d values;
      if (j == 0) {
        AppendVector(line, scale * root_head);
        values = pose.segment<3>(3);
      } else {
        const Eigen::Matrix3d& rest = skeleton.rest_rotation[j];
        const Eigen::Matrix3d relative =
            rest * EulerToMatrix(EulerOrder::kXYZ, pose.segment<3>(column[j])) * rest.transpose();
        values = MatrixToEuler(EulerOrder::kXYZ, relative);
        for (int k = 0; k < 3; ++k) values[k] = Unwrap(values[k], previous[n][k]);
        previous[n] = values;
      }
      AppendVector(line, kDegreesPerRadian * values);
    }
    // Without the space AppendVector puts before the first value.
    text.append(line, 1);
    text += '\n';
  }
  WriteFileAtomically(path, text);
}

}  // namespace bodies
