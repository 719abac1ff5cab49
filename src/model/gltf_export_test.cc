#include "model/gltf_export.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>
#include <unistd.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <random>
#include <set>
#include <tuple>

#include "core/error.h"
#include "model/primitive_models.h"
#include "model/skinning.h"
#include "testing/shared_data.h"
#include "testing/skinning_checks.h"
#include "testing/temp_folder.h"

#include "model/makehuman.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

using testing::TempFolder;

// Cylindrical UVs, u = angle / 2 pi and v = height: the triangles across angle 0 get u near 1
// on one side and near 0 on the other, a seam that splits the vertices there.
void AddCylindricalUvs(BodyModel& model) {
  for (const Eigen::Vector3i& t : model.triangles) {
    Eigen::Vector3d u;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = model.vertex_mean.segment<3>(3 * t[k]);
      u[k] = std::atan2(p.z(), p.x()) / (2 * M_PI);
      if (u[k] < 0) u[k] += 1;
    }
    if (u.maxCoeff() - u.minCoeff() > 0.5) {
      for (int k = 0; k < 3; ++k) u[k] += u[k] < 0.5 ? 1.0 : 0.0;
    }
    for (int k = 0; k < 3; ++k) {
      const double v = model.vertex_mean[3 * t[k] + 1] / 0.9;
      model.corner_uvs.emplace_back(static_cast<float>(u[k] / 2), static_cast<float>(v));
    }
  }
}

BodyModel SeamedCylinder() {
  CylinderModelOptions o;
  o.with_branch = true;
  o.rings = 9;
  o.segments = 12;
  BodyModel model = MakeCylinderModel(o);
  AddCylindricalUvs(model);
  return model;
}

tinygltf::Model LoadGlb(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model document;
  std::string error;
  std::string warning;
  const bool ok = loader.LoadBinaryFromFile(&document, &error, &warning, path);
  EXPECT_TRUE(ok) << error;
  EXPECT_TRUE(warning.empty()) << warning;
  return document;
}

template <typename T>
std::vector<T> ReadAccessor(const tinygltf::Model& document, int index, int component_type) {
  const tinygltf::Accessor& accessor = document.accessors.at(index);
  EXPECT_EQ(accessor.componentType, component_type);
  const tinygltf::BufferView& view = document.bufferViews.at(accessor.bufferView);
  const int width = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(accessor.type));
  std::vector<T> values(accessor.count * width);
  EXPECT_LE(accessor.byteOffset + values.size() * sizeof(T), view.byteLength);
  std::memcpy(values.data(),
              document.buffers.at(view.buffer).data.data() + view.byteOffset + accessor.byteOffset,
              values.size() * sizeof(T));
  return values;
}

std::vector<float> ReadFloats(const tinygltf::Model& document, int index) {
  return ReadAccessor<float>(document, index, TINYGLTF_COMPONENT_TYPE_FLOAT);
}

// Local TRS of each node, overridable by an animation keyframe.
struct NodeTrs {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
};

std::vector<NodeTrs> RestTrs(const tinygltf::Model& document) {
  std::vector<NodeTrs> trs(document.nodes.size());
  for (std::size_t n = 0; n < document.nodes.size(); ++n) {
    const tinygltf::Node& node = document.nodes[n];
    EXPECT_TRUE(node.matrix.empty());
    if (node.translation.size() == 3) {
      trs[n].translation =
          Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]);
    }
    if (node.rotation.size() == 4) {
      trs[n].rotation = Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1],
                                           node.rotation[2]);
    }
    if (node.scale.size() == 3)
      trs[n].scale = Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]);
  }
  return trs;
}

// Overrides the animated paths with the sampler outputs at keyframe `key` (no interpolation).
void ApplyKeyframe(const tinygltf::Model& document, int key, std::vector<NodeTrs>& trs) {
  const tinygltf::Animation& animation = document.animations.at(0);
  for (const tinygltf::AnimationChannel& channel : animation.channels) {
    const std::vector<float> out =
        ReadFloats(document, animation.samplers.at(channel.sampler).output);
    NodeTrs& node = trs.at(channel.target_node);
    if (channel.target_path == "rotation") {
      const float* q = out.data() + 4 * key;
      node.rotation = Eigen::Quaterniond(q[3], q[0], q[1], q[2]);
    } else if (channel.target_path == "translation") {
      const float* t = out.data() + 3 * key;
      node.translation = Eigen::Vector3d(t[0], t[1], t[2]);
    } else {
      ADD_FAILURE() << "unexpected animated path " << channel.target_path;
    }
  }
}

