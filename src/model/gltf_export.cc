#include "model/gltf_export.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/rotation.h"
#include "model/mesh_export.h"

namespace bodies {
namespace {

// glTF's one JOINTS_0/WEIGHTS_0 set holds 4 influences per vertex.
constexpr int kMaxInfluences = 4;
// Skin is a dielectric with a soft sheen: no metal, fairly rough.
constexpr double kMaterialMetallic = 0.0;
constexpr double kMaterialRoughness = 0.7;
// Buffer views start on 4-byte boundaries (glTF: accessor offsets are multiples of the
// component size, at most 4 bytes here).
constexpr std::size_t kBufferAlignment = 4;
// The first 8 bytes of every PNG file (PNG specification, section 5.2).
constexpr std::array<unsigned char, 8> kPngSignature = {0x89, 'P',  'N',  'G',
                                                        '\r', '\n', 0x1a, '\n'};

// Appends one tightly packed buffer view with a single accessor over it; returns the accessor.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model& document) : document_(document) {
    document_.buffers.emplace_back();
  }

  int Add(const void* data, std::size_t bytes, int component_type, int type, std::size_t count,
          int target, std::vector<double> min = {}, std::vector<double> max = {}) {
    tinygltf::Accessor accessor;
    accessor.bufferView = AddView(data, bytes, target);
    accessor.byteOffset = 0;
    accessor.componentType = component_type;
    accessor.type = type;
    accessor.count = count;
    accessor.minValues = std::move(min);
    accessor.maxValues = std::move(max);
    document_.accessors.push_back(accessor);
    return static_cast<int>(document_.accessors.size()) - 1;
  }

  // A buffer view alone (an embedded image: no accessor, no target); returns the view.
  int AddView(const void* data, std::size_t bytes, int target = 0) {
    std::vector<unsigned char>& buffer = document_.buffers[0].data;
    buffer.resize((buffer.size() + kBufferAlignment - 1) / kBufferAlignment * kBufferAlignment, 0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* begin = static_cast<const unsigned char*>(data);
    buffer.insert(buffer.end(), begin, begin + bytes);
    document_.bufferViews.push_back(view);
    return static_cast<int>(document_.bufferViews.size()) - 1;
  }

  // Float vectors of `width` components (VEC2/VEC3/VEC4/SCALAR), with their bounds (glTF
  // requires them for POSITION, morph POSITION and animation inputs; harmless elsewhere).
  int AddFloats(const std::vector<float>& values, int width, int type, int target, bool bounds) {
    const std::size_t count = values.size() / width;
    std::vector<double> min;
    std::vector<double> max;
    if (bounds) {
      min.assign(width, INFINITY);
      max.assign(width, -INFINITY);
      for (std::size_t i = 0; i < count; ++i) {
        for (int k = 0; k < width; ++k) {
          min[k] = std::min<double>(min[k], values[i * width + k]);
          max[k] = std::max<double>(max[k], values[i * width + k]);
        }
      }
    }
    return Add(values.data(), values.size() * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT, type,
               count, target, std::move(min), std::move(max));
  }

 private:
  tinygltf::Model& document_;
};

std::vector<double> ToVector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// glTF quaternions are (x, y, z, w).
std::array<float, 4> ToGltfQuaternion(const Eigen::Matrix3d& rotation) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(rotation).normalized();
  return {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()),
          static_cast<float>(q.w())};
}

