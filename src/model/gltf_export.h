#pragma once

// glTF 2.0 binary (.glb) writer: the body as a skinned mesh with one morph target per
// blendshape, its skeleton as a glTF skin and, optionally, a pose sequence as an animation
// (DESIGN.md: `body.glb`, opens in Blender and three.js).
//
// What the file holds:
//  - base positions = the rest mesh AT THE GIVEN SHAPE (model.RestVertices(shape)), with
//    area-weighted normals and, when the model has per-corner UVs, TEXCOORD_0 (v flipped: glTF's
//    origin is the top-left corner). UV seams split model vertices (VertexSplitForGltf);
//  - one morph target per blendshape: POSITION deltas = its column of vertex_basis, names in
//    mesh.extras.targetNames, default weights 0. glTF cannot move joints with morph weights, so
//    the skeleton is built at the given shape and the sliders only move the surface relative to
//    it (a slider far from 0 leaves the joints where the given shape put them);
//  - a skin: one node per bone with its local rest TRS (rotation from Skeleton::rest_rotation,
//    translation from the shaped bone heads), inverseBindMatrices = inverse of each bone's rest
//    model_from_bone, JOINTS_0 / WEIGHTS_0 with at most 4 influences per vertex (glTF's single
//    set: the 4 largest weights are kept and renormalised to sum 1);
//  - an animation (GltfOptions::poses): per keyframe, bone j's node rotation is
//    rest_local_rotation_j * E_xyz(beta_j) (skinning.h: M_j = M_parent R_rest_j E R_rest_j^T,
//    so the bone frame M_j R_rest_j = M_parent R_rest_j E) and the root's is
//    E_yxz(root) * R_rest_root, its translation the rest head plus the pose's translation.
//    Standard glTF skinning then reproduces Skinner's posed vertices at each keyframe (up to
//    float storage and the 4-influence limit).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/body_model.h"

namespace bodies {

struct GltfOptions {
  // Keyframe rate of the animation (frames per second); keyframe k is at time k / fps.
  double fps = 30.0;
  // Pose vectors (layout in skinning.h, model.pose_size() each); empty: no animation.
  std::vector<Eigen::VectorXd> poses;
  std::string animation_name = "motion";
  // Linear RGBA base colour of the single material (a neutral skin tone) when untextured.
  Eigen::Vector4d base_color{0.8, 0.6, 0.5, 1.0};
  // A PNG file's bytes: the base colour texture over the model's corner UVs, in the conventions
  // of pipeline/texture_baker.h (row 0 is v = 1). Empty: untextured. Embedded in the glb's buffer
  // as the material's baseColorTexture (TEXCOORD_0), with a white base colour factor so that the
  // texture alone colours the body.
  std::vector<unsigned char> base_color_png;
};

// Writes `path` (.glb). shape: S weights or empty (mean shape). Throws InputError naming `path`
// for a wrong shape or pose size, non-finite values, fps <= 0, a texture that is not a PNG or a
// texture for a model without UVs, or an unwritable path.
void WriteGlb(const std::string& path, const BodyModel& model, const Eigen::VectorXd& shape,
              const GltfOptions& options = {});

// How the glTF vertices and indices relate to the model's: glTF vertices are the distinct
// (model vertex, corner UV) pairs over the triangles' corners, in first-use order; without UVs,
// the vertices that some triangle uses. Vertices that no triangle uses are dropped.
struct GltfVertexSplit {
  std::vector<int> model_vertex;   // per glTF vertex, the model vertex it copies
  std::vector<int> corner_vertex;  // per triangle corner (3T), its glTF vertex
};
GltfVertexSplit VertexSplitForGltf(const BodyModel& model);

}  // namespace bodies