// Standard glTF skinning (spec §3.7.3): joint matrix = global(joint node) * inverse bind matrix,
// vertex = sum of weights * joint matrix * position. Returns 3 x count positions.
Eigen::VectorXd GltfSkinnedPositions(const tinygltf::Model& document,
                                     const std::vector<NodeTrs>& trs) {
  std::vector<Eigen::Matrix4d> global(document.nodes.size(), Eigen::Matrix4d::Identity());
  std::vector<int> parent(document.nodes.size(), -1);
  for (std::size_t n = 0; n < document.nodes.size(); ++n) {
    for (const int child : document.nodes[n].children) parent[child] = static_cast<int>(n);
  }
  // Our writer lists parents before children; a glTF reader in general would recurse.
  for (std::size_t n = 0; n < document.nodes.size(); ++n) {
    Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
    local.topLeftCorner<3, 3>() =
        trs[n].rotation.normalized().toRotationMatrix() * trs[n].scale.asDiagonal();
    local.topRightCorner<3, 1>() = trs[n].translation;
    EXPECT_LT(parent[n], static_cast<int>(n));
    global[n] = parent[n] < 0 ? local : Eigen::Matrix4d(global[parent[n]] * local);
  }
  const tinygltf::Skin& skin = document.skins.at(0);
  const std::vector<float> ibm = ReadFloats(document, skin.inverseBindMatrices);
  std::vector<Eigen::Matrix4d> joint_matrix(skin.joints.size());
  for (std::size_t j = 0; j < skin.joints.size(); ++j) {
    joint_matrix[j] = global[skin.joints[j]] *
                      Eigen::Map<const Eigen::Matrix4f>(ibm.data() + 16 * j).cast<double>();
  }
  const tinygltf::Primitive& primitive = document.meshes.at(0).primitives.at(0);
  const std::vector<float> positions = ReadFloats(document, primitive.attributes.at("POSITION"));
  const std::vector<float> weights = ReadFloats(document, primitive.attributes.at("WEIGHTS_0"));
  const std::vector<std::uint16_t> joints = ReadAccessor<std::uint16_t>(
      document, primitive.attributes.at("JOINTS_0"), TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  const std::size_t count = positions.size() / 3;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(3 * count);
  for (std::size_t g = 0; g < count; ++g) {
    const Eigen::Vector4d x(positions[3 * g], positions[3 * g + 1], positions[3 * g + 2], 1.0);
    for (int k = 0; k < 4; ++k) {
      out.segment<3>(3 * g) +=
          weights[4 * g + k] * (joint_matrix.at(joints[4 * g + k]) * x).head<3>();
    }
  }
  return out;
}

// Largest distance between glTF vertex g and model vertex split.model_vertex[g] of `expected`.
double MaxMappedError(const Eigen::VectorXd& gltf, const Eigen::VectorXd& expected,
                      const GltfVertexSplit& split) {
  double worst = 0;
  for (std::size_t g = 0; g < split.model_vertex.size(); ++g) {
    worst = std::max(
        worst, (gltf.segment<3>(3 * g) - expected.segment<3>(3 * split.model_vertex[g])).norm());
  }
  return worst;
}

TEST(GlbExport, ReadsBackWithSeamSplitsMorphTargetsAndSkin) {
  TempFolder folder;
  const BodyModel model = SeamedCylinder();
  std::mt19937 rng(11);
  const Eigen::VectorXd shape = testing::RandomShape(model, rng);
  const std::string path = folder.File("body.glb");
  WriteGlb(path, model, shape);
  const tinygltf::Model document = LoadGlb(path);

  std::set<std::tuple<int, float, float>> distinct;
  for (int c = 0; c < 3 * model.num_triangles(); ++c) {
    distinct.emplace(model.triangles[c / 3][c % 3], model.corner_uvs[c].x(),
                     model.corner_uvs[c].y());
  }
  ASSERT_GT(distinct.size(), static_cast<std::size_t>(model.num_vertices()));  // seams split
  const GltfVertexSplit split = VertexSplitForGltf(model);
  ASSERT_EQ(split.model_vertex.size(), distinct.size());

  ASSERT_EQ(document.meshes.size(), 1u);
  const tinygltf::Mesh& mesh = document.meshes[0];
  ASSERT_EQ(mesh.primitives.size(), 1u);
  const tinygltf::Primitive& primitive = mesh.primitives[0];
  const std::vector<float> positions = ReadFloats(document, primitive.attributes.at("POSITION"));
  ASSERT_EQ(positions.size(), 3 * distinct.size());
  const std::vector<std::uint32_t> indices = ReadAccessor<std::uint32_t>(
      document, primitive.indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  ASSERT_EQ(indices.size(), 3u * model.num_triangles());
  const Eigen::VectorXd rest = model.RestVertices(shape);
  for (std::size_t c = 0; c < indices.size(); ++c) {
    ASSERT_EQ(split.model_vertex.at(indices[c]), model.triangles[c / 3][c % 3]);
  }
  const Eigen::VectorXd gltf_positions =
      Eigen::Map<const Eigen::VectorXf>(positions.data(),
                                        static_cast<Eigen::Index>(positions.size()))
          .cast<double>();
  // Float storage of coordinates below 1.2 m.
  EXPECT_LT(MaxMappedError(gltf_positions, rest, split), 1e-6);
  const std::vector<float> uvs = ReadFloats(document, primitive.attributes.at("TEXCOORD_0"));
  for (std::size_t c = 0; c < indices.size(); ++c) {
    EXPECT_EQ(uvs[2 * indices[c]], model.corner_uvs[c].x());
    EXPECT_NEAR(uvs[2 * indices[c] + 1], 1.0f - model.corner_uvs[c].y(), 1e-7);
  }

  ASSERT_EQ(primitive.targets.size(), 2u);
  ASSERT_TRUE(mesh.extras.Has("targetNames"));
  const tinygltf::Value& names = mesh.extras.Get("targetNames");
  ASSERT_EQ(names.ArrayLen(), 2u);
  EXPECT_EQ(names.Get(0).Get<std::string>(), "radius-incr");
  EXPECT_EQ(names.Get(1).Get<std::string>(), "length-incr");
  EXPECT_EQ(mesh.weights, std::vector<double>({0.0, 0.0}));
  for (int s = 0; s < 2; ++s) {
    const std::vector<float> delta = ReadFloats(document, primitive.targets[s].at("POSITION"));
    ASSERT_EQ(delta.size(), positions.size());
    for (std::size_t g = 0; g < split.model_vertex.size(); ++g) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(delta[3 * g + k], model.vertex_basis(3 * split.model_vertex[g] + k, s), 1e-7);
      }
    }
  }

  ASSERT_EQ(document.skins.size(), 1u);
  const tinygltf::Skin& skin = document.skins[0];
  ASSERT_EQ(static_cast<int>(skin.joints.size()), model.num_bones());
  for (int j = 0; j < model.num_bones(); ++j) {
    EXPECT_EQ(document.nodes.at(skin.joints[j]).name, model.skeleton.bone_names[j]);
  }
  EXPECT_TRUE(document.animations.empty());
}

