#pragma once
// The shape Modeler (paper §2.7, Eq. 9-16): the blendshape weights s of the body over the tracked
// frames, with each frame's pose held fixed.
//
// Per frame t (AddFrame), at the pose the tracker found and the shape s0 the skinner holds:
//   E_modeling^t(s) = gamma1 sum_i w_i (n_i^T (v_i(s) - x_i))^2                       Eq. 2
//                   + gamma2 sum_k w_k (m_k^T (pi(v_k(s)) - u_k))^2                    Eq. 3
// (the surface and contour residuals of energy/surface_term.h and energy/contour_term.h, now
// differentiated w.r.t. the SHAPE instead of the pose). With the pose fixed the bone rotations do
// not depend on s and the bone heads are linear in s (joint_basis), so every posed vertex
// v_i(s) = sum_j w_j (M_j (m_i + B_i s - t_j(s)) + p_j(s)) is affine in s: the surface residuals
// are exactly linear, the contour residuals only through the projection pi. Their Jacobian
// d v_i / d s is Skinner::VertexJacobians' shape block (it includes the joints moving with s).
// The frame's J^T J, J^T r and r^T r (S x S, S, scalar) at s0 go into the ShapeAccumulator in
// absolute form (Eq. 12-14; a per-frame weighted mean, gamma = 1 offline, < 1 online), and
// Solve() minimises the accumulated quadratic plus gamma3 R(s) (Eq. 9, R = Eq. 15 or 16) with
// ShapeSolver, warm-started from the current shape.
//
// Pose elimination (pose_damping > 0, not in the paper): the frame is linearised in the pose too,
// and the best pose correction for each shape is eliminated before accumulation, so that a pose
// tracked with a wrong shape does not hold the shape where it was (see ModelerOptions).
//
// Frames: the skinner poses vertices in the CAMERA frame (pipeline/tracker.h: camera_from_model
// is the identity), so the surface points and normals and the contour pixels are compared with
// its posed vertices directly.
//
// Cost: no allocation per AddFrame once the largest frame has been seen; the residual rows are
// built in fixed-size chunks in parallel and summed in a fixed order (deterministic).

#include <array>
#include <span>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "core/camera.h"
#include "energy/contour_term.h"
#include "energy/surface_term.h"
#include "model/body_model.h"
#include "model/skinning.h"
#include "solve/normal_equations.h"
#include "solve/shape_accumulator.h"
#include "solve/shape_solver.h"

