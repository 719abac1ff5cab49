#include "pipeline/scan_fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <unordered_map>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "core/error.h"
#include "core/rotation.h"
#include "io/pcd.h"
#include "io/ply.h"
#include "model/mesh_export.h"
#include "model/obj_reader.h"
#include "model/skinning.h"

namespace bodies {
namespace {

// Fewer points than this cannot describe a body.
constexpr int kMinScanPoints = 100;
// The scan's neighbour grid: cells of this size (a few voxels across, a few cells per gate).
constexpr double kGridCell_m = 0.04;
// 8 million cells (32 MB of offsets): a 2.5 m x 2.5 m x 2.5 m box at 4 cm needs 250,000.
constexpr std::size_t kMaxGridCells = std::size_t{1} << 23;
// The heading score truncates each squared distance at this distance: a limb fitted to the
// wrong place counts as missing, not as its (unbounded) distance.
constexpr double kScoreTruncation_m = 0.05;

double Milliseconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

// Points binned in a dense grid of cubic cells over a box (CSR: cell_start_, indices_), for
// nearest-neighbour and radius queries. Points outside the box are left out.
class PointGrid {
 public:
  void Build(const std::vector<Eigen::Vector3d>& points, const Eigen::AlignedBox3d& box,
             double cell) {
    points_ = &points;
    origin_ = box.min();
    // A stray point far off (before the stray test removes it) must not make the grid huge:
    // the cells grow until there are at most kMaxGridCells.
    cell_ = cell;
    std::size_t cells = 0;
    for (;; cell_ *= 2) {
      for (int k = 0; k < 3; ++k)
        dims_[k] = std::max(1, static_cast<int>(std::ceil(box.sizes()[k] / cell_)) + 1);
      cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
      if (cells <= kMaxGridCells) break;
    }
    cell_start_.assign(cells + 1, 0);
    cell_of_.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      cell_of_[i] = CellIndex(points[i]);
      if (cell_of_[i] >= 0) ++cell_start_[static_cast<std::size_t>(cell_of_[i]) + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
    indices_.resize(cell_start_[cells]);
    std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < points.size(); ++i)
      if (cell_of_[i] >= 0)
        indices_[fill[static_cast<std::size_t>(cell_of_[i])]++] = static_cast<int>(i);
  }

  // Calls f(index, squared distance) for every point within `radius` of q.
  template <typename F>
  void ForEachWithin(const Eigen::Vector3d& q, double radius, F&& f) const {
    int lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      // In doubles first: a point far off (or not finite) is outside, not an int overflow.
      const double low = std::floor((q[k] - radius - origin_[k]) / cell_);
      const double high = std::floor((q[k] + radius - origin_[k]) / cell_);
      if (!(high >= 0 && low <= dims_[k] - 1)) return;
      lo[k] = static_cast<int>(std::max(low, 0.0));
      hi[k] = static_cast<int>(std::min(high, dims_[k] - 1.0));
    }
    const double r2 = radius * radius;
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          const std::size_t c = (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x;
          for (int j = cell_start_[c]; j < cell_start_[c + 1]; ++j) {
            const int i = indices_[static_cast<std::size_t>(j)];
            const double d2 = ((*points_)[static_cast<std::size_t>(i)] - q).squaredNorm();
            if (d2 <= r2) f(i, d2);
          }
        }
  }

  // The nearest point within `radius` (-1 when none), its squared distance in d2.
  int Nearest(const Eigen::Vector3d& q, double radius, double& d2) const {
    int best = -1;
    d2 = radius * radius;
    ForEachWithin(q, radius, [&](int i, double d) {
      if (d < d2 || (d == d2 && best < 0)) {
        d2 = d;
        best = i;
      }
    });
    return best;
  }

