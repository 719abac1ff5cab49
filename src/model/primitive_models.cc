#include "model/primitive_models.h"

#include <cmath>

#include "core/error.h"

namespace bodies {
namespace {

constexpr double kRadiusGrowth = 0.5;  // "radius-incr" at weight 1: semi-axes x (1 + 0.5)
constexpr double kLengthGrowth = 0.3;  // "length-incr" at weight 1: length x (1 + 0.3)

struct Tube {
  Eigen::Vector3d origin;
  Eigen::Vector3d axis;   // unit, along the tube
  Eigen::Vector3d side;   // unit, the radius_x direction
  Eigen::Vector3d depth;  // unit, the radius_z direction
  double length;
  double radius_x;
  double radius_z;
  // Bones along the tube: influence of bone b at axial fraction f (0..1).
  std::vector<int> bones;
  std::vector<double> bone_at;  // axial fraction where each bone starts
};

// Smooth partition of unity over the bones of a tube: each bone owns [start_b, start_{b+1}) and
// blends linearly with its neighbour over `blend` either side of the boundary.
void TubeWeights(const Tube& tube, double f, std::vector<std::pair<int, double>>& out) {
  out.clear();
  const double blend = 0.06;
  const int n = static_cast<int>(tube.bones.size());
  for (int b = 0; b < n; ++b) {
    const double lo = tube.bone_at[b];
    const double hi = b + 1 < n ? tube.bone_at[b + 1] : 2.0;
    auto ramp = [&](double x) { return std::clamp((x + blend) / (2 * blend), 0.0, 1.0); };
    const double w = (b == 0 ? 1.0 : ramp(f - lo)) * (b + 1 == n ? 1.0 : 1.0 - ramp(f - hi));
    if (w > 1e-9) out.emplace_back(tube.bones[b], w);
  }
  double sum = 0;
  for (const auto& p : out) sum += p.second;
  for (auto& p : out) p.second /= sum;
}

}  // namespace

BodyModel MakeCylinderModel(const CylinderModelOptions& o) {
  BODIES_CHECK(
      o.rings >= 4 && o.segments >= 3 && o.length_m > 0 && o.radius_x_m > 0 && o.radius_z_m > 0,
      "cylinder options");
  BodyModel model;
  model.name = "cylinder";
  model.basis_name = "cylinder";
  model.blendshape_names = {"radius-incr", "length-incr"};
  const int ns = 2;

  Skeleton& sk = model.skeleton;
  sk.bone_names = {"base", "middle", "top"};
  sk.parent = {-1, 0, 1};
  std::vector<Eigen::Vector3d> heads = {
      {0, 0, 0}, {0, o.length_m / 3, 0}, {0, 2 * o.length_m / 3, 0}};
  std::vector<Eigen::Vector3d> tails = {heads[1], heads[2], {0, o.length_m, 0}};
  std::vector<Tube> tubes(1);
  tubes[0] = Tube{{0, 0, 0},    {0, 1, 0},  {1, 0, 0},
                  {0, 0, 1},    o.length_m, o.radius_x_m,
                  o.radius_z_m, {0, 1, 2},  {0.0, 1.0 / 3, 2.0 / 3}};
  if (o.with_branch) {
    sk.bone_names.push_back("branch");
    sk.parent.push_back(1);
    const Eigen::Vector3d start(o.radius_x_m * 1.2, o.length_m * 0.5, 0);
    heads.push_back(start);
    tails.push_back(start + Eigen::Vector3d(o.length_m * 0.4, 0, 0));
    tubes.push_back(Tube{start,
                         {1, 0, 0},
                         {0, 1, 0},
                         {0, 0, 1},
                         o.length_m * 0.4,
                         o.radius_x_m * 0.4,
                         o.radius_z_m * 0.4,
                         {3},
                         {0.0}});
  }
  const int nb = sk.size();
  for (int j = 0; j < nb; ++j) {
    sk.rest_rotation.push_back(BoneFrameFromHeadTailRoll(heads[j], tails[j], 0.0));
    sk.tail_mean.push_back(tails[j]);
  }
  model.tracked_bones.clear();
  for (int j = 1; j < nb; ++j) model.tracked_bones.push_back(j);

  // Joints: mean + basis. "length-incr" scales y by (1 + kLengthGrowth); it moves every point
  // by kLengthGrowth * y along Y. "radius-incr" does not move joints on the main axis; the branch
  // starts at the main tube's surface, so it moves out with the radius.
  model.joint_mean.resize(3 * nb);
  model.joint_basis = BasisMatrix::Zero(3 * nb, ns);
  for (int j = 0; j < nb; ++j) {
    model.joint_mean.segment<3>(3 * j) = heads[j];
    model.joint_basis(3 * j + 1, 1) = kLengthGrowth * heads[j].y();
    if (j == 3) model.joint_basis(3 * j + 0, 0) = kRadiusGrowth * heads[j].x();
  }

  std::vector<Eigen::Vector3d> mean;
  std::vector<Eigen::Vector3d> d_radius;
  std::vector<std::pair<int, double>> scratch;
  for (const Tube& tube : tubes) {
    const int first = static_cast<int>(mean.size());
    auto add_vertex = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& radial, double f) {
      mean.push_back(p);
      // Radius growth scales the radial offset; for the branch, its origin also moves out.
      Eigen::Vector3d dr = kRadiusGrowth * radial;
      if (&tube != &tubes[0]) dr.x() += kRadiusGrowth * tube.origin.x();
      d_radius.push_back(dr);
      TubeWeights(tube, f, scratch);
      model.weight_offset.push_back(static_cast<int>(model.weight_bone.size()));
      for (const auto& [b, w] : scratch) {
        model.weight_bone.push_back(b);
        model.weight_value.push_back(w);
      }
    };
    for (int r = 0; r < o.rings; ++r) {
      const double f = static_cast<double>(r) / (o.rings - 1);
      for (int s = 0; s < o.segments; ++s) {
        const double a = 2 * M_PI * s / o.segments;
        const Eigen::Vector3d radial =
            tube.radius_x * std::cos(a) * tube.side + tube.radius_z * std::sin(a) * tube.depth;
        add_vertex(tube.origin + f * tube.length * tube.axis + radial, radial, f);
      }
    }
    const int bottom = static_cast<int>(mean.size());
    add_vertex(tube.origin, Eigen::Vector3d::Zero(), 0.0);
    const int top = static_cast<int>(mean.size());
    add_vertex(tube.origin + tube.length * tube.axis, Eigen::Vector3d::Zero(), 1.0);
    // The quads below face along axis x depth (outward) when that equals `side`, i.e. when
    // (side x depth) . axis < 0; otherwise flip every triangle so all face outward.
    const bool flip = tube.side.cross(tube.depth).dot(tube.axis) > 0;
    auto tri = [&](int a, int b, int c) {
      model.triangles.push_back(flip ? Eigen::Vector3i(a, c, b) : Eigen::Vector3i(a, b, c));
    };
    for (int r = 0; r + 1 < o.rings; ++r) {
      for (int s = 0; s < o.segments; ++s) {
        const int s1 = (s + 1) % o.segments;
        const int a = first + r * o.segments + s;
        const int b = first + r * o.segments + s1;
        const int c = first + (r + 1) * o.segments + s1;
        const int d = first + (r + 1) * o.segments + s;
        tri(a, c, b);
        tri(a, d, c);
      }
    }
    for (int s = 0; s < o.segments; ++s) {
      const int s1 = (s + 1) % o.segments;
      tri(bottom, first + s, first + s1);
      tri(top, first + (o.rings - 1) * o.segments + s1, first + (o.rings - 1) * o.segments + s);
    }
  }
  model.weight_offset.push_back(static_cast<int>(model.weight_bone.size()));

  const int nv = static_cast<int>(mean.size());
  model.vertex_mean.resize(3 * nv);
  model.vertex_basis = BasisMatrix::Zero(3 * nv, ns);
  for (int i = 0; i < nv; ++i) {
    model.vertex_mean.segment<3>(3 * i) = mean[i];
    model.vertex_basis.block<3, 1>(3 * i, 0) = d_radius[i];
    model.vertex_basis(3 * i + 1, 1) = kLengthGrowth * mean[i].y();
  }
  for (int j = 0; j < nb; ++j) {
    Landmark l;
    l.name = sk.bone_names[j];
    l.bone = j;
    l.mean = heads[j];
    l.basis = model.joint_basis.middleRows(3 * j, 3);
    model.landmarks.push_back(l);
  }
  model.CheckConsistent();
  return model;
}

}  // namespace bodies
