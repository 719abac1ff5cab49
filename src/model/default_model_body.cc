#include "model/default_model_body.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace bodies::default_model {
namespace {

// ---- Skeleton proportions: fractions of stature (Drillis & Contini via Winter 2009, Fig. 4.1,
// where the book gives them; the rest are placed to match MakeHuman's joint cubes). ----
constexpr double kAnkleHeight = 0.039;     // Winter: ankle 0.039 H
constexpr double kKneeHeight = 0.285;      // Winter: knee 0.285 H
constexpr double kHipJointHeight = 0.520;  // hip-joint centre, just below the trochanter (0.530 H)
constexpr double kHipJointHalfWidth =
    0.053;                                // half of the hip-joint separation (hip width 0.191 H)
constexpr double kKneeAbduction = 0.012;  // legs slightly apart, as in MakeHuman's rest pose
constexpr double kAnkleAbduction = 0.020;
constexpr double kPelvisHeight = 0.555;
constexpr double kSpine01Height = 0.600;
constexpr double kSpine02Height = 0.670;
constexpr double kSpine03Height = 0.740;
constexpr double kNeckBaseHeight =
    0.830;  // top of the sternum / C7, just above the shoulder 0.818 H
constexpr double kHeadJointHeight = 0.885;    // atlas, about chin level (0.870 H)
constexpr double kSpineDepth = -0.010;        // the spine runs behind the torso's centre line
constexpr double kShoulderHeight = 0.805;     // gleno-humeral centre, below the acromion (0.818 H)
constexpr double kShoulderHalfWidth = 0.104;  // joint centre, inside the acromion (0.259 H / 2)
constexpr double kClavicleHalfWidth = 0.012;  // sterno-clavicular joint
constexpr double kClavicleHeight = 0.815;
constexpr double kClavicleDepth = 0.010;
constexpr double kUpperArmLength = 0.186;     // Winter: upper arm 0.186 H
constexpr double kForearmLength = 0.146;      // Winter: forearm 0.146 H
constexpr double kHandLength = 0.108;         // Winter: hand 0.108 H
constexpr double kArmDropRadians = M_PI / 4;  // A-pose: arms 45 degrees below horizontal
constexpr double kFootBallHeight = 0.012;
constexpr double kFootBallForward = 0.080;
constexpr double kHeelBack = 0.024;  // heel axis behind the ankle (foot 0.152 H in total)
constexpr double kToeForward = 0.106;
constexpr double kFootAxisHeight_m = 0.030;  // so that the soles lie at y = 0
constexpr double kChinHeight = 0.885;        // bottom of the jaw tube (chin 0.870 H with its cap)
constexpr double kSkullLow = 0.925;
constexpr double kSkullHigh = 0.955;
constexpr double kTorsoLow = 0.475;  // bottom station of the torso loft (crotch 0.47 H)
constexpr double kTorsoHigh = 0.835;

// ---- Blend radii of the smooth unions (metres): how wide the fillets are. ----
constexpr double kBlendNeck = 0.025;
constexpr double kBlendHead = 0.020;
constexpr double kBlendFace = 0.008;
constexpr double kBlendEar = 0.005;
constexpr double kBlendShoulder = 0.040;
constexpr double kBlendArm = 0.020;
constexpr double kBlendElbow = 0.015;
constexpr double kBlendWrist = 0.012;
constexpr double kBlendThumb = 0.008;
constexpr double kBlendHip = 0.030;
constexpr double kBlendKnee = 0.015;
constexpr double kBlendAnkle = 0.015;

constexpr double kThighGirthFullAt = 0.3;  // along the thigh, where its girth factor is full
constexpr double kTorsoExponent = 2.4;     // a little boxier than an ellipse, like a torso
constexpr double kFootExponent = 2.5;      // flat sole

// Polynomial smooth minimum (C1), fillet radius k.
double SmoothMin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - 0.25 * h * h * k;
}

Profile MakeProfile(std::initializer_list<std::pair<double, double>> knots, double scale = 1.0) {
  Profile p;
  for (const auto& [t, v] : knots) {
    p.t.push_back(t);
    p.value.push_back(v * scale);
  }
  return p;
}

Profile Constant(double v) { return MakeProfile({{0.0, v}, {1.0, v}}); }

// Orthonormal frame for a tube along p0 -> p1 with `w` as close to `preferred_w` as possible.
void SetFrame(Tube& tube, const Eigen::Vector3d& preferred_w) {
  const Eigen::Vector3d d = (tube.p1 - tube.p0).normalized();
  tube.w = (preferred_w - preferred_w.dot(d) * d).normalized();
  tube.u = tube.w.cross(d).normalized();
}

