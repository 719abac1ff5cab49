#include "model/mesh_export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include "core/error.h"
#include "model/primitive_models.h"
#include "testing/skinning_checks.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

using testing::TempFolder;

BodyModel SmallBranchedCylinder() {
  CylinderModelOptions o;
  o.with_branch = true;
  o.rings = 7;
  o.segments = 10;
  return MakeCylinderModel(o);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct ObjContents {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector2d> vt;
  std::vector<Eigen::Vector3d> vn;
  // Per corner: 0-based v, vt, vn indices (-1 when absent).
  std::vector<Eigen::Vector3i> corners;
  int faces = 0;
  std::string mtllib;
  std::string usemtl;
};

ObjContents ParseObj(const std::string& path) {
  ObjContents obj;
  std::istringstream in(ReadFile(path));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string tag;
    fields >> tag;
    if (tag == "v") {
      Eigen::Vector3d p;
      fields >> p.x() >> p.y() >> p.z();
      obj.v.push_back(p);
    } else if (tag == "vt") {
      Eigen::Vector2d p;
      fields >> p.x() >> p.y();
      obj.vt.push_back(p);
    } else if (tag == "vn") {
      Eigen::Vector3d p;
      fields >> p.x() >> p.y() >> p.z();
      obj.vn.push_back(p);
    } else if (tag == "f") {
      std::string corner;
      while (fields >> corner) {
        Eigen::Vector3i c(-1, -1, -1);
        std::istringstream parts(corner);
        std::string part;
        for (int k = 0; k < 3 && std::getline(parts, part, '/'); ++k) {
          if (!part.empty()) c[k] = std::stoi(part) - 1;
        }
        obj.corners.push_back(c);
      }
      ++obj.faces;
    } else if (tag == "mtllib") {
      fields >> obj.mtllib;
    } else if (tag == "usemtl") {
      fields >> obj.usemtl;
    }
  }
  return obj;
}

// Per-corner UVs from the corner's vertex (a planar projection): enough to check that OBJ
// corners reference the right vt values.
void AddPlanarUvs(BodyModel& model) {
  for (const Eigen::Vector3i& t : model.triangles) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = model.vertex_mean.segment<3>(3 * t[k]);
      model.corner_uvs.emplace_back(static_cast<float>(0.5 + p.x()), static_cast<float>(p.y()));
    }
  }
}

TEST(ObjExport, RoundTripsVerticesUvsNormalsAndFaces) {
  TempFolder folder;
  BodyModel model = SmallBranchedCylinder();
  AddPlanarUvs(model);
  std::mt19937 rng(3);
  const Eigen::VectorXd vertices = model.RestVertices(testing::RandomShape(model, rng));
  const std::string path = folder.File("body.obj");
  WriteObj(path, model, vertices);

  const ObjContents obj = ParseObj(path);
  ASSERT_EQ(static_cast<int>(obj.v.size()), model.num_vertices());
  ASSERT_EQ(obj.faces, model.num_triangles());
  ASSERT_EQ(obj.vn.size(), obj.v.size());
  std::set<std::pair<float, float>> distinct;
  for (const auto& uv : model.corner_uvs) distinct.emplace(uv.x(), uv.y());
  EXPECT_EQ(obj.vt.size(), distinct.size());
  for (int i = 0; i < model.num_vertices(); ++i) {
    // 9 significant digits on coordinates below 1.5 m.
    EXPECT_LT((obj.v[i] - vertices.segment<3>(3 * i)).norm(), 1e-8) << "vertex " << i;
    EXPECT_NEAR(obj.vn[i].norm(), 1.0, 1e-8);
  }
  for (int t = 0; t < model.num_triangles(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3i& c = obj.corners[3 * t + k];
      ASSERT_EQ(c[0], model.triangles[t][k]);
      ASSERT_EQ(c[2], c[0]);
      ASSERT_GE(c[1], 0);
      EXPECT_LT((obj.vt[c[1]] - model.corner_uvs[3 * t + k].cast<double>()).norm(), 1e-7);
    }
  }
  // A side vertex of the main tube (ring 1, segment 0, at +X): its normal is radial, outward
  // when the triangles wind counter-clockwise seen from outside (positive signed volume).
  double signed_volume = 0;
  for (const Eigen::Vector3i& t : model.triangles) {
    signed_volume += vertices.segment<3>(3 * t[0]).dot(
                         vertices.segment<3>(3 * t[1]).cross(vertices.segment<3>(3 * t[2]))) /
                     6;
  }
  const int side = 10;
  EXPECT_GT(std::copysign(1.0, signed_volume) * obj.vn[side].x(), 0.99);
  EXPECT_TRUE(obj.mtllib.empty());
}

