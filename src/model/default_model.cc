#include "model/default_model.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"
#include "core/parallel.h"
#include "model/default_model_body.h"
#include "model/default_model_mesh.h"

namespace bodies {
namespace {

using default_model::Anthropometry;
using default_model::Body;
using default_model::kBoneCount;

// Meshing: a 1.3 cm grid resolves the hand (2.8 cm thick); marching tetrahedra gives a few times
// the target count, which the collapse pass brings down to it (MakeHuman's body: 13,380).
constexpr double kGridSpacing_m = 0.013;
constexpr double kGridMargin_m = 0.02;
constexpr int kTargetVertices = 11000;
constexpr int kRelaxIterations = 3;
constexpr double kRelaxStep = 0.5;
constexpr int kProjectionSteps = 2;  // Newton steps onto F = 0 (F is nearly a distance)
// Bound on |grad F| used to skip grid points far from the surface (the superelliptic tube
// distances stretch by up to the aspect ratio of their cross-sections, about 2.5).
constexpr double kFieldLipschitz = 3.0;

// Skinning: bone j gets exp(-d_j / tau), d_j the distance to the part it carries, so weights
// blend over a few centimetres around each joint, where neighbouring tubes overlap; weights below
// kWeightFloor (after normalisation) are removed continuously (subtracted, not cut).
constexpr double kSkinningFalloff_m = 0.015;
constexpr double kWeightFloor = 0.02;
constexpr int kMaxInfluences = 4;

// Blendshapes are derivatives at the mean shape, by forward differences of this step in weight
// (the field is smooth in the parameters: the truncation error is ~1e-4 of the displacement).
constexpr double kShapeStep = 1e-4;

// UV atlas: one box-projection chart per dominant normal direction, 3 x 2 cells.
constexpr float kChartPadding = 0.01f;

Eigen::Vector3d ProjectOnto(const Body& body, Eigen::Vector3d x) {
  for (int k = 0; k < kProjectionSteps; ++k) {
    const double f = body.Field(x);
    const Eigen::Vector3d g = body.ForwardGradient(x, f);
    const double g2 = g.squaredNorm();
    if (!(g2 > 1e-12)) break;
    x -= f * g / g2;
  }
  return x;
}

// Parameter along the bone (0 at its head, 1 at its tail) of the point nearest to x.
double AlongBone(const Eigen::Vector3d& head, const Eigen::Vector3d& tail,
                 const Eigen::Vector3d& x) {
  const Eigen::Vector3d d = tail - head;
  return std::clamp((x - head).dot(d) / d.squaredNorm(), 0.0, 1.0);
}

void SetSkinningWeights(const Body& body, const std::vector<Eigen::Vector3d>& vertices,
                        BodyModel& model) {
  const int nv = static_cast<int>(vertices.size());
  std::vector<std::array<std::pair<int, double>, kMaxInfluences>> chosen(nv);
  std::vector<int> count(nv, 0);
  ParallelFor(nv, 256, [&](std::size_t begin, std::size_t end) {
    std::array<double, kBoneCount> w;
    for (std::size_t i = begin; i < end; ++i) {
      double sum = 0;
      for (int j = 0; j < kBoneCount; ++j) {
        w[j] = std::exp(-body.BoneDistance(j, vertices[i]) / kSkinningFalloff_m);
        sum += w[j];
      }
      for (double& v : w) v = std::max(v / sum - kWeightFloor, 0.0);
      std::array<int, kBoneCount> order;
      for (int j = 0; j < kBoneCount; ++j) order[j] = j;
      std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return w[x] > w[y]; });
      double kept = 0;
      int n = 0;
      for (; n < kMaxInfluences && w[order[n]] > 0; ++n) kept += w[order[n]];
      BODIES_CHECK(n > 0, "a default-model vertex far from every bone");
      for (int k = 0; k < n; ++k) chosen[i][k] = {order[k], w[order[k]] / kept};
      std::sort(chosen[i].begin(), chosen[i].begin() + n);
      count[i] = n;
    }
  });
  model.weight_offset.assign(1, 0);
  model.weight_bone.clear();
  model.weight_value.clear();
  for (int i = 0; i < nv; ++i) {
    for (int k = 0; k < count[i]; ++k) {
      model.weight_bone.push_back(chosen[i][k].first);
      model.weight_value.push_back(chosen[i][k].second);
    }
    model.weight_offset.push_back(static_cast<int>(model.weight_bone.size()));
  }
}

