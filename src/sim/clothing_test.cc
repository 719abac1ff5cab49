#include "sim/clothing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/error.h"
#include "measure/measurements.h"
#include "model/default_model.h"

namespace bodies {
namespace {

// The model with `displacement` folded into its mean mesh (the layer's outer surface).
BodyModel WithLayer(const BodyModel& model, const Eigen::VectorXd& displacement) {
  BodyModel out = model;
  out.vertex_mean += displacement;
  return out;
}

TEST(Clothing, LooseLayerIsOneToFourCmOnTheTorsoAndZeroOnHeadForearmsHandsAndFeet) {
  const BodyModel& model = DefaultBodyModel();
  const ClothingOptions options;
  const Eigen::VectorXd d = LooseLayerDisplacement(model, {}, options, 7);
  const std::vector<double> weights = LooseLayerWeights(model);
  const std::vector<int> dominant = DominantBoneOfVertices(model);
  double torso_min = INFINITY, torso_max = 0, bare_max = 0;
  for (int v = 0; v < model.num_vertices(); ++v) {
    const double offset = d.segment<3>(3 * v).norm();
    const std::string& bone = model.skeleton.bone_names[dominant[v]];
    if (weights[v] > 0.999) {
      torso_min = std::min(torso_min, offset);
      torso_max = std::max(torso_max, offset);
    }
    if (bone == "head" || bone.starts_with("lowerarm") || bone.starts_with("hand") ||
        bone.starts_with("foot"))
      bare_max = std::max(bare_max, offset);
  }
  std::printf("fully loose vertices: offset %.1f-%.1f mm; head, forearms, hands, feet: %.2f mm\n",
              1000 * torso_min, 1000 * torso_max, 1000 * bare_max);
  EXPECT_GE(torso_min, options.min_offset_m - 1e-9);
  EXPECT_LE(torso_max, options.max_offset_m + 1e-9);
  // The waves span most of the range (three waves of 0.5 m over a 0.5 m wide torso).
  EXPECT_GT(torso_max - torso_min, 0.5 * (options.max_offset_m - options.min_offset_m));
  EXPECT_LT(bare_max, 1e-3);

  EXPECT_EQ(d, LooseLayerDisplacement(model, {}, options, 7));
  EXPECT_NE(d, LooseLayerDisplacement(model, {}, options, 8));
}

// Measured with the body's own definitions, the layer's hips girth grows by about 2 pi times the
// offset (a convex tape around a surface moved out along its normals), the stature stays.
TEST(Clothing, OuterHipsGirthGrowsByTheLayerAndTheHeightStays) {
  const BodyModel& model = DefaultBodyModel();
  const ClothingOptions options;
  const Measurements body = MeasureBody(model, {});
  const BodyModel layer = WithLayer(model, LooseLayerDisplacement(model, {}, options, 3));
  const Measurements outer = MeasureBody(layer, {});
  std::printf(
      "body / outer (cm): hips %.1f / %.1f, chest %.1f / %.1f, waist %.1f / %.1f, "
      "thigh %.1f / %.1f, upper arm %.1f / %.1f, height %.2f / %.2f\n",
      body.hips_cm, outer.hips_cm, body.chest_cm, outer.chest_cm, body.waist_cm, outer.waist_cm,
      body.thigh_cm, outer.thigh_cm, body.upper_arm_cm, outer.upper_arm_cm, body.height_cm,
      outer.height_cm);
  const double two_pi_cm = 2 * std::numbers::pi * 100;
  for (const auto& [name, grown] : {std::pair{"hips", outer.hips_cm - body.hips_cm},
                                    std::pair{"waist", outer.waist_cm - body.waist_cm},
                                    std::pair{"chest", outer.chest_cm - body.chest_cm}}) {
    EXPECT_GT(grown, 0.8 * two_pi_cm * options.min_offset_m) << name;
    EXPECT_LT(grown, 1.1 * two_pi_cm * options.max_offset_m) << name;
  }
  EXPECT_GT(outer.thigh_cm, body.thigh_cm + 0.8 * two_pi_cm * options.min_offset_m);
  EXPECT_NEAR(outer.height_cm, body.height_cm, 0.2);
}

TEST(Clothing, BadOptionsAreInputErrors) {
  ClothingOptions options;
  options.min_offset_m = 0.05;  // above the maximum
  EXPECT_THROW(options.Check(), InputError);
  options = {};
  options.waves = 0;
  EXPECT_THROW(LooseLayerDisplacement(DefaultBodyModel(), {}, options, 1), InputError);
}

}  // namespace
}  // namespace bodies
