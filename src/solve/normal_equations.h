#pragma once

// Gauss-Newton normal equations of a weighted least-squares energy E = sum_k w_k ||r_k||^2,
// accumulated term by term (htrack / KISS-ICP style: every energy term adds w J^T J and w J^T r
// into one shared system, paper §2.7 "the linear system ... is computed analytically").

#include <Eigen/Core>

namespace bodies {

// Row-major so that the Jacobian row of one residual is contiguous (the layout Skinner writes).
using RowMajorMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct NormalEquations {
  Eigen::MatrixXd JtJ;  // P x P, symmetric (both triangles are kept filled)
  Eigen::VectorXd Jtr;  // P; the gradient of E is 2 Jtr
  double cost = 0;      // E = sum of weighted squared residuals

  NormalEquations() = default;
  explicit NormalEquations(int num_parameters) { Reset(num_parameters); }

  int size() const { return static_cast<int>(Jtr.size()); }

  // Zeroes the system for P parameters; allocates only when P differs from the current size.
  void Reset(int num_parameters);

  // r: m residuals; jacobian: m x P rows dr/dx over all P parameters; weight >= 0.
  //   JtJ += w J^T J,  Jtr += w J^T r,  cost += w r^T r.
  // Dense symmetric rank-m update (SYRK through Eigen): best for rows without many zeros.
  void AddResiduals(const Eigen::Ref<const Eigen::VectorXd>& r,
                    const Eigen::Ref<const RowMajorMatrixXd>& jacobian, double weight);

  // Same sums, but each row visits only its non-zero entries. A vertex depends only on the root
  // and its bone chain, so ~3/4 of a surface row is exactly zero on a 60-value body pose, and
  // this is ~2x faster than the dense update there (bench/solve_bench, BM_AddResiduals).
  void AddSparseResiduals(const Eigen::Ref<const Eigen::VectorXd>& r,
                          const Eigen::Ref<const RowMajorMatrixXd>& jacobian, double weight);

  // Residuals that depend only on parameters [first, first + jacobian.cols()), e.g. pose priors on
  // the joint angles; jacobian holds only those columns.
  void AddResidualsToBlock(int first, const Eigen::Ref<const Eigen::VectorXd>& r,
                           const Eigen::Ref<const RowMajorMatrixXd>& jacobian, double weight);

  // Linear residuals r = A d on parameters [first, first + d.size()) whose Gram matrix
  // hessian = A^T A was precomputed: JtJ += w H, Jtr += w H d, cost += w d^T H d.
  void AddQuadraticToBlock(int first, const Eigen::Ref<const Eigen::MatrixXd>& hessian,
                           const Eigen::Ref<const Eigen::VectorXd>& d, double weight);

  // Adds another system of the same size (a parallel reduction's join).
  void Add(const NormalEquations& other);

  bool AllFinite() const;
};

}  // namespace bodies
