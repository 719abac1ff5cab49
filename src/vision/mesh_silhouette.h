#pragma once

// Silhouette of the rendered template mesh (paper §2.4): the boundary pixels of the rendered
// mask (the mask minus its erosion), the mesh vertex each shows, and the outward 2D normal there.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "core/image.h"
#include "vision/region_gradient.h"

namespace bodies {

struct SilhouetteOptions {
  double blur_sigma_px = 2.0;  // the same Gaussian as the depth contour's, so normals compare
  float min_gradient = 1e-3f;  // of the blurred 0/1 mask, per pixel (a step peaks near 0.2)

  void Check() const;  // throws InputError
};

struct SilhouetteVertex {
  int vertex = -1;         // mesh vertex index
  Eigen::Vector2f pixel;   // mean of the boundary pixels that show it (u, v)
  Eigen::Vector2f normal;  // unit, outward, the normalized sum of those pixels' normals
};

class MeshSilhouetteExtractor {
 public:
  explicit MeshSilhouetteExtractor(const SilhouetteOptions& options = {});

  // triangle_ids: rendered triangle per pixel, -1 = background. barycentrics: per pixel, the
  // weights of the triangle's 1st and 2nd corners (the 3rd is 1 - both). triangles: corner
  // vertex indices. Each boundary pixel shows the corner of largest weight; vertices are
  // deduplicated, in order of first appearance (row-major). Throws InputError on mismatched
  // sizes, a triangle id out of range or a negative vertex index.
  void Extract(const Image<std::int32_t>& triangle_ids, const Image<Eigen::Vector2f>& barycentrics,
               std::span<const Eigen::Vector3i> triangles,
               std::vector<SilhouetteVertex>* silhouette);

 private:
  SilhouetteOptions options_;
  Image<std::uint8_t> mask_;
  Image<std::uint8_t> eroded_;
  Image<float> region_;
  std::vector<Eigen::Vector2i> boundary_;
  std::vector<int> slot_of_vertex_;  // -1, or the vertex's index in the output
  std::vector<int> pixels_of_slot_;
  RegionGradient gradient_;
};

}  // namespace bodies