enum Part {
  kTorsoPart,
  kNeckPart,
  kSkullPart,
  kJawPart,
  kNosePart,
  kEarLPart,
  kEarRPart,
  kClavLPart,
  kUpperArmLPart,
  kForearmLPart,
  kPalmLPart,
  kFingersLPart,
  kThumbLPart,
  kClavRPart,
  kUpperArmRPart,
  kForearmRPart,
  kPalmRPart,
  kFingersRPart,
  kThumbRPart,
  kThighLPart,
  kCalfLPart,
  kFootLPart,
  kThighRPart,
  kCalfRPart,
  kFootRPart,
  kPartCount
};
constexpr int kSideStride = kClavRPart - kClavLPart;
constexpr int kLegStride = kThighRPart - kThighLPart;

}  // namespace

const std::array<const char*, kBoneCount>& BoneNames() {
  static const std::array<const char*, kBoneCount> names = {
      "pelvis",     "spine_01",   "spine_02",   "spine_03",   "neck_01",
      "head",       "clavicle_l", "upperarm_l", "lowerarm_l", "hand_l",
      "clavicle_r", "upperarm_r", "lowerarm_r", "hand_r",     "thigh_l",
      "calf_l",     "foot_l",     "thigh_r",    "calf_r",     "foot_r"};
  return names;
}

const std::array<int, kBoneCount>& BoneParents() {
  static const std::array<int, kBoneCount> parents = {
      -1,         kPelvis,    kSpine01,   kSpine02, kSpine03,   kNeck01,    kSpine03,
      kClavicleL, kUpperarmL, kLowerarmL, kSpine03, kClavicleR, kUpperarmR, kLowerarmR,
      kPelvis,    kThighL,    kCalfL,     kPelvis,  kThighR,    kCalfR};
  return parents;
}

double Profile::operator()(double at) const {
  const int n = static_cast<int>(t.size());
  if (at <= t.front()) return value.front();
  if (at >= t.back()) return value.back();
  int i = 0;
  while (i + 2 < n && at > t[i + 1]) ++i;
  const double h = t[i + 1] - t[i];
  auto slope = [&](int k) {
    if (k == 0) return (value[1] - value[0]) / (t[1] - t[0]);
    if (k == n - 1) return (value[n - 1] - value[n - 2]) / (t[n - 1] - t[n - 2]);
    return (value[k + 1] - value[k - 1]) / (t[k + 1] - t[k - 1]);
  };
  const double s = (at - t[i]) / h;
  const double s2 = s * s;
  const double s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * value[i] + (s3 - 2 * s2 + s) * h * slope(i) +
         (-2 * s3 + 3 * s2) * value[i + 1] + (s3 - s2) * h * slope(i + 1);
}

void Profile::Scale(double factor) {
  for (double& v : value) v *= factor;
}

void Tube::Finalize() {
  constexpr int kSamples = 24;
  const Eigen::Vector3d d = (p1 - p0).normalized();
  box_min = Eigen::Vector3d::Constant(INFINITY);
  box_max = Eigen::Vector3d::Constant(-INFINITY);
  for (int k = 0; k <= kSamples; ++k) {
    const double t = static_cast<double>(k) / kSamples;
    const double radius = std::max({a(t), front(t), back(t)}) + std::abs(offset(t));
    const Eigen::Vector3d c = p0 + t * (p1 - p0);
    const double cap = k == 0 ? cap0 : (k == kSamples ? cap1 : 0.0);
    for (const double along : {0.0, k == 0 ? -cap * radius : cap * radius}) {
      const Eigen::Vector3d e = c + along * d;
      box_min = box_min.cwiseMin(e - Eigen::Vector3d::Constant(radius));
      box_max = box_max.cwiseMax(e + Eigen::Vector3d::Constant(radius));
    }
  }
  box_min -= Eigen::Vector3d::Constant(kFieldMargin);
  box_max += Eigen::Vector3d::Constant(kFieldMargin);
}