void CheckInputs(const std::string& path, const BodyModel& model, const Eigen::VectorXd& shape,
                 const GltfOptions& options) {
  if (shape.size() != 0 && shape.size() != model.num_shapes()) {
    ThrowInputError(path, "shape has " + std::to_string(shape.size()) + " weights, the model has " +
                              std::to_string(model.num_shapes()));
  }
  if (!shape.allFinite()) ThrowInputError(path, "shape weights are not finite (NaN or inf)");
  if (!options.base_color_png.empty()) {
    if (model.corner_uvs.empty()) ThrowInputError(path, "a texture needs a model with UVs");
    const bool png =
        options.base_color_png.size() >= kPngSignature.size() &&
        std::equal(kPngSignature.begin(), kPngSignature.end(), options.base_color_png.begin());
    if (!png) ThrowInputError(path, "the base colour texture is not a PNG file");
  }
  if (options.poses.empty()) return;
  if (!(options.fps > 0 && std::isfinite(options.fps))) {
    ThrowInputError(path, "animation fps must be positive, got " + std::to_string(options.fps));
  }
  for (std::size_t k = 0; k < options.poses.size(); ++k) {
    const Eigen::VectorXd& pose = options.poses[k];
    if (pose.size() != model.pose_size()) {
      ThrowInputError(path, "pose " + std::to_string(k) + " has " + std::to_string(pose.size()) +
                                " values, the model needs " + std::to_string(model.pose_size()));
    }
    if (!pose.allFinite()) ThrowInputError(path, "pose " + std::to_string(k) + " is not finite");
  }
}

// Rest transforms of the bones at the shaped joints: local rotation and translation of each
// bone node relative to its parent (the root's relative to the model frame).
struct RestSkeleton {
  std::vector<Eigen::Matrix3d> local_rotation;
  std::vector<Eigen::Vector3d> local_translation;
};

RestSkeleton BuildRestSkeleton(const BodyModel& model, const Eigen::VectorXd& joints) {
  const Skeleton& skeleton = model.skeleton;
  RestSkeleton rest;
  for (int j = 0; j < skeleton.size(); ++j) {
    const int parent = skeleton.parent[j];
    const Eigen::Vector3d head = joints.segment<3>(3 * j);
    if (parent < 0) {
      rest.local_rotation.push_back(skeleton.rest_rotation[j]);
      rest.local_translation.push_back(head);
    } else {
      const Eigen::Matrix3d& up = skeleton.rest_rotation[parent];
      rest.local_rotation.push_back(up.transpose() * skeleton.rest_rotation[j]);
      rest.local_translation.push_back(up.transpose() * (head - joints.segment<3>(3 * parent)));
    }
  }
  return rest;
}

// Keyframe outputs, (x, y, z, w) per key, with each quaternion's sign chosen nearest to the
// previous key's so that interpolation between keys takes the short way round.
void AppendQuaternion(const Eigen::Matrix3d& rotation, std::vector<float>& track) {
  std::array<float, 4> q = ToGltfQuaternion(rotation);
  if (track.size() >= 4) {
    const float* previous = track.data() + track.size() - 4;
    float dot = 0;
    for (int k = 0; k < 4; ++k) dot += q[k] * previous[k];
    if (dot < 0) {
      for (float& c : q) c = -c;
    }
  }
  track.insert(track.end(), q.begin(), q.end());
}

