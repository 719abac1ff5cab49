#pragma once

// Measurements of a given rest-pose mesh in a model's topology (`bodies measure --mesh`): a
// MakeHuman export, a `body_rest.obj` of `bodies fit`, any mesh whose vertex i is model vertex i.
// The definitions are BodyMeasurer's (measure/measurements.h), unchanged; what the mesh does not
// carry are the joint landmarks they are anchored on (shoulders, elbows, hips, knees), so each
// landmark is regressed from the vertices around it: weights w over its K nearest mean-shape
// vertices with sum_k w_k v_k(s) = l(s) for the mean and every blendshape (least squares, the
// weights summing to 1 so the regressor moves with the mesh; the landmarks are linear in the
// shape, as the vertices are, so for a mesh in the model's span it is exact up to the fit).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "measure/measurements.h"
#include "model/body_model.h"

namespace bodies {

struct LandmarkRegressor {
  struct Entry {
    std::vector<int> vertices;
    std::vector<double> weights;
  };
  std::vector<Entry> landmarks;  // one per model.landmarks entry
  // Largest error of the regressor over the mean and every unit blendshape, metres.
  double max_error_m = 0;
};

// K nearest vertices per landmark (used by a triangle), ridge lambda on the weights.
LandmarkRegressor MakeLandmarkRegressor(const BodyModel& model, int neighbours = 48,
                                        double ridge = 1e-6);

// The model with `vertices` (3V, metres, rest pose, model frame) as its mean mesh and the
// regressed landmarks as their means: BodyMeasurer(result).Measure({}) measures the mesh.
// InputError naming `source` for a wrong vertex count or non-finite coordinates.
BodyModel ModelWithRestMesh(const BodyModel& model, const Eigen::VectorXd& vertices,
                            const std::string& source);

}  // namespace bodies