 private:
  int CellIndex(const Eigen::Vector3d& p) const {
    int c[3];
    for (int k = 0; k < 3; ++k) {
      const double t = std::floor((p[k] - origin_[k]) / cell_);
      if (!(t >= 0 && t < dims_[k])) return -1;
      c[k] = static_cast<int>(t);
    }
    return (c[2] * dims_[1] + c[1]) * dims_[0] + c[0];
  }
  const std::vector<Eigen::Vector3d>* points_ = nullptr;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double cell_ = 1;
  int dims_[3] = {1, 1, 1};
  std::vector<int> cell_start_, indices_, cell_of_;
};

// The scan averaged per voxel, with unit normals (unsigned), stray points removed.
struct PreparedScan {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;
  // Points averaged into each, over their mean: a correspondence weighs what its points would
  // (averaging only compresses; a sparse stray voxel weighs as little as its few points).
  std::vector<double> weights;
  Eigen::AlignedBox3d box;
  PointGrid grid;
};

void Prepare(const Scan& scan, const ScanFitOptions& options, const std::string& source,
             PreparedScan& out) {
  // Normals given by the file, or from its triangles (area-weighted; a mesh's winding is
  // consistent, so they average within a voxel).
  std::vector<Eigen::Vector3d> given = scan.normals;
  if (given.empty() && !scan.triangles.empty()) {
    given.assign(scan.points.size(), Eigen::Vector3d::Zero());
    for (const Eigen::Vector3i& t : scan.triangles) {
      const Eigen::Vector3d n = (scan.points[static_cast<std::size_t>(t[1])] -
                                 scan.points[static_cast<std::size_t>(t[0])])
                                    .cross(scan.points[static_cast<std::size_t>(t[2])] -
                                           scan.points[static_cast<std::size_t>(t[0])]);
      for (int k = 0; k < 3; ++k) given[static_cast<std::size_t>(t[k])] += n;
    }
  }
  struct Voxel {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    int count = 0;
    std::size_t first = 0;  // order of first appearance, for a deterministic result
  };
  std::unordered_map<std::int64_t, Voxel> voxels;
  voxels.reserve(scan.points.size() / 4 + 16);
  const auto key = [&](const Eigen::Vector3d& p) {
    const auto c = [&](double v) {
      return static_cast<std::int64_t>(std::floor(v / options.voxel_m)) + (1 << 20);
    };
    return (c(p.x()) << 42) | (c(p.y()) << 21) | c(p.z());
  };
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Eigen::Vector3d& p = scan.points[i];
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > 1e3) continue;
    auto [it, inserted] = voxels.try_emplace(key(p));
    if (inserted) it->second.first = i;
    it->second.sum += p;
    ++it->second.count;
    if (!given.empty()) {
      const Eigen::Vector3d& n = given[i];
      // Given normals need not share a side; align each with the voxel's running sum.
      it->second.normal += it->second.normal.dot(n) < 0 ? -n : n;
    }
  }
  std::vector<const Voxel*> order;
  order.reserve(voxels.size());
  for (const auto& [k, v] : voxels) order.push_back(&v);
  std::sort(order.begin(), order.end(),
            [](const Voxel* a, const Voxel* b) { return a->first < b->first; });
  std::vector<Eigen::Vector3d> centres, voxel_normals;
  std::vector<int> counts;
  centres.reserve(order.size());
  for (const Voxel* v : order) {
    centres.push_back(v->sum / v->count);
    voxel_normals.push_back(v->normal);
    counts.push_back(v->count);
  }
  if (static_cast<int>(centres.size()) < kMinScanPoints)
    ThrowInputError(source, "has " + std::to_string(centres.size()) +
                                " points after averaging in " + std::to_string(options.voxel_m) +
                                " m cubes (a body needs " + std::to_string(kMinScanPoints) +
                                " at least)");
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& p : centres) box.extend(p);
  PointGrid grid;
  grid.Build(centres, box, kGridCell_m);
  // PCA normal and stray test over the neighbourhood.
  for (std::size_t i = 0; i < centres.size(); ++i) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    int n = 0;
    grid.ForEachWithin(centres[i], options.normal_radius_m, [&](int j, double) {
      const Eigen::Vector3d& q = centres[static_cast<std::size_t>(j)];
      mean += q;
      second += q * q.transpose();
      ++n;
    });
    if (n < options.min_neighbours) continue;
    Eigen::Vector3d normal = voxel_normals[i];
    if (normal.squaredNorm() < 1e-24) {
      mean /= n;
      const Eigen::Matrix3d covariance = second / n - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
      normal = eigen.eigenvectors().col(0);
    }
    out.points.push_back(centres[i]);
    out.normals.push_back(normal.normalized());
    out.weights.push_back(counts[i]);
  }
  double mean_count = 0;
  for (double w : out.weights) mean_count += w;
  mean_count /= static_cast<double>(std::max<std::size_t>(out.weights.size(), 1));
  for (double& w : out.weights) w /= mean_count;
  if (static_cast<int>(out.points.size()) < kMinScanPoints)
    ThrowInputError(source, "has only " + std::to_string(out.points.size()) +
                                " points with neighbours (a body needs " +
                                std::to_string(kMinScanPoints) + " at least)");
  out.box.setEmpty();
  for (const Eigen::Vector3d& p : out.points) out.box.extend(p);
  out.grid.Build(out.points, out.box, kGridCell_m);
}

