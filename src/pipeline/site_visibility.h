#pragma once
// Which measurement sites a sequence showed (DESIGN.md "Real recordings": a measurement whose
// site was never in view is reported unavailable, never extrapolated). A site is seen in a
// frame when at least kSeenShare of its vertices project inside the image, kBorderMarginPx from
// its edges, in front of the camera (half: a simulated turn's soles, 10 px above the image's
// bottom in the rest pose, have 76 % of their vertices inside when the toes point at the camera). A
// site's vertices are those of the fitted rest body near the site's height (kSiteBandM) on the
// site's body part: chest and waist on the trunk, hips on the trunk and legs, thigh on the legs,
// upper arm on the arms; stature needs the top of the head and the soles (the top and bottom
// kSiteBandM of the body) each seen.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "measure/measurements.h"
#include "model/body_model.h"

namespace bodies {

enum class MeasurementSite { kUpperArm, kThigh, kChest, kWaist, kHips, kHead, kSoles };
inline constexpr int kNumMeasurementSites = 7;

class SiteVisibility {
 public:
  static constexpr double kSiteBandM = 0.02;
  static constexpr double kSeenShare = 0.5;
  static constexpr int kBorderMarginPx = 4;

  // The sites of `model` at `shape` (S weights), measured as `m`.
  SiteVisibility(const BodyModel& model, const Eigen::VectorXd& shape, const Measurements& m);

  // One tracked frame: `posed` is 3V camera-frame vertices of the fitted pose.
  void AddFrame(const Eigen::VectorXd& posed, const PinholeCamera& camera);

  int frames_seen(MeasurementSite site) const { return seen_[static_cast<std::size_t>(site)]; }
  // Every site (with vertices) seen at least once: further frames change no verdict.
  bool AllSeen() const;
  // Why the measurement `name` (MeasurementsToJson's keys) is unavailable, or "" when its site
  // (for "height": the head and the soles) was seen in at least one frame.
  std::string UnavailableReason(const std::string& name) const;

 private:
  std::array<std::vector<int>, kNumMeasurementSites> vertices_;
  std::array<int, kNumMeasurementSites> seen_{};
};

}  // namespace bodies