// Blendshape k at weight 1: the derivative of the surface with respect to its parameter change.
// Normal part from the implicit function, dx.n = -(dF/ds) / |grad F|; tangential part from the
// skeleton, each vertex following its bones' heads and tails where it lies along them (so a
// longer leg stretches its vertices along it instead of piling them at the ends).
void SetBlendshapes(const Body& body, const std::vector<Eigen::Vector3d>& vertices,
                    BodyModel& model) {
  const auto& shapes = default_model::Blendshapes();
  const int ns = static_cast<int>(shapes.size());
  const int nv = static_cast<int>(vertices.size());
  model.vertex_basis.setZero(3 * nv, ns);
  model.joint_basis.setZero(3 * kBoneCount, ns);
  std::vector<Eigen::Vector3d> normal(nv);
  std::vector<double> gradient_norm(nv);
  std::vector<double> field(nv);
  ParallelFor(nv, 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      field[i] = body.Field(vertices[i]);
      const Eigen::Vector3d g = body.Gradient(vertices[i]);
      gradient_norm[i] = g.norm();
      normal[i] = g / gradient_norm[i];
    }
  });
  const Eigen::Vector3d head_landmark_mean = body.head_centre;
  Eigen::Matrix<double, 3, Eigen::Dynamic> head_landmark_basis(3, ns);
  for (int k = 0; k < ns; ++k) {
    Anthropometry plus;
    shapes[k].apply(plus, kShapeStep);
    const Body bp = default_model::BuildBody(plus);
    std::array<Eigen::Vector3d, kBoneCount> d_head, d_tail;
    for (int j = 0; j < kBoneCount; ++j) {
      d_head[j] = (bp.head[j] - body.head[j]) / kShapeStep;
      d_tail[j] = (bp.tail[j] - body.tail[j]) / kShapeStep;
      model.joint_basis.block<3, 1>(3 * j, k) = d_head[j];
    }
    head_landmark_basis.col(k) = (bp.head_centre - body.head_centre) / kShapeStep;
    ParallelFor(nv, 256, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        const Eigen::Vector3d& x = vertices[i];
        Eigen::Vector3d skeletal = Eigen::Vector3d::Zero();
        for (int w = model.weight_offset[i]; w < model.weight_offset[i + 1]; ++w) {
          const int j = model.weight_bone[w];
          const double t = AlongBone(body.head[j], body.tail[j], x);
          skeletal += model.weight_value[w] * ((1 - t) * d_head[j] + t * d_tail[j]);
        }
        const double d_field = (bp.Field(x) - field[i]) / kShapeStep;
        const double normal_motion = -d_field / gradient_norm[i];
        const Eigen::Vector3d dx = skeletal + normal[i] * (normal_motion - normal[i].dot(skeletal));
        model.vertex_basis.block<3, 1>(3 * i, k) = dx;
      }
    });
  }
  // Landmarks: the tracker joints of DESIGN.md; all but the head are bone heads.
  struct Attachment {
    const char* name;
    int bone;
  };
  namespace dm = default_model;
  const std::array<Attachment, 15> attachments = {{{"head", dm::kHead},
                                                   {"neck", dm::kNeck01},
                                                   {"torso", dm::kSpine02},
                                                   {"left_shoulder", dm::kUpperarmL},
                                                   {"left_elbow", dm::kLowerarmL},
                                                   {"left_hand", dm::kHandL},
                                                   {"right_shoulder", dm::kUpperarmR},
                                                   {"right_elbow", dm::kLowerarmR},
                                                   {"right_hand", dm::kHandR},
                                                   {"left_hip", dm::kThighL},
                                                   {"left_knee", dm::kCalfL},
                                                   {"left_foot", dm::kFootL},
                                                   {"right_hip", dm::kThighR},
                                                   {"right_knee", dm::kCalfR},
                                                   {"right_foot", dm::kFootR}}};
  model.landmarks.clear();
  for (const auto& at : attachments) {
    Landmark l;
    l.name = at.name;
    l.bone = at.bone;
    if (l.name == "head") {
      l.mean = head_landmark_mean;
      l.basis = head_landmark_basis;
    } else {
      l.mean = body.head[at.bone];
      l.basis = model.joint_basis.middleRows<3>(3 * at.bone);
    }
    model.landmarks.push_back(std::move(l));
  }
}

