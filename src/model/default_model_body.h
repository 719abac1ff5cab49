#pragma once

// The implicit body of the embedded default model: anthropometric parameters -> skeleton and a
// smooth implicit function F(x) (negative inside, roughly a signed distance in metres) built from
// lofted superelliptic tubes along the skeleton, joined by smooth unions.
//
// Why an implicit body: a union of swept tubes meshed once by an iso-surface extractor is
// watertight and free of self-intersections by construction (armpits, crotch and neck need no
// hand-made stitching), and every semantic blendshape becomes the derivative of F with respect to
// one anthropometric parameter (the surface moves along its normal by -dF/ds / |grad F|), while
// skeleton-driven stretch supplies the tangential part (default_model.cc).

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace bodies::default_model {

// A median adult in multiplicative form: every factor is 1 for the mean shape, and a blendshape
// is a linear change of these numbers. Segment lengths are fractions of stature from Drillis,
// Contini & Bluestein (1964), as tabulated in D. A. Winter, "Biomechanics and Motor Control of
// Human Movement", 4th ed. (2009), Fig. 4.1; girths are set mid-way between the female and male
// medians of the ANSUR II survey (Gordon et al. 2014, US Army NSRDEC TR-15/007): chest ~96 cm,
// waist ~82 cm, hips ~100 cm, thigh ~56 cm, upper arm ~30 cm, for a stature of 1.70 m.
struct Anthropometry {
  double stature_m = 1.70;    // ANSUR II female/male median mid-point, rounded
  double length_scale = 1.0;  // all lengths (height-*)
  double girth_scale = 1.0;   // all girths
  double neck_girth = 1.0;
  double chest_girth = 1.0;  // chest ring under the arms (measure-bust-*)
  double bust_depth = 1.0;   // forward bulge of the bust (gender-*)
  double waist_girth = 1.0;
  double belly_depth = 1.0;  // forward bulge of the abdomen (weight-*)
  double hips_girth = 1.0;
  double buttock_depth = 1.0;
  double thigh_girth = 1.0;
  double calf_girth = 1.0;
  double upperarm_girth = 1.0;
  double forearm_girth = 1.0;
  double shoulder_width = 1.0;  // biacromial breadth (measure-shoulder-dist-*)
  double hip_width = 1.0;       // hip-joint separation and pelvis breadth (gender-*)
};

// Bones in parent-first order, MakeHuman game_engine names.
enum Bone {
  kPelvis,
  kSpine01,
  kSpine02,
  kSpine03,
  kNeck01,
  kHead,
  kClavicleL,
  kUpperarmL,
  kLowerarmL,
  kHandL,
  kClavicleR,
  kUpperarmR,
  kLowerarmR,
  kHandR,
  kThighL,
  kCalfL,
  kFootL,
  kThighR,
  kCalfR,
  kFootR,
  kBoneCount
};
const std::array<const char*, kBoneCount>& BoneNames();
const std::array<int, kBoneCount>& BoneParents();

// Piecewise cubic Hermite profile over t in [0, 1] (tangents from neighbouring secants, which is
// Catmull-Rom for uniform knots); clamped outside.
struct Profile {
  std::vector<double> t;
  std::vector<double> value;
  double operator()(double at) const;
  void Scale(double factor);
};

// A lofted tube: axis p0 -> p1, cross-section a superellipse with semi-axis `a` along `u` and
// `front`/`back` semi-axes along +w / -w, centred `offset` along w, ellipsoidal end caps whose
// length is `cap0` / `cap1` times the local radius.
struct Tube {
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d p1 = Eigen::Vector3d::UnitY();
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d w = Eigen::Vector3d::UnitZ();
  Profile a, front, back, offset;
  double exponent = 2.0;
  double cap0 = 1.0;
  double cap1 = 1.0;
  int bone = 0;
  // Bounding box of the surface grown by kFieldMargin (filled by Finalize()).
  Eigen::Vector3d box_min, box_max;
  void Finalize();
  double Distance(const Eigen::Vector3d& x) const;
};

// Beyond this distance from a primitive's box the field returns the box distance, a lower bound;
// larger than every blend radius so that the zero set and every blend are exact.
constexpr double kFieldMargin = 0.06;

// The body for one set of anthropometric parameters.
struct Body {
  std::array<Eigen::Vector3d, kBoneCount> head, tail;  // bone heads and tails, model frame
  Eigen::Vector3d head_centre;                         // the "head" tracker joint
  std::vector<Tube> tubes;
  std::array<std::vector<int>, kBoneCount> tubes_of_bone;
  // Height windows of the torso bones along the spine (y), for skinning weights.
  std::array<double, kBoneCount> window_lo, window_hi;

  // F(x): negative inside, about the distance to the surface near it (metres).
  double Field(const Eigen::Vector3d& x) const;
  Eigen::Vector3d Gradient(const Eigen::Vector3d& x) const;  // central differences
  // Cheaper forward differences given F(x), for projecting points onto the surface.
  Eigen::Vector3d ForwardGradient(const Eigen::Vector3d& x, double field_at_x) const;
  // About the distance from x to the part of the body that bone j carries (0 inside it).
  double BoneDistance(int bone, const Eigen::Vector3d& x) const;
  // Bounding box of the body (without margin).
  Eigen::Vector3d box_min, box_max;
};

Body BuildBody(const Anthropometry& a);

// One semantic blendshape: its MakeHuman-like name and the change of the parameters it makes at
// weight 1 (applied as a derivative at the mean, so the shape is exactly linear in the weight).
struct Blendshape {
  std::string name;
  void (*apply)(Anthropometry& a, double weight);
};
const std::vector<Blendshape>& Blendshapes();

}  // namespace bodies::default_model