double Tube::Distance(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d outside = (box_min - x).cwiseMax(x - box_max).cwiseMax(0.0);
  if (outside.maxCoeff() > 0) return kFieldMargin + outside.norm();
  const Eigen::Vector3d axis = p1 - p0;
  const double length = axis.norm();
  const Eigen::Vector3d d = axis / length;
  const double along = (x - p0).dot(d);
  const double t = std::clamp(along / length, 0.0, 1.0);
  const double excess = along - t * length;
  const Eigen::Vector3d q = x - (p0 + t * axis + offset(t) * w);
  const double qu = q.dot(u);
  const double qw = q.dot(w);
  const double ra = a(t);
  const double rf = front(t);
  const double rb = back(t);
  const double rw = qw >= 0 ? rf : rb;
  // The cap length uses the mean radius, not the side one, so that it is continuous across qw = 0.
  const double cap = (excess < 0 ? cap0 : cap1) * 0.5 * (ra + 0.5 * (rf + rb));
  const double radial =
      exponent == 2.0
          ? std::sqrt((qu / ra) * (qu / ra) + (qw / rw) * (qw / rw))
          : std::pow(std::pow(std::abs(qu / ra), exponent) + std::pow(std::abs(qw / rw), exponent),
                     1.0 / exponent);
  const double rho = std::sqrt(radial * radial + (excess / cap) * (excess / cap));
  const double norm = std::sqrt(qu * qu + qw * qw + excess * excess);
  // Distance along the ray from the axis: |q| (1 - 1/rho), exact for a circle, close otherwise.
  if (rho < 1e-12) return -std::min({ra, rf, rb});
  return norm * (1.0 - 1.0 / rho);
}

double Body::Field(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d outside = (box_min - x).cwiseMax(x - box_max).cwiseMax(0.0);
  if (outside.maxCoeff() > kFieldMargin) return outside.norm();
  const auto D = [&](int part) { return tubes[part].Distance(x); };
  double skull = SmoothMin(D(kSkullPart), D(kJawPart), kBlendHead);
  skull = SmoothMin(skull, D(kNosePart), kBlendFace);
  skull = SmoothMin(skull, D(kEarLPart), kBlendEar);
  skull = SmoothMin(skull, D(kEarRPart), kBlendEar);
  double core = SmoothMin(D(kTorsoPart), D(kNeckPart), kBlendNeck);
  core = SmoothMin(core, skull, kBlendHead);
  for (int side = 0; side < 2; ++side) {
    const int o = side * kSideStride;
    double arm = SmoothMin(D(kUpperArmLPart + o), D(kForearmLPart + o), kBlendElbow);
    double hand = SmoothMin(D(kPalmLPart + o), D(kFingersLPart + o), kBlendWrist);
    hand = SmoothMin(hand, D(kThumbLPart + o), kBlendThumb);
    arm = SmoothMin(arm, hand, kBlendWrist);
    core = SmoothMin(core, D(kClavLPart + o), kBlendShoulder);
    core = SmoothMin(core, arm, kBlendArm);
  }
  double result = INFINITY;
  // Each leg blends into the torso but not into the other leg (a hard union between them), so
  // that the thighs stay apart below the crotch.
  for (int side = 0; side < 2; ++side) {
    const int o = side * kLegStride;
    double leg = SmoothMin(D(kThighLPart + o), D(kCalfLPart + o), kBlendKnee);
    leg = SmoothMin(leg, D(kFootLPart + o), kBlendAnkle);
    result = std::min(result, SmoothMin(core, leg, kBlendHip));
  }
  return result;
}

Eigen::Vector3d Body::ForwardGradient(const Eigen::Vector3d& x, double field_at_x) const {
  constexpr double kStep = 1e-5;
  Eigen::Vector3d g;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[k] = kStep;
    g[k] = (Field(x + e) - field_at_x) / kStep;
  }
  return g;
}

Eigen::Vector3d Body::Gradient(const Eigen::Vector3d& x) const {
  constexpr double kStep = 1e-5;  // metres; F is C1 and its curvature radius is centimetres
  Eigen::Vector3d g;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[k] = kStep;
    g[k] = (Field(x + e) - Field(x - e)) / (2 * kStep);
  }
  return g;
}

double Body::BoneDistance(int bone, const Eigen::Vector3d& x) const {
  double d = INFINITY;
  for (const int part : tubes_of_bone[bone]) d = std::min(d, tubes[part].Distance(x));
  d = std::max(d, 0.0);
  return d + std::max({0.0, window_lo[bone] - x.y(), x.y() - window_hi[bone]});
}

