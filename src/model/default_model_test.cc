#include "model/default_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <set>
#include <unordered_map>

#include "measure/measurements.h"
#include "model/skinning.h"
#include "testing/skinning_checks.h"

namespace bodies {
namespace {

const BodyModel& Model() { return DefaultBodyModel(); }

Eigen::Vector3d Vertex(const Eigen::VectorXd& v, int i) { return v.segment<3>(3 * i); }

// ---- a tiny orthographic rasterizer for the visual check (front and side views) ----

struct View {
  Eigen::Vector3d right, up, toward_viewer;
};

cv::Mat Render(const BodyModel& model, const Eigen::VectorXd& vertices, const View& view) {
  constexpr int kSize = 640;
  constexpr double kMetresAcross = 2.0;
  constexpr double kLightAmbient = 0.15;
  const double scale = kSize / kMetresAcross;
  cv::Mat image(kSize, kSize, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<double> depth(kSize * kSize, -INFINITY);
  const double centre_up = 0.5 * model.Height({});
  auto project = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(kSize / 2.0 + scale * p.dot(view.right),
                           kSize / 2.0 - scale * (p.dot(view.up) - centre_up),
                           p.dot(view.toward_viewer));
  };
  for (const auto& t : model.triangles) {
    const Eigen::Vector3d a = Vertex(vertices, t[0]);
    const Eigen::Vector3d b = Vertex(vertices, t[1]);
    const Eigen::Vector3d c = Vertex(vertices, t[2]);
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    const double facing = n.dot(view.toward_viewer);
    if (facing <= 0) continue;
    const double shade = kLightAmbient + (1 - kLightAmbient) * facing;
    const Eigen::Vector3d pa = project(a), pb = project(b), pc = project(c);
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({pa.x(), pb.x(), pc.x()}))));
    const int x1 =
        std::min(kSize - 1, static_cast<int>(std::ceil(std::max({pa.x(), pb.x(), pc.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({pa.y(), pb.y(), pc.y()}))));
    const int y1 =
        std::min(kSize - 1, static_cast<int>(std::ceil(std::max({pa.y(), pb.y(), pc.y()}))));
    const double area =
        (pb.x() - pa.x()) * (pc.y() - pa.y()) - (pb.y() - pa.y()) * (pc.x() - pa.x());
    if (std::abs(area) < 1e-12) continue;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 = ((pb.x() - px) * (pc.y() - py) - (pb.y() - py) * (pc.x() - px)) / area;
        const double w1 = ((pc.x() - px) * (pa.y() - py) - (pc.y() - py) * (pa.x() - px)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * pa.z() + w1 * pb.z() + w2 * pc.z();
        double& d = depth[y * kSize + x];
        if (z <= d) continue;
        d = z;
        image.at<cv::Vec3b>(y, x) =
            cv::Vec3b(static_cast<uchar>(200 * shade), static_cast<uchar>(180 * shade),
                      static_cast<uchar>(160 * shade));
      }
    }
  }
  return image;
}

void WriteViews(const BodyModel& model, const Eigen::VectorXd& vertices, const std::string& stem) {
  const std::filesystem::path dir = BODIES_ARTIFACT_DIR;
  std::filesystem::create_directories(dir);
  const View front{Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  const View side{-Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX()};
  cv::Mat both;
  cv::hconcat(Render(model, vertices, front), Render(model, vertices, side), both);
  ASSERT_TRUE(cv::imwrite((dir / (stem + ".png")).string(), both));
}

// ---- mesh topology and geometry helpers ----

std::uint64_t EdgeKey(int a, int b) {
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}

double TriangleArea(const Eigen::VectorXd& v, const Eigen::Vector3i& t) {
  return 0.5 * (Vertex(v, t[1]) - Vertex(v, t[0])).cross(Vertex(v, t[2]) - Vertex(v, t[0])).norm();
}

// Segment pq against triangle abc (Moller-Trumbore), strictly inside both.
bool SegmentHitsTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                         const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c) {
  constexpr double kEps = 1e-12;
  const Eigen::Vector3d d = q - p;
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < kEps) return false;
  const Eigen::Vector3d s = p - a;
  const double u = s.dot(h) / det;
  if (u <= 0 || u >= 1) return false;
  const Eigen::Vector3d qv = s.cross(e1);
  const double v = d.dot(qv) / det;
  if (v <= 0 || u + v >= 1) return false;
  const double t = e2.dot(qv) / det;
  return t > 0 && t < 1;
}

