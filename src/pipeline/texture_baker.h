#pragma once

// Texture baking (paper §4, Fig. 12): every RGB frame of a tracked sequence is projected into the
// model's UV space, and each texel keeps the average of the colours that saw it, weighted by the
// foreshortening, the cosine between the surface normal and the viewing ray.
//
// The UV layout is rasterised once (BodyModel::corner_uvs): each texel whose centre lies inside a
// UV triangle remembers that triangle and its barycentrics. A frame then costs one render of the
// posed mesh (the z-buffer that says which surface the camera sees) and a gather over those
// texels, grouped by triangle: interpolate the posed point and normal, project it, keep it when it
// faces the camera and is the surface the z-buffer holds there, and add its bilinear RGB sample.
//
// Texture conventions (OBJ/glTF, what Blender and three.js read): u right, v up, so image row 0
// is v = 1; texel (x, y) is centred on uv = ((x + 0.5) / W, 1 - (y + 0.5) / H). The simulator's
// textured render (sim/rasterizer.h) samples nearest texels with centres at x / (W - 1), half a
// texel apart from this at the borders; it is only a test renderer.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "model/body_model.h"
#include "model/skinning.h"
#include "sim/rasterizer.h"

namespace bodies {

struct TextureBakerOptions {
  // Texels per side of the square texture. 1024: a body 2-3 m from a 640x480 depth camera is seen
  // at 4-5 mm per pixel, and 1024^2 texels over a body's ~1.8 m^2 (charts fill about half of the
  // atlas) are ~2 mm each, already finer than any frame; 2048 would cost 4x the memory and time
  // per frame for detail the camera never records.
  int texture_size = 1024;
  // Use every k-th AddFrame call (1 = all). Consecutive frames at 30 fps see nearly the same
  // view, so a stride of 2-5 loses little colour and saves the time.
  int frame_stride = 1;
  // Views at a cosine below this add nothing: at grazing angles (cos 0.2 = 78 degrees) a pixel
  // smears over a long strip of surface, and RGB-to-depth misregistration and edge pixels that mix
  // in the background dominate. The weight of a view is its cosine, so near this it is small.
  double min_cosine = 0.2;
  // A texel is visible when its depth is at most this far behind the z-buffer at its pixel, plus
  // one pixel's footprint times the surface slope (tan of the view angle): the texel and the pixel
  // centre are up to a pixel apart on the same sloped surface. 1 cm is far below the gap between
  // a limb and the torso behind it.
  double depth_tolerance_m = 0.01;
  // InputError for a size outside [8, 8192], a stride below 1, a cosine outside [0, 1) or a
  // negative tolerance.
  void Check() const;
};

class TextureBaker {
 public:
  // Rasterises the UV layout. Keeps a reference: the model must outlive the baker. InputError
  // (naming the model) when it has no per-corner UVs or a UV is not finite.
  explicit TextureBaker(const BodyModel& model, const TextureBakerOptions& options = {});

  // Adds one frame: posed_skinner holds the frame's shape and pose, so that its posed vertices are
  // in the camera frame of `rgb` (RGB registered to depth: the same camera). Only every
  // frame_stride-th call is used; returns whether this one was. No allocation once the first
  // frame of a camera size has been added. InputError when rgb is not camera.width x height or
  // the camera is not usable; BODIES_CHECK when the skinner's model is not the baker's.
  bool AddFrame(const Skinner& posed_skinner, const Image<Rgb8>& rgb, const PinholeCamera& camera);

  // The texture (texture_size^2, row 0 = v 1): observed texels are their weighted mean colour;
  // texels of the UV charts never observed are filled from the nearest observed texels of the
  // same chart (a breadth-first dilation, each layer the mean of the layer before), whole charts
  // never observed by the mean observed colour, and texels outside every chart from the nearest
  // chart texel, so that seams and mipmaps never pull in black. Mid grey when nothing was seen.
  Image<Rgb8> Finish() const;
  // 255 where a texel was observed in at least one frame, 0 elsewhere (same size as Finish()).
  Image<std::uint8_t> ObservedMask() const;
  // Observed texels over chart texels (texels the UV layout covers), in [0, 1].
  double ObservedFraction() const;

  int chart_texels() const { return static_cast<int>(texel_index_.size()); }
  int frames_used() const { return frames_used_; }
  const TextureBakerOptions& options() const { return options_; }

 private:
  void ComputeCharts();

  const BodyModel& model_;
  TextureBakerOptions options_;
  double orientation_sign_ = 1;  // -1 when the mesh winds clockwise seen from outside

  // Chart texels sorted by triangle (structure of arrays): texel_index_ is y * size + x,
  // triangle_first_[t] .. triangle_first_[t + 1] are triangle t's texels.
  std::vector<std::int32_t> texel_index_;
  std::vector<Eigen::Vector2f> texel_barycentric_;  // (b1, b2): (1 - b1 - b2) a + b1 b + b2 c
  std::vector<std::int32_t> triangle_first_;
  std::vector<std::int32_t> texel_chart_;     // UV island of each chart texel
  std::vector<Eigen::Vector4f> accumulated_;  // weighted r, g, b and the weight sum per texel

  // Per-frame buffers, reused.
  Rasterizer rasterizer_;
  RenderBuffers render_;
  Eigen::VectorXd posed_vertices_;
  Eigen::VectorXd vertex_normals_;
  int calls_ = 0;
  int frames_used_ = 0;
};

// `texture` as the bytes of a PNG file (OpenCV's encoder), e.g. for GltfOptions::base_color_png;
// InputError when it is empty or cannot be encoded.
std::vector<unsigned char> EncodeTexturePng(const Image<Rgb8>& texture);

// Writes `texture` as a PNG (EncodeTexturePng, through WriteFileAtomically); InputError naming
// the path when it cannot be written.
void WriteTexturePng(const std::string& path, const Image<Rgb8>& texture);

// A textured mesh in one folder: the texture PNG beside the OBJ and its MTL (STEM.mtl, map_Kd =
// the PNG's file name), via model/mesh_export.h. `vertices`: 3V, e.g. model.RestVertices(shape).
// texture_file_name is relative to the OBJ's folder (default "texture.png").
void WriteTexturedObj(const std::string& obj_path, const BodyModel& model,
                      const Eigen::VectorXd& vertices, const Image<Rgb8>& texture,
                      const std::string& texture_file_name = "texture.png");

}  // namespace bodies
