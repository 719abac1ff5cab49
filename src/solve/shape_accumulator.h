#pragma once

// Temporal accumulation of the modelling constraints (paper §2.7, Eq. 12-14).
//
// Every tracked frame t contributes a linearised modelling energy in the blendshape weights s
// (S of them). With the pose and the correspondences of the frame held fixed, the posed vertices
// are linear in the rest vertices m + B s, so the frame's residual is affine in s:
//   e_t(s) = ||J_t s - y_t||^2 = s^T (J_t^T J_t) s - 2 s^T (J_t^T y_t) + y_t^T y_t.
// We accumulate in this absolute form (not in steps ds from the shape each frame was tracked
// with): online, every frame is linearised at a different shape, and steps taken from different
// points cannot be summed, while the absolute quadratics can.
//
// Sign convention (the one of the whole modelling stage): the residual is J s - y, so that
//   E(s) = s^T A s - 2 s^T r + c,   gradient 2 (A s - r),   unconstrained minimiser A s = r,
// with A = sum w_t J_t^T J_t, r = sum w_t J_t^T y_t, c = sum w_t y_t^T y_t. The paper's
// M_lhs and M_rhs are A and r (its b^t is our y^t).
//
// Eq. 12-14 make (A, r, c) the weighted MEAN of the frames' quadratics with weights gamma^(t-k):
//   w_t = gamma w_(t-1) + 1 = sum_k gamma^(t-k),   A_t = sum_k gamma^(t-k) J_k^T J_k / w_t,
// so gamma = 1 is the plain mean over frames (offline) and gamma < 1 forgets old frames (online).
// Being a mean, E does not grow with the number of frames, which keeps the regularizer weight
// gamma3 of Eq. 9 meaningful whatever the sequence length.

#include <Eigen/Core>

#include "solve/normal_equations.h"

namespace bodies {

// A convex quadratic in the blendshape weights: E(s) = s^T A s - 2 s^T r + c.
struct ShapeQuadratic {
  Eigen::MatrixXd A;  // S x S, symmetric positive semi-definite (both triangles filled)
  Eigen::VectorXd r;  // S
  double c = 0;       // E(0); c >= 0 for a sum of squares

  int size() const { return static_cast<int>(r.size()); }
  // s^T A s - 2 s^T r + c for s of size S.
  double Evaluate(const Eigen::Ref<const Eigen::VectorXd>& s) const;
  bool AllFinite() const;
};

struct ShapeAccumulatorOptions {
  // gamma of Eq. 12-14, in (0, 1]. 1: offline, every frame weighs the same. Below 1: online, a
  // frame k steps back weighs gamma^k, so about 1 / (1 - gamma) frames matter (0.9: ~10 frames,
  // a third of a second at 30 fps). Online is the common mode, hence the default.
  double temporal_decay = 0.9;

  // InputError (naming "ShapeAccumulatorOptions") for a value out of range.
  void Check() const;
};

class ShapeAccumulator {
 public:
  ShapeAccumulator(int num_shapes, const ShapeAccumulatorOptions& options = {});

  int num_shapes() const { return quadratic_.size(); }
  int num_frames() const { return num_frames_; }
  // w_t of Eq. 12 (0 before the first frame).
  double temporal_weight() const { return temporal_weight_; }
  // The accumulated (A, r, c); all zero before the first frame.
  const ShapeQuadratic& quadratic() const { return quadratic_; }

  // Adds frame t in absolute form: jtj = J^T J (S x S, symmetric), jty = J^T y (S), yty = y^T y.
  // Eq. 12-14. A frame with a non-finite entry is not accumulated and false is returned (the
  // caller reports the frame as skipped); sizes other than S are a programmer error.
  bool AddFrame(const Eigen::Ref<const Eigen::MatrixXd>& jtj,
                const Eigen::Ref<const Eigen::VectorXd>& jty, double yty);

  // Adds a frame linearised at the shape `shape_at_linearization` in the NormalEquations
  // convention (residual r0 + J ds, cost = r0^T r0, Jtr = J^T r0), by rewriting it in absolute
  // form: y = J s0 - r0, so J^T y = JtJ s0 - Jtr and y^T y = s0^T JtJ s0 - 2 s0^T Jtr + cost.
  bool AddLinearization(const NormalEquations& frame,
                        const Eigen::Ref<const Eigen::VectorXd>& shape_at_linearization);

  // Forgets every frame (a new sequence); keeps the buffers.
  void Reset();

 private:
  ShapeAccumulatorOptions options_;
  ShapeQuadratic quadratic_;
  Eigen::VectorXd jty_buffer_;
  double temporal_weight_ = 0;
  int num_frames_ = 0;
};

}  // namespace bodies