// Every stride-th index of [0, n) so that at most `limit` are taken.
std::vector<int> Strided(int n, int limit) {
  const int stride = std::max(1, (n + limit - 1) / limit);
  std::vector<int> out;
  for (int i = 0; i < n; i += stride) out.push_back(i);
  return out;
}

// One fit of pose and shape (the state of a hypothesis and its rounds).
class ScanFitter {
 public:
  ScanFitter(const BodyModel& model, const PreparedScan& scan, const ScanFitOptions& options)
      : model_(model),
        scan_(scan),
        options_(options),
        skinner_(model),
        problem_(skinner_, options.pose),
        modeler_(model, options.modeler) {
    LevenbergMarquardtOptions solver = options.pose.solver;
    solver.max_iterations = options.pose_iterations;
    problem_.set_solver_options(solver);
    std::vector<char> used(static_cast<std::size_t>(model.num_vertices()), 0);
    for (const Eigen::Vector3i& t : model.triangles)
      for (int k = 0; k < 3; ++k) used[static_cast<std::size_t>(t[k])] = 1;
    for (int v = 0; v < model.num_vertices(); ++v)
      if (used[static_cast<std::size_t>(v)]) used_vertices_.push_back(v);
    Sample(options.max_correspondences);
    grid_box_ = scan.box;
    grid_box_.extend(scan.box.min() - Eigen::Vector3d::Constant(options.gate_start_m));
    grid_box_.extend(scan.box.max() + Eigen::Vector3d::Constant(options.gate_start_m));
  }