namespace bodies {

struct ModelerOptions {
  // gamma1 of Eq. 9 on the point-to-plane residuals (metres): the reference weight, as
  // SurfaceTermOptions::weight.
  double surface_weight = 1.0;
  // gamma2 of Eq. 9 per squared pixel of contour residual, as ContourTermOptions::weight: one
  // pixel at 2.5 m is 2.5 / 570 m = 4.4 mm, and (2.5 / 570)^2 = 1.9e-5 makes it cost what 4.4 mm
  // of point-to-plane error costs.
  double contour_weight = 1.9e-5;
  // The depth contour's targets are moved this many pixels inwards, against their outward
  // normal, before the shape is fitted to them (a sensor whose edges bleed outwards). The girths
  // are very sensitive to it: on the 16 MakeHuman macro+measure turns (issue 6 set, landmarks),
  // 0.35 px moved chest / waist / hips / thigh / upper arm by -2.8 / -4.0 / -3.8 / -2.4 / -2.1 cm
  // (from +0.2 / +0.9 / +1.5 / +1.0 / +1.2 to -2.6 / -3.1 / -2.3 / -1.3 / -0.9), so it is off by
  // default rather than tuned to the simulator.
  double contour_offset_px = 0.0;
  // The frame's pose is not held exactly: each frame's constraints are linearised in the pose
  // AND the shape, and the pose correction is eliminated (Schur complement) with a damping of
  // pose_damping per squared metre / radian, so that the frame says what shape fits it best once
  // the pose may adjust too. Holding the pose the tracker found with the current shape (the
  // paper's alternation; pose_damping <= 0) keeps a body too thin or too short where it started:
  // the tracker moves a thin body forward until its front meets the data, and at that pose
  // the thin shape fits. 0.01 makes a metre of root motion cost what one correspondence 10 cm
  // off costs: the data decide every pose parameter they see, the damping only those they miss.
  // 1.0 still left poses tracked with a wrong shape holding it: bench/shape_bias tracking
  // MakeHuman subject 12 (seq 1, depth only) with its own fitted shape gave hips / thigh
  // -1.21 / -1.06 cm with 1.0, -0.87 / -0.78 with 0.1, -0.52 / -0.59 with 0.01 (-0.46 / -0.54
  // with 0.001); at the true shape's poses 0.01 is also the better (-0.24 / -0.40 -> +0.14 /
  // -0.07). On the 16 turns of scripts/eval_shape.sh (landmarks) 1.0 -> 0.01 moved the mean
  // |error| chest / waist / hips / thigh / upper arm from 0.65 / 0.62 / 0.36 / 0.46 / 0.32 to
  // 0.37 / 0.37 / 0.49 / 0.19 / 0.46 cm, the repeatability from 0.44 to 0.25 cm; on 4 held-out
  // sequences (FIRST_SUBJECT=21) chest 0.57 -> 0.26, upper arm 0.43 -> 0.61, repeatability 0.36
  // -> 0.18 cm. The girths come out larger: hips and upper arm lose what chest gains.
  double pose_damping = 0.01;
  // Per-part balance of each frame's data (not in the paper). The trunk has several times the
  // correspondences of an arm, so a blendshape that moves the whole body (weight, gender) is
  // decided by the trunk's data and the arm follows wherever the trunk's fit puts it. With
  // part_balance = b > 0 the rows of each BodyPart are weighted (n_max / n_part)^b, n_part the
  // part's summed correspondence weight in the frame (surface and contour rows apart) and n_max
  // that of the part with the most, at most max_part_boost: b = 1 gives every part seen the say
  // of the largest, 0 weighs every correspondence alike (the paper).
  // On the 16 MakeHuman turns of scripts/eval_shape.sh, 0 -> 0.5 moved the mean |error| of
  // hips / thigh from 0.46 / 0.17 to 0.37 / 0.13 cm (the others within 0.03, the repeatability
  // 0.267 -> 0.250); on 4 held-out sequences (FIRST_SUBJECT=21) waist / hips / upper arm from
  // 0.45 / 0.34 / 0.61 to 0.39 / 0.28 / 0.56 cm. 1 was no better than 0.5 (hips 0.37, thigh 0.16).
  double part_balance = 0.5;
  double max_part_boost = 4.0;
  // Vertices nearer the camera than this (metres) are not projected: zero contour residual and
  // row, as in ContourTerm.
  double min_depth_m = 0.05;
  // gamma of Eq. 12-14 (ShapeAccumulatorOptions: 0.9, online, by default; 1 = offline).
  ShapeAccumulatorOptions accumulation;
  // Regularization (Eq. 15 L2 / Eq. 16 L1), method and gamma3 of Eq. 9 (ShapeSolverOptions: L1,
  // projected SOR with active set, gamma3 = 0 by default). gamma3 is relative to the per-frame
  // mean energy of one frame's correspondences (a few thousand squared residuals).
  ShapeSolverOptions solver;

  // InputError (naming "ModelerOptions", or the nested options' names) for a value out of range.
  void Check() const;
};

class Modeler {
 public:
  // The model must outlive the Modeler. Starts at the mean shape (all weights 0), no frames.
  explicit Modeler(const BodyModel& model, const ModelerOptions& options = {});

  // Linearises the frame's modelling energy at the skinner's shape and pose (the frame's tracked
  // pose; the skinner must be of a model with this model's vertices and blendshapes) and
  // accumulates it (Eq. 10-14). Correspondences with weight 0 add nothing; vertex indices must be
  // valid (BODIES_CHECK). Returns false, and changes nothing, for a frame with a non-finite
  // point, normal, pixel or weight, a negative weight, a non-finite skinner pose or shape, or no
  // correspondence of positive weight: the caller reports the frame as not used for the shape.
  // Throws InputError for an unusable camera.
  bool AddFrame(const Skinner& skinner, std::span<const SurfaceCorrespondence> surface,
                std::span<const ContourCorrespondence> contour, const PinholeCamera& camera);

  // Minimises the accumulated energy plus gamma3 R(s) (Eq. 15 / 16) from the current shape and
  // returns the new shape. When the solve fails (see solve_summary()) the shape is left as it
  // was; without any accumulated frame nothing is solved and the shape is returned unchanged.
  const Eigen::VectorXd& Solve();

