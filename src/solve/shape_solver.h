#pragma once

// The shape solvers of the modelling stage (paper §2.7, Eq. 9, 15, 16): minimise
//   F(s) = E(s) + gamma3 R(s),   E(s) = s^T A s - 2 s^T r + c   (ShapeQuadratic, accumulated
// over frames by ShapeAccumulator), R(s) = ||s||_2^2 (Eq. 15) or ||s||_1 (Eq. 16),
// with every blendshape weight s_k in [0, 1] (DESIGN.md; Eq. 15 may also be solved unbounded).
//
// On the feasible set s_k >= 0, so ||s||_1 = sum_k s_k: the L1 problem restricted to [0, 1]^S
// is a smooth convex quadratic program, F(s) = s^T A s - 2 s^T (r - gamma3 / 2 1) + c, with no
// kink inside the box. The regularizer is a constant pull of gamma3 / 2 on every r_k, and the
// sparsity of Eq. 16 comes entirely from weights being pushed onto the bound 0 (where the kink
// of |s_k| sits). Two consequences: (1) every box-constrained method solves it exactly, not only
// the L1-specific ones; (2) unlike L2 it does not shrink weights towards 0 in proportion to their
// size: a weight that stays positive is moved by a fixed amount, so large weights keep their
// meaning (the compact "tags" of paper Fig. 11).
//
// Methods:
//  - kGaussNewton (L2 only): one LDLT solve of (A + gamma3 I) s = r, unbounded; exact, the
//    paper's "Gauss-Newton, no damping necessary". Clamping its result to [0, 1] would NOT give
//    the bounded optimum, so it is offered only as the unbounded solve.
//  - kProjectedSor (L2 or L1, bounded): projected Gauss-Seidel with successive over-relaxation
//    (Cryer 1971, "The solution of a quadratic programming problem using systematic
//    overrelaxation"), the paper's L1 method [its ref. 16]. Coordinate k's exact 1-D minimiser of
//    F on [0, 1] is a soft-threshold of its right-hand side followed by clipping; the relaxed
//    update is s_k <- clip((1 - omega) s_k + omega t_k, 0, 1) with t_k the unclipped 1-D
//    minimiser (equal to the soft-threshold where that is positive). For a positive-definite
//    Q = A + (L2 ? gamma3 : 0) I it converges to the bounded optimum for every omega in (0, 2).
//    Over-relaxation pays where blendshapes overlap their neighbours (a banded, Laplacian-like
//    Q); where they all share one dominant common component (Q nearly rank one plus a small
//    diagonal) omega = 1 is faster (shape_solver_test shows both). Either way SOR alone needs
//    thousands of sweeps on ill-conditioned problems, so by default a primal active-set method
//    started from SOR's iterate finishes the solve exactly (active_set_interval).
//  - kReweightedGaussNewton (L1 only): iteratively reweighted least squares (the paper's
//    alternative [its ref. 17]): |s_k| is majorised at the previous iterate s'_k by
//    s_k^2 / (2 max(|s'_k|, eps)) + const, the resulting L2 problem is solved by LDLT and the
//    result clipped to [0, 1]; weights that reach 1 are held there (and released when the
//    gradient pulls them back) so that the others are solved with them fixed. A weight that
//    reaches 0 stays there (its weight 1 / eps freezes it), so it starts from the centre of the
//    box, never from a warm start; weights driven to 0 end near eps, not exactly at 0.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>
#include <vector>

#include "solve/shape_accumulator.h"

namespace bodies {

enum class ShapeRegularization {
  kL2,  // Eq. 15, gamma3 ||s||_2^2
  kL1,  // Eq. 16, gamma3 ||s||_1
};

enum class ShapeSolverMethod {
  kGaussNewton,            // L2, unbounded
  kProjectedSor,           // L2 or L1, s in [0, 1]
  kReweightedGaussNewton,  // L1, s clipped to [0, 1]
};

struct ShapeSolverOptions {
  ShapeRegularization regularization = ShapeRegularization::kL1;
  ShapeSolverMethod method = ShapeSolverMethod::kProjectedSor;
  // gamma3 of Eq. 9, >= 0. Relative to E, which ShapeAccumulator keeps as a per-frame mean, so
  // it does not depend on the sequence length. 0 gives plain (bounded) least squares; the
  // Modeler sets it with the other energy weights of Eq. 9.
  double regularization_weight = 0;
  // omega of SOR, in (0, 2); 1 is plain projected Gauss-Seidel. Blendshapes are far from
  // orthogonal (MakeHuman's targets overlap strongly). Alone, SOR at 1.6 needed 4x fewer sweeps
  // than 1 where blendshapes overlap their neighbours, but 3.5x more where one common component
  // dominates (shape_solver_test). With the active-set step below it hardly matters.
  double relaxation = 1.6;
  // Converged when the largest change of a weight in one sweep (SOR) or one reweighting (IRLS)
  // is at most this. Weights are in [0, 1]; 1e-9 is far below what moves a vertex (a weight
  // of 1 moves a MakeHuman vertex by centimetres at most).
  double tolerance = 1e-9;
  // SOR sweeps before giving up (S^2 multiply-adds each: well under 1 us for S = 30).
  int max_sweeps = 10000;
  // Every this many SOR sweeps, run a primal active-set method from SOR's iterate (its weights
  // at 0 or 1 held there, the others from a Cholesky solve of their block; a weight is held when
  // it reaches a bound, released when the gradient pulls it inside) and stop when it reaches the
  // optimality conditions (KKT) within `tolerance`; otherwise SOR goes on from the improved
  // point. Plain SOR needs thousands of sweeps on ill-conditioned problems (condition 1e4); with
  // this step every test and benchmark problem (S = 8 to 30) ended at the first try, and the
  // interval (1 to 10) changed the time per solve by under 15 %. 0: plain SOR, the paper's
  // method.
  int active_set_interval = 5;
  // Reweighted LDLT solves of IRLS before giving up.
  int max_reweightings = 200;
  // eps of the IRLS weights 1 / max(|s_k|, eps): the smallest weight value treated as non-zero.
  double reweighting_floor = 1e-8;

