#include "measure/mesh_measure.h"

#include <gtest/gtest.h>

#include "model/default_model.h"
#include "testing/input_error.h"

namespace bodies {
namespace {

// The regressed landmarks reproduce the model's own over its whole shape space, so a mesh of a
// shape measures as that shape does: within a millimetre (the landmarks only place the bands;
// the girths come from the mesh itself).
TEST(MeshMeasure, ARestMeshOfAShapeMeasuresAsTheShape) {
  const BodyModel model = MakeDefaultBodyModel();
  Eigen::VectorXd shape = Eigen::VectorXd::Zero(model.num_shapes());
  for (int k = 0; k < model.num_shapes(); k += 3) shape[k] = 0.1 * (1 + k % 5);
  const Measurements truth = MeasureBody(model, shape);
  const BodyModel mesh_model = ModelWithRestMesh(model, model.RestVertices(shape), "mesh.obj");
  const Measurements m = MeasureBody(mesh_model, Eigen::VectorXd());
  EXPECT_NEAR(m.chest_cm, truth.chest_cm, 0.1);
  EXPECT_NEAR(m.waist_cm, truth.waist_cm, 0.1);
  EXPECT_NEAR(m.hips_cm, truth.hips_cm, 0.1);
  EXPECT_NEAR(m.thigh_cm, truth.thigh_cm, 0.1);
  EXPECT_NEAR(m.upper_arm_cm, truth.upper_arm_cm, 0.1);
  EXPECT_NEAR(m.height_cm, truth.height_cm, 0.01);
}

TEST(MeshMeasure, AnotherTopologyIsAnInputErrorNamingTheFile) {
  const BodyModel model = MakeDefaultBodyModel();
  const std::string error =
      testing::ErrorOf([&] { ModelWithRestMesh(model, Eigen::VectorXd::Zero(30), "scan.ply"); });
  EXPECT_NE(error.find("scan.ply"), std::string::npos) << error;
  EXPECT_NE(error.find("has 10 vertices"), std::string::npos) << error;
}

}  // namespace
}  // namespace bodies
