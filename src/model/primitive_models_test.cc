#include "model/primitive_models.h"

#include <gtest/gtest.h>

#include <cmath>

namespace bodies {
namespace {

// Signed volume by the divergence theorem: positive when every triangle faces outward.
double SignedVolume(const BodyModel& model) {
  double volume = 0;
  for (const auto& t : model.triangles) {
    const Eigen::Vector3d a = model.vertex_mean.segment<3>(3 * t[0]);
    const Eigen::Vector3d b = model.vertex_mean.segment<3>(3 * t[1]);
    const Eigen::Vector3d c = model.vertex_mean.segment<3>(3 * t[2]);
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

TEST(PrimitiveModels, CylinderIsClosedAndFacesOutward) {
  CylinderModelOptions o;
  const BodyModel model = MakeCylinderModel(o);
  // Inscribed polygon area times length: the tessellated cylinder's exact volume.
  const double polygon_area =
      0.5 * o.segments * o.radius_x_m * o.radius_z_m * std::sin(2 * M_PI / o.segments);
  EXPECT_NEAR(SignedVolume(model), polygon_area * o.length_m, 1e-9);
}

TEST(PrimitiveModels, BranchFacesOutwardToo) {
  CylinderModelOptions o;
  o.with_branch = true;
  const BodyModel with = MakeCylinderModel(o);
  o.with_branch = false;
  const BodyModel without = MakeCylinderModel(o);
  EXPECT_GT(SignedVolume(with) - SignedVolume(without), 0.0);
}

}  // namespace
}  // namespace bodies
