// Loads the embedded default body model from the installed libraries and measures its mean
// shape; run_consumer_test.sh compares the numbers with the installed `bodies model info`.

#include <Eigen/Core>
#include <cstdio>

#include "measure/measurements.h"
#include "model/default_model.h"

#ifndef BODIES_PACKAGE_VERSION
#define BODIES_PACKAGE_VERSION "unknown"  // built through bodies.pc, which has no define
#endif

int main() {
  const bodies::BodyModel& model = bodies::DefaultBodyModel();
  const bodies::Measurements measured = bodies::MeasureBody(model, Eigen::VectorXd());
  std::printf("package %s\n", BODIES_PACKAGE_VERSION);
  std::printf("vertices %d\n", model.num_vertices());
  std::printf("blendshapes %d\n", model.num_shapes());
  std::printf("height_cm %.1f\n", measured.height_cm);
  std::printf("waist_cm %.1f\n", measured.waist_cm);
  return 0;
}
