#include "pipeline/site_visibility.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "model/skinning.h"

namespace bodies {
namespace {

bool IsArm(BodyPart p) { return p == BodyPart::kLeftArm || p == BodyPart::kRightArm; }
bool IsLeg(BodyPart p) { return p == BodyPart::kLeftLeg || p == BodyPart::kRightLeg; }

}  // namespace

SiteVisibility::SiteVisibility(const BodyModel& model, const Eigen::VectorXd& shape,
                               const Measurements& m) {
  Skinner skinner(model);
  skinner.SetShape(shape.size() == model.num_shapes() ? shape
                                                      : Eigen::VectorXd::Zero(model.num_shapes()));
  skinner.SetPose(Eigen::VectorXd::Zero(model.pose_size()));
  const Eigen::VectorXd& rest = skinner.rest_vertices();
  Eigen::VectorXd landmarks;
  skinner.LandmarkJacobians(landmarks, nullptr, nullptr);
  const std::vector<BodyPart> parts = BodyPartOfVertices(model);
  double soles = std::numeric_limits<double>::infinity();
  double crown = -soles;
  for (int i = 0; i < model.num_vertices(); ++i) {
    soles = std::min(soles, rest[3 * i + 1]);
    crown = std::max(crown, rest[3 * i + 1]);
  }
  // The upper arm's site: halfway between the shoulder and the elbow (both sides average).
  double arm_mid = -1;
  const int shoulders[2] = {model.FindLandmark("left_shoulder"),
                            model.FindLandmark("right_shoulder")};
  const int elbows[2] = {model.FindLandmark("left_elbow"), model.FindLandmark("right_elbow")};
  if (shoulders[0] >= 0 && shoulders[1] >= 0 && elbows[0] >= 0 && elbows[1] >= 0) {
    arm_mid = 0;
    for (int s = 0; s < 2; ++s)
      arm_mid += 0.25 * (landmarks[3 * shoulders[s] + 1] + landmarks[3 * elbows[s] + 1]);
    arm_mid -= soles;
  }
  const double cm = 0.01;
  const double chest = m.chest_height_cm * cm, waist = m.waist_height_cm * cm;
  const double hips = m.buttock_height_cm * cm;
  const double thigh = (m.crotch_height_cm * cm) - 0.03;
  const double top = crown - soles;
  for (int i = 0; i < model.num_vertices(); ++i) {
    const double h = rest[3 * i + 1] - soles;
    const BodyPart part = parts[static_cast<std::size_t>(i)];
    const auto near = [&](double site) { return std::abs(h - site) <= kSiteBandM; };
    const auto add = [&](MeasurementSite site) {
      vertices_[static_cast<std::size_t>(site)].push_back(i);
    };
    if (part == BodyPart::kTrunk && near(chest)) add(MeasurementSite::kChest);
    if (part == BodyPart::kTrunk && near(waist)) add(MeasurementSite::kWaist);
    if (!IsArm(part) && near(hips)) add(MeasurementSite::kHips);
    if (IsLeg(part) && near(thigh)) add(MeasurementSite::kThigh);
    if (IsArm(part) && arm_mid > 0 && near(arm_mid)) add(MeasurementSite::kUpperArm);
    if (h >= top - kSiteBandM) add(MeasurementSite::kHead);
    if (h <= kSiteBandM) add(MeasurementSite::kSoles);
  }
}

void SiteVisibility::AddFrame(const Eigen::VectorXd& posed, const PinholeCamera& camera) {
  const double margin = kBorderMarginPx;
  for (std::size_t s = 0; s < vertices_.size(); ++s) {
    const std::vector<int>& ids = vertices_[s];
    if (ids.empty()) continue;
    int inside = 0;
    for (const int i : ids) {
      const Eigen::Vector3d p = posed.segment<3>(3 * i);
      if (!(p.z() > 0)) continue;
      const Eigen::Vector2d uv = camera.Project(p);
      inside += uv.x() >= margin && uv.x() <= camera.width - 1 - margin && uv.y() >= margin &&
                uv.y() <= camera.height - 1 - margin;
    }
    if (inside >= kSeenShare * static_cast<double>(ids.size())) ++seen_[s];
  }
}

bool SiteVisibility::AllSeen() const {
  for (std::size_t s = 0; s < vertices_.size(); ++s)
    if (!vertices_[s].empty() && seen_[s] == 0) return false;
  return true;
}

std::string SiteVisibility::UnavailableReason(const std::string& name) const {
  const auto unseen = [&](MeasurementSite site) { return frames_seen(site) == 0; };
  if (name == "height") {
    if (unseen(MeasurementSite::kHead) && unseen(MeasurementSite::kSoles))
      return "neither the top of the head nor the soles were in view";
    if (unseen(MeasurementSite::kHead)) return "the top of the head was never in view";
    if (unseen(MeasurementSite::kSoles)) return "the soles were never in view";
    return "";
  }
  static const std::pair<const char*, MeasurementSite> kSites[] = {
      {"upper_arm", MeasurementSite::kUpperArm},
      {"thigh", MeasurementSite::kThigh},
      {"chest", MeasurementSite::kChest},
      {"waist", MeasurementSite::kWaist},
      {"hips", MeasurementSite::kHips}};
  for (const auto& [site_name, site] : kSites)
    if (name == site_name && unseen(site))
      return std::string("the ") + (name == "upper_arm" ? "upper arm" : name) +
             " site was never in view (cut by the image border)";
  return "";
}

}  // namespace bodies