TEST(GlbExport, RestPoseGltfSkinningReproducesTheShapedRestMesh) {
  TempFolder folder;
  const BodyModel model = SeamedCylinder();
  std::mt19937 rng(12);
  const Eigen::VectorXd shape = testing::RandomShape(model, rng);
  WriteGlb(folder.File("rest.glb"), model, shape);
  const tinygltf::Model document = LoadGlb(folder.File("rest.glb"));
  const Eigen::VectorXd skinned = GltfSkinnedPositions(document, RestTrs(document));
  EXPECT_LT(MaxMappedError(skinned, model.RestVertices(shape), VertexSplitForGltf(model)), 1e-5);
}

TEST(GlbExport, AnimationKeyframesReproduceSkinnerPosedVertices) {
  TempFolder folder;
  BodyModel model = SeamedCylinder();
  std::mt19937 rng(13);
  // Arbitrary rest bone frames (they only define the Euler axes), so that the rest-frame algebra
  // of the node rotations is exercised on every bone, not only the branch.
  std::normal_distribution<double> normal;
  for (Eigen::Matrix3d& r : model.skeleton.rest_rotation) {
    r = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
            .normalized()
            .toRotationMatrix();
  }
  const Eigen::VectorXd shape = testing::RandomShape(model, rng);
  GltfOptions options;
  options.fps = 25;
  for (int k = 0; k < 4; ++k) options.poses.push_back(testing::RandomPose(model, rng));
  WriteGlb(folder.File("motion.glb"), model, shape, options);
  const tinygltf::Model document = LoadGlb(folder.File("motion.glb"));

  ASSERT_EQ(document.animations.size(), 1u);
  const tinygltf::Animation& animation = document.animations[0];
  // Root translation and rotation, one rotation per tracked bone.
  EXPECT_EQ(animation.channels.size(), 2 + model.tracked_bones.size());
  const std::vector<float> times = ReadFloats(document, animation.samplers.at(0).input);
  ASSERT_EQ(times.size(), options.poses.size());
  EXPECT_FLOAT_EQ(times[3], 3 / 25.0f);

  Skinner skinner(model);
  skinner.SetShape(shape);
  const GltfVertexSplit split = VertexSplitForGltf(model);
  Eigen::VectorXd expected;
  for (int k = 0; k < static_cast<int>(options.poses.size()); ++k) {
    std::vector<NodeTrs> trs = RestTrs(document);
    ApplyKeyframe(document, k, trs);
    skinner.SetPose(options.poses[k]);
    skinner.PoseVertices(expected);
    // Float quaternions (1e-7 rad) over 1 m lever arms through 3 levels, float positions.
    EXPECT_LT(MaxMappedError(GltfSkinnedPositions(document, trs), expected, split), 1e-4)
        << "keyframe " << k;
  }
}

