#include "io/ply.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "model/mesh_export.h"
#include "model/primitive_models.h"
#include "testing/input_error.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

using testing::ErrorOf;
using testing::TempFolder;

std::string Write(const TempFolder& folder, const std::string& name, const std::string& bytes) {
  const std::string path = folder.File(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

template <typename T>
void Append(std::string& bytes, T value) {
  bytes.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

TEST(Ply, ReadsAsciiVerticesNormalsAndFanTriangulatedFaces) {
  TempFolder folder;
  const std::string path = Write(folder, "quad.ply",
                                 "ply\r\nformat ascii 1.0\ncomment a quad\nelement vertex 4\n"
                                 "property float x\nproperty float y\nproperty float z\n"
                                 "property uchar red\nproperty float nx\nproperty float ny\n"
                                 "property float nz\nelement face 1\n"
                                 "property list uchar int vertex_indices\nend_header\n"
                                 "0 0 0 255 0 0 1\n1 0 0 255 0 0 1\n1 1 0 255 0 0 1\n"
                                 "0 1.5 0 255 0 0 1\n4 0 1 2 3\n");
  const PlyMesh mesh = ReadPly(path);
  ASSERT_EQ(mesh.num_vertices(), 4);
  EXPECT_EQ(mesh.points[3], Eigen::Vector3d(0, 1.5, 0));
  ASSERT_EQ(mesh.normals.size(), 4u);
  EXPECT_EQ(mesh.normals[0], Eigen::Vector3d(0, 0, 1));
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_EQ(mesh.triangles[1], Eigen::Vector3i(0, 2, 3));
}

TEST(Ply, BinaryPointsRoundTripAndOtherElementsAreSkipped) {
  TempFolder folder;
  const std::vector<Eigen::Vector3d> points = {{0.5, 1.25, -2}, {3, 4, 5}};
  const std::string path = folder.File("points.ply");
  WritePlyPoints(path, points, {{0, 1, 0}, {1, 0, 0}}, "test");
  PlyMesh mesh = ReadPly(path);
  ASSERT_EQ(mesh.num_vertices(), 2);
  EXPECT_EQ(mesh.points[0], points[0]);
  EXPECT_EQ(mesh.normals[1], Eigen::Vector3d(1, 0, 0));
  EXPECT_TRUE(mesh.triangles.empty());

  // A camera element before the vertices, doubles, and a face list of int8 counts and uint indices.
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement camera 1\nproperty double f\n"
      "element vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
      "element face 1\nproperty list char uint vertex_index\nend_header\n";
  Append(bytes, 570.0);
  for (int i = 0; i < 9; ++i) Append(bytes, 0.1 * i);
  Append(bytes, static_cast<std::int8_t>(3));
  for (std::uint32_t i : {2u, 1u, 0u}) Append(bytes, i);
  mesh = ReadPly(Write(folder, "binary.ply", bytes));
  ASSERT_EQ(mesh.num_vertices(), 3);
  EXPECT_DOUBLE_EQ(mesh.points[2].z(), 0.8);
  ASSERT_EQ(mesh.triangles.size(), 1u);
  EXPECT_EQ(mesh.triangles[0], Eigen::Vector3i(2, 1, 0));
}

TEST(Ply, ReadsTheMeshesWePlyWriterWrites) {
  TempFolder folder;
  const BodyModel model = MakeCylinderModel();
  const std::string path = folder.File("box.ply");
  WritePly(path, model, model.vertex_mean);
  const PlyMesh mesh = ReadPly(path);
  ASSERT_EQ(mesh.num_vertices(), model.num_vertices());
  ASSERT_EQ(mesh.triangles.size(), model.triangles.size());
  for (int i = 0; i < model.num_vertices(); ++i)
    EXPECT_NEAR((mesh.points[i] - model.vertex_mean.segment<3>(3 * i)).norm(), 0, 1e-6);
  EXPECT_EQ(mesh.triangles.back(), model.triangles.back());
}

TEST(Ply, BadFilesGiveOneErrorNamingTheFileAndTheProblem) {
  TempFolder folder;
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  struct Case {
    std::string bytes, problem;
  };
  const Case cases[] = {
      {"PLY nope", "not a PLY file"},
      {"ply\nformat binary_big_endian 1.0\nelement vertex 0\nend_header\n", "binary_big_endian"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n", "lacks"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\n", "unknown property type"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no end_header"},
      {header + "0 0 0\n1 1 1\n3 0 1 2\n", "vertex index 2 out of range"},
      {header + "0 0 0\n1 1 1\n2 0 1\n", "fewer than 3 corners"},
      {header + "0 0 0\n1 1 zz\n3 0 1 1\n", "bad number 'zz' in vertex 1"},
      {header + "0 0 0\n1 1 nan\n3 0 1 1\n", "bad number 'nan'"},
      {header + "0 0 0\n1 1 1\n3 0", "data ends inside face 0"},
      {header + "0 0 0\n", "more than the file's"},
      {"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
       "property float y\nproperty float z\nend_header\n0123",
       "more than the file's"},
  };
  for (const Case& c : cases) {
    const std::string path = Write(folder, "bad.ply", c.bytes);
    const std::string error = ErrorOf([&] { ReadPly(path); });
    EXPECT_NE(error.find(path), std::string::npos) << error;
    EXPECT_NE(error.find(c.problem), std::string::npos) << c.problem << ": " << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
  EXPECT_NE(ErrorOf([&] { ReadPly(folder.File("missing.ply")); }).find("missing.ply"),
            std::string::npos);
}

}  // namespace
}  // namespace bodies