void AddAnimation(const BodyModel& model, const RestSkeleton& rest, const GltfOptions& options,
                  int first_bone_node, BufferBuilder& buffers, tinygltf::Model& document) {
  const int frames = static_cast<int>(options.poses.size());
  std::vector<float> times(frames);
  for (int k = 0; k < frames; ++k) times[k] = static_cast<float>(k / options.fps);
  const int input = buffers.AddFloats(times, 1, TINYGLTF_TYPE_SCALAR, 0, true);

  tinygltf::Animation animation;
  animation.name = options.animation_name;
  auto add_channel = [&](const std::vector<float>& values, int width, int type, int bone,
                         const char* target_path) {
    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.output = buffers.AddFloats(values, width, type, 0, false);
    sampler.interpolation = "LINEAR";
    animation.samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = static_cast<int>(animation.samplers.size()) - 1;
    channel.target_node = first_bone_node + bone;
    channel.target_path = target_path;
    animation.channels.push_back(channel);
  };

  // Root: translation t_root + pose translation, rotation E_yxz(root) R_rest_root (skinning.h).
  std::vector<float> root_translation;
  std::vector<float> root_rotation;
  root_translation.reserve(3 * frames);
  root_rotation.reserve(4 * frames);
  for (const Eigen::VectorXd& pose : options.poses) {
    const Eigen::Vector3d t = rest.local_translation[0] + pose.head<3>();
    for (int k = 0; k < 3; ++k) root_translation.push_back(static_cast<float>(t[k]));
    AppendQuaternion(EulerToMatrix(EulerOrder::kYXZ, pose.segment<3>(3)) * rest.local_rotation[0],
                     root_rotation);
  }
  add_channel(root_translation, 3, TINYGLTF_TYPE_VEC3, 0, "translation");
  add_channel(root_rotation, 4, TINYGLTF_TYPE_VEC4, 0, "rotation");

  // Tracked bone j: R_rest_parent^T R_rest_j E_xyz(beta_j), from M_j R_rest_j = M_parent R_rest_j
  // E.
  std::vector<float> track;
  track.reserve(4 * frames);
  for (std::size_t m = 0; m < model.tracked_bones.size(); ++m) {
    const int bone = model.tracked_bones[m];
    track.clear();
    for (const Eigen::VectorXd& pose : options.poses) {
      const Eigen::Vector3d angles = pose.segment<3>(6 + 3 * static_cast<int>(m));
      AppendQuaternion(rest.local_rotation[bone] * EulerToMatrix(EulerOrder::kXYZ, angles), track);
    }
    add_channel(track, 4, TINYGLTF_TYPE_VEC4, bone, "rotation");
  }
  document.animations.push_back(std::move(animation));
}

}  // namespace

GltfVertexSplit VertexSplitForGltf(const BodyModel& model) {
  GltfVertexSplit split;
  const int nt = model.num_triangles();
  split.corner_vertex.resize(3 * static_cast<std::size_t>(nt));
  const bool uvs = !model.corner_uvs.empty();
  // Per model vertex, the glTF vertices made from it so far and their UVs: a vertex has only a
  // few distinct UVs (one per side of a seam), so a linear scan beats a hash map.
  std::vector<std::vector<std::pair<Eigen::Vector2f, int>>> copies(model.num_vertices());
  for (int t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      const int v = model.triangles[t][k];
      const Eigen::Vector2f uv = uvs ? model.corner_uvs[3 * t + k] : Eigen::Vector2f::Zero();
      int found = -1;
      for (const auto& [copy_uv, index] : copies[v]) {
        if (copy_uv == uv) found = index;
      }
      if (found < 0) {
        found = static_cast<int>(split.model_vertex.size());
        split.model_vertex.push_back(v);
        copies[v].emplace_back(uv, found);
      }
      split.corner_vertex[3 * t + k] = found;
    }
  }
  return split;
}

