#pragma once

// CPU z-buffer rasterizer: depth, per-pixel triangle and object ids, barycentrics, face normals
// and optionally Lambert-shaded or textured RGB, for one pinhole camera and several meshes.
//
// Why our own instead of OpenGL/EGL: it runs headless on any machine (CI, servers without a GPU
// or display), it is exact and deterministic (fixed-point edge functions with a top-left fill
// rule: every pixel centre is covered by exactly one of two triangles sharing an edge, the same
// bytes on every machine and thread count), and it gives what tracking needs besides depth: the
// triangle and the perspective-correct barycentrics under every pixel (mesh silhouettes and
// projective correspondences, DESIGN.md "The pipeline").
//
// Conventions: pixel (x, y) is sampled at its centre, which is the integer point (x, y) of the
// PinholeCamera projection u = fx X/Z + cx (OpenCV: x right, y down, z forward). Depth is Z along
// the optical axis in metres, as a depth camera reports it.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/camera.h"
#include "core/image.h"

namespace bodies {

// One mesh to draw. Non-owning: the arrays must outlive the Render() call.
struct MeshView {
  std::span<const double> vertices;            // 3V: x0 y0 z0 x1 ..., in the mesh's own frame
  std::span<const Eigen::Vector3i> triangles;  // indices into vertices
  Eigen::Isometry3d world_from_mesh = Eigen::Isometry3d::Identity();
  std::int16_t object_id = 0;     // person = 0, scene objects > 0 (written to RenderBuffers)
  Rgb8 colour = {200, 200, 200};  // albedo for Lambert shading when there is no texture
  // Optional texture: 3 UVs per triangle (BodyModel::corner_uvs; [0,1]^2, v up) and the image.
  std::span<const Eigen::Vector2f> corner_uvs;
  const Image<Rgb8>* texture = nullptr;
  // Skip triangles seen from behind. Only for closed meshes wound counter-clockwise when seen
  // from outside (OBJ/glTF convention); off by default, so a mesh of either winding draws right.
  bool cull_back_faces = false;
};

struct RasterizerOptions {
  // Triangles are clipped against the plane Z = near_m (camera frame). Below the 0.5 m minimum
  // range of Kinect-like sensors, so nothing they can measure is lost.
  double near_m = 0.05;
  bool render_rgb = false;      // fill RenderBuffers::rgb
  bool render_normals = false;  // fill RenderBuffers::normal (the Kinect noise model needs it)
  // Lambert shading with a light at the camera: albedo * (ambient + (1 - ambient) cos(incidence)).
  double ambient = 0.25;
  // Rows per band: the unit of binning and of parallel work. 16 rows keep a band's z-buffer in
  // L1 cache at 640 px and give 30 bands at 480 rows, enough to balance a few threads.
  int band_rows = 16;
  // Frames with fewer pixels than this run on the calling thread: below about 200x200 the
  // task overhead of splitting costs more than it saves.
  double parallel_min_pixels = 40000;
};

// Outputs, owned by the caller and reused across frames: Render() resizes them to the camera's
// size (allocating only when the size changes) and overwrites every pixel.
struct RenderBuffers {
  Image<float> depth_m;             // Z in metres; 0 = nothing
  Image<std::int32_t> triangle_id;  // index into that mesh's triangles; -1 = none
  Image<std::int16_t> object_id;    // MeshView::object_id; -1 = none
  // Perspective-correct barycentrics (b1, b2) of the pixel's centre ray on its triangle (a, b, c),
  // in the mesh's own corner order: point = (1 - b1 - b2) a + b1 b + b2 c.
  Image<Eigen::Vector2f> barycentric;
  Image<Eigen::Vector3f> normal;  // unit face normal, camera frame, facing the camera; 0 = none
  Image<Rgb8> rgb;                // shaded colour; black where nothing (render_rgb only)
};

class Rasterizer {
 public:
  explicit Rasterizer(const RasterizerOptions& options = {});

  // Draws `meshes` seen by `camera` at `camera_from_world`. At exactly equal depth the triangle
  // drawn first (meshes in order, then triangles in order) keeps the pixel; the result does not
  // depend on the number of threads.
  void Render(const PinholeCamera& camera, const Eigen::Isometry3d& camera_from_world,
              std::span<const MeshView> meshes, RenderBuffers& out);

  const RasterizerOptions& options() const { return options_; }

  // Scratch types (public so that the implementation's free helpers can name them).
  struct Vertex {
    Eigen::Vector3d in_camera;
    double u = 0, v = 0;  // projection (valid when in_camera.z() >= near_m)
  };
  // A triangle ready to scan: fixed-point screen corners (kSubpixelBits fractional bits) ordered
  // so that the signed area is positive, its pixel bounding box, and what interpolation needs.
  struct Setup {
    enum class State : std::uint8_t { kSkip, kDraw, kClip };
    std::array<std::int32_t, 3> x{}, y{};
    std::array<std::int32_t, 3> bias{};  // 0 on top and left edges, -1 elsewhere (fill rule)
    int min_x = 0, max_x = -1, min_y = 0, max_y = -1;
    // Corner weight over depth, w_i / Z_i = a_i x + b_i y + c_i, affine on screen (perspective-
    // correct interpolation). From the unsnapped corners, so depths are exact to rounding.
    std::array<double, 3> a{}, b{}, c{};
    // (b1, b2) of each corner on the mesh triangle: the unit corners, or points on its edges for
    // the pieces of a triangle clipped by the near plane.
    std::array<std::array<float, 2>, 3> corner_barycentric{};
    std::int32_t triangle = -1;
    std::int32_t mesh = -1;
    State state = State::kSkip;
  };

 private:
  RasterizerOptions options_;
  // Reused per frame: no allocation once the largest scene has been drawn.
  std::vector<Vertex> vertices_;  // all meshes' vertices in the camera frame
  void ResolveRow(const PinholeCamera& camera, std::span<const MeshView> meshes, int y,
                  RenderBuffers& out) const;

  std::vector<std::size_t> vertex_offset_;        // first vertex of each mesh
  std::vector<std::size_t> triangle_offset_;      // first setup slot of each mesh
  std::vector<Setup> setups_;                     // one slot per triangle (invalid when not drawn)
  std::vector<Setup> clipped_;                    // pieces of triangles crossing the near plane
  std::vector<std::vector<std::uint32_t>> bins_;  // per band: setup indices in draw order
  Image<std::int16_t> mesh_index_;                // which mesh won each pixel (scratch)
};

}  // namespace bodies
