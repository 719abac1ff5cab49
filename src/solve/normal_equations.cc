#include "solve/normal_equations.h"

#include <cmath>
#include <vector>

#include "core/error.h"

namespace bodies {
namespace {

// Copies the lower triangle of a symmetric matrix into its upper triangle.
void MirrorLowerToUpper(Eigen::MatrixXd& m) {
  const Eigen::Index n = m.rows();
  for (Eigen::Index col = 1; col < n; ++col) {
    for (Eigen::Index row = 0; row < col; ++row) m(row, col) = m(col, row);
  }
}

}  // namespace

void NormalEquations::Reset(int num_parameters) {
  BODIES_CHECK(num_parameters >= 0, "negative parameter count");
  if (Jtr.size() != num_parameters) {
    JtJ.resize(num_parameters, num_parameters);
    Jtr.resize(num_parameters);
  }
  JtJ.setZero();
  Jtr.setZero();
  cost = 0;
}

void NormalEquations::AddResiduals(const Eigen::Ref<const Eigen::VectorXd>& r,
                                   const Eigen::Ref<const RowMajorMatrixXd>& jacobian,
                                   double weight) {
  BODIES_CHECK(jacobian.rows() == r.size() && jacobian.cols() == size(), "residual block size");
  if (r.size() == 0 || weight == 0) return;
  JtJ.selfadjointView<Eigen::Lower>().rankUpdate(jacobian.transpose(), weight);
  MirrorLowerToUpper(JtJ);
  Jtr.noalias() += weight * (jacobian.transpose() * r);
  cost += weight * r.squaredNorm();
}

void NormalEquations::AddSparseResiduals(const Eigen::Ref<const Eigen::VectorXd>& r,
                                         const Eigen::Ref<const RowMajorMatrixXd>& jacobian,
                                         double weight) {
  BODIES_CHECK(jacobian.rows() == r.size() && jacobian.cols() == size(), "residual block size");
  if (r.size() == 0 || weight == 0) return;
  const int p = size();
  // Indices and values of one row's non-zeros; P is small (a pose), so the stack would do, but a
  // thread_local buffer keeps the size dynamic without allocating per call.
  thread_local std::vector<int> columns;
  thread_local std::vector<double> values;
  columns.resize(p);
  values.resize(p);
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    const double* row = jacobian.data() + i * jacobian.outerStride();
    int nonzero = 0;
    for (int c = 0; c < p; ++c) {
      if (row[c] != 0) {
        columns[nonzero] = c;
        values[nonzero] = row[c];
        ++nonzero;
      }
    }
    const double wr = weight * r[i];
    for (int a = 0; a < nonzero; ++a) {
      const double wa = weight * values[a];
      double* column = JtJ.data() + static_cast<Eigen::Index>(columns[a]) * p;
      // Lower triangle only: rows columns[b] >= columns[a].
      for (int b = a; b < nonzero; ++b) column[columns[b]] += wa * values[b];
      Jtr[columns[a]] += wr * values[a];
    }
  }
  MirrorLowerToUpper(JtJ);
  cost += weight * r.squaredNorm();
}

void NormalEquations::AddResidualsToBlock(int first, const Eigen::Ref<const Eigen::VectorXd>& r,
                                          const Eigen::Ref<const RowMajorMatrixXd>& jacobian,
                                          double weight) {
  const Eigen::Index n = jacobian.cols();
  BODIES_CHECK(jacobian.rows() == r.size() && first >= 0 && first + n <= size(),
               "residual block size");
  if (r.size() == 0 || weight == 0) return;
  JtJ.block(first, first, n, n).noalias() += weight * (jacobian.transpose() * jacobian);
  Jtr.segment(first, n).noalias() += weight * (jacobian.transpose() * r);
  cost += weight * r.squaredNorm();
}

void NormalEquations::AddQuadraticToBlock(int first,
                                          const Eigen::Ref<const Eigen::MatrixXd>& hessian,
                                          const Eigen::Ref<const Eigen::VectorXd>& d,
                                          double weight) {
  const Eigen::Index n = d.size();
  BODIES_CHECK(hessian.rows() == n && hessian.cols() == n && first >= 0 && first + n <= size(),
               "quadratic block size");
  if (weight == 0) return;
  JtJ.block(first, first, n, n) += weight * hessian;
  // Column by column, so that no temporary H d is allocated; H is symmetric.
  for (Eigen::Index j = 0; j < n; ++j) {
    const double hd = hessian.col(j).dot(d);
    Jtr[first + j] += weight * hd;
    cost += weight * d[j] * hd;
  }
}

void NormalEquations::Add(const NormalEquations& other) {
  BODIES_CHECK(other.size() == size(), "normal equations of different sizes");
  JtJ += other.JtJ;
  Jtr += other.Jtr;
  cost += other.cost;
}

bool NormalEquations::AllFinite() const {
  return std::isfinite(cost) && JtJ.allFinite() && Jtr.allFinite();
}

}  // namespace bodies
