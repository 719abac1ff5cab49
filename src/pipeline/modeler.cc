#include "pipeline/modeler.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.h"
#include "core/parallel.h"

namespace bodies {
namespace {

// Correspondence rows per chunk: Skinner::VertexJacobians runs a chunk this size inline (its own
// parallel grain is 512 points), chunks are what runs in parallel, and every chunk has the same
// size so that its buffers are never resized after the first frame.
constexpr std::size_t kChunkRows = 256;

bool FiniteNonNegative(double value) { return std::isfinite(value) && value >= 0; }

// Checks the options before any member is built from them.
const ModelerOptions& Checked(const ModelerOptions& options) {
  options.Check();
  return options;
}

}  // namespace

void ModelerOptions::Check() const {
  if (!FiniteNonNegative(surface_weight) || !FiniteNonNegative(contour_weight)) {
    ThrowInputError("ModelerOptions", "surface_weight and contour_weight must be finite and >= 0");
  }
  if (!(std::isfinite(contour_offset_px) && std::abs(contour_offset_px) <= 5))
    ThrowInputError("ModelerOptions", "contour_offset_px must be in [-5, 5]");
  if (!(std::isfinite(part_balance) && part_balance >= 0 && part_balance <= 1))
    ThrowInputError("ModelerOptions", "part_balance must be in [0, 1]");
  if (!(std::isfinite(max_part_boost) && max_part_boost >= 1))
    ThrowInputError("ModelerOptions", "max_part_boost must be finite and >= 1");
  if (!std::isfinite(pose_damping))
    ThrowInputError("ModelerOptions", "pose_damping must be finite");
  if (!(std::isfinite(min_depth_m) && min_depth_m > 0)) {
    ThrowInputError("ModelerOptions", "min_depth_m must be finite and > 0");
  }
  accumulation.Check();
  solver.Check();
}

Modeler::Modeler(const BodyModel& model, const ModelerOptions& options)
    : model_(model),
      options_(Checked(options)),
      accumulator_(model.num_shapes(), options.accumulation),
      all_frames_(model.num_shapes(), ShapeAccumulatorOptions{.temporal_decay = 1.0}),
      solver_(options.solver),
      shape_(Eigen::VectorXd::Zero(model.num_shapes())),
      frame_(model.num_shapes()),
      scratch_(model.num_shapes()),
      vertex_part_(BodyPartOfVertices(model)) {}

void Modeler::SetShape(const Eigen::VectorXd& shape) {
  BODIES_CHECK(shape.size() == model_.num_shapes(), "shape vector size");
  if (!shape.allFinite()) ThrowInputError("Modeler::SetShape", "non-finite shape weight");
  shape_ = shape;
}

void Modeler::Reset() {
  accumulator_.Reset();
  all_frames_.Reset();
}

bool Modeler::GatherRows(std::span<const SurfaceCorrespondence> surface,
                         std::span<const ContourCorrespondence> contour) {
  vertices_.clear();
  surface_points_.clear();
  surface_normals_.clear();
  contour_pixels_.clear();
  contour_normals_.clear();
  const int nv = model_.num_vertices();
  for (const SurfaceCorrespondence& c : surface) {
    BODIES_CHECK(c.vertex >= 0 && c.vertex < nv, "vertex index out of range");
    if (!c.point_in_camera.allFinite() || !c.normal_in_camera.allFinite() ||
        !FiniteNonNegative(c.weight)) {
      return false;
    }
  }
  for (const ContourCorrespondence& c : contour) {
    BODIES_CHECK(c.vertex >= 0 && c.vertex < nv, "vertex index out of range");
    if (!c.pixel.allFinite() || !c.normal.allFinite() || !FiniteNonNegative(c.weight)) {
      return false;
    }
  }
  const PartWeights surface_boost = PartBoosts(surface);
  const PartWeights contour_boost = PartBoosts(contour);
  for (const SurfaceCorrespondence& c : surface) {
    if (c.weight == 0) continue;
    const double w = options_.surface_weight * c.weight * surface_boost[PartIndex(c.vertex)];
    vertices_.push_back(c.vertex);
    surface_points_.push_back(c.point_in_camera);
    surface_normals_.push_back(std::sqrt(w) * c.normal_in_camera);
  }
  for (const ContourCorrespondence& c : contour) {
    if (c.weight == 0) continue;
    const double w = options_.contour_weight * c.weight * contour_boost[PartIndex(c.vertex)];
    vertices_.push_back(c.vertex);
    // The target moved contour_offset_px against the outward normal (ModelerOptions).
    contour_pixels_.push_back(c.pixel - options_.contour_offset_px * c.normal);
    contour_normals_.push_back(std::sqrt(w) * c.normal);
  }
  num_surface_rows_ = static_cast<int>(surface_points_.size());
  num_contour_rows_ = static_cast<int>(contour_pixels_.size());
  if (vertices_.empty()) return false;
  // Padding rows (vertex 0, no target) complete the last chunk; LinearizeChunk zeroes them.
  const std::size_t padded = (vertices_.size() + kChunkRows - 1) / kChunkRows * kChunkRows;
  vertices_.resize(padded, 0);
  return true;
}

template <typename Correspondence>
Modeler::PartWeights Modeler::PartBoosts(std::span<const Correspondence> matches) const {
  PartWeights boost;
  boost.fill(1.0);
  if (options_.part_balance <= 0) return boost;
  PartWeights total{};
  for (const Correspondence& c : matches) total[PartIndex(c.vertex)] += c.weight;
  const double largest = *std::max_element(total.begin(), total.end());
  for (int p = 0; p < kNumBodyParts; ++p) {
    if (total[p] > 0)
      boost[p] =
          std::min(options_.max_part_boost, std::pow(largest / total[p], options_.part_balance));
  }
  return boost;
}

void Modeler::LinearizeChunk(const Skinner& skinner, std::size_t c) {
  Chunk& chunk = chunks_[c];
  const int ns = model_.num_shapes();
  // Columns: [pose (np, only when the pose is eliminated), shape (ns)].
  const int np = options_.pose_damping > 0 ? model_.pose_size() : 0;
  const std::size_t first = c * kChunkRows;
  skinner.VertexJacobians(std::span<const int>(vertices_.data() + first, kChunkRows),
                          chunk.positions, np > 0 ? &chunk.d_pose : nullptr, &chunk.d_shape);
  if (chunk.residuals.size() != static_cast<Eigen::Index>(kChunkRows)) {
    chunk.residuals.resize(kChunkRows);
  }
  if (chunk.jacobian.rows() != static_cast<Eigen::Index>(kChunkRows) ||
      chunk.jacobian.cols() != np + ns) {
    chunk.jacobian.resize(kChunkRows, np + ns);
  }
  const std::size_t num_surface = static_cast<std::size_t>(num_surface_rows_);
  const std::size_t num_rows = num_surface + static_cast<std::size_t>(num_contour_rows_);
  for (std::size_t k = 0; k < kChunkRows; ++k) {
    const std::size_t i = first + k;
    const Eigen::Vector3d v = chunk.positions.segment<3>(3 * k);
    const auto d_vertex = chunk.d_shape.middleRows<3>(3 * k);  // d v / d s, 3 x S
    if (i < num_surface) {
      // Eq. 2: sqrt(gamma1 w) n^T (v(s) - x), linear in s.
      const Eigen::Vector3d& n = surface_normals_[i];
      chunk.residuals[k] = n.dot(v - surface_points_[i]);
      chunk.jacobian.row(k).tail(ns).noalias() = n.transpose() * d_vertex;
      if (np > 0)
        chunk.jacobian.row(k).head(np).noalias() =
            n.transpose() * chunk.d_pose.middleRows<3>(3 * k);
    } else if (i < num_rows && v.z() >= options_.min_depth_m) {
      // Eq. 3 in the image: sqrt(gamma2 w) m^T (pi(v(s)) - u), with the row m^T dpi/dv dv/ds,
      // dpi/dv = [fx/z, 0, -fx x/z^2; 0, fy/z, -fy y/z^2] (as ContourTerm).
      const std::size_t j = i - num_surface;
      const Eigen::Vector2d& m = contour_normals_[j];
      chunk.residuals[k] = m.dot(camera_.Project(v) - contour_pixels_[j]);
      const double inv_z = 1.0 / v.z();
      const double a = m.x() * camera_.fx * inv_z;
      const double b = m.y() * camera_.fy * inv_z;
      const Eigen::RowVector3d d_pixel(a, b, -(a * v.x() + b * v.y()) * inv_z);
      chunk.jacobian.row(k).tail(ns).noalias() = d_pixel * d_vertex;
      if (np > 0)
        chunk.jacobian.row(k).head(np).noalias() = d_pixel * chunk.d_pose.middleRows<3>(3 * k);
    } else {
      // Padding, or a contour vertex the camera cannot see.
      chunk.residuals[k] = 0;
      chunk.jacobian.row(k).setZero();
    }
  }
  chunk.equations.Reset(np + ns);
  const Eigen::Index used =
      static_cast<Eigen::Index>(std::min(kChunkRows, num_rows > first ? num_rows - first : 0));
  chunk.equations.AddResiduals(chunk.residuals.head(used), chunk.jacobian.topRows(used), 1.0);
}

bool Modeler::AddFrame(const Skinner& skinner, std::span<const SurfaceCorrespondence> surface,
                       std::span<const ContourCorrespondence> contour,
                       const PinholeCamera& camera) {
  BODIES_CHECK(skinner.model().num_vertices() == model_.num_vertices() &&
                   skinner.model().num_shapes() == model_.num_shapes(),
               "skinner of a different model");
  camera.Check("Modeler camera");
  if (!skinner.shape().allFinite() || !skinner.pose().allFinite()) return false;
  if (!GatherRows(surface, contour)) return false;
  camera_ = camera;

  const std::size_t num_chunks = vertices_.size() / kChunkRows;
  if (chunks_.size() < num_chunks) chunks_.resize(num_chunks);
  ParallelFor(num_chunks, 1, [this, &skinner](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) LinearizeChunk(skinner, c);
  });
  // Summed in chunk order, so the result does not depend on the thread schedule.
  const int ns = model_.num_shapes();
  scratch_.Reset(ns);
  if (options_.pose_damping > 0) {
    const int np = model_.pose_size();
    joint_.Reset(np + ns);
    for (std::size_t c = 0; c < num_chunks; ++c) joint_.Add(chunks_[c].equations);
    // min over the pose correction d of |r0 + Jp d + Js ds|^2 + mu |d|^2:
    //   d = -(App + mu I)^-1 (gp + Aps ds), which leaves over ds the Schur complement
    //   Ass - Asp M Aps, gradient gs - Asp M gp and cost c - gp^T M gp, M = (App + mu I)^-1.
    damped_pose_block_ = joint_.JtJ.topLeftCorner(np, np);
    damped_pose_block_.diagonal().array() += options_.pose_damping;
    pose_block_.compute(damped_pose_block_);
    if (pose_block_.info() != Eigen::Success) return false;
    pose_solve_.resize(np, ns + 1);
    pose_solve_.leftCols(ns) = joint_.JtJ.topRightCorner(np, ns);
    pose_solve_.col(ns) = joint_.Jtr.head(np);
    pose_block_.solveInPlace(pose_solve_);
    const auto shape_pose = joint_.JtJ.bottomLeftCorner(ns, np);
    scratch_.JtJ.noalias() = joint_.JtJ.bottomRightCorner(ns, ns);
    scratch_.JtJ.noalias() -= shape_pose * pose_solve_.leftCols(ns);
    for (int j = 0; j < ns; ++j) {  // symmetric up to rounding: make it exactly so, in place
      for (int i = j + 1; i < ns; ++i)
        scratch_.JtJ(i, j) = scratch_.JtJ(j, i) = 0.5 * (scratch_.JtJ(i, j) + scratch_.JtJ(j, i));
    }
    scratch_.Jtr = joint_.Jtr.tail(ns);
    scratch_.Jtr.noalias() -= shape_pose * pose_solve_.col(ns);
    scratch_.cost = joint_.cost - joint_.Jtr.head(np).dot(pose_solve_.col(ns));
  } else {
    for (std::size_t c = 0; c < num_chunks; ++c) scratch_.Add(chunks_[c].equations);
  }

  // Eq. 12-14 in absolute form (ShapeAccumulator); rejects a non-finite linearisation.
  if (!accumulator_.AddLinearization(scratch_, skinner.shape())) return false;
  // The plain mean of every frame, when accumulator_ is not that already (finite: accepted).
  if (options_.accumulation.temporal_decay < 1)
    all_frames_.AddLinearization(scratch_, skinner.shape());
  std::swap(frame_, scratch_);
  return true;
}

const Eigen::VectorXd& Modeler::Solve() {
  if (accumulator_.num_frames() == 0) return shape_;
  // Eq. 9 with Eq. 15 or 16; ShapeSolver leaves shape_ at the start when it fails.
  summary_ = solver_.Solve(accumulator_.quadratic(), shape_);
  return shape_;
}

const Eigen::VectorXd& Modeler::SolveOverAllFrames() {
  if (options_.accumulation.temporal_decay >= 1) return Solve();
  if (all_frames_.num_frames() == 0) return shape_;
  summary_ = solver_.Solve(all_frames_.quadratic(), shape_);
  return shape_;
}

}  // namespace bodies