TEST(ObjExport, TextureImageWritesMaterialLibraryBesideTheObj) {
  TempFolder folder;
  BodyModel model = SmallBranchedCylinder();
  AddPlanarUvs(model);
  ObjOptions options;
  options.texture_image = "texture.png";
  options.write_normals = false;
  WriteObj(folder.File("scan.obj"), model, model.vertex_mean, options);

  const ObjContents obj = ParseObj(folder.File("scan.obj"));
  EXPECT_EQ(obj.mtllib, "scan.mtl");
  EXPECT_EQ(obj.usemtl, "body");
  EXPECT_TRUE(obj.vn.empty());
  EXPECT_EQ(obj.corners[0][2], -1);
  const std::string mtl = ReadFile(folder.File("scan.mtl"));
  EXPECT_NE(mtl.find("newmtl body\n"), std::string::npos);
  EXPECT_NE(mtl.find("map_Kd texture.png\n"), std::string::npos);
  EXPECT_EQ(folder.Entries(), 2);
}

TEST(PlyExport, RoundTripsBinaryVerticesAndFaces) {
  TempFolder folder;
  const BodyModel model = SmallBranchedCylinder();
  const std::string path = folder.File("body.ply");
  WritePly(path, model, model.vertex_mean);

  const std::string bytes = ReadFile(path);
  const std::string end = "end_header\n";
  const std::size_t body = bytes.find(end);
  ASSERT_NE(body, std::string::npos);
  const std::string header = bytes.substr(0, body);
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(header.find("element vertex " + std::to_string(model.num_vertices()) + "\n"),
            std::string::npos);
  EXPECT_NE(header.find("element face " + std::to_string(model.num_triangles()) + "\n"),
            std::string::npos);
  const std::size_t expected =
      body + end.size() + 12 * model.num_vertices() + 13 * model.num_triangles();
  ASSERT_EQ(bytes.size(), expected);
  const char* p = bytes.data() + body + end.size();
  for (int i = 0; i < 3 * model.num_vertices(); ++i, p += 4) {
    float value;
    std::memcpy(&value, p, 4);
    // Float storage: half an ulp of values below 1 m.
    EXPECT_NEAR(value, model.vertex_mean[i], 6e-8) << "coordinate " << i;
  }
  for (int t = 0; t < model.num_triangles(); ++t) {
    ASSERT_EQ(*p++, 3);
    for (int k = 0; k < 3; ++k, p += 4) {
      std::int32_t index;
      std::memcpy(&index, p, 4);
      ASSERT_EQ(index, model.triangles[t][k]);
    }
  }
}

TEST(MeshExport, PicksTheFormatFromTheExtension) {
  TempFolder folder;
  const BodyModel model = SmallBranchedCylinder();
  WriteMesh(folder.File("a.OBJ"), model, Eigen::VectorXd());
  WriteMesh(folder.File("b.ply"), model, Eigen::VectorXd());
  WriteMesh(folder.File("c.glb"), model, Eigen::VectorXd());
  EXPECT_EQ(ReadFile(folder.File("a.OBJ")).substr(0, 14), "# bodies mesh:");
  EXPECT_EQ(ReadFile(folder.File("b.ply")).substr(0, 4), "ply\n");
  EXPECT_EQ(ReadFile(folder.File("c.glb")).substr(0, 4), "glTF");
  const std::string stl = folder.File("d.stl");
  try {
    WriteMesh(stl, model, Eigen::VectorXd());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(stl), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'.stl'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(folder.Entries(), 3);
}

TEST(MeshExport, MissingFolderThrowsInputErrorNamingThePath) {
  const BodyModel model = SmallBranchedCylinder();
  const std::string path = "/nonexistent-bodies-folder/sub/body.obj";
  for (const std::string& file : {path, path.substr(0, path.size() - 3) + "ply"}) {
    try {
      WriteMesh(file, model, Eigen::VectorXd());
      FAIL() << "expected InputError for " << file;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(fs::exists("/nonexistent-bodies-folder"));
}

TEST(MeshExport, BadVerticesThrowAndLeaveNoFileBehind) {
  TempFolder folder;
  const BodyModel model = SmallBranchedCylinder();
  Eigen::VectorXd vertices = model.vertex_mean;
  vertices[7] = std::numeric_limits<double>::quiet_NaN();
  ObjOptions textured;
  textured.texture_image = "texture.png";
  EXPECT_THROW(WriteObj(folder.File("nan.obj"), model, vertices, textured), InputError);
  EXPECT_THROW(WritePly(folder.File("nan.ply"), model, vertices), InputError);
  EXPECT_THROW(WritePly(folder.File("short.ply"), model, vertices.head(9)), InputError);
  EXPECT_THROW(WriteMesh(folder.File("shape.obj"), model, Eigen::VectorXd::Zero(5)), InputError);
  EXPECT_EQ(folder.Entries(), 0);
}

}  // namespace
}  // namespace bodies