int DominantBone(const BodyModel& model, const Eigen::Vector3i& t) {
  std::map<int, double> sum;
  for (int c = 0; c < 3; ++c) {
    for (int k = model.weight_offset[t[c]]; k < model.weight_offset[t[c] + 1]; ++k) {
      sum[model.weight_bone[k]] += model.weight_value[k];
    }
  }
  return std::max_element(sum.begin(), sum.end(),
                          [](auto& x, auto& y) { return x.second < y.second; })
      ->first;
}

Eigen::VectorXd Weights(const BodyModel& model, const std::map<std::string, double>& values) {
  Eigen::VectorXd s = Eigen::VectorXd::Zero(model.num_shapes());
  for (const auto& [name, value] : values) {
    const int k = model.FindBlendshape(name);
    EXPECT_GE(k, 0) << name;
    if (k >= 0) s[k] = value;
  }
  return s;
}

// ---- tests ----

TEST(DefaultModel, HasTheContractedSizesNamesAndFrame) {
  const BodyModel& m = Model();
  EXPECT_EQ(m.name, "default");
  EXPECT_EQ(m.basis_name, "default");
  EXPECT_GE(m.num_vertices(), 8000);
  EXPECT_LE(m.num_vertices(), 15000);
  EXPECT_EQ(m.corner_uvs.size(), 3 * m.triangles.size());
  for (const auto& uv : m.corner_uvs) {
    ASSERT_TRUE(uv.x() >= 0 && uv.x() <= 1 && uv.y() >= 0 && uv.y() <= 1);
  }
  for (const char* bone : {"pelvis",     "spine_01",   "spine_02",   "spine_03",   "neck_01",
                           "head",       "clavicle_l", "clavicle_r", "upperarm_l", "upperarm_r",
                           "lowerarm_l", "lowerarm_r", "hand_l",     "hand_r",     "thigh_l",
                           "thigh_r",    "calf_l",     "calf_r",     "foot_l",     "foot_r"}) {
    EXPECT_GE(m.skeleton.Find(bone), 0) << bone;
  }
  EXPECT_EQ(m.skeleton.Find("pelvis"), 0);
  EXPECT_EQ(static_cast<int>(m.tracked_bones.size()), m.num_bones() - 1);
  EXPECT_GE(m.num_shapes(), 12);
  for (const char* shape : {"height-min",
                            "height-max",
                            "weight-min",
                            "weight-max",
                            "muscle-min",
                            "muscle-max",
                            "gender-female",
                            "gender-male",
                            "measure-bust-circ-decr",
                            "measure-bust-circ-incr",
                            "measure-waist-circ-decr",
                            "measure-waist-circ-incr",
                            "measure-hips-circ-decr",
                            "measure-hips-circ-incr",
                            "measure-thigh-circ-decr",
                            "measure-thigh-circ-incr",
                            "measure-upperarm-circ-decr",
                            "measure-upperarm-circ-incr",
                            "measure-shoulder-dist-decr",
                            "measure-shoulder-dist-incr"}) {
    EXPECT_GE(m.FindBlendshape(shape), 0) << shape;
  }
  ASSERT_EQ(m.landmarks.size(), TrackerJointNames().size());
  for (std::size_t k = 0; k < m.landmarks.size(); ++k)
    EXPECT_EQ(m.landmarks[k].name, TrackerJointNames()[k]);
  // Frame: +X is the person's left, the face (nose) points to +Z, the soles are at y = 0.
  const Eigen::Vector3d left_hand = m.landmarks[m.FindLandmark("left_hand")].mean;
  EXPECT_GT(left_hand.x(), 0.4);
  double lowest = INFINITY, most_forward_head = -INFINITY;
  for (int i = 0; i < m.num_vertices(); ++i) {
    const Eigen::Vector3d v = Vertex(m.vertex_mean, i);
    lowest = std::min(lowest, v.y());
    if (v.y() > 1.5) most_forward_head = std::max(most_forward_head, v.z());
  }
  EXPECT_NEAR(lowest, 0.0, 0.005);
  EXPECT_GT(most_forward_head, 0.10);  // the nose
}