  // The shape whose rest body best matches the mean body scaled to the scan's stature (its
  // vertical extent): the start of every hypothesis, so that shoulders, hips and knees start
  // near their heights instead of a mean body's (a 1.45 m subject against a 1.66 m mean had its
  // forearms settle on the hips).
  void FitStature() {
    start_shape_ = Eigen::VectorXd::Zero(model_.num_shapes());
    Start(0);
    double low = INFINITY, high = -INFINITY;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int v : used_vertices_) {
      low = std::min(low, posed_[3 * v + 1]);
      high = std::max(high, posed_[3 * v + 1]);
      centre += posed_.segment<3>(3 * v);
    }
    centre /= static_cast<double>(used_vertices_.size());
    const double scale = (scan_.box.max().y() - scan_.box.min().y()) / (high - low);
    const Eigen::Vector3d sole(centre.x(), low, centre.z());
    normals_ = AreaWeightedVertexNormals(model_, posed_);
    matches_.clear();
    for (int v : vertex_samples_) {
      matches_.push_back(
          {v, sole + scale * (posed_.segment<3>(3 * v) - sole), normals_.segment<3>(3 * v), 1.0});
    }
    modeler_.Reset();
    if (modeler_.AddFrame(skinner_, matches_, {}, PinholeCamera{})) {
      const Eigen::VectorXd& shape = modeler_.Solve();
      if (shape.allFinite()) start_shape_ = shape;
    }
  }

  // The start shape, rest pose turned by `yaw` about +Y, soles on the scan's lowest point and
  // the horizontal centroid on the scan's.
  void Start(double yaw) {
    shape_ = start_shape_.size() == model_.num_shapes()
                 ? start_shape_
                 : Eigen::VectorXd::Zero(model_.num_shapes());
    skinner_.SetShape(shape_);
    modeler_.SetShape(shape_);
    pose_ = Eigen::VectorXd::Zero(model_.pose_size());
    pose_.segment<3>(3) = MatrixToEuler(
        EulerOrder::kYXZ, Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix());
    skinner_.SetPose(pose_);
    skinner_.PoseVertices(posed_);
    Eigen::Vector3d model_centre = Eigen::Vector3d::Zero(), scan_centre = Eigen::Vector3d::Zero();
    double model_sole = INFINITY;
    for (int v : used_vertices_) {
      model_centre += posed_.segment<3>(3 * v);
      model_sole = std::min(model_sole, posed_[3 * v + 1]);
    }
    model_centre /= static_cast<double>(used_vertices_.size());
    for (const Eigen::Vector3d& p : scan_.points) scan_centre += p;
    scan_centre /= static_cast<double>(scan_.points.size());
    pose_.head<3>() =
        Eigen::Vector3d(scan_centre.x() - model_centre.x(), scan_.box.min().y() - model_sole,
                        scan_centre.z() - model_centre.z());
    skinner_.SetPose(pose_);
  }

  // One round: correspondences within `gate`, the pose, then (solve_shape) the shape.
  void Round(double gate, bool solve_shape) {
    FindCorrespondences(gate);
    if (matches_.empty()) return;
    problem_.surface().SetCorrespondences(matches_, model_, Eigen::Isometry3d::Identity());
    Eigen::VectorXd pose = pose_;
    const LevenbergMarquardtSummary summary = problem_.Solve(pose);
    if (summary.IsSolutionUsable() && pose.allFinite()) pose_ = pose;
    skinner_.SetPose(pose_);
    if (!solve_shape) return;
    FindCorrespondences(gate);
    modeler_.Reset();
    if (matches_.empty() || !modeler_.AddFrame(skinner_, matches_, {}, PinholeCamera{})) return;
    const Eigen::VectorXd& shape = modeler_.Solve();
    if (shape.allFinite()) shape_ = shape;
    skinner_.SetShape(shape_);
    skinner_.SetPose(pose_);
  }

  // Truncated mean squared point distance, both directions (the heading score), and the
  // point-to-plane RMS of the correspondences within `gate`.
  double Score(double gate, double* rms, int* count, double* explained) {
    PoseModel();
    const double t2 = kScoreTruncation_m * kScoreTruncation_m;
    double forward = 0, backward = 0;
    for (int v : vertex_samples_) {
      double d2 = t2;
      scan_.grid.Nearest(posed_.segment<3>(3 * v), kScoreTruncation_m, d2);
      forward += std::min(d2, t2);
    }
    for (int i : scan_samples_) {
      double d2 = t2;
      model_grid_.Nearest(scan_.points[static_cast<std::size_t>(i)], kScoreTruncation_m, d2);
      backward += std::min(d2, t2);
    }
    FindCorrespondences(gate);
    double sum = 0;
    for (const SurfaceCorrespondence& m : matches_) {
      const double r = m.normal_in_camera.dot(posed_.segment<3>(3 * m.vertex) - m.point_in_camera);
      sum += r * r;
    }
    if (rms != nullptr)
      *rms = matches_.empty() ? 0 : std::sqrt(sum / static_cast<double>(matches_.size()));
    if (count != nullptr) *count = static_cast<int>(matches_.size());
    if (explained != nullptr)
      *explained =
          static_cast<double>(backward_matches_) / static_cast<double>(scan_samples_.size());
    return forward / static_cast<double>(vertex_samples_.size()) +
           backward / static_cast<double>(scan_samples_.size());
  }

  const Eigen::VectorXd& pose() const { return pose_; }
  const Eigen::VectorXd& shape() const { return shape_; }
  void Set(const Eigen::VectorXd& pose, const Eigen::VectorXd& shape) {
    pose_ = pose;
    shape_ = shape;
    skinner_.SetShape(shape_);
    modeler_.SetShape(shape_);
    skinner_.SetPose(pose_);
  }

  // At most `limit` correspondences per direction, evenly strided.
  void Sample(int limit) {
    vertex_samples_.clear();
    for (int i : Strided(static_cast<int>(used_vertices_.size()), limit))
      vertex_samples_.push_back(used_vertices_[static_cast<std::size_t>(i)]);
    scan_samples_ = Strided(static_cast<int>(scan_.points.size()), limit);
  }

 private:
  void PoseModel() {
    skinner_.PoseVertices(posed_);
    vertex_points_.resize(used_vertices_.size());
    for (std::size_t k = 0; k < used_vertices_.size(); ++k)
      vertex_points_[k] = posed_.segment<3>(3 * used_vertices_[k]);
    model_grid_.Build(vertex_points_, grid_box_, kGridCell_m);
  }

  void FindCorrespondences(double gate) {
    PoseModel();
    normals_ = AreaWeightedVertexNormals(model_, posed_);
    matches_.clear();
    backward_matches_ = 0;
    const auto agree = [&](int vertex, const Eigen::Vector3d& normal) {
      return std::abs(normals_.segment<3>(3 * vertex).dot(normal)) >= options_.min_normal_agreement;
    };
    double d2 = 0;
    for (int v : vertex_samples_) {
      const int i = scan_.grid.Nearest(posed_.segment<3>(3 * v), gate, d2);
      if (i < 0 || !agree(v, scan_.normals[static_cast<std::size_t>(i)])) continue;
      const Eigen::Vector3d& n = scan_.normals[static_cast<std::size_t>(i)];
      const Eigen::Vector3d& p = scan_.points[static_cast<std::size_t>(i)];
      matches_.push_back({v, p, n, scan_.weights[static_cast<std::size_t>(i)]});
    }
    for (int i : scan_samples_) {
      const Eigen::Vector3d& p = scan_.points[static_cast<std::size_t>(i)];
      const int k = model_grid_.Nearest(p, gate, d2);
      if (k < 0) continue;
      const int v = used_vertices_[static_cast<std::size_t>(k)];
      if (!agree(v, scan_.normals[static_cast<std::size_t>(i)])) continue;
      const Eigen::Vector3d& n = scan_.normals[static_cast<std::size_t>(i)];
      matches_.push_back({v, p, n, scan_.weights[static_cast<std::size_t>(i)]});
      ++backward_matches_;
    }
  }

  const BodyModel& model_;
  const PreparedScan& scan_;
  const ScanFitOptions& options_;
  Skinner skinner_;
  PoseProblem problem_;
  Modeler modeler_;
  std::vector<int> used_vertices_, vertex_samples_, scan_samples_;
  Eigen::AlignedBox3d grid_box_;
  Eigen::VectorXd pose_, shape_, posed_, normals_, start_shape_;
  std::vector<Eigen::Vector3d> vertex_points_;
  PointGrid model_grid_;
  std::vector<SurfaceCorrespondence> matches_;
  int backward_matches_ = 0;
};

