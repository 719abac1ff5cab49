#include "measure/mesh_measure.h"

#include <algorithm>
#include <numeric>

#include <Eigen/Dense>

#include "core/error.h"

namespace bodies {

LandmarkRegressor MakeLandmarkRegressor(const BodyModel& model, int neighbours, double ridge) {
  LandmarkRegressor out;
  const int ns = model.num_shapes();
  std::vector<char> used(static_cast<std::size_t>(model.num_vertices()), 0);
  for (const Eigen::Vector3i& t : model.triangles)
    for (int k = 0; k < 3; ++k) used[static_cast<std::size_t>(t[k])] = 1;
  std::vector<int> candidates;
  for (int v = 0; v < model.num_vertices(); ++v)
    if (used[static_cast<std::size_t>(v)]) candidates.push_back(v);
  for (const Landmark& landmark : model.landmarks) {
    const int k = std::min<int>(neighbours, static_cast<int>(candidates.size()));
    std::vector<int> nearest = candidates;
    const auto distance = [&](int v) {
      return (model.vertex_mean.segment<3>(3 * v) - landmark.mean).squaredNorm();
    };
    std::partial_sort(nearest.begin(), nearest.begin() + k, nearest.end(),
                      [&](int a, int b) { return distance(a) < distance(b); });
    nearest.resize(static_cast<std::size_t>(k));
    // Rows: 3 per shape sample (mean, then each unit blendshape), then sum w = 1 (weighted).
    const int samples = ns + 1;
    Eigen::MatrixXd a(3 * samples + 1, k);
    Eigen::VectorXd b(3 * samples + 1);
    constexpr double kSumWeight = 10.0;
    for (int s = 0; s < samples; ++s) {
      for (int c = 0; c < k; ++c) {
        const int v = nearest[static_cast<std::size_t>(c)];
        Eigen::Vector3d p = model.vertex_mean.segment<3>(3 * v);
        if (s > 0) p = p + model.vertex_basis.block(3 * v, s - 1, 3, 1);
        a.block<3, 1>(3 * s, c) = p;
      }
      Eigen::Vector3d l = landmark.mean;
      if (s > 0) l = l + landmark.basis.col(s - 1);
      b.segment<3>(3 * s) = l;
    }
    a.row(3 * samples).setConstant(kSumWeight);
    b[3 * samples] = kSumWeight;
    const Eigen::MatrixXd normal = a.transpose() * a + ridge * Eigen::MatrixXd::Identity(k, k);
    const Eigen::VectorXd w = normal.ldlt().solve(a.transpose() * b);
    const Eigen::VectorXd residual = a.topRows(3 * samples) * w - b.head(3 * samples);
    for (int s = 0; s < samples; ++s)
      out.max_error_m = std::max(out.max_error_m, residual.segment<3>(3 * s).norm());
    out.landmarks.push_back({nearest, std::vector<double>(w.data(), w.data() + k)});
  }
  return out;
}

BodyModel ModelWithRestMesh(const BodyModel& model, const Eigen::VectorXd& vertices,
                            const std::string& source) {
  if (vertices.size() != 3 * static_cast<Eigen::Index>(model.num_vertices()))
    ThrowInputError(source, "has " + std::to_string(vertices.size() / 3) + " vertices, the model " +
                                model.name + " has " + std::to_string(model.num_vertices()) +
                                " (not in its topology)");
  if (!vertices.allFinite()) ThrowInputError(source, "has a non-finite coordinate");
  const LandmarkRegressor regressor = MakeLandmarkRegressor(model);
  BodyModel out = model;
  out.vertex_mean = vertices;
  for (std::size_t j = 0; j < out.landmarks.size(); ++j) {
    const LandmarkRegressor::Entry& e = regressor.landmarks[j];
    Eigen::Vector3d l = Eigen::Vector3d::Zero();
    for (std::size_t c = 0; c < e.vertices.size(); ++c)
      l += e.weights[c] * vertices.segment<3>(3 * e.vertices[c]);
    out.landmarks[j].mean = l;
  }
  return out;
}

}  // namespace bodies