TEST(DefaultModel, LandmarksSitOnTheirContractedBonesAndHeads) {
  const BodyModel& m = Model();
  const std::map<std::string, std::string> bone_of = {{"left_shoulder", "upperarm_l"},
                                                      {"left_elbow", "lowerarm_l"},
                                                      {"left_hand", "hand_l"},
                                                      {"left_hip", "thigh_l"},
                                                      {"left_knee", "calf_l"},
                                                      {"left_foot", "foot_l"},
                                                      {"right_shoulder", "upperarm_r"},
                                                      {"right_elbow", "lowerarm_r"},
                                                      {"right_hand", "hand_r"},
                                                      {"right_hip", "thigh_r"},
                                                      {"right_knee", "calf_r"},
                                                      {"right_foot", "foot_r"},
                                                      {"head", "head"},
                                                      {"neck", "neck_01"}};
  for (const auto& [landmark, bone] : bone_of) {
    const Landmark& l = m.landmarks[m.FindLandmark(landmark)];
    const int j = m.skeleton.Find(bone);
    EXPECT_EQ(l.bone, j) << landmark;
    if (landmark != "head") {
      EXPECT_LT((l.mean - m.joint_mean.segment<3>(3 * j)).norm(), 1e-12) << landmark;
      EXPECT_LT((l.basis - m.joint_basis.middleRows<3>(3 * j)).norm(), 1e-12) << landmark;
    }
  }
  EXPECT_NE(m.landmarks[m.FindLandmark("torso")].bone, 0);
  // A-pose: the upper arm points 45 degrees below horizontal.
  const Eigen::Vector3d arm = m.landmarks[m.FindLandmark("left_elbow")].mean -
                              m.landmarks[m.FindLandmark("left_shoulder")].mean;
  EXPECT_NEAR(std::atan2(-arm.y(), arm.x()), M_PI / 4, 0.02);
}

