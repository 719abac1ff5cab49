#pragma once

// Mesh writers: Wavefront OBJ (with an optional MTL material referencing a texture image) and
// binary PLY, both in the model frame and in metres (DESIGN.md: `body_rest.obj`, the textured scan
// output, `bodies model export`).
//
// Every file is written through WriteFileAtomically. Bad input (a vertex array of the wrong size,
// non-finite coordinates, a missing output folder) throws InputError naming the output path, and
// nothing is left behind.

#include <Eigen/Core>
#include <string>

#include "model/body_model.h"

namespace bodies {

struct ObjOptions {
  // `vt` lines and v/vt face corners when the model has per-corner UVs (BodyModel::corner_uvs).
  bool write_uvs = true;
  // `vn` lines: area-weighted vertex normals of the written vertices (one per vertex).
  bool write_normals = true;
  // Empty: no material. Otherwise the image file name (relative to the OBJ, e.g. "texture.png")
  // that the material's diffuse map (map_Kd) references; the material goes to STEM.mtl beside
  // the OBJ, which the OBJ names with `mtllib`.
  std::string texture_image;
  // Name of the material (`newmtl` / `usemtl`) when texture_image is set.
  std::string material_name = "body";
};

// vertices: 3V coordinates (x0 y0 z0 x1 ...) of the model's vertices, e.g. model.RestVertices(s)
// or Skinner::PoseVertices. Writes every vertex (also those no triangle uses) so that OBJ vertex
// i is model vertex i.
void WriteObj(const std::string& path, const BodyModel& model, const Eigen::VectorXd& vertices,
              const ObjOptions& options = {});

// Binary little-endian PLY: `vertex` (float x, y, z) and `face` (uchar count, int indices).
void WritePly(const std::string& path, const BodyModel& model, const Eigen::VectorXd& vertices);

// The rest mesh at `shape` (empty = mean shape), in the format named by the extension of `path`
// (case-insensitive): .obj (default ObjOptions), .ply, or .glb (WriteGlb with default
// GltfOptions). Any other extension throws InputError.
void WriteMesh(const std::string& path, const BodyModel& model, const Eigen::VectorXd& shape);

// Unit vertex normals (3V) of the mesh with the given 3V coordinates: the area-weighted mean of
// the adjacent triangles' normals (the cross product's length is twice the area, so summing raw
// cross products weights by area). Vertices with no (or only degenerate) triangles get +Y.
Eigen::VectorXd AreaWeightedVertexNormals(const BodyModel& model, const Eigen::VectorXd& vertices);

}  // namespace bodies
