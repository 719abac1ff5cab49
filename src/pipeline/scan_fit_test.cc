#include "pipeline/scan_fit.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "measure/measurements.h"
#include "model/default_model.h"
#include "model/model_spec.h"
#include "model/primitive_models.h"
#include "sim/fused_scan.h"
#include "testing/input_error.h"
#include "testing/shared_data.h"

namespace bodies {
namespace {

TEST(ScanFit, UpFromAxisTakesEachAxisToPlusY) {
  const std::pair<const char*, Eigen::Vector3d> axes[] = {
      {"y", Eigen::Vector3d::UnitY()}, {"-y", -Eigen::Vector3d::UnitY()},
      {"z", Eigen::Vector3d::UnitZ()}, {"-Z", -Eigen::Vector3d::UnitZ()},
      {"x", Eigen::Vector3d::UnitX()}, {"-x", -Eigen::Vector3d::UnitX()}};
  for (const auto& [name, axis] : axes) {
    const Eigen::Matrix3d r = UpFromAxis(name);
    EXPECT_NEAR((r * axis - Eigen::Vector3d::UnitY()).norm(), 0, 1e-12) << name;
    EXPECT_NEAR(r.determinant(), 1, 1e-12) << name;
  }
  EXPECT_NE(testing::ErrorOf([] { UpFromAxis("up"); }).find("--up up"), std::string::npos);
}

TEST(ScanFit, TooFewPointsIsAnInputErrorNamingTheScan) {
  const BodyModel model = MakeCylinderModel();
  Scan scan;
  for (int i = 0; i < 50; ++i) scan.points.emplace_back(0.001 * i, 0, 0);
  const std::string error =
      testing::ErrorOf([&] { FitScan(model, scan, ScanFitOptions{}, "few.ply"); });
  EXPECT_NE(error.find("few.ply"), std::string::npos) << error;
}

// The fused scan of `sim`'s subject, rotated so that its up is the scan's +Z and back (as
// fit-scan --up z does), fitted at the default settings; the heading must be found.
struct FittedScan {
  Measurements truth, fit;
  ScanFitResult result;
};
FittedScan FitSimulatedScan(const BodyModel& model, const SimulatorOptions& sim, int views) {
  FusedScanOptions fused;
  fused.views = views;
  const FusedScan simulated = MakeFusedScan(model, "model", sim, fused);
  Scan scan;
  const Eigen::Matrix3d scan_from_up = UpFromAxis("z").transpose();
  for (const Eigen::Vector3d& p : simulated.points)
    scan.points.push_back(UpFromAxis("z") * (scan_from_up * p));
  // A stray point far off (a reflection): dropped, and no grid of 500 m at 4 cm.
  scan.points.emplace_back(500, 0, 0);
  FittedScan out;
  out.result = FitScan(model, scan, ScanFitOptions{}, "scan.ply");
  out.truth = MeasureBody(simulated.subject_model, simulated.shape);
  out.fit = MeasureBody(model, out.result.shape);
  const double heading = simulated.truth["scan"]["heading_rad"].get<double>();
  const double heading_error =
      std::remainder(out.result.heading_rad - heading, 2 * std::numbers::pi);
  // The hypotheses are 30 degrees apart: the chosen one is one of the two around the truth.
  EXPECT_LT(std::abs(heading_error), std::numbers::pi / 6)
      << out.result.heading_rad << " vs " << heading;
  return out;
}

// Ideal depth (no sensor noise) from 8 views of a default-model subject: every girth within
// 3 mm, the stature within 3 mm (the scan says all there is; what is left is the fit's own).
TEST(ScanFit, AnIdealFusedScanGivesTheGirthsWithinThreeMillimetres) {
  const BodyModel model = MakeDefaultBodyModel();
  SimulatorOptions sim;
  sim.seed = 3;
  sim.motion = "apose";
  sim.noise = false;
  const FittedScan f = FitSimulatedScan(model, sim, 8);
  EXPECT_GT(f.result.explained, 0.95);
  EXPECT_NEAR(f.fit.chest_cm, f.truth.chest_cm, 0.3);
  EXPECT_NEAR(f.fit.waist_cm, f.truth.waist_cm, 0.3);
  EXPECT_NEAR(f.fit.hips_cm, f.truth.hips_cm, 0.3);
  EXPECT_NEAR(f.fit.thigh_cm, f.truth.thigh_cm, 0.3);
  EXPECT_NEAR(f.fit.upper_arm_cm, f.truth.upper_arm_cm, 0.3);
  EXPECT_NEAR(f.fit.height_cm, f.truth.height_cm, 0.3);
}

// A Kinect v1 scan (12 views at 2.3-2.7 m) of MakeHuman subject 2, one of the subjects the scan
// settings were chosen on (docs/2026-12-20-scans.md): each girth within its ISO 20685-1 limit on
// the mean error (9 mm, 4 mm for the upper arm). One subject is no mean: the held-out table is
// scripts/eval_scan.sh's.
TEST(ScanFit, AKinectScanOfAMakeHumanSubjectGivesTheGirthsWithinIsoLimits) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  const BodyModel model = LoadModel("makehuman:" + dir, "macro+measure");
  SimulatorOptions sim;
  sim.seed = 2;
  sim.motion = "apose";
  const FittedScan f = FitSimulatedScan(model, sim, 12);
  EXPECT_GT(f.result.explained, 0.9);
  EXPECT_NEAR(f.fit.chest_cm, f.truth.chest_cm, 0.9);
  EXPECT_NEAR(f.fit.waist_cm, f.truth.waist_cm, 0.9);
  EXPECT_NEAR(f.fit.hips_cm, f.truth.hips_cm, 0.9);
  EXPECT_NEAR(f.fit.thigh_cm, f.truth.thigh_cm, 0.9);
  EXPECT_NEAR(f.fit.upper_arm_cm, f.truth.upper_arm_cm, 0.4);
}

}  // namespace
}  // namespace bodies
