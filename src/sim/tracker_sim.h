#pragma once

// Simulated skeleton tracker: turns ground-truth tracker joints into what a NiTE-like tracker
// reports (DESIGN.md, "a simulated skeleton tracker"): a constant per-joint bias (a tracker's
// joints are not the anatomical points), per-frame noise, dropouts (null, confidence 0),
// occasional outliers, and left/right swaps when the person faces away from the camera (NiTE
// assumes a frontal user and mirrors the labels). Every random choice comes from one seeded
// generator, so a seed gives the same output on every run.

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "io/landmarks_file.h"

namespace bodies {

struct TrackerSimOptions {
  std::uint64_t seed = 1;
  double bias_min_m = 0.02;            // per-joint constant offset length, uniform in
  double bias_max_m = 0.05;            //   [min, max], direction uniform on the sphere
  double noise_sigma_m = 0.01;         // per-frame isotropic Gaussian noise per axis
  double dropout_probability = 0.02;   // a joint is missing in a frame (null, confidence 0)
  double outlier_probability = 0.005;  // a joint lands far off in a frame
  double outlier_offset_m = 0.3;       // length of an outlier's offset (random direction)
  double outlier_confidence = 0.5;     // NiTE reports such joints with middling confidence
  double confidence = 1.0;             // confidence of a normally tracked joint
  // While the person faces away, each frame starts a swap with this probability; a swap lasts
  // until the person faces the camera again (NiTE keeps a mirrored skeleton once it has one).
  double swap_start_probability = 0.25;

  void Check() const;  // InputError on a negative length, a probability outside [0, 1], min > max
};

class TrackerSimulator {
 public:
  // `joint_names`: the joints given to Track(), in order (left_* pairs with right_* for swaps).
  TrackerSimulator(std::vector<std::string> joint_names, const TrackerSimOptions& options = {});

  const std::vector<std::string>& joint_names() const { return joint_names_; }
  const std::vector<Eigen::Vector3d>& bias() const { return bias_; }  // per joint, metres
  bool swapped() const { return swapped_; }  // whether the last Track() mirrored the labels

  // One frame: `joints_in_camera` are the true positions (camera frame, metres) in joint_names()
  // order; `faces_away` says whether the person's front points away from the camera. Fills
  // `out` (reusing its storage) with the frame `index`.
  void Track(int index, std::span<const Eigen::Vector3d> joints_in_camera, bool faces_away,
             LandmarksFrame& out);

 private:
  double Uniform();              // [0, 1)
  double Gaussian();             // standard normal
  Eigen::Vector3d UnitVector();  // uniform on the sphere

  std::vector<std::string> joint_names_;
  TrackerSimOptions options_;
  std::mt19937_64 random_;
  std::vector<Eigen::Vector3d> bias_;
  std::vector<int> mirror_;  // index of the other side's joint (itself for centre joints)
  bool swapped_ = false;
};

// Whether a person whose front points along `forward_in_camera` (camera frame: z away from the
// camera) shows the camera their back: the front points away, with z > 0.
bool FacesAwayFromCamera(const Eigen::Vector3d& forward_in_camera);

}  // namespace bodies
