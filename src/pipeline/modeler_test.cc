#include "pipeline/modeler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "core/error.h"
#include "model/default_model.h"
#include "model/primitive_models.h"
#include "model/skinning.h"

namespace bodies {
namespace {

// Radial growth of a bump blendshape at its centre, weight 1 (metres).
constexpr double kBumpAmplitudeM = 0.03;

// The cylinder test model with its two blendshapes ("radius-incr" moves the branch joint,
// "length-incr" moves every joint) and `bumps` more: radial Gaussian bulges of the main tube at
// evenly spaced heights, each overlapping its neighbours (correlated, like MakeHuman's targets).
BodyModel CylinderWithBumps(int bumps) {
  CylinderModelOptions cylinder;
  cylinder.with_branch = true;
  BodyModel model = MakeCylinderModel(cylinder);
  const int nv = model.num_vertices();
  const int old_shapes = model.num_shapes();
  const int ns = old_shapes + bumps;
  const int main_tube_vertices = cylinder.rings * cylinder.segments;
  BasisMatrix vertex_basis = BasisMatrix::Zero(3 * nv, ns);
  vertex_basis.leftCols(old_shapes) = model.vertex_basis;
  const double spacing = cylinder.length_m / (bumps + 1);
  for (int k = 0; k < bumps; ++k) {
    model.blendshape_names.push_back("bump-" + std::to_string(k));
    const double centre = spacing * (k + 1);
    for (int i = 0; i < main_tube_vertices; ++i) {
      const Eigen::Vector3d p = model.vertex_mean.segment<3>(3 * i);
      const Eigen::Vector3d radial = Eigen::Vector3d(p.x(), 0, p.z()).normalized();
      const double t = (p.y() - centre) / spacing;
      vertex_basis.block<3, 1>(3 * i, old_shapes + k) =
          kBumpAmplitudeM * std::exp(-0.5 * t * t) * radial;
    }
  }
  model.vertex_basis = vertex_basis;
  BasisMatrix joint_basis = BasisMatrix::Zero(model.joint_basis.rows(), ns);
  joint_basis.leftCols(old_shapes) = model.joint_basis;
  model.joint_basis = joint_basis;
  for (Landmark& l : model.landmarks) {
    BasisMatrix basis = BasisMatrix::Zero(3, ns);
    basis.leftCols(old_shapes) = l.basis;
    l.basis = basis;
  }
  model.CheckConsistent();
  return model;
}

// A pose with every angle non-zero, 2.5 m in front of the camera.
Eigen::VectorXd BentPose(const BodyModel& model) {
  Eigen::VectorXd pose(model.pose_size());
  for (int i = 0; i < pose.size(); ++i) pose[i] = 0.15 + 0.05 * i * (i % 2 == 0 ? 1 : -1);
  pose.head<3>() = Eigen::Vector3d(0.05, -0.3, 2.5);
  return pose;
}

// Area-weighted vertex normals of the posed mesh (3V).
std::vector<Eigen::Vector3d> VertexNormals(const BodyModel& model, const Eigen::VectorXd& posed) {
  std::vector<Eigen::Vector3d> normals(model.num_vertices(), Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& t : model.triangles) {
    const Eigen::Vector3d a = posed.segment<3>(3 * t[0]);
    const Eigen::Vector3d n =
        (posed.segment<3>(3 * t[1]) - a).cross(posed.segment<3>(3 * t[2]) - a);
    for (int c = 0; c < 3; ++c) normals[t[c]] += n;
  }
  for (Eigen::Vector3d& n : normals) n.normalize();
  return normals;
}

// Perfect surface data: every vertex of the model posed at (pose, shape), its true normal.
std::vector<SurfaceCorrespondence> PerfectSurface(const BodyModel& model,
                                                  const Eigen::VectorXd& pose,
                                                  const Eigen::VectorXd& shape) {
  Skinner truth(model);
  truth.SetShape(shape);
  truth.SetPose(pose);
  Eigen::VectorXd posed;
  truth.PoseVertices(posed);
  const std::vector<Eigen::Vector3d> normals = VertexNormals(model, posed);
  std::vector<SurfaceCorrespondence> out;
  for (int i = 0; i < model.num_vertices(); ++i) {
    out.push_back({i, posed.segment<3>(3 * i), normals[i], 1.0});
  }
  return out;
}

ModelerOptions L2Options(double temporal_decay, double gamma3) {
  ModelerOptions options;
  options.accumulation.temporal_decay = temporal_decay;
  options.solver.regularization = ShapeRegularization::kL2;
  options.solver.regularization_weight = gamma3;
  return options;
}

// Offline (gamma = 1) re-linearisation: each pass forgets the previous pass's frame and
// linearises the same data at the newest shape.
void Relinearize(Modeler& modeler, Skinner& skinner, std::span<const SurfaceCorrespondence> surface,
                 std::span<const ContourCorrespondence> contour, int passes) {
  const PinholeCamera camera;
  for (int pass = 0; pass < passes; ++pass) {
    modeler.Reset();
    skinner.SetShape(modeler.shape());
    ASSERT_TRUE(modeler.AddFrame(skinner, surface, contour, camera));
    modeler.Solve();
    ASSERT_TRUE(modeler.solve_summary().IsSolutionUsable())
        << modeler.solve_summary().BriefReport();
  }
}

// The cylinder with 4 bumps in a bent pose, seen perfectly with a known shape.
struct BumpsSeen {
  BodyModel model = CylinderWithBumps(4);
  Eigen::VectorXd truth = (Eigen::VectorXd(6) << 0.3, 0.7, 0.2, 0.55, 0.8, 0.4).finished();
  Eigen::VectorXd pose = BentPose(model);
  std::vector<SurfaceCorrespondence> surface = PerfectSurface(model, pose, truth);
};

TEST(Modeler, PerfectSurfaceDataRecoversTheShape) {
  const BumpsSeen seen;
  for (const ShapeSolverMethod method :
       {ShapeSolverMethod::kGaussNewton, ShapeSolverMethod::kProjectedSor}) {
    ModelerOptions options = L2Options(1.0, 0.0);
    options.solver.method = method;
    Modeler modeler(seen.model, options);
    Skinner skinner(seen.model);
    skinner.SetPose(seen.pose);  // and the mean shape, s = 0
    Relinearize(modeler, skinner, seen.surface, {}, 3);
    // The surface residuals are affine in s (fixed pose): the first solve is already exact, up
    // to the conditioning of A (1e-4 is far above the rounding of 3,000 residuals).
    EXPECT_LT((modeler.shape() - seen.truth).cwiseAbs().maxCoeff(), 1e-4)
        << modeler.shape().transpose();
    EXPECT_LT(modeler.last_frame().cost, 1e-20);
  }
}

// Contour correspondences on the left and right outline of the cylinder's main tube: the
// vertices facing +-X in the model, matched to the pixels where the TRUE shape projects them,
// with horizontal image normals. Only the width of the silhouette is observed.
std::vector<ContourCorrespondence> SideContour(const BodyModel& model, const Eigen::VectorXd& pose,
                                               const Eigen::VectorXd& shape) {
  const CylinderModelOptions cylinder;
  Skinner truth(model);
  truth.SetShape(shape);
  truth.SetPose(pose);
  Eigen::VectorXd posed;
  truth.PoseVertices(posed);
  const PinholeCamera camera;
  std::vector<ContourCorrespondence> out;
  for (int ring = 1; ring + 1 < cylinder.rings; ++ring) {
    for (const int segment : {0, cylinder.segments / 2}) {
      const int v = ring * cylinder.segments + segment;
      const Eigen::Vector2d normal(segment == 0 ? 1.0 : -1.0, 0.0);
      out.push_back({v, camera.Project(posed.segment<3>(3 * v)), normal, 1.0});
    }
  }
  return out;
}

// The tracker found the pose with a wrong shape, 2 cm too near the camera. Held fixed, that pose
// makes the fit pick a wrong shape to reach the data; with the pose correction eliminated
// (pose_damping > 0), the frame's own data move the body back and the shape comes out right.
TEST(Modeler, EliminatingThePoseRemovesTheBiasOfAnOffsetPose) {
  const BumpsSeen seen;
  Eigen::VectorXd tracked = seen.pose;
  tracked.head<3>() += Eigen::Vector3d(0.004, -0.01, -0.02);
  double errors[2];
  for (const double damping : {0.0, 1.0}) {
    ModelerOptions options = L2Options(1.0, 0.0);
    options.pose_damping = damping;
    Modeler modeler(seen.model, options);
    Skinner skinner(seen.model);
    skinner.SetPose(tracked);
    Relinearize(modeler, skinner, seen.surface, {}, 3);
    errors[damping > 0] = (modeler.shape() - seen.truth).cwiseAbs().maxCoeff();
  }
  std::printf("largest weight error: %.4f with the pose held, %.6f with it eliminated\n", errors[0],
              errors[1]);
  EXPECT_GT(errors[0], 0.05);
  // Translation enters linearly, so one elimination is exact up to the damping's pull (mu = 1
  // against ~3,000 unit rows).
  EXPECT_LT(errors[1], 2e-3);
}

TEST(Modeler, ContourWidthPullsTheRadiusTowardsTheSilhouette) {
  CylinderModelOptions cylinder;
  const BodyModel model = MakeCylinderModel(cylinder);
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(model.pose_size());
  pose.head<3>() = Eigen::Vector3d(0.1, -0.4, 2.5);
  pose[3] = 0.3;  // yaw: the outline vertices also move in depth with the radius
  const Eigen::VectorXd truth = Eigen::Vector2d(0.6, 0.0);
  const std::vector<ContourCorrespondence> contour = SideContour(model, pose, truth);

  Modeler modeler(model, L2Options(1.0, 0.0));
  Skinner skinner(model);
  skinner.SetPose(pose);
  Relinearize(modeler, skinner, {}, contour, 1);
  const double first = modeler.shape()[0];
  // One linearisation of the projection already gets most of the way (the 1/z of pi is nearly
  // constant over a few cm at 2.5 m) ...
  EXPECT_GT(first, 0.5);
  EXPECT_LT(std::abs(first - truth[0]), 0.05);
  // ... and re-linearising converges to the width of the true silhouette. Length is not seen by
  // horizontal normals: no data, so the bounded solver keeps it at 0.
  Relinearize(modeler, skinner, {}, contour, 4);
  EXPECT_NEAR(modeler.shape()[0], truth[0], 1e-6);
  EXPECT_EQ(modeler.shape()[1], 0.0);
}

// Weighted residuals of the frame at shape s, in the Modeler's order (surface, then contour),
// computed from scratch with PoseVertices and PinholeCamera::Project.
Eigen::VectorXd Residuals(const BodyModel& model, const Eigen::VectorXd& pose,
                          const Eigen::VectorXd& shape, const ModelerOptions& options,
                          const std::vector<SurfaceCorrespondence>& surface,
                          const std::vector<ContourCorrespondence>& contour) {
  Skinner skinner(model);
  skinner.SetShape(shape);
  skinner.SetPose(pose);
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  const PinholeCamera camera;
  Eigen::VectorXd r(surface.size() + contour.size());
  int row = 0;
  for (const SurfaceCorrespondence& c : surface) {
    r[row++] = std::sqrt(options.surface_weight * c.weight) *
               c.normal_in_camera.dot(posed.segment<3>(3 * c.vertex) - c.point_in_camera);
  }
  for (const ContourCorrespondence& c : contour) {
    r[row++] = std::sqrt(options.contour_weight * c.weight) *
               c.normal.dot(camera.Project(posed.segment<3>(3 * c.vertex)) - c.pixel);
  }
  return r;
}

// Checks the frame's J^T J, J^T r and r^T r from AddFrame (at shape0) against a central
// finite-difference Jacobian of Residuals() in s, and the accumulated quadratic against the
// linearised frame at another shape. With pose_damping > 0 the reference is built from
// finite-difference Jacobians in the pose AND the shape: the reduced system after minimising
// over the damped pose correction (the Schur complement), and the accumulated quadratic against
// that minimum found by a direct least-squares solve of the stacked system.
void ExpectLinearizationMatchesFiniteDifferences(
    const BodyModel& model, const Eigen::VectorXd& pose, const Eigen::VectorXd& shape0,
    const Eigen::VectorXd& other_shape, const std::vector<SurfaceCorrespondence>& surface,
    const std::vector<ContourCorrespondence>& contour, double pose_damping) {
  ModelerOptions options = L2Options(1.0, 0.0);
  options.contour_weight = 1e-3;  // contour rows weigh about as much as surface rows here
  options.pose_damping = pose_damping;
  // Every row weighs what Residuals gives it (PartBalanceWeighsTheLimbsUpToTheTrunk tests the
  // per-part weights).
  options.part_balance = 0;
  Modeler modeler(model, options);
  Skinner skinner(model);
  skinner.SetShape(shape0);
  skinner.SetPose(pose);
  ASSERT_TRUE(modeler.AddFrame(skinner, surface, contour, PinholeCamera{}));

  // Central differences; the step trades truncation (the projection's curvature, ~1e-8 relative)
  // against rounding of metre-sized coordinates (1e-16 / 1e-5).
  const double h = 1e-5;
  const Eigen::VectorXd r0 = Residuals(model, pose, shape0, options, surface, contour);
  // d residuals / d at[k], with `residuals` evaluated at `at` moved by +-h along k.
  const auto central = [h](const Eigen::VectorXd& at, int k, const auto& residuals) {
    Eigen::VectorXd plus = at, minus = at;
    plus[k] += h;
    minus[k] -= h;
    return Eigen::VectorXd((residuals(plus) - residuals(minus)) / (2 * h));
  };
  const auto at_shape = [&](const Eigen::VectorXd& s) {
    return Residuals(model, pose, s, options, surface, contour);
  };
  const auto at_pose = [&](const Eigen::VectorXd& p) {
    return Residuals(model, p, shape0, options, surface, contour);
  };
  Eigen::MatrixXd jacobian(r0.size(), model.num_shapes());
  for (int k = 0; k < model.num_shapes(); ++k) jacobian.col(k) = central(shape0, k, at_shape);
  const int np = pose_damping > 0 ? model.pose_size() : 0;
  Eigen::MatrixXd d_pose(r0.size(), np);
  for (int k = 0; k < np; ++k) d_pose.col(k) = central(pose, k, at_pose);
  Eigen::MatrixXd jtj = jacobian.transpose() * jacobian;
  Eigen::VectorXd jtr = jacobian.transpose() * r0;
  double cost = r0.squaredNorm();
  if (np > 0) {
    Eigen::MatrixXd damped = d_pose.transpose() * d_pose;
    damped.diagonal().array() += pose_damping;
    const Eigen::MatrixXd inverse = damped.inverse();
    const Eigen::MatrixXd cross = jacobian.transpose() * d_pose;  // S x P
    const Eigen::VectorXd gp = d_pose.transpose() * r0;
    jtj -= cross * inverse * cross.transpose();
    jtr -= cross * inverse * gp;
    cost -= gp.dot(inverse * gp);
  }
  const NormalEquations& frame = modeler.last_frame();
  EXPECT_NEAR(frame.cost, cost, 1e-9 * r0.squaredNorm());
  EXPECT_LT((frame.JtJ - jtj).norm(), 1e-6 * jtj.norm());
  EXPECT_LT((frame.Jtr - jtr).norm(), 1e-6 * jtr.norm());
  // The accumulated quadratic is the same frame in absolute form (one frame, gamma = 1):
  // E(s) = min_d ||r0 + Jp d + J (s - s0)||^2 + mu ||d||^2 (d absent when the pose is held).
  const Eigen::VectorXd moved = r0 + jacobian * (other_shape - shape0);
  double expected = moved.squaredNorm();
  if (np > 0) {
    Eigen::MatrixXd stacked(r0.size() + np, np);
    stacked << d_pose, std::sqrt(pose_damping) * Eigen::MatrixXd::Identity(np, np);
    Eigen::VectorXd target(r0.size() + np);
    target << -moved, Eigen::VectorXd::Zero(np);
    const Eigen::VectorXd d = stacked.colPivHouseholderQr().solve(target);
    expected = (stacked * d - target).squaredNorm();
  }
  EXPECT_NEAR(modeler.quadratic().Evaluate(other_shape), expected, 1e-7 * expected);
}

Eigen::VectorXd RandomWeights(int size, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd s(size);
  for (int k = 0; k < size; ++k) s[k] = unit(rng);
  return s;
}

// On a tree skeleton at a bent pose, with "length-incr" moving every joint: the shape Jacobian
// must include the bone heads that move with s (Skinner's dp_j/ds terms).
TEST(Modeler, FrameLinearizationMatchesFiniteDifferencesOfTheResiduals) {
  const BodyModel model = CylinderWithBumps(3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Eigen::VectorXd shape0 = RandomWeights(model.num_shapes(), rng);
  const Eigen::VectorXd truth = RandomWeights(model.num_shapes(), rng);
  const Eigen::VectorXd pose = BentPose(model);

  // Noisy correspondences with random weights, so that no residual is zero.
  std::vector<SurfaceCorrespondence> surface = PerfectSurface(model, pose, truth);
  for (SurfaceCorrespondence& c : surface) {
    c.point_in_camera += 0.005 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    c.weight = 0.2 + unit(rng);
  }
  std::vector<ContourCorrespondence> contour = SideContour(model, pose, truth);
  for (ContourCorrespondence& c : contour) {
    c.pixel += Eigen::Vector2d(noise(rng), noise(rng));
    const double angle = 0.3 * noise(rng);
    c.normal = Eigen::Vector2d(c.normal.x() * std::cos(angle), std::sin(angle));
    c.weight = 0.2 + unit(rng);
  }
  for (const double pose_damping : {0.0, 1.0}) {
    SCOPED_TRACE(pose_damping);
    ExpectLinearizationMatchesFiniteDifferences(model, pose, shape0, 0.5 * (shape0 + truth),
                                                surface, contour, pose_damping);
  }
}

// The same on the embedded default model (20 blendshapes, a human skeleton), upright in the
// camera frame and bent at every tracked joint.
// part_balance weighs each body part's rows up towards the part with the most (at most
// max_part_boost): every correspondence here is 1 mm off, so a frame's cost counts the rows with
// their weights.
TEST(Modeler, PartBalanceWeighsTheLimbsUpToTheTrunk) {
  const BodyModel& model = DefaultBodyModel();
  const std::vector<BodyPart> part = BodyPartOfVertices(model);
  Skinner skinner(model);
  skinner.SetPose(Eigen::VectorXd::Zero(model.pose_size()));
  const std::vector<SurfaceCorrespondence> perfect =
      PerfectSurface(model, skinner.pose(), skinner.shape());
  // 300 trunk rows, and 100 (a third) or 30 (a tenth) of the left arm's.
  auto frame = [&](int arm_rows) {
    std::vector<SurfaceCorrespondence> rows;
    int trunk = 0, arm = 0;
    for (SurfaceCorrespondence c : perfect) {
      int& taken = part[c.vertex] == BodyPart::kTrunk ? trunk : arm;
      const int limit = part[c.vertex] == BodyPart::kTrunk ? 300 : arm_rows;
      if (part[c.vertex] != BodyPart::kTrunk && part[c.vertex] != BodyPart::kLeftArm) continue;
      if (taken >= limit) continue;
      ++taken;
      c.point_in_camera -= 0.001 * c.normal_in_camera;
      rows.push_back(c);
    }
    EXPECT_EQ(trunk, 300);
    EXPECT_EQ(arm, arm_rows);
    return rows;
  };
  auto cost = [&](double balance, int arm_rows) {
    ModelerOptions options = L2Options(1.0, 0.0);
    options.pose_damping = 0;  // the cost of the rows themselves
    options.part_balance = balance;
    options.max_part_boost = 4;
    Modeler modeler(model, options);
    EXPECT_TRUE(modeler.AddFrame(skinner, frame(arm_rows), {}, PinholeCamera()));
    return modeler.last_frame().cost / 1e-6;  // in rows of 1 mm
  };
  EXPECT_NEAR(cost(0.0, 100), 400, 1e-6);
  EXPECT_NEAR(cost(1.0, 100), 300 + 3 * 100, 1e-6);  // the arm weighs as the trunk
  EXPECT_NEAR(cost(0.5, 100), 300 + std::sqrt(3.0) * 100, 1e-6);
  EXPECT_NEAR(cost(1.0, 30), 300 + 4 * 30, 1e-6);  // boosted at most 4 times
}

TEST(Modeler, DefaultModelLinearizationMatchesFiniteDifferences) {
  const BodyModel& model = DefaultBodyModel();
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(model.pose_size());
  for (int i = 6; i < pose.size(); ++i) pose[i] = 0.1 * noise(rng);
  pose[4] = M_PI;  // pitch: model +Y up becomes image up, the body faces the camera
  pose.head<3>() = Eigen::Vector3d(0, 0, 2.5) - model.joint_mean.head<3>();
  const Eigen::VectorXd shape0 = RandomWeights(model.num_shapes(), rng);
  Skinner skinner(model);
  skinner.SetShape(shape0);
  skinner.SetPose(pose);
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  const PinholeCamera camera;
  std::vector<SurfaceCorrespondence> surface;
  std::vector<ContourCorrespondence> contour;
  for (int v = 0; v < model.num_vertices(); v += 29) {
    const Eigen::Vector3d p = posed.segment<3>(3 * v);
    surface.push_back({v, p + 0.01 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng)),
                       Eigen::Vector3d(noise(rng), noise(rng), noise(rng)).normalized(), 1.0});
    if (v % 7 == 0) {
      contour.push_back({v, camera.Project(p) + Eigen::Vector2d(noise(rng), noise(rng)),
                         Eigen::Vector2d(noise(rng), noise(rng)).normalized(), 1.0});
    }
  }
  const Eigen::VectorXd other = RandomWeights(model.num_shapes(), rng);
  for (const double pose_damping : {0.0, 1.0}) {
    SCOPED_TRACE(pose_damping);
    ExpectLinearizationMatchesFiniteDifferences(model, pose, shape0, other, surface, contour,
                                                pose_damping);
  }
}

TEST(Modeler, L1IsSparserThanL2AndKeepsWeightsInTheBox) {
  const BodyModel model = CylinderWithBumps(8);
  Eigen::VectorXd truth = Eigen::VectorXd::Zero(model.num_shapes());
  truth[4] = 0.8;  // bump-2
  truth[8] = 0.6;  // bump-6
  const Eigen::VectorXd pose = BentPose(model);
  std::vector<SurfaceCorrespondence> surface = PerfectSurface(model, pose, truth);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.003);  // 3 mm, a Kinect at 1.5 m
  for (SurfaceCorrespondence& c : surface) {
    c.point_in_camera += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  auto count_active = [](const Eigen::VectorXd& s) { return (s.array() > 0.05).count(); };
  const double gamma3 = 0.02;
  Eigen::VectorXd solution[2];
  for (const ShapeRegularization regularization :
       {ShapeRegularization::kL2, ShapeRegularization::kL1}) {
    ModelerOptions options = L2Options(1.0, gamma3);
    options.solver.regularization = regularization;
    // The pose is the true one: held, so that only the regularisation tells the solutions apart
    // (eliminating it lets the bent cylinder's pose absorb part of the bumps).
    options.pose_damping = 0;
    Modeler modeler(model, options);
    Skinner skinner(model);
    skinner.SetPose(pose);
    Relinearize(modeler, skinner, surface, {}, 2);
    const Eigen::VectorXd& s = modeler.shape();
    EXPECT_GE(s.minCoeff(), 0.0);
    EXPECT_LE(s.maxCoeff(), 1.0);
    solution[regularization == ShapeRegularization::kL1 ? 1 : 0] = s;
  }
  SCOPED_TRACE(::testing::Message()
               << "L2 " << solution[0].transpose() << "\nL1 " << solution[1].transpose());
  EXPECT_LT(count_active(solution[1]), count_active(solution[0]));
  EXPECT_EQ(count_active(solution[1]), 2);
  // L1 keeps the two true bumps and most of their size: its pull is a constant gamma3 / 2 on
  // the right-hand side, while L2 shrinks them and spreads them onto the overlapping neighbours.
  for (const int k : {4, 8}) {
    EXPECT_LT(std::abs(solution[1][k] - truth[k]), 0.1) << k;
    EXPECT_LT(std::abs(solution[1][k] - truth[k]), std::abs(solution[0][k] - truth[k])) << k;
  }
}

// The cylinder seen perfectly for kFramesBefore frames with shape `before`, then kFramesAfter
// frames with `after` (the tests of online against offline accumulation).
constexpr int kFramesBefore = 10;
constexpr int kFramesAfter = 3;
struct ShapeChange {
  BodyModel model = MakeCylinderModel();
  Eigen::VectorXd pose = [this] {
    Eigen::VectorXd p = Eigen::VectorXd::Zero(model.pose_size());
    p.head<3>() = Eigen::Vector3d(0, -0.4, 2.5);
    return p;
  }();
  Eigen::VectorXd before = Eigen::Vector2d(0.2, 0.3);
  Eigen::VectorXd after = Eigen::Vector2d(0.7, 0.3);
  std::vector<SurfaceCorrespondence> data_before = PerfectSurface(model, pose, before);
  std::vector<SurfaceCorrespondence> data_after = PerfectSurface(model, pose, after);
  const std::vector<SurfaceCorrespondence>& DataAt(int t) const {
    return t < kFramesBefore ? data_before : data_after;
  }
};

TEST(Modeler, OnlineFollowsAChangeOfTheDataFasterThanOffline) {
  const ShapeChange c;
  const BodyModel& model = c.model;
  double error[2];
  for (const double decay : {1.0, 0.5}) {
    Modeler modeler(model, L2Options(decay, 0.0));
    Skinner skinner(model);
    skinner.SetPose(c.pose);
    for (int t = 0; t < kFramesBefore + kFramesAfter; ++t) {
      skinner.SetShape(modeler.shape());
      ASSERT_TRUE(modeler.AddFrame(skinner, c.DataAt(t), {}, PinholeCamera{}));
      modeler.Solve();
    }
    EXPECT_EQ(modeler.num_frames(), kFramesBefore + kFramesAfter);
    error[decay < 1 ? 1 : 0] = (modeler.shape() - c.after).norm();
  }
  // Offline weighs all 13 frames alike: about 3/13 of the way to the new shape. Online at
  // gamma = 0.5 gives the last 3 frames (1 + 0.5 + 0.25) / 2 = 7/8 of the weight.
  const double change = (c.after - c.before).norm();
  EXPECT_GT(error[0], 0.6 * change);
  EXPECT_LT(error[1], 0.2 * change);
}

// The online modeler's whole-sequence answer: after the same frames (each added at the shape the
// online solve had then), SolveOverAllFrames() is the minimiser of their plain mean, the shape
// the offline accumulation gives from the same linearisations, not the recent frames' shape.
TEST(Modeler, SolveOverAllFramesWeighsEveryFrameAlikeOnline) {
  const ShapeChange c;
  const BodyModel& model = c.model;
  Modeler online(model, L2Options(0.5, 0.0));
  Modeler offline(model, L2Options(1.0, 0.0));
  Skinner skinner(model);
  skinner.SetPose(c.pose);
  for (int t = 0; t < kFramesBefore + kFramesAfter; ++t) {
    skinner.SetShape(online.shape());
    const auto& data = c.DataAt(t);
    ASSERT_TRUE(online.AddFrame(skinner, data, {}, PinholeCamera{}));
    ASSERT_TRUE(offline.AddFrame(skinner, data, {}, PinholeCamera{}));
    online.Solve();
  }
  const Eigen::VectorXd recent = online.shape();
  EXPECT_LT((recent - c.after).norm(), 0.2 * (c.after - c.before).norm());
  offline.SetShape(recent);
  const Eigen::VectorXd expected = offline.Solve();
  const Eigen::VectorXd all = online.SolveOverAllFrames();
  EXPECT_LT((all - expected).norm(), 1e-6);
  // 10 of 13 frames show `before`: the plain mean's minimiser lies 3/13 of the way to `after`.
  const Eigen::VectorXd mean = c.before + (3.0 / 13.0) * (c.after - c.before);
  EXPECT_LT((all - mean).norm(), 0.02);
  EXPECT_EQ(online.shape(), all);
  online.Reset();
  EXPECT_EQ(online.SolveOverAllFrames(), all);  // nothing left to solve: the shape stays
}

TEST(Modeler, RejectsAFrameWithNonFiniteDataAndKeepsTheQuadratic) {
  const BodyModel model = MakeCylinderModel();
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(model.pose_size());
  pose.head<3>() = Eigen::Vector3d(0, -0.4, 2.5);
  const Eigen::VectorXd truth = Eigen::Vector2d(0.4, 0.5);
  const std::vector<SurfaceCorrespondence> surface = PerfectSurface(model, pose, truth);
  const std::vector<ContourCorrespondence> contour = SideContour(model, pose, truth);
  Modeler modeler(model, L2Options(0.9, 0.0));
  Skinner skinner(model);
  skinner.SetPose(pose);
  const PinholeCamera camera;
  ASSERT_TRUE(modeler.AddFrame(skinner, surface, contour, camera));
  const ShapeQuadratic kept = modeler.quadratic();
  const NormalEquations kept_frame = modeler.last_frame();

  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<SurfaceCorrespondence> bad_point = surface;
  bad_point[17].point_in_camera.y() = nan;
  std::vector<ContourCorrespondence> bad_normal = contour;
  bad_normal[3].normal.x() = nan;
  std::vector<SurfaceCorrespondence> negative_weight = surface;
  negative_weight[5].weight = -1;
  std::vector<SurfaceCorrespondence> all_zero_weight = surface;
  for (SurfaceCorrespondence& c : all_zero_weight) c.weight = 0;
  EXPECT_FALSE(modeler.AddFrame(skinner, bad_point, contour, camera));
  EXPECT_FALSE(modeler.AddFrame(skinner, surface, bad_normal, camera));
  EXPECT_FALSE(modeler.AddFrame(skinner, negative_weight, contour, camera));
  EXPECT_FALSE(modeler.AddFrame(skinner, all_zero_weight, {}, camera));
  EXPECT_FALSE(modeler.AddFrame(skinner, {}, {}, camera));
  Eigen::VectorXd nan_pose = pose;
  nan_pose[4] = nan;
  Skinner nan_skinner(model);
  nan_skinner.SetPose(nan_pose);
  EXPECT_FALSE(modeler.AddFrame(nan_skinner, surface, contour, camera));

  EXPECT_EQ(modeler.num_frames(), 1);
  EXPECT_EQ(modeler.quadratic().A, kept.A);
  EXPECT_EQ(modeler.quadratic().r, kept.r);
  EXPECT_EQ(modeler.quadratic().c, kept.c);
  EXPECT_EQ(modeler.last_frame().JtJ, kept_frame.JtJ);
  EXPECT_EQ(modeler.last_frame().cost, kept_frame.cost);
}

TEST(Modeler, SolveWithoutFramesKeepsTheShape) {
  const BodyModel model = MakeCylinderModel();
  Modeler modeler(model, L2Options(1.0, 0.0));
  modeler.SetShape(Eigen::Vector2d(0.25, 0.75));
  EXPECT_EQ(modeler.Solve(), Eigen::Vector2d(0.25, 0.75));
  EXPECT_EQ(modeler.solve_summary().iterations, 0);
}

TEST(Modeler, RejectsInvalidOptions) {
  const BodyModel model = MakeCylinderModel();
  ModelerOptions options;
  options.surface_weight = -1;
  EXPECT_THROW(Modeler(model, options), InputError);
  options = {};
  options.contour_weight = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Modeler(model, options), InputError);
  options = {};
  options.accumulation.temporal_decay = 0;
  EXPECT_THROW(Modeler(model, options), InputError);
  options = {};
  options.solver.regularization_weight = -1;
  EXPECT_THROW(Modeler(model, options), InputError);
}

}  // namespace
}  // namespace bodies