// Box projection: each triangle goes to the chart of its dominant normal direction (+X, -X, +Y,
// -Y, +Z, -Z), projected orthographically and scaled to its cell of a 3 x 2 atlas. Distortion is
// bounded (the normal is within 55 degrees of the projection axis), and per-corner UVs carry the
// seams between charts.
void SetUvs(const std::vector<Eigen::Vector3d>& vertices,
            const std::vector<Eigen::Vector3i>& triangles, BodyModel& model) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-INFINITY);
  for (const auto& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::Vector3d extent = hi - lo;
  model.corner_uvs.clear();
  model.corner_uvs.reserve(3 * triangles.size());
  for (const auto& t : triangles) {
    const Eigen::Vector3d n =
        (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    const bool positive = n[axis] >= 0;
    const int chart = 2 * axis + (positive ? 0 : 1);
    // In-chart axes (horizontal, vertical) as seen from outside the body along -n.
    const int h_axis = axis == 0 ? 2 : 0;
    const int v_axis = axis == 1 ? 2 : 1;
    const double h_sign =
        (axis == 0) ? (positive ? -1.0 : 1.0) : (axis == 2 && !positive ? -1.0 : 1.0);
    const double v_sign = (axis == 1 && positive) ? -1.0 : 1.0;
    const float cell_u = static_cast<float>(chart % 3) / 3.0f;
    const float cell_v = static_cast<float>(chart / 3) / 2.0f;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d p = vertices[t[c]];
      double h = (p[h_axis] - lo[h_axis]) / extent[h_axis];
      double v = (p[v_axis] - lo[v_axis]) / extent[v_axis];
      if (h_sign < 0) h = 1 - h;
      if (v_sign < 0) v = 1 - v;
      const float scale_u = 1.0f / 3.0f - 2 * kChartPadding;
      const float scale_v = 1.0f / 2.0f - 2 * kChartPadding;
      model.corner_uvs.emplace_back(cell_u + kChartPadding + scale_u * static_cast<float>(h),
                                    cell_v + kChartPadding + scale_v * static_cast<float>(v));
    }
  }
}

}  // namespace

BodyModel MakeDefaultBodyModel() {
  const Anthropometry mean_adult;
  const Body body = default_model::BuildBody(mean_adult);
  const auto field = [&](const Eigen::Vector3d& x) { return body.Field(x); };
  const auto project = [&](const Eigen::Vector3d& x) { return ProjectOnto(body, x); };

  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(kGridMargin_m);
  default_model::TriangleMesh mesh = default_model::ExtractIsoSurface(
      field, body.box_min - margin, body.box_max + margin, kGridSpacing_m, kFieldLipschitz);
  default_model::SimplifyOptions simplify;
  simplify.target_vertices = kTargetVertices;
  default_model::Simplify(mesh, project, simplify);
  default_model::Relax(mesh, project, kRelaxIterations, kRelaxStep);

  BodyModel model;
  model.name = "default";
  model.basis_name = "default";
  const int nv = static_cast<int>(mesh.vertices.size());
  model.vertex_mean.resize(3 * nv);
  for (int i = 0; i < nv; ++i) model.vertex_mean.segment<3>(3 * i) = mesh.vertices[i];
  model.triangles = mesh.triangles;
  SetUvs(mesh.vertices, mesh.triangles, model);

  auto& skeleton = model.skeleton;
  model.joint_mean.resize(3 * kBoneCount);
  for (int j = 0; j < kBoneCount; ++j) {
    skeleton.bone_names.emplace_back(default_model::BoneNames()[j]);
    skeleton.parent.push_back(default_model::BoneParents()[j]);
    skeleton.rest_rotation.push_back(BoneFrameFromHeadTailRoll(body.head[j], body.tail[j], 0.0));
    skeleton.tail_mean.push_back(body.tail[j]);
    model.joint_mean.segment<3>(3 * j) = body.head[j];
  }
  for (int j = 1; j < kBoneCount; ++j) model.tracked_bones.push_back(j);

  SetSkinningWeights(body, mesh.vertices, model);
  for (const auto& shape : default_model::Blendshapes())
    model.blendshape_names.push_back(shape.name);
  SetBlendshapes(body, mesh.vertices, model);
  model.CheckConsistent();
  return model;
}

const BodyModel& DefaultBodyModel() {
  static const BodyModel model = MakeDefaultBodyModel();
  return model;
}

}  // namespace bodies