Body BuildBody(const Anthropometry& a) {
  const double L = a.stature_m * a.length_scale;
  const double G = a.girth_scale;
  Body body;
  auto& head = body.head;
  auto& tail = body.tail;

  // ---- skeleton ----
  const double hip_x = kHipJointHalfWidth * L * a.hip_width;
  head[kPelvis] = {0, kPelvisHeight * L, kSpineDepth * L};
  head[kSpine01] = {0, kSpine01Height * L, kSpineDepth * L};
  head[kSpine02] = {0, kSpine02Height * L, kSpineDepth * L};
  head[kSpine03] = {0, kSpine03Height * L, kSpineDepth * L};
  head[kNeck01] = {0, kNeckBaseHeight * L, kSpineDepth * L};
  head[kHead] = {0, kHeadJointHeight * L, 0.5 * kSpineDepth * L};
  tail[kPelvis] = head[kSpine01];
  tail[kSpine01] = head[kSpine02];
  tail[kSpine02] = head[kSpine03];
  tail[kSpine03] = head[kNeck01];
  tail[kNeck01] = head[kHead];
  tail[kHead] = {0, L, 0.5 * kSpineDepth * L};
  body.head_centre = {0, 0.5 * (kSkullLow + kSkullHigh) * L, 0};

  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;  // +X is the person's left
    const int o = side == 0 ? 0 : kClavicleR - kClavicleL;
    const Eigen::Vector3d shoulder(sx * kShoulderHalfWidth * L * a.shoulder_width,
                                   kShoulderHeight * L, kSpineDepth * L);
    const Eigen::Vector3d arm_dir(sx * std::cos(kArmDropRadians), -std::sin(kArmDropRadians), 0);
    head[kClavicleL + o] = {sx * kClavicleHalfWidth * L, kClavicleHeight * L, kClavicleDepth * L};
    tail[kClavicleL + o] = shoulder;
    head[kUpperarmL + o] = shoulder;
    tail[kUpperarmL + o] = head[kLowerarmL + o] = shoulder + kUpperArmLength * L * arm_dir;
    tail[kLowerarmL + o] = head[kHandL + o] = head[kLowerarmL + o] + kForearmLength * L * arm_dir;
    tail[kHandL + o] = head[kHandL + o] + kHandLength * L * arm_dir;

    const int l = side == 0 ? 0 : kThighR - kThighL;
    head[kThighL + l] = {sx * hip_x, kHipJointHeight * L, 0};
    tail[kThighL + l] = head[kCalfL + l] = {sx * (hip_x + kKneeAbduction * L), kKneeHeight * L, 0};
    tail[kCalfL + l] = head[kFootL + l] = {sx * (hip_x + kAnkleAbduction * L), kAnkleHeight * L, 0};
    tail[kFootL + l] = head[kFootL + l] + Eigen::Vector3d(0, kFootBallHeight * L - kAnkleHeight * L,
                                                          kFootBallForward * L);
  }

  // ---- surface primitives; radii in metres for the median adult (see Anthropometry) ----
  body.tubes.resize(kPartCount);
  auto& tubes = body.tubes;
  {
    // Torso stations: (height fraction, half-width, front depth, back depth) and the girth
    // factors of each: hips at the bottom, waist, chest under the arms, neck at the top.
    struct Station {
      double height, half_width, front, back, width_factor, front_factor, back_factor;
    };
    const double hips = G * a.hips_girth;
    const double hip_breadth = 1.0 + 0.5 * (a.hip_width - 1.0);
    const double waist = G * a.waist_girth;
    const double chest = G * a.chest_girth;
    const double between_hw = 0.5 * (hips + waist);
    const double between_wc = 0.5 * (waist + chest);
    const double bust_half = 1.0 + 0.5 * (a.bust_depth - 1.0);
    const double shoulders = 1.0 + 0.5 * (a.shoulder_width - 1.0);
    const double upper_chest = 0.5 * (chest + G);
    const Station stations[] = {
        {kTorsoLow, 0.118, 0.068, 0.078, hips * hip_breadth, hips, hips},
        {0.500, 0.162, 0.082, 0.106, hips * hip_breadth, hips, hips * a.buttock_depth},
        {0.530, 0.175, 0.088, 0.122, hips * hip_breadth, hips, hips * a.buttock_depth},
        {0.570, 0.165, 0.093, 0.107, between_hw, between_hw * a.belly_depth, between_hw},
        {0.625, 0.150, 0.099, 0.092, waist, waist * a.belly_depth, waist},
        {0.680, 0.157, 0.104, 0.096, between_wc, between_wc, between_wc},
        {0.725, 0.165, 0.125, 0.103, chest, chest * a.bust_depth, chest},
        {0.765, 0.170, 0.116, 0.108, chest, chest * bust_half, chest},
        {0.800, 0.150, 0.080, 0.090, upper_chest * shoulders, upper_chest, upper_chest},
        {kTorsoHigh, 0.080, 0.055, 0.065, G * a.neck_girth, G * a.neck_girth, G * a.neck_girth}};
    Tube& t = tubes[kTorsoPart];
    t.p0 = {0, kTorsoLow * L, 0};
    t.p1 = {0, kTorsoHigh * L, 0};
    const double span = (kTorsoHigh - kTorsoLow) * L;
    for (const Station& s : stations) {
      const double at = (s.height * L - t.p0.y()) / span;
      t.a.t.push_back(at);
      t.a.value.push_back(s.half_width * s.width_factor);
      t.front.t.push_back(at);
      t.front.value.push_back(s.front * s.front_factor);
      t.back.t.push_back(at);
      t.back.value.push_back(s.back * s.back_factor);
    }
    t.offset = Constant(0);
    SetFrame(t, Eigen::Vector3d::UnitZ());
    t.exponent = kTorsoExponent;
    t.cap0 = 0.35;
    t.cap1 = 0.5;
  }
  {
    Tube& t = tubes[kNeckPart];
    t.p0 = {0, (kNeckBaseHeight - 0.015) * L, kSpineDepth * L};
    t.p1 = {0, (kHeadJointHeight + 0.01) * L, 0.5 * kSpineDepth * L};
    const double r = 0.057 * G * a.neck_girth;
    t.a = t.front = t.back = Constant(r);
    t.offset = Constant(0);
    SetFrame(t, Eigen::Vector3d::UnitZ());
    t.cap0 = t.cap1 = 0.5;
  }
  {
    Tube& t = tubes[kSkullPart];
    t.p0 = {0, kSkullLow * L, 0};
    t.p1 = {0, kSkullHigh * L, 0};
    t.a = Constant(0.074);
    t.front = Constant(0.093);
    t.back = Constant(0.100);
    t.offset = Constant(0.006);
    SetFrame(t, Eigen::Vector3d::UnitZ());
    t.cap0 = 1.0;
    // The crown at exactly the stature.
    t.cap1 = (L - t.p1.y()) / (0.5 * (0.074 + 0.5 * (0.093 + 0.100)));
  }
  {
    Tube& t = tubes[kJawPart];
    t.p0 = {0, kChinHeight * L, 0.030};
    t.p1 = {0, 0.915 * L, 0.015};
    t.a = MakeProfile({{0, 0.042}, {1, 0.064}});
    t.front = MakeProfile({{0, 0.040}, {1, 0.070}});
    t.back = MakeProfile({{0, 0.035}, {1, 0.060}});
    t.offset = Constant(0);
    SetFrame(t, Eigen::Vector3d::UnitZ());
    t.cap0 = 0.6;
    t.cap1 = 0.5;
  }
  {
    Tube& t = tubes[kNosePart];
    t.p0 = {0, 0.937 * L, 0.090};
    t.p1 = {0, 0.915 * L, 0.106};
    t.a = Constant(0.010);
    t.front = t.back = Constant(0.011);
    t.offset = Constant(0);
    SetFrame(t, Eigen::Vector3d::UnitZ());
  }
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    Tube& t = tubes[side == 0 ? kEarLPart : kEarRPart];
    t.p0 = {sx * 0.073, 0.925 * L, -0.004};
    t.p1 = {sx * 0.073, 0.947 * L, -0.012};
    t.a = Constant(0.009);
    t.front = t.back = Constant(0.017);
    t.offset = Constant(0);
    SetFrame(t, Eigen::Vector3d::UnitZ());
  }
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const int o = side * kSideStride;
    const int b = side == 0 ? 0 : kClavicleR - kClavicleL;
    const Eigen::Vector3d shoulder = head[kUpperarmL + b];
    const Eigen::Vector3d elbow = head[kLowerarmL + b];
    const Eigen::Vector3d wrist = head[kHandL + b];
    const Eigen::Vector3d arm_dir = (tail[kHandL + b] - wrist).normalized();
    const double hand_length = (tail[kHandL + b] - wrist).norm();
    {
      Tube& t = tubes[kClavLPart + o];
      t.p0 = {sx * 0.02, (kNeckBaseHeight - 0.02) * L, kSpineDepth * L};
      t.p1 = shoulder + Eigen::Vector3d(0, 0.008, 0);
      t.a = MakeProfile({{0, 0.045}, {1, 0.042}}, G);
      t.front = t.back = MakeProfile({{0, 0.048}, {1, 0.042}}, G);
      t.offset = Constant(0);
      SetFrame(t, Eigen::Vector3d::UnitZ());
      t.cap0 = 0.8;
      t.cap1 = 0.8;
    }
    {
      Tube& t = tubes[kUpperArmLPart + o];
      t.p0 = shoulder;
      t.p1 = elbow;
      const double g = G * a.upperarm_girth;
      t.a = MakeProfile({{0, 0.053}, {0.3, 0.049}, {0.5, 0.048}, {0.75, 0.044}, {1, 0.038}}, g);
      t.front = t.back =
          MakeProfile({{0, 0.052}, {0.3, 0.048}, {0.5, 0.047}, {0.75, 0.043}, {1, 0.037}}, g);
      t.offset = Constant(0);
      SetFrame(t, Eigen::Vector3d::UnitZ());
      t.cap0 = 1.0;
      t.cap1 = 0.8;
    }
    {
      Tube& t = tubes[kForearmLPart + o];
      t.p0 = elbow;
      t.p1 = wrist;
      const double g = G * a.forearm_girth;
      t.a = MakeProfile({{0, 0.038}, {0.25, 0.041}, {0.6, 0.035}, {1, 0.028}}, g);
      t.front = t.back = MakeProfile({{0, 0.036}, {0.25, 0.037}, {0.6, 0.030}, {1, 0.022}}, g);
      t.offset = Constant(0);
      SetFrame(t, Eigen::Vector3d::UnitZ());
      t.cap0 = t.cap1 = 0.8;
    }
    // Palms face the thighs: the hand's breadth lies along Z, its thickness in the frontal plane.
    const Eigen::Vector3d thickness_dir = arm_dir.cross(Eigen::Vector3d::UnitZ()).normalized();
    {
      Tube& t = tubes[kPalmLPart + o];
      t.p0 = wrist + 0.05 * hand_length * arm_dir;
      t.p1 = wrist + 0.55 * hand_length * arm_dir;
      t.w = thickness_dir;
      t.u = Eigen::Vector3d::UnitZ();
      t.a = MakeProfile({{0, 0.030}, {0.4, 0.041}, {1, 0.044}});
      t.front = t.back = MakeProfile({{0, 0.018}, {0.5, 0.016}, {1, 0.014}});
      t.offset = Constant(0);
      t.cap0 = 0.6;
      t.cap1 = 0.3;
    }
    {
      Tube& t = tubes[kFingersLPart + o];
      t.p0 = wrist + 0.55 * hand_length * arm_dir;
      t.p1 = wrist + 0.92 * hand_length * arm_dir;
      t.w = thickness_dir;
      t.u = Eigen::Vector3d::UnitZ();
      t.a = MakeProfile({{0, 0.043}, {1, 0.033}});
      t.front = t.back = MakeProfile({{0, 0.013}, {1, 0.010}});
      t.offset = Constant(0);
      t.cap0 = 0.5;
      t.cap1 = 0.8;
    }
    {
      Tube& t = tubes[kThumbLPart + o];
      t.p0 = wrist + 0.15 * hand_length * arm_dir + Eigen::Vector3d(0, 0, 0.022);
      t.p1 = wrist + 0.55 * hand_length * arm_dir + Eigen::Vector3d(0, 0, 0.050);
      t.a = MakeProfile({{0, 0.013}, {1, 0.010}});
      t.front = t.back = MakeProfile({{0, 0.012}, {1, 0.009}});
      t.offset = Constant(0);
      SetFrame(t, thickness_dir);
    }
  }
  for (int side = 0; side < 2; ++side) {
    const int o = side * kLegStride;
    const int b = side == 0 ? 0 : kThighR - kThighL;
    {
      Tube& t = tubes[kThighLPart + o];
      t.p0 = head[kThighL + b];
      t.p1 = head[kCalfL + b];
      const double g = G * a.thigh_girth;
      // The thigh's own girth factor fades out towards the hip joint, where the thigh merges
      // into the buttocks (the hips measurement), so measure-thigh-* leaves the hips alone.
      t.a = MakeProfile({{0, 0.080}, {0.35, 0.078}, {0.6, 0.067}, {0.85, 0.054}, {1, 0.050}}, G);
      t.front = t.back =
          MakeProfile({{0, 0.096}, {0.35, 0.093}, {0.6, 0.079}, {0.85, 0.059}, {1, 0.052}}, G);
      for (Profile* p : {&t.a, &t.front, &t.back}) {
        for (std::size_t k = 0; k < p->t.size(); ++k) {
          const double reach = std::clamp(p->t[k] / kThighGirthFullAt, 0.0, 1.0);
          p->value[k] *= 1.0 + reach * (g / G - 1.0);
        }
      }
      t.offset = Constant(0);
      SetFrame(t, Eigen::Vector3d::UnitZ());
      t.cap0 = 1.0;
      t.cap1 = 0.8;
    }
    {
      Tube& t = tubes[kCalfLPart + o];
      t.p0 = head[kCalfL + b];
      t.p1 = head[kFootL + b];
      const double g = G * a.calf_girth;
      t.a = MakeProfile({{0, 0.049}, {0.25, 0.053}, {0.6, 0.041}, {0.9, 0.031}, {1, 0.031}}, g);
      t.front = MakeProfile({{0, 0.050}, {0.25, 0.048}, {0.6, 0.038}, {1, 0.030}}, g);
      t.back = MakeProfile({{0, 0.050}, {0.25, 0.064}, {0.6, 0.045}, {1, 0.031}}, g);
      t.offset = Constant(0);
      SetFrame(t, Eigen::Vector3d::UnitZ());
      t.cap0 = t.cap1 = 0.8;
    }
    {
      Tube& t = tubes[kFootLPart + o];
      const Eigen::Vector3d ankle = head[kFootL + b];
      const double toe_out = 0.005 * (side == 0 ? 1.0 : -1.0);
      t.p0 = {ankle.x(), kFootAxisHeight_m, -kHeelBack * L};
      t.p1 = {ankle.x() + toe_out, kFootAxisHeight_m, kToeForward * L};
      t.a = MakeProfile({{0, 0.030}, {0.3, 0.036}, {0.7, 0.045}, {1, 0.040}});
      t.front = MakeProfile({{0, 0.036}, {0.3, 0.046}, {0.65, 0.030}, {1, 0.017}});
      t.back = Constant(kFootAxisHeight_m);
      t.offset = Constant(0);
      SetFrame(t, Eigen::Vector3d::UnitY());
      t.exponent = kFootExponent;
      t.cap0 = 0.8;
      t.cap1 = 0.6;
    }
  }
  for (Tube& t : tubes) t.Finalize();

  // ---- which primitives each bone carries (skinning), and the torso's height windows ----
  auto& parts = body.tubes_of_bone;
  parts[kPelvis] = parts[kSpine01] = parts[kSpine02] = parts[kSpine03] = {kTorsoPart};
  parts[kNeck01] = {kNeckPart};
  parts[kHead] = {kSkullPart, kJawPart, kNosePart, kEarLPart, kEarRPart};
  for (int side = 0; side < 2; ++side) {
    const int o = side * kSideStride;
    const int b = side == 0 ? 0 : kClavicleR - kClavicleL;
    parts[kClavicleL + b] = {kClavLPart + o};
    parts[kUpperarmL + b] = {kUpperArmLPart + o};
    parts[kLowerarmL + b] = {kForearmLPart + o};
    parts[kHandL + b] = {kPalmLPart + o, kFingersLPart + o, kThumbLPart + o};
    const int lo = side * kLegStride;
    const int lb = side == 0 ? 0 : kThighR - kThighL;
    parts[kThighL + lb] = {kThighLPart + lo};
    parts[kCalfL + lb] = {kCalfLPart + lo};
    parts[kFootL + lb] = {kFootLPart + lo};
  }
  body.window_lo.fill(-INFINITY);
  body.window_hi.fill(INFINITY);
  body.window_hi[kPelvis] = head[kSpine01].y();
  body.window_lo[kSpine01] = head[kSpine01].y();
  body.window_hi[kSpine01] = head[kSpine02].y();
  body.window_lo[kSpine02] = head[kSpine02].y();
  body.window_hi[kSpine02] = head[kSpine03].y();
  body.window_lo[kSpine03] = head[kSpine03].y();

  body.box_min = Eigen::Vector3d::Constant(INFINITY);
  body.box_max = Eigen::Vector3d::Constant(-INFINITY);
  for (const Tube& t : tubes) {
    body.box_min = body.box_min.cwiseMin(t.box_min + Eigen::Vector3d::Constant(kFieldMargin));
    body.box_max = body.box_max.cwiseMax(t.box_max - Eigen::Vector3d::Constant(kFieldMargin));
  }
  return body;
}