// The gate of round r of n: geometric from start to end.
double Gate(const ScanFitOptions& o, int r, int n) {
  if (n <= 1) return o.gate_end_m;
  return o.gate_start_m * std::pow(o.gate_end_m / o.gate_start_m, static_cast<double>(r) / (n - 1));
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

ScanFitOptions::ScanFitOptions() {
  // The fit's modelling settings (pipeline/fit_settings.h): L1 with gamma3 3e-4.
  modeler.solver.regularization_weight = 3e-4;
}

void ScanFitOptions::Check() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(voxel_m) || !positive(normal_radius_m) || !positive(gate_start_m) ||
      !positive(gate_end_m) || gate_end_m > gate_start_m || !positive(refine_gate_start_m) ||
      gate_end_m > refine_gate_start_m)
    ThrowInputError("ScanFitOptions", "sizes must be finite and > 0, gate_end_m <= gate_start_m");
  if (min_neighbours < 3 || headings < 1 || heading_rounds < 1 || rounds < 1 ||
      max_correspondences < 10 || pose_only_rounds < 0 || pose_iterations < 1)
    ThrowInputError("ScanFitOptions", "counts out of range");
  if (!(min_normal_agreement >= 0 && min_normal_agreement <= 1))
    ThrowInputError("ScanFitOptions", "min_normal_agreement must be in [0, 1]");
  pose.Check();
  modeler.Check();
}

Scan ReadScan(const std::string& path) {
  const std::string extension = Lower(std::filesystem::path(path).extension().string());
  Scan scan;
  if (extension == ".ply") {
    PlyMesh mesh = ReadPly(path);
    scan.points = std::move(mesh.points);
    scan.triangles = std::move(mesh.triangles);
    scan.normals = std::move(mesh.normals);
  } else if (extension == ".obj") {
    const ObjMesh mesh = ReadObj(path);
    for (int i = 0; i < mesh.num_vertices(); ++i)
      scan.points.emplace_back(mesh.positions.segment<3>(3 * i));
    for (int f = 0; f < mesh.num_faces(); ++f) {
      const int begin = mesh.face_offset[static_cast<std::size_t>(f)];
      const int end = mesh.face_offset[static_cast<std::size_t>(f) + 1];
      for (int c = begin + 1; c + 1 < end; ++c)
        scan.triangles.emplace_back(mesh.corner_vertex[static_cast<std::size_t>(begin)],
                                    mesh.corner_vertex[static_cast<std::size_t>(c)],
                                    mesh.corner_vertex[static_cast<std::size_t>(c) + 1]);
    }
  } else if (extension == ".pcd") {
    const PointCloud cloud = ReadPcd(path);
    for (const Eigen::Vector3f& p : cloud.points)
      if (p.allFinite()) scan.points.emplace_back(p.cast<double>());
  } else {
    ThrowInputError(path, "unknown scan format '" + extension + "' (expected .ply, .obj or .pcd)");
  }
  if (static_cast<int>(scan.points.size()) < kMinScanPoints)
    ThrowInputError(path, "has " + std::to_string(scan.points.size()) + " points (a body needs " +
                              std::to_string(kMinScanPoints) + " at least)");
  return scan;
}