void WriteGlb(const std::string& path, const BodyModel& model, const Eigen::VectorXd& shape_in,
              const GltfOptions& options) {
  CheckInputs(path, model, shape_in, options);
  const Eigen::VectorXd shape =
      shape_in.size() == 0 ? Eigen::VectorXd::Zero(model.num_shapes()) : shape_in;
  const Eigen::VectorXd vertices = model.RestVertices(shape);
  const Eigen::VectorXd joints = model.RestJoints(shape);
  const Eigen::VectorXd normals = AreaWeightedVertexNormals(model, vertices);
  const GltfVertexSplit split = VertexSplitForGltf(model);
  const std::size_t count = split.model_vertex.size();
  const int nb = model.num_bones();
  const int ns = model.num_shapes();

  tinygltf::Model document;
  document.asset.version = "2.0";
  document.asset.generator = "bodies";
  BufferBuilder buffers(document);

  // --- mesh ---
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  {
    std::vector<std::uint32_t> indices(split.corner_vertex.begin(), split.corner_vertex.end());
    primitive.indices = buffers.Add(indices.data(), indices.size() * sizeof(std::uint32_t),
                                    TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                    indices.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  }
  std::vector<float> values(3 * count);
  auto gather = [&](const auto& source) {
    for (std::size_t g = 0; g < count; ++g) {
      for (int k = 0; k < 3; ++k) {
        values[3 * g + k] = static_cast<float>(source(3 * split.model_vertex[g] + k));
      }
    }
  };
  gather([&](int row) { return vertices[row]; });
  primitive.attributes["POSITION"] =
      buffers.AddFloats(values, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  gather([&](int row) { return normals[row]; });
  primitive.attributes["NORMAL"] =
      buffers.AddFloats(values, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  if (!model.corner_uvs.empty()) {
    std::vector<float> uvs(2 * count);
    for (std::size_t c = 0; c < split.corner_vertex.size(); ++c) {
      const Eigen::Vector2f& uv = model.corner_uvs[c];
      uvs[2 * split.corner_vertex[c]] = uv.x();
      uvs[2 * split.corner_vertex[c] + 1] = 1.0f - uv.y();  // glTF: v down from the top-left
    }
    primitive.attributes["TEXCOORD_0"] =
        buffers.AddFloats(uvs, 2, TINYGLTF_TYPE_VEC2, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  }

  // The 4 largest influences of each model vertex, renormalised; unused slots are joint 0 with
  // weight 0, as glTF asks.
  {
    std::vector<std::uint16_t> joint_slots(kMaxInfluences * count, 0);
    std::vector<float> weight_slots(kMaxInfluences * count, 0.0f);
    std::vector<std::pair<double, int>> influences;
    BODIES_CHECK(nb <= UINT16_MAX + 1, "too many bones for JOINTS_0");
    for (std::size_t g = 0; g < count; ++g) {
      const int v = split.model_vertex[g];
      influences.clear();
      for (int k = model.weight_offset[v]; k < model.weight_offset[v + 1]; ++k) {
        influences.emplace_back(model.weight_value[k], model.weight_bone[k]);
      }
      const int kept = std::min<int>(kMaxInfluences, static_cast<int>(influences.size()));
      std::partial_sort(influences.begin(), influences.begin() + kept, influences.end(),
                        [](const auto& a, const auto& b) { return a.first > b.first; });
      double total = 0;
      for (int n = 0; n < kept; ++n) total += influences[n].first;
      // Float weights must sum to 1: the largest takes what the others leave.
      float others = 0;
      for (int n = 1; n < kept; ++n) {
        weight_slots[kMaxInfluences * g + n] = static_cast<float>(influences[n].first / total);
        others += weight_slots[kMaxInfluences * g + n];
      }
      weight_slots[kMaxInfluences * g] = 1.0f - others;
      for (int n = 0; n < kept; ++n) {
        joint_slots[kMaxInfluences * g + n] = static_cast<std::uint16_t>(influences[n].second);
      }
    }
    primitive.attributes["JOINTS_0"] =
        buffers.Add(joint_slots.data(), joint_slots.size() * sizeof(std::uint16_t),
                    TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, count,
                    TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.attributes["WEIGHTS_0"] = buffers.AddFloats(
        weight_slots, kMaxInfluences, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  }

  // One morph target per blendshape: POSITION deltas = its basis column, default weight 0.
  tinygltf::Mesh mesh;
  mesh.name = model.name;
  tinygltf::Value::Array target_names;
  for (int s = 0; s < ns; ++s) {
    gather([&](int row) { return model.vertex_basis(row, s); });
    primitive.targets.push_back(
        {{"POSITION",
          buffers.AddFloats(values, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true)}});
    target_names.emplace_back(model.blendshape_names[s]);
    mesh.weights.push_back(0.0);
  }
  if (ns > 0) {
    tinygltf::Value::Object extras;
    extras["targetNames"] = tinygltf::Value(std::move(target_names));
    mesh.extras = tinygltf::Value(std::move(extras));
  }

  tinygltf::Material material;
  material.name = "body";
  material.pbrMetallicRoughness.baseColorFactor = {options.base_color[0], options.base_color[1],
                                                   options.base_color[2], options.base_color[3]};
  if (!options.base_color_png.empty()) {
    // The PNG in the buffer, sampled with mipmaps (a body seen whole is minified) and clamped:
    // UV charts end inside the atlas, and the baker pads them with their border colours.
    tinygltf::Image image;
    image.name = "texture";
    image.mimeType = "image/png";
    image.bufferView =
        buffers.AddView(options.base_color_png.data(), options.base_color_png.size());
    document.images.push_back(image);
    tinygltf::Sampler sampler;
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    sampler.wrapS = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    document.samplers.push_back(sampler);
    tinygltf::Texture texture;
    texture.source = 0;
    texture.sampler = 0;
    document.textures.push_back(texture);
    material.pbrMetallicRoughness.baseColorTexture.index = 0;
    material.pbrMetallicRoughness.baseColorTexture.texCoord = 0;
    material.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
  }
  material.pbrMetallicRoughness.metallicFactor = kMaterialMetallic;
  material.pbrMetallicRoughness.roughnessFactor = kMaterialRoughness;
  document.materials.push_back(material);
  primitive.material = 0;
  mesh.primitives.push_back(std::move(primitive));
  document.meshes.push_back(std::move(mesh));

  // --- skeleton: node 0 is the skinned mesh, node 1 + j is bone j ---
  constexpr int kFirstBoneNode = 1;
  const RestSkeleton rest = BuildRestSkeleton(model, joints);
  tinygltf::Node mesh_node;
  mesh_node.name = model.name;
  mesh_node.mesh = 0;
  mesh_node.skin = 0;
  document.nodes.push_back(mesh_node);
  tinygltf::Skin skin;
  skin.name = "skeleton";
  skin.skeleton = kFirstBoneNode;
  std::vector<float> inverse_bind(16 * static_cast<std::size_t>(nb));
  for (int j = 0; j < nb; ++j) {
    tinygltf::Node node;
    node.name = model.skeleton.bone_names[j];
    node.translation = ToVector(rest.local_translation[j]);
    const std::array<float, 4> q = ToGltfQuaternion(rest.local_rotation[j]);
    node.rotation.assign(q.begin(), q.end());
    document.nodes.push_back(node);
    const int parent = model.skeleton.parent[j];
    if (parent >= 0) document.nodes[kFirstBoneNode + parent].children.push_back(kFirstBoneNode + j);
    skin.joints.push_back(kFirstBoneNode + j);

    // inverse of model_from_bone = [R | t]: [R^T | -R^T t], column-major.
    Eigen::Matrix4d bone_from_model = Eigen::Matrix4d::Identity();
    const Eigen::Matrix3d& r = model.skeleton.rest_rotation[j];
    bone_from_model.topLeftCorner<3, 3>() = r.transpose();
    bone_from_model.topRightCorner<3, 1>() = -r.transpose() * joints.segment<3>(3 * j);
    for (int c = 0; c < 4; ++c) {
      for (int row = 0; row < 4; ++row) {
        inverse_bind[16 * j + 4 * c + row] = static_cast<float>(bone_from_model(row, c));
      }
    }
  }
  skin.inverseBindMatrices = buffers.AddFloats(inverse_bind, 16, TINYGLTF_TYPE_MAT4, 0, false);
  document.skins.push_back(skin);

  if (!options.poses.empty()) {
    AddAnimation(model, rest, options, kFirstBoneNode, buffers, document);
  }

  tinygltf::Scene scene;
  scene.name = model.name;
  scene.nodes = {0, kFirstBoneNode};
  document.scenes.push_back(scene);
  document.defaultScene = 0;

  tinygltf::TinyGLTF writer;
  WriteFileAtomically(path, [&](std::ostream& out) {
    if (!writer.WriteGltfSceneToStream(&document, out, false, true)) {
      ThrowInputError(path, "glTF serialisation failed");
    }
  });
}

}  // namespace bodies