TEST(DefaultModel, IsAClosedConsistentlyOrientedManifoldOfGenusZero) {
  const BodyModel& m = Model();
  std::unordered_map<std::uint64_t, int> directed;
  for (const auto& t : m.triangles) {
    ASSERT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    for (int c = 0; c < 3; ++c) ++directed[EdgeKey(t[c], t[(c + 1) % 3])];
  }
  int bad = 0;
  for (const auto& [key, count] : directed) {
    const int a = static_cast<int>(key >> 32);
    const int b = static_cast<int>(key & 0xffffffffu);
    // Each directed edge once and its reverse once: every edge in exactly two triangles, which
    // traverse it in opposite directions (consistent orientation).
    const auto reverse = directed.find(EdgeKey(b, a));
    if (count != 1 || reverse == directed.end() || reverse->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0);
  const long edges = static_cast<long>(directed.size()) / 2;
  EXPECT_EQ(m.num_vertices() - edges + m.num_triangles(), 2);  // Euler characteristic of a sphere
  // Outward: the signed volume is positive and about that of an adult (~65 litres).
  double volume = 0;
  for (const auto& t : m.triangles) {
    volume += Vertex(m.vertex_mean, t[0])
                  .dot(Vertex(m.vertex_mean, t[1]).cross(Vertex(m.vertex_mean, t[2]))) /
              6;
  }
  EXPECT_GT(volume, 0.045);
  EXPECT_LT(volume, 0.095);
}

TEST(DefaultModel, RestPoseHasNoSelfIntersections) {
  const BodyModel& m = Model();
  const Eigen::VectorXd& v = m.vertex_mean;
  // Uniform grid of triangle bounding boxes; each edge is tested against the triangles sharing a
  // cell with it and none of its vertices.
  constexpr double kCell = 0.03;
  std::unordered_map<std::uint64_t, std::vector<int>> cells;
  auto cell_key = [](int i, int j, int k) {
    return (static_cast<std::uint64_t>(i + 512) << 40) |
           (static_cast<std::uint64_t>(j + 512) << 20) | static_cast<std::uint64_t>(k + 512);
  };
  auto for_cells = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, auto&& fn) {
    const Eigen::Vector3i a = (lo / kCell).array().floor().cast<int>();
    const Eigen::Vector3i b = (hi / kCell).array().floor().cast<int>();
    for (int i = a.x(); i <= b.x(); ++i)
      for (int j = a.y(); j <= b.y(); ++j)
        for (int k = a.z(); k <= b.z(); ++k) fn(cell_key(i, j, k));
  };
  for (int t = 0; t < m.num_triangles(); ++t) {
    const auto& tri = m.triangles[t];
    const Eigen::Vector3d lo =
        Vertex(v, tri[0]).cwiseMin(Vertex(v, tri[1])).cwiseMin(Vertex(v, tri[2]));
    const Eigen::Vector3d hi =
        Vertex(v, tri[0]).cwiseMax(Vertex(v, tri[1])).cwiseMax(Vertex(v, tri[2]));
    for_cells(lo, hi, [&](std::uint64_t key) { cells[key].push_back(t); });
  }
  int hits = 0;
  std::set<std::pair<int, int>> seen_edges;
  for (const auto& tri : m.triangles) {
    for (int c = 0; c < 3; ++c) {
      const int a = std::min(tri[c], tri[(c + 1) % 3]);
      const int b = std::max(tri[c], tri[(c + 1) % 3]);
      if (!seen_edges.insert({a, b}).second) continue;
      const Eigen::Vector3d p = Vertex(v, a), q = Vertex(v, b);
      std::set<int> tested;
      for_cells(p.cwiseMin(q), p.cwiseMax(q), [&](std::uint64_t key) {
        const auto it = cells.find(key);
        if (it == cells.end()) return;
        for (const int t : it->second) {
          const auto& o = m.triangles[t];
          if ((o.array() == a).any() || (o.array() == b).any() || !tested.insert(t).second)
            continue;
          hits +=
              SegmentHitsTriangle(p, q, Vertex(v, o[0]), Vertex(v, o[1]), Vertex(v, o[2])) ? 1 : 0;
        }
      });
    }
  }
  EXPECT_EQ(hits, 0);
}