TEST(GlbExport, WithoutUvsEveryModelVertexIsOneGltfVertex) {
  TempFolder folder;
  CylinderModelOptions o;
  o.with_branch = true;
  o.rings = 5;
  o.segments = 6;
  const BodyModel model = MakeCylinderModel(o);
  WriteGlb(folder.File("plain.glb"), model, Eigen::VectorXd());
  const tinygltf::Model document = LoadGlb(folder.File("plain.glb"));
  const tinygltf::Primitive& primitive = document.meshes.at(0).primitives.at(0);
  EXPECT_EQ(primitive.attributes.count("TEXCOORD_0"), 0u);
  EXPECT_EQ(document.accessors.at(primitive.attributes.at("POSITION")).count,
            static_cast<std::size_t>(model.num_vertices()));
  const GltfVertexSplit split = VertexSplitForGltf(model);
  EXPECT_EQ(split.model_vertex.size(), static_cast<std::size_t>(model.num_vertices()));
  EXPECT_LT(
      MaxMappedError(GltfSkinnedPositions(document, RestTrs(document)), model.vertex_mean, split),
      1e-5);
}

TEST(GlbExport, KeepsTheFourLargestInfluencesRenormalised) {
  TempFolder folder;
  BodyModel model = SeamedCylinder();
  // A fifth bone (untracked, off "top") so that vertex 0 can have five influences.
  Skeleton& sk = model.skeleton;
  sk.bone_names.push_back("extra");
  sk.parent.push_back(2);
  sk.rest_rotation.push_back(Eigen::Matrix3d::Identity());
  sk.tail_mean.push_back(Eigen::Vector3d(0, 1.0, 0));
  const int nb = sk.size();
  model.joint_mean.conservativeResize(3 * nb);
  model.joint_mean.tail<3>() = Eigen::Vector3d(0, 0.9, 0);
  model.joint_basis.conservativeResize(3 * nb, Eigen::NoChange);
  model.joint_basis.bottomRows<3>().setZero();
  const std::vector<double> five = {0.1, 0.3, 0.15, 0.25, 0.2};  // bones 0..4
  const int old_count = model.weight_offset[1];
  model.weight_bone.erase(model.weight_bone.begin(), model.weight_bone.begin() + old_count);
  model.weight_value.erase(model.weight_value.begin(), model.weight_value.begin() + old_count);
  model.weight_bone.insert(model.weight_bone.begin(), {0, 1, 2, 3, 4});
  model.weight_value.insert(model.weight_value.begin(), five.begin(), five.end());
  for (std::size_t i = 1; i < model.weight_offset.size(); ++i)
    model.weight_offset[i] += 5 - old_count;
  model.CheckConsistent();

  WriteGlb(folder.File("five.glb"), model, Eigen::VectorXd());
  const tinygltf::Model document = LoadGlb(folder.File("five.glb"));
  const tinygltf::Primitive& primitive = document.meshes.at(0).primitives.at(0);
  const std::vector<float> weights = ReadFloats(document, primitive.attributes.at("WEIGHTS_0"));
  const std::vector<std::uint16_t> joints = ReadAccessor<std::uint16_t>(
      document, primitive.attributes.at("JOINTS_0"), TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  const GltfVertexSplit split = VertexSplitForGltf(model);
  int checked = 0;
  for (std::size_t g = 0; g < split.model_vertex.size(); ++g) {
    if (split.model_vertex[g] != 0) continue;
    ++checked;
    // Bone 0 (0.1) is dropped; the rest keep their order of size and sum to 1.
    EXPECT_EQ(joints[4 * g], 1);
    EXPECT_EQ(joints[4 * g + 1], 3);
    EXPECT_EQ(joints[4 * g + 2], 4);
    EXPECT_EQ(joints[4 * g + 3], 2);
    EXPECT_NEAR(weights[4 * g], 0.3 / 0.9, 1e-7);
    EXPECT_NEAR(weights[4 * g + 1], 0.25 / 0.9, 1e-7);
    EXPECT_NEAR(weights[4 * g + 2], 0.2 / 0.9, 1e-7);
    EXPECT_NEAR(weights[4 * g + 3], 0.15 / 0.9, 1e-7);
  }
  EXPECT_GE(checked, 1);
}

// A 4 x 2 PNG whose texels are all different, so that a flipped or reordered read-back shows.
std::vector<unsigned char> SmallPng() {
  cv::Mat bgr(2, 4, CV_8UC3);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 4; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(10 * x, 100 + 50 * y, 200);
  }
  std::vector<unsigned char> png;
  EXPECT_TRUE(cv::imencode(".png", bgr, png));
  return png;
}