  // Current shape weights (S): the last solve's result, or the start.
  const Eigen::VectorXd& shape() const { return shape_; }
  // Minimises the mean over EVERY frame since Reset() (gamma = 1, each frame as linearised
  // where it was added) plus gamma3 R(s), from the current shape, and makes it the current
  // shape. Online (gamma < 1) Solve() follows the last ~1 / (1 - gamma) frames, so the shape a
  // whole sequence supports is this one; with gamma = 1 it is Solve().
  const Eigen::VectorXd& SolveOverAllFrames();

  // Replaces the current shape (a start other than the mean; size S). Keeps the frames.
  void SetShape(const Eigen::VectorXd& shape);
  // Forgets every accumulated frame (a new pass or sequence); keeps the shape as the next warm
  // start, and the buffers.
  void Reset();

  int num_frames() const { return accumulator_.num_frames(); }
  // The accumulated (A, r, c) of Eq. 12-14, E(s) = s^T A s - 2 s^T r + c.
  const ShapeQuadratic& quadratic() const { return accumulator_.quadratic(); }
  // The last accepted frame's linearisation at its skinner's shape s0, in the NormalEquations
  // convention (residuals r0 + J ds): JtJ = J^T J, Jtr = J^T r0, cost = r0^T r0, with J and r0
  // the weighted residuals of all its correspondences (gamma1 and gamma2 included); with
  // pose_damping > 0, the system left over s once the pose correction is eliminated.
  const NormalEquations& last_frame() const { return frame_; }
  // Summary of the last Solve() that ran.
  const ShapeSolverSummary& solve_summary() const { return summary_; }
  const ModelerOptions& options() const { return options_; }

 private:
  // Buffers of one chunk of kChunkRows correspondence rows: posed vertices, their shape
  // Jacobians, the weighted residual rows and their normal equations.
  struct Chunk {
    Eigen::VectorXd positions;
    JacobianMatrix d_pose;
    JacobianMatrix d_shape;
    Eigen::VectorXd residuals;
    RowMajorMatrixXd jacobian;
    NormalEquations equations;
  };
  using PartWeights = std::array<double, kNumBodyParts>;
  int PartIndex(int vertex) const { return static_cast<int>(vertex_part_[vertex]); }
  // The part_balance multiplier of each BodyPart's rows, from the matches' summed weights.
  template <typename Correspondence>
  PartWeights PartBoosts(std::span<const Correspondence> matches) const;
  // Copies the usable correspondences into the row arrays below; false for a frame to reject.
  bool GatherRows(std::span<const SurfaceCorrespondence> surface,
                  std::span<const ContourCorrespondence> contour);
  // Linearises rows [kChunkRows c, kChunkRows (c + 1)) into chunks_[c].
  void LinearizeChunk(const Skinner& skinner, std::size_t c);

  const BodyModel& model_;
  ModelerOptions options_;
  ShapeAccumulator accumulator_;
  // gamma = 1 over the same frames (SolveOverAllFrames); unused when accumulator_ has gamma = 1.
  ShapeAccumulator all_frames_;
  ShapeSolver solver_;
  ShapeSolverSummary summary_;
  Eigen::VectorXd shape_;
  NormalEquations frame_;
  NormalEquations scratch_;  // the frame being added, swapped into frame_ once accepted
  // With pose_damping > 0: the frame's system over [pose, shape] before the pose is eliminated,
  // and the factorisation of its damped pose block.
  NormalEquations joint_;
  Eigen::MatrixXd damped_pose_block_;  // A_pp + mu I
  Eigen::LLT<Eigen::MatrixXd> pose_block_;
  Eigen::MatrixXd pose_solve_;  // (A_pp + mu I)^-1 [A_ps | g_p]

  // Rows of the current frame, structure of arrays: surface rows first, then contour rows, then
  // padding up to a whole number of chunks (vertex 0 with a zero normal: a zero row). Normals are
  // pre-scaled by sqrt(gamma w).
  std::vector<int> vertices_;
  int num_surface_rows_ = 0;
  int num_contour_rows_ = 0;
  std::vector<Eigen::Vector3d> surface_points_;
  std::vector<Eigen::Vector3d> surface_normals_;
  std::vector<Eigen::Vector2d> contour_pixels_;
  std::vector<Eigen::Vector2d> contour_normals_;
  // BodyPartOfVertices, for part_balance.
  std::vector<BodyPart> vertex_part_;
  PinholeCamera camera_;
  std::vector<Chunk> chunks_;
};

}  // namespace bodies