// Arms are the upper-arm bones down (not the clavicles), legs the thighs down, all else trunk;
// the model frame has +X on the person's left.
TEST(DefaultModel, BodyPartsAreTheTrunkAndFourLimbsOnTheirSides) {
  const BodyModel& m = DefaultBodyModel();
  const std::vector<BodyPart> part = BodyPartOfVertices(m);
  ASSERT_EQ(part.size(), static_cast<std::size_t>(m.num_vertices()));
  const auto at = [&m](const char* landmark) { return m.landmarks[m.FindLandmark(landmark)].mean; };
  int count[kNumBodyParts] = {};
  Eigen::Vector3d centre[kNumBodyParts];
  for (Eigen::Vector3d& c : centre) c.setZero();
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector3d p = m.vertex_mean.segment<3>(3 * v);
    ++count[static_cast<int>(part[v])];
    centre[static_cast<int>(part[v])] += p;
    switch (part[v]) {
      case BodyPart::kLeftArm:
        EXPECT_GT(p.x(), at("left_shoulder").x() - 0.08) << v;
        break;
      case BodyPart::kRightArm:
        EXPECT_LT(p.x(), at("right_shoulder").x() + 0.08) << v;
        break;
      case BodyPart::kLeftLeg:
      case BodyPart::kRightLeg:
        EXPECT_LT(p.y(), at("left_hip").y() + 0.12) << v;
        EXPECT_EQ(part[v] == BodyPart::kLeftLeg, p.x() > 0) << v;
        break;
      case BodyPart::kTrunk:
        EXPECT_GT(p.y(), at("left_knee").y()) << v;
        break;
    }
  }
  for (int k = 0; k < kNumBodyParts; ++k) {
    ASSERT_GT(count[k], m.num_vertices() / 40) << k;
    centre[k] /= count[k];
  }
  // A mirror-symmetric body (its mesh is not vertex for vertex): the limbs' centres mirror.
  for (const int left : {1, 3}) {
    EXPECT_NEAR(centre[left].x(), -centre[left + 1].x(), 0.02) << left;
    EXPECT_NEAR(centre[left].y(), centre[left + 1].y(), 0.02) << left;
  }
  // The trunk has the most vertices: part_balance (pipeline/modeler.h) weighs parts up to it.
  EXPECT_GT(count[0], std::max(count[1], count[3]));
}

TEST(DefaultModel, TwoGenerationsAreBitIdentical) {
  const auto start = std::chrono::steady_clock::now();
  const BodyModel a = MakeDefaultBodyModel();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("generation_ms", static_cast<int>(1000 * seconds));
  std::cout << "default model generated in " << 1000 * seconds << " ms: " << a.num_vertices()
            << " vertices, " << a.num_triangles() << " triangles\n";
  const BodyModel& b = Model();
  EXPECT_TRUE((a.vertex_mean.array() == b.vertex_mean.array()).all());
  EXPECT_TRUE((a.vertex_basis.array() == b.vertex_basis.array()).all());
  EXPECT_TRUE((a.joint_mean.array() == b.joint_mean.array()).all());
  EXPECT_TRUE((a.joint_basis.array() == b.joint_basis.array()).all());
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.corner_uvs, b.corner_uvs);
  EXPECT_EQ(a.weight_offset, b.weight_offset);
  EXPECT_EQ(a.weight_bone, b.weight_bone);
  EXPECT_EQ(a.weight_value, b.weight_value);
  for (std::size_t k = 0; k < a.landmarks.size(); ++k) {
    EXPECT_TRUE((a.landmarks[k].basis.array() == b.landmarks[k].basis.array()).all());
  }
}

TEST(DefaultModel, JacobiansMatchFiniteDifferences) {
  const BodyModel& m = Model();
  std::mt19937 rng(3);
  const std::vector<int> vertices = testing::SampleVertices(m, rng, 0.01);
  // Same tolerance as the skinning suite (skinning_test.cc): central differences are accurate to
  // ~1e-10; a wrong term gives errors of order 0.01-1.
  constexpr double kTolerance = 1e-7;
  for (int trial = 0; trial < 2; ++trial) {
    Eigen::VectorXd pose = testing::RandomPose(m, rng);
    if (trial == 1) testing::PutAtEulerSingularity(m, pose);
    testing::ExpectJacobianErrorsBelow(
        testing::CompareJacobians(m, pose, testing::RandomShape(m, rng), vertices), kTolerance);
  }
}