TEST(GlbExport, TextureIsEmbeddedAsTheBaseColourTextureOverTexcoord0) {
  TempFolder folder;
  const BodyModel model = SeamedCylinder();
  GltfOptions options;
  options.base_color_png = SmallPng();
  WriteGlb(folder.File("textured.glb"), model, Eigen::VectorXd(), options);
  const tinygltf::Model document = LoadGlb(folder.File("textured.glb"));

  ASSERT_EQ(document.materials.size(), 1u);
  const tinygltf::PbrMetallicRoughness& pbr = document.materials[0].pbrMetallicRoughness;
  EXPECT_EQ(pbr.baseColorTexture.index, 0);
  EXPECT_EQ(pbr.baseColorTexture.texCoord, 0);
  EXPECT_EQ(pbr.baseColorFactor, (std::vector<double>{1, 1, 1, 1}));
  EXPECT_EQ(document.meshes.at(0).primitives.at(0).attributes.count("TEXCOORD_0"), 1u);
  ASSERT_EQ(document.textures.size(), 1u);
  ASSERT_EQ(document.images.size(), 1u);
  const tinygltf::Image& image = document.images[0];
  EXPECT_EQ(image.mimeType, "image/png");
  EXPECT_TRUE(image.uri.empty());
  // The PNG's bytes, unchanged, in a buffer view of the glb's own buffer.
  const tinygltf::BufferView& view = document.bufferViews.at(image.bufferView);
  EXPECT_EQ(view.byteOffset % 4, 0u);
  const std::vector<unsigned char>& buffer = document.buffers.at(view.buffer).data;
  ASSERT_LE(view.byteOffset + view.byteLength, buffer.size());
  EXPECT_EQ(std::vector<unsigned char>(buffer.begin() + static_cast<long>(view.byteOffset),
                                       buffer.begin() + static_cast<long>(view.byteOffset) +
                                           static_cast<long>(view.byteLength)),
            options.base_color_png);
  // tinygltf decodes it: row 0 first, RGB(A) in texel order.
  EXPECT_EQ(image.width, 4);
  EXPECT_EQ(image.height, 2);
  ASSERT_GE(image.component, 3);
  const auto texel = [&](int x, int y, int c) {
    return static_cast<int>(image.image.at((y * image.width + x) * image.component + c));
  };
  EXPECT_EQ(texel(3, 0, 0), 200);
  EXPECT_EQ(texel(3, 0, 1), 100);
  EXPECT_EQ(texel(3, 0, 2), 30);
  EXPECT_EQ(texel(1, 1, 1), 150);
  ASSERT_EQ(document.samplers.size(), 1u);
  EXPECT_EQ(document.textures[0].sampler, 0);
  EXPECT_EQ(document.samplers[0].minFilter, TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR);
}