Eigen::Matrix3d UpFromAxis(const std::string& axis) {
  const std::string a = Lower(axis);
  const double half = std::numbers::pi / 2;
  if (a == "y" || a == "+y") return Eigen::Matrix3d::Identity();
  if (a == "-y")
    return Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  if (a == "z" || a == "+z")
    return Eigen::AngleAxisd(-half, Eigen::Vector3d::UnitX()).toRotationMatrix();
  if (a == "-z") return Eigen::AngleAxisd(half, Eigen::Vector3d::UnitX()).toRotationMatrix();
  if (a == "x" || a == "+x")
    return Eigen::AngleAxisd(half, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  if (a == "-x") return Eigen::AngleAxisd(-half, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ThrowInputError("--up " + axis, "expected x, y, z, -x, -y or -z");
}

ScanFitResult FitScan(const BodyModel& model, const Scan& scan_in_up, const ScanFitOptions& options,
                      const std::string& source, const std::function<void(int, int)>& progress) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  ScanFitResult result;
  result.points_read = static_cast<int>(scan_in_up.points.size());
  PreparedScan scan;
  Prepare(scan_in_up, options, source, scan);
  result.points_used = static_cast<int>(scan.points.size());
  result.prepare_ms = Milliseconds(start);

  const int total = options.headings * options.heading_rounds + options.rounds;
  int done = 0;
  ScanFitter fitter(model, scan, options);
  // --- heading hypotheses ---
  const auto headings_start = std::chrono::steady_clock::now();
  int best = 0;
  Eigen::VectorXd best_pose, best_shape;
  fitter.Sample(options.heading_correspondences);
  fitter.FitStature();
  for (int h = 0; h < options.headings; ++h) {
    const double yaw = 2 * std::numbers::pi * h / options.headings;
    fitter.Start(yaw);
    for (int r = 0; r < options.heading_rounds; ++r) {
      fitter.Round(Gate(options, r, options.heading_rounds), r >= options.pose_only_rounds);
      if (progress) progress(++done, total);
    }
    result.heading_scores_m2.push_back(fitter.Score(options.gate_end_m, nullptr, nullptr, nullptr));
    if (h == 0 || result.heading_scores_m2.back() <
                      result.heading_scores_m2[static_cast<std::size_t>(best)]) {
      best = h;
      best_pose = fitter.pose();
      best_shape = fitter.shape();
    }
  }
  result.headings_ms = Milliseconds(headings_start);
  result.heading_rad = 2 * std::numbers::pi * best / options.headings;

  // --- the chosen heading, refined from its start ---
  const auto refine_start = std::chrono::steady_clock::now();
  fitter.Sample(options.max_correspondences);
  fitter.Set(best_pose, best_shape);
  // It starts where its hypothesis ended, with a gate narrower than the hypotheses' start
  // (restarting it at 20 cm let a forearm settle on the hip).
  for (int r = 0; r < options.rounds; ++r) {
    const double t = options.rounds > 1 ? static_cast<double>(r) / (options.rounds - 1) : 1.0;
    fitter.Round(
        options.refine_gate_start_m * std::pow(options.gate_end_m / options.refine_gate_start_m, t),
        true);
    if (progress) progress(++done, total);
  }
  result.score_m2 =
      fitter.Score(options.gate_end_m, &result.rms_m, &result.correspondences, &result.explained);
  result.pose = fitter.pose();
  result.shape = fitter.shape();
  result.refine_ms = Milliseconds(refine_start);
  result.total_ms = Milliseconds(start);
  return result;
}

}  // namespace bodies