  // InputError (naming "ShapeSolverOptions") for a value out of range or a method that does not
  // solve the chosen regularization.
  void Check() const;
};

enum class ShapeTermination {
  kConverged,            // the tolerance was met (or the exact solve succeeded)
  kMaxIterations,        // not converged; s holds the last (feasible, finite) iterate
  kNonFiniteInput,       // the quadratic or the start had a non-finite entry; s not changed
  kNonFiniteSolution,    // an iterate became non-finite; s restored to the start
  kLinearSolverFailure,  // the (regularized) system was singular or indefinite; s not changed
};

const char* ToString(ShapeTermination termination);

struct ShapeSolverSummary {
  ShapeRegularization regularization = ShapeRegularization::kL1;  // what was solved
  ShapeSolverMethod method = ShapeSolverMethod::kProjectedSor;    // and how
  ShapeTermination termination = ShapeTermination::kMaxIterations;
  int iterations = 0;            // SOR sweeps, IRLS reweightings, or 1 for Gauss-Newton
  double initial_objective = 0;  // F at the (projected) start
  double final_objective = 0;    // F at the returned s
  int num_at_lower_bound = 0;    // weights exactly 0 on return
  int num_at_upper_bound = 0;    // weights exactly 1 on return

  // Converged or out of iterations with a finite objective.
  bool IsSolutionUsable() const;
  // One line: "shape L1 SOR: converged after 42 iterations, F 1.2e-01 -> 3.4e-03, 5 at 0, 1 at 1".
  std::string BriefReport() const;
};

// Holds the buffers of a solve so that the online Modeler, solving after every frame, allocates
// nothing once the size is known.
class ShapeSolver {
 public:
  explicit ShapeSolver(const ShapeSolverOptions& options = {});

  const ShapeSolverOptions& options() const { return options_; }

  // F(s) = E(s) + gamma3 R(s) for the configured regularization (R evaluated as written, also
  // outside the box).
  double Objective(const ShapeQuadratic& energy, const Eigen::Ref<const Eigen::VectorXd>& s) const;

  // Minimises F from s (size S: a warm start, e.g. the previous frame's shape, projected to the
  // box first by the bounded methods; size 0: start at 0). On return s holds the solution, or
  // the start where the termination says so.
  ShapeSolverSummary Solve(const ShapeQuadratic& energy, Eigen::VectorXd& s);

 private:
  void SolveGaussNewton(const ShapeQuadratic& energy, Eigen::VectorXd& s,
                        ShapeSolverSummary& summary);
  void SolveProjectedSor(const ShapeQuadratic& energy, Eigen::VectorXd& s,
                         ShapeSolverSummary& summary);
  void SolveReweighted(const ShapeQuadratic& energy, Eigen::VectorXd& s,
                       ShapeSolverSummary& summary);
  // Factorizes system_ into ldlt_; false when it is not numerically positive definite.
  bool Factorize();
  // Primal active-set iterations on s^T Q s - 2 s^T q (system_, rhs_) over the box from s, whose
  // weights on a bound start held there. candidate_: a feasible point with F no higher than at
  // s; true when it is optimal (KKT) within tolerance.
  bool SolveOnActiveSet(const Eigen::VectorXd& s);

  ShapeSolverOptions options_;
  Eigen::MatrixXd system_;  // Q = A + diagonal regularization
  Eigen::VectorXd rhs_;     // q
  Eigen::VectorXd start_;
  Eigen::VectorXd previous_;
  Eigen::VectorXd candidate_;
  std::vector<int> free_;        // indices of the weights not held on a bound
  std::vector<char> is_free_;    // per weight: not held on a bound
  Eigen::MatrixXd free_system_;  // Q on them (top-left block used)
  Eigen::VectorXd free_rhs_;
  std::vector<bool> held_;  // IRLS: weights held at the upper bound
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

}  // namespace bodies