const std::vector<Blendshape>& Blendshapes() {
  // Magnitudes follow MakeHuman's modifiers at weight 1: height-max adds about 17 cm, a
  // measure-*-incr changes its girth by 6-8 % (several cm), gender and weight move several girths
  // at once. Each is a linear change of the Anthropometry factors.
  static const std::vector<Blendshape> shapes = {
      {"height-min",
       [](Anthropometry& a, double w) {
         a.length_scale -= 0.09 * w;
         a.girth_scale -= 0.03 * w;
       }},
      {"height-max",
       [](Anthropometry& a, double w) {
         a.length_scale += 0.10 * w;
         a.girth_scale += 0.03 * w;
       }},
      {"weight-min",
       [](Anthropometry& a, double w) {
         a.waist_girth -= 0.10 * w;
         a.belly_depth -= 0.15 * w;
         a.hips_girth -= 0.07 * w;
         a.buttock_depth -= 0.08 * w;
         a.thigh_girth -= 0.09 * w;
         a.upperarm_girth -= 0.10 * w;
         a.chest_girth -= 0.05 * w;
         a.neck_girth -= 0.06 * w;
         a.calf_girth -= 0.06 * w;
         a.forearm_girth -= 0.05 * w;
       }},
      {"weight-max",
       [](Anthropometry& a, double w) {
         a.waist_girth += 0.14 * w;
         a.belly_depth += 0.20 * w;
         a.hips_girth += 0.08 * w;
         a.buttock_depth += 0.08 * w;
         a.thigh_girth += 0.10 * w;
         a.upperarm_girth += 0.12 * w;
         a.chest_girth += 0.07 * w;
         a.neck_girth += 0.08 * w;
         a.calf_girth += 0.07 * w;
         a.forearm_girth += 0.06 * w;
       }},
      {"muscle-min",
       [](Anthropometry& a, double w) {
         a.upperarm_girth -= 0.08 * w;
         a.forearm_girth -= 0.07 * w;
         a.thigh_girth -= 0.05 * w;
         a.calf_girth -= 0.06 * w;
         a.chest_girth -= 0.03 * w;
         a.neck_girth -= 0.05 * w;
         a.shoulder_width -= 0.02 * w;
       }},
      {"muscle-max",
       [](Anthropometry& a, double w) {
         a.upperarm_girth += 0.12 * w;
         a.forearm_girth += 0.10 * w;
         a.thigh_girth += 0.07 * w;
         a.calf_girth += 0.08 * w;
         a.chest_girth += 0.05 * w;
         a.neck_girth += 0.10 * w;
         a.shoulder_width += 0.03 * w;
         a.waist_girth -= 0.02 * w;
       }},
      {"gender-female",
       [](Anthropometry& a, double w) {
         a.shoulder_width -= 0.05 * w;
         a.hip_width += 0.05 * w;
         a.hips_girth += 0.04 * w;
         a.bust_depth += 0.20 * w;
         a.waist_girth -= 0.04 * w;
         a.neck_girth -= 0.06 * w;
         a.upperarm_girth -= 0.04 * w;
         a.buttock_depth += 0.06 * w;
       }},
      {"gender-male",
       [](Anthropometry& a, double w) {
         a.shoulder_width += 0.05 * w;
         a.hip_width -= 0.03 * w;
         a.hips_girth -= 0.03 * w;
         a.bust_depth -= 0.12 * w;
         a.waist_girth += 0.03 * w;
         a.neck_girth += 0.08 * w;
         a.upperarm_girth += 0.04 * w;
       }},
      {"measure-bust-circ-decr", [](Anthropometry& a, double w) { a.chest_girth -= 0.07 * w; }},
      {"measure-bust-circ-incr", [](Anthropometry& a, double w) { a.chest_girth += 0.07 * w; }},
      {"measure-waist-circ-decr", [](Anthropometry& a, double w) { a.waist_girth -= 0.08 * w; }},
      {"measure-waist-circ-incr", [](Anthropometry& a, double w) { a.waist_girth += 0.08 * w; }},
      {"measure-hips-circ-decr", [](Anthropometry& a, double w) { a.hips_girth -= 0.10 * w; }},
      {"measure-hips-circ-incr", [](Anthropometry& a, double w) { a.hips_girth += 0.10 * w; }},
      {"measure-thigh-circ-decr", [](Anthropometry& a, double w) { a.thigh_girth -= 0.10 * w; }},
      {"measure-thigh-circ-incr", [](Anthropometry& a, double w) { a.thigh_girth += 0.10 * w; }},
      {"measure-upperarm-circ-decr",
       [](Anthropometry& a, double w) { a.upperarm_girth -= 0.12 * w; }},
      {"measure-upperarm-circ-incr",
       [](Anthropometry& a, double w) { a.upperarm_girth += 0.12 * w; }},
      {"measure-shoulder-dist-decr",
       [](Anthropometry& a, double w) { a.shoulder_width -= 0.08 * w; }},
      {"measure-shoulder-dist-incr",
       [](Anthropometry& a, double w) { a.shoulder_width += 0.08 * w; }},
  };
  return shapes;
}

}  // namespace bodies::default_model