// Elbows and knees bent to 90 degrees (forearms forward, shins back): with smooth weights no
// triangle collapses or flips and the limb keeps its surface area (no candy-wrapper pinch).
TEST(DefaultModel, BendingElbowsAndKneesTo90DegreesKeepsTrianglesHealthy) {
  const BodyModel& m = Model();
  Skinner skinner(m);
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(m.pose_size());
  auto column = [&](const char* bone) {
    const int j = m.skeleton.Find(bone);
    const auto it = std::find(m.tracked_bones.begin(), m.tracked_bones.end(), j);
    return 6 + 3 * static_cast<int>(it - m.tracked_bones.begin());
  };
  // Bone X is the flexion axis (rest frames have zero roll, so X lies in the frontal plane for
  // the arms and points sideways for the legs); pick the sign that sends forearms to +Z, shins -Z.
  struct Bend {
    const char* bone;
    const char* child;
    double towards_z;
  };
  const Bend bends[] = {{"lowerarm_l", "hand_l", 1},
                        {"lowerarm_r", "hand_r", 1},
                        {"calf_l", "foot_l", -1},
                        {"calf_r", "foot_r", -1}};
  for (const Bend& b : bends) {
    pose[column(b.bone)] = M_PI / 2;
    skinner.SetPose(pose);
    const double z = skinner.joint_position(m.skeleton.Find(b.child)).z();
    if (z * b.towards_z < 0) pose[column(b.bone)] = -M_PI / 2;
  }
  skinner.SetPose(pose);
  for (const Bend& b : bends) {
    EXPECT_GT(skinner.joint_position(m.skeleton.Find(b.child)).z() * b.towards_z, 0.2) << b.bone;
  }
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  WriteViews(m, posed, "default_model_bent");

  std::set<int> joint_bones;
  for (const char* bone : {"upperarm_l", "lowerarm_l", "upperarm_r", "lowerarm_r", "thigh_l",
                           "calf_l", "thigh_r", "calf_r"}) {
    joint_bones.insert(m.skeleton.Find(bone));
  }
  double rest_area = 0, posed_area = 0, worst_ratio = INFINITY;
  for (const auto& t : m.triangles) {
    if (!joint_bones.count(DominantBone(m, t))) continue;
    const double before = TriangleArea(m.vertex_mean, t);
    const double after = TriangleArea(posed, t);
    rest_area += before;
    posed_area += after;
    worst_ratio = std::min(worst_ratio, after / before);
  }
  std::cout << "limb area ratio " << posed_area / rest_area << ", worst triangle ratio "
            << worst_ratio << "\n";
  EXPECT_NEAR(posed_area / rest_area, 1.0, 0.05);
  EXPECT_GT(worst_ratio, 0.15);
}

TEST(DefaultModel, RendersFrontAndSideViews) {
  const BodyModel& m = Model();
  WriteViews(m, m.vertex_mean, "default_model_rest");
  const Eigen::VectorXd shaped = m.RestVertices(
      Weights(m, {{"gender-female", 1.0}, {"weight-max", 0.5}, {"height-min", 0.5}}));
  WriteViews(m, shaped, "default_model_female_heavy_short");
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(BODIES_ARTIFACT_DIR) /
                                      "default_model_rest.png"));
}

TEST(DefaultModel, MeasurementsOfTheMeanShapeArePlausibleForAnAdult) {
  const Measurements mm = MeasureBody(Model(), {});
  std::cout << "mean shape: height " << mm.height_cm << ", chest " << mm.chest_cm << ", waist "
            << mm.waist_cm << ", hips " << mm.hips_cm << ", thigh " << mm.thigh_cm << ", upper arm "
            << mm.upper_arm_cm << " cm\n";
  EXPECT_GT(mm.height_cm, 160);
  EXPECT_LT(mm.height_cm, 185);
  EXPECT_GT(mm.chest_cm, 85);
  EXPECT_LT(mm.chest_cm, 110);
  EXPECT_GT(mm.waist_cm, 70);
  EXPECT_LT(mm.waist_cm, 95);
  EXPECT_GT(mm.hips_cm, 90);
  EXPECT_LT(mm.hips_cm, 110);
  EXPECT_GT(mm.thigh_cm, 50);
  EXPECT_LT(mm.thigh_cm, 62);
  EXPECT_GT(mm.upper_arm_cm, 26);
  EXPECT_LT(mm.upper_arm_cm, 34);
}

