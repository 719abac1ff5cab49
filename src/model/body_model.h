#pragma once

// BodyModel: everything that defines a parametric, articulated body (paper §2.1).
//
// Rest-pose geometry is linear in the shape weights s (one weight per blendshape, in [0, 1]):
//   v_rest(s) = vertex_mean + vertex_basis * s            (vertices, metres, model frame)
//   t_rest(s) = joint_mean  + joint_basis  * s            (bone heads: linear because joints are
//                                                          means of vertex sets, §2.1 / DESIGN.md)
// Model frame: Y up, the body faces +Z, +X is the person's left (MakeHuman's frame, in metres).
//
// Posing is linear blend skinning with the parametrisation of skinning.h.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace bodies {

// Row-major so that the 3 x S block of one vertex (or joint) is contiguous: the shape Jacobian
// reads one such block per vertex.
using BasisMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Skeleton {
  std::vector<std::string> bone_names;
  // parent[j] < j for every j > 0; bone 0 is the single root (parent -1).
  std::vector<int> parent;
  // model_from_bone rotation of each bone at rest. Fixed (computed once from the mean shape), so
  // that only joint translations depend on shape; it defines the axes the Euler angles turn about.
  std::vector<Eigen::Matrix3d> rest_rotation;
  // Bone tails (end points) of the mean shape, for exporters (bone display, BVH end sites).
  std::vector<Eigen::Vector3d> tail_mean;

  int size() const { return static_cast<int>(bone_names.size()); }
  int Find(const std::string& name) const;  // -1 when absent
};

// A point rigidly attached to one bone whose rest position is linear in shape: the 15 tracker
// joints of DESIGN.md (head, neck, torso, shoulders, ...), which need not be bone heads.
struct Landmark {
  std::string name;
  int bone = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  BasisMatrix basis;  // 3 x S
};

// The 15 NiTE / Kinect v1 tracker joints, in this order (DESIGN.md).
const std::vector<std::string>& TrackerJointNames();

struct BodyModel {
  std::string name;  // "default", "makehuman:DIR", ...

  // --- mesh (mean shape, rest pose) ---
  Eigen::VectorXd vertex_mean;  // 3V, x0 y0 z0 x1 ...
  BasisMatrix vertex_basis;     // 3V x S
  std::vector<Eigen::Vector3i> triangles;
  // Per-corner texture coordinates (3 per triangle, same order as `triangles`), [0,1]^2, v up;
  // empty when the model has none. Per corner because UV seams split vertices.
  std::vector<Eigen::Vector2f> corner_uvs;

  // --- shape space ---
  std::vector<std::string> blendshape_names;  // S names, MakeHuman-style
  std::string basis_name;                     // e.g. "macro", "macro+measure"

  // --- skeleton and skinning ---
  Skeleton skeleton;
  Eigen::VectorXd joint_mean;  // 3J, bone heads of the mean shape
  BasisMatrix joint_basis;     // 3J x S
  // Skinning weights in CSR form: influences of vertex i are [weight_offset[i],
  // weight_offset[i+1]). Each vertex's weights are positive and sum to 1.
  std::vector<int> weight_offset;  // V + 1
  std::vector<int> weight_bone;
  std::vector<double> weight_value;

  // --- tracked bones: the pose vector is [root translation (3), root rotation (3, YXZ Euler),
  //     then 3 XYZ Euler angles for each bone in tracked_bones, in that order]. The root bone
  //     (bone 0) carries the root rotation; untracked bones keep their rest orientation. ---
  std::vector<int> tracked_bones;   // bone indices (not the root), ascending
  std::vector<Landmark> landmarks;  // the 15 tracker joints in TrackerJointNames() order

  int num_vertices() const { return static_cast<int>(vertex_mean.size() / 3); }
  int num_triangles() const { return static_cast<int>(triangles.size()); }
  int num_bones() const { return skeleton.size(); }
  int num_shapes() const { return static_cast<int>(blendshape_names.size()); }
  int pose_size() const { return 6 + 3 * static_cast<int>(tracked_bones.size()); }
  int FindBlendshape(const std::string& name) const;  // -1 when absent
  int FindLandmark(const std::string& name) const;    // -1 when absent

  // Rest vertices (3V) and bone heads (3J) for shape weights s (size S, or empty = mean shape).
  Eigen::VectorXd RestVertices(const Eigen::VectorXd& shape) const;
  Eigen::VectorXd RestJoints(const Eigen::VectorXd& shape) const;

  // Vertical extent of the rest mesh in metres (MakeHuman's height definition).
  double Height(const Eigen::VectorXd& shape) const;

  // Internal consistency of sizes, indices, weights and the bone order; a failure is a bug in
  // a loader (BODIES_CHECK). Loaders call this before returning.
  void CheckConsistent() const;
};

// Parses "NAME=VALUE" shape assignments (command line --shape) into a weight vector; throws
// InputError for an unknown name or a value outside [0, 1].
Eigen::VectorXd ShapeFromAssignments(const BodyModel& model,
                                     const std::vector<std::string>& assignments);

// The body parts a person's data split into (BodyPartOfVertices).
enum class BodyPart : std::uint8_t { kTrunk, kLeftArm, kRightArm, kLeftLeg, kRightLeg };
inline constexpr int kNumBodyParts = 5;

// The first bone of the limb whose joint landmark is `distal` (an elbow or a knee): the
// ancestor-or-self of its bone whose rest head lies nearest the landmark `proximal` (the shoulder
// or the hip). -1 when either landmark index is out of range.
int LimbRootBone(const BodyModel& model, int distal, int proximal);

// Each bone's part: a limb root (LimbRootBone of elbow / shoulder, knee / hip) and its descendants
// are that limb, the rest (torso, clavicles, neck, head) the trunk. All trunk for a model without
// those landmarks.
std::vector<BodyPart> BodyPartOfBones(const BodyModel& model);

// Each vertex's dominant bone: the one with its largest skinning weight (the first of equals).
std::vector<int> DominantBoneOfVertices(const BodyModel& model);

// Each vertex's part: that of its dominant bone.
std::vector<BodyPart> BodyPartOfVertices(const BodyModel& model);

// Bone frame with +Y from head to tail and `roll` radians about it (Blender's/MakeHuman's bone
// convention, so exported rigs look right in Blender). Returns model_from_bone.
Eigen::Matrix3d BoneFrameFromHeadTailRoll(const Eigen::Vector3d& head, const Eigen::Vector3d& tail,
                                          double roll);

}  // namespace bodies
