#include "sim/tracker_sim.h"

#include <cmath>

#include "core/error.h"

namespace bodies {
namespace {

constexpr const char* kLeft = "left_";
constexpr const char* kRight = "right_";

bool InUnitInterval(double p) { return p >= 0.0 && p <= 1.0; }

// "left_hand" <-> "right_hand"; "" for a centre joint.
std::string MirrorName(const std::string& name) {
  const std::string left = kLeft;
  const std::string right = kRight;
  if (name.rfind(left, 0) == 0) return right + name.substr(left.size());
  if (name.rfind(right, 0) == 0) return left + name.substr(right.size());
  return {};
}

}  // namespace

void TrackerSimOptions::Check() const {
  if (!(bias_min_m >= 0.0 && bias_max_m >= bias_min_m))
    ThrowInputError("tracker options", "need 0 <= bias_min_m <= bias_max_m");
  if (!(noise_sigma_m >= 0.0)) ThrowInputError("tracker options", "noise_sigma_m must be >= 0");
  if (!(outlier_offset_m >= 0.0))
    ThrowInputError("tracker options", "outlier_offset_m must be >= 0");
  if (!InUnitInterval(dropout_probability) || !InUnitInterval(outlier_probability) ||
      !InUnitInterval(swap_start_probability) || !InUnitInterval(outlier_confidence) ||
      !InUnitInterval(confidence)) {
    ThrowInputError("tracker options", "probabilities and confidences must be in [0, 1]");
  }
}

TrackerSimulator::TrackerSimulator(std::vector<std::string> joint_names,
                                   const TrackerSimOptions& options)
    : joint_names_(std::move(joint_names)), options_(options), random_(options.seed) {
  options_.Check();
  const std::size_t n = joint_names_.size();
  bias_.resize(n);
  for (auto& b : bias_) {
    const double length =
        options_.bias_min_m + (options_.bias_max_m - options_.bias_min_m) * Uniform();
    b = length * UnitVector();
  }
  mirror_.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    mirror_[j] = static_cast<int>(j);
    const std::string other = MirrorName(joint_names_[j]);
    for (std::size_t k = 0; k < n && !other.empty(); ++k) {
      if (joint_names_[k] == other) mirror_[j] = static_cast<int>(k);
    }
  }
}

double TrackerSimulator::Uniform() {
  // 53 random bits -> [0, 1): the same numbers with every standard library (unlike the
  // <random> distributions, whose algorithms are unspecified).
  constexpr double kScale = 1.0 / 9007199254740992.0;  // 2^-53
  return static_cast<double>(random_() >> 11) * kScale;
}

double TrackerSimulator::Gaussian() {
  // Box-Muller; 1 - u keeps the logarithm's argument in (0, 1].
  const double u = 1.0 - Uniform();
  const double v = Uniform();
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * v);
}

Eigen::Vector3d TrackerSimulator::UnitVector() {
  // Uniform on the sphere: z uniform in [-1, 1], azimuth uniform (Archimedes).
  const double z = 2.0 * Uniform() - 1.0;
  const double azimuth = 2.0 * M_PI * Uniform();
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(azimuth), r * std::sin(azimuth), z};
}

void TrackerSimulator::Track(int index, std::span<const Eigen::Vector3d> joints_in_camera,
                             bool faces_away, LandmarksFrame& out) {
  BODIES_CHECK(joints_in_camera.size() == joint_names_.size(), "one position per tracker joint");
  const std::size_t n = joint_names_.size();
  if (!faces_away) {
    swapped_ = false;
  } else if (!swapped_ && Uniform() < options_.swap_start_probability) {
    swapped_ = true;
  }
  out.index = index;
  out.positions.resize(n);
  out.confidence.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    // Draw every number whatever happens to the joint, so that one option does not shift the
    // random stream of the others.
    const double dropout = Uniform();
    const double outlier = Uniform();
    const Eigen::Vector3d outlier_direction = UnitVector();
    const Eigen::Vector3d noise(Gaussian(), Gaussian(), Gaussian());
    if (dropout < options_.dropout_probability) {
      out.positions[j].reset();
      out.confidence[j] = 0.0;
      continue;
    }
    // A swapped tracker labels the person's right joints as left ones: label j sees joint
    // mirror(j).
    const Eigen::Vector3d& truth =
        joints_in_camera[swapped_ ? static_cast<std::size_t>(mirror_[j]) : j];
    Eigen::Vector3d reported = truth + bias_[j] + options_.noise_sigma_m * noise;
    out.confidence[j] = options_.confidence;
    if (outlier < options_.outlier_probability) {
      reported += options_.outlier_offset_m * outlier_direction;
      out.confidence[j] = options_.outlier_confidence;
    }
    out.positions[j] = reported;
  }
}

bool FacesAwayFromCamera(const Eigen::Vector3d& forward_in_camera) {
  return forward_in_camera.z() > 0.0;
}

}  // namespace bodies