TEST(GlbExport, TextureThatIsNotAPngOrHasNoUvsThrowsInputError) {
  TempFolder folder;
  GltfOptions options;
  options.base_color_png = {'G', 'I', 'F', '8', '9', 'a', 0, 0, 0};
  EXPECT_THROW(WriteGlb(folder.File("gif.glb"), SeamedCylinder(), Eigen::VectorXd(), options),
               InputError);
  options.base_color_png = SmallPng();
  CylinderModelOptions o;
  o.rings = 4;
  o.segments = 4;
  EXPECT_THROW(WriteGlb(folder.File("plain.glb"), MakeCylinderModel(o), Eigen::VectorXd(), options),
               InputError);
  EXPECT_TRUE(folder.Empty());
}

TEST(GlbExport, BadInputThrowsInputErrorNamingThePathAndWritesNothing) {
  TempFolder folder;
  const BodyModel model = SeamedCylinder();
  GltfOptions options;
  options.poses.push_back(Eigen::VectorXd::Zero(model.pose_size() - 1));
  const std::string path = folder.File("bad.glb");
  try {
    WriteGlb(path, model, Eigen::VectorXd(), options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("pose 0"), std::string::npos) << e.what();
  }
  options.poses[0] = Eigen::VectorXd::Zero(model.pose_size());
  options.fps = 0;
  EXPECT_THROW(WriteGlb(path, model, Eigen::VectorXd(), options), InputError);
  EXPECT_THROW(WriteGlb(path, model, Eigen::VectorXd::Constant(2, NAN)), InputError);
  EXPECT_TRUE(folder.Empty());
  const std::string missing = "/nonexistent-bodies-folder/body.glb";
  try {
    WriteGlb(missing, model, Eigen::VectorXd());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}

TEST(GlbExport, MakeHumanGltfSkinningReproducesRestAndPosedMeshes) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  TempFolder folder;
  const BodyModel model = LoadMakeHumanModel(dir);
  std::mt19937 rng(14);
  const Eigen::VectorXd shape = testing::RandomShape(model, rng);
  GltfOptions options;
  options.poses.push_back(testing::RandomPose(model, rng, 0.5));
  WriteGlb(folder.File("makehuman.glb"), model, shape, options);
  const tinygltf::Model document = LoadGlb(folder.File("makehuman.glb"));
  const GltfVertexSplit split = VertexSplitForGltf(model);
  EXPECT_EQ(document.meshes.at(0).primitives.at(0).targets.size(),
            static_cast<std::size_t>(model.num_shapes()));
  EXPECT_EQ(document.skins.at(0).joints.size(), static_cast<std::size_t>(model.num_bones()));
  // Rest pose: every joint matrix is the identity up to float rounding, so the 4-influence
  // truncation does not matter here.
  EXPECT_LT(MaxMappedError(GltfSkinnedPositions(document, RestTrs(document)),
                           model.RestVertices(shape), split),
            1e-5);

  std::vector<NodeTrs> trs = RestTrs(document);
  ApplyKeyframe(document, 0, trs);
  const Eigen::VectorXd gltf = GltfSkinnedPositions(document, trs);
  Skinner skinner(model);
  skinner.SetShape(shape);
  skinner.SetPose(options.poses[0]);
  Eigen::VectorXd expected;
  skinner.PoseVertices(expected);
  // Vertices with at most 4 influences match to float precision (measured 1e-7 m); the 608 with
  // more (MakeHuman's game_engine weights have up to 6, dropping at most 3.4 % of the weight)
  // differ by the dropped weight times the spread of their bones' motions (measured 3 mm).
  double exact_worst = 0;
  double truncated_worst = 0;
  for (std::size_t g = 0; g < split.model_vertex.size(); ++g) {
    const int v = split.model_vertex[g];
    const double error = (gltf.segment<3>(3 * g) - expected.segment<3>(3 * v)).norm();
    double& worst =
        model.weight_offset[v + 1] - model.weight_offset[v] <= 4 ? exact_worst : truncated_worst;
    worst = std::max(worst, error);
  }
  EXPECT_LT(exact_worst, 1e-4);
  EXPECT_LT(truncated_worst, 0.01);
}

}  // namespace
}  // namespace bodies
