#include "sim/clothing.h"

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "core/error.h"
#include "model/mesh_export.h"

namespace bodies {
namespace {

// Bones whose skinning weight makes a vertex loose (name prefixes, both sides).
constexpr std::array<const char*, 5> kLooseBonePrefixes = {"pelvis", "spine", "clavicle", "thigh",
                                                           "upperleg"};

bool IsLooseBone(const std::string& name) {
  for (const char* prefix : kLooseBonePrefixes)
    if (name.starts_with(prefix)) return true;
  return false;
}

}  // namespace

void ClothingOptions::Check() const {
  if (!(min_offset_m >= 0 && min_offset_m <= max_offset_m && wavelength_m > 0 && waves >= 1)) {
    ThrowInputError("clothing options",
                    "offsets must satisfy 0 <= min <= max, wavelength > 0 and waves >= 1");
  }
}

std::vector<double> LooseLayerWeights(const BodyModel& model) {
  std::vector<bool> loose(static_cast<std::size_t>(model.num_bones()));
  for (int b = 0; b < model.num_bones(); ++b)
    loose[static_cast<std::size_t>(b)] = IsLooseBone(model.skeleton.bone_names[b]);
  std::vector<double> weights(static_cast<std::size_t>(model.num_vertices()), 0.0);
  for (int v = 0; v < model.num_vertices(); ++v)
    for (int k = model.weight_offset[v]; k < model.weight_offset[v + 1]; ++k)
      if (loose[static_cast<std::size_t>(model.weight_bone[k])])
        weights[static_cast<std::size_t>(v)] += model.weight_value[k];
  return weights;
}

Eigen::VectorXd LooseLayerDisplacement(const BodyModel& model, const Eigen::VectorXd& shape,
                                       const ClothingOptions& options, std::uint64_t seed) {
  options.Check();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> phase(0.0, 2 * std::numbers::pi);
  std::vector<Eigen::Vector3d> directions;
  std::vector<double> phases;
  for (int w = 0; w < options.waves; ++w) {
    Eigen::Vector3d d(normal(rng), normal(rng), normal(rng));
    directions.push_back(d.normalized() * (2 * std::numbers::pi / options.wavelength_m));
    phases.push_back(phase(rng));
  }
  const Eigen::VectorXd rest = model.RestVertices(shape);
  const Eigen::VectorXd normals = AreaWeightedVertexNormals(model, rest);
  const std::vector<double> weights = LooseLayerWeights(model);
  Eigen::VectorXd displacement = Eigen::VectorXd::Zero(rest.size());
  for (int v = 0; v < model.num_vertices(); ++v) {
    const double weight = weights[static_cast<std::size_t>(v)];
    if (weight == 0) continue;
    const Eigen::Vector3d p = rest.segment<3>(3 * v);
    double wave = 0;  // in [-1, 1]
    for (std::size_t w = 0; w < directions.size(); ++w)
      wave += std::sin(directions[w].dot(p) + phases[w]) / static_cast<double>(directions.size());
    const double offset =
        options.min_offset_m + 0.5 * (1 + wave) * (options.max_offset_m - options.min_offset_m);
    displacement.segment<3>(3 * v) = weight * offset * normals.segment<3>(3 * v);
  }
  return displacement;
}

}  // namespace bodies