TEST(DefaultModel, EachGirthBlendshapeChangesItsOwnMeasurementMost) {
  const BodyModel& m = Model();
  BodyMeasurer measurer(m);
  const Measurements base = measurer.Measure({});
  auto values = [](const Measurements& x) {
    return std::map<std::string, double>{{"bust", x.chest_cm},
                                         {"waist", x.waist_cm},
                                         {"hips", x.hips_cm},
                                         {"thigh", x.thigh_cm},
                                         {"upperarm", x.upper_arm_cm}};
  };
  const auto base_values = values(base);
  for (const std::string site : {"bust", "waist", "hips", "thigh", "upperarm"}) {
    for (const std::string direction : {"decr", "incr"}) {
      const std::string name = "measure-" + site + "-circ-" + direction;
      const auto changed = values(measurer.Measure(Weights(m, {{name, 1.0}})));
      const double own = changed.at(site) - base_values.at(site);
      std::cout << name << ": own " << own << " cm;";
      EXPECT_GT(std::abs(own), 2.0) << name;
      EXPECT_EQ(own > 0, direction == "incr") << name;
      for (const auto& [other, value] : changed) {
        if (other == site) continue;
        const double cross = value - base_values.at(other);
        std::cout << " " << other << " " << cross;
        EXPECT_LT(std::abs(cross), 0.3 * std::abs(own)) << name << " changes " << other;
      }
      std::cout << "\n";
    }
  }
}

TEST(DefaultModel, HeightAndShoulderBlendshapesHaveMakeHumanLikeMagnitudes) {
  const BodyModel& m = Model();
  const double height = m.Height({});
  const double taller = m.Height(Weights(m, {{"height-max", 1.0}})) - height;
  const double shorter = height - m.Height(Weights(m, {{"height-min", 1.0}}));
  std::cout << "height " << height << " m, height-max +" << taller << ", height-min -" << shorter
            << "\n";
  EXPECT_GT(taller, 0.15);
  EXPECT_LT(taller, 0.20);
  EXPECT_GT(shorter, 0.12);
  EXPECT_LT(shorter, 0.20);
  auto shoulder_distance = [&](const Eigen::VectorXd& s) {
    const Eigen::VectorXd joints = m.RestJoints(s);
    const int l = m.skeleton.Find("upperarm_l"), r = m.skeleton.Find("upperarm_r");
    return (joints.segment<3>(3 * l) - joints.segment<3>(3 * r)).norm();
  };
  const double wider =
      shoulder_distance(Weights(m, {{"measure-shoulder-dist-incr", 1.0}})) - shoulder_distance({});
  EXPECT_GT(wider, 0.02);
  // Joints follow the shape: the vertices around the left elbow move with the elbow.
  const Eigen::VectorXd s = Weights(m, {{"height-max", 1.0}});
  const int elbow = m.skeleton.Find("lowerarm_l");
  const Eigen::Vector3d joint_motion = (m.joint_basis * s).segment<3>(3 * elbow);
  const Eigen::VectorXd vertex_motion = m.vertex_basis * s;
  Eigen::Vector3d mean_motion = Eigen::Vector3d::Zero();
  int count = 0;
  for (int i = 0; i < m.num_vertices(); ++i) {
    if ((Vertex(m.vertex_mean, i) - m.joint_mean.segment<3>(3 * elbow)).norm() < 0.06) {
      mean_motion += Vertex(vertex_motion, i);
      ++count;
    }
  }
  ASSERT_GT(count, 10);
  EXPECT_LT((mean_motion / count - joint_motion).norm(), 0.01);
}

}  // namespace
}  // namespace bodies
