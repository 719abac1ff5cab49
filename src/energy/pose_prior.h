#pragma once

// Pose prior (§2.5). A PCA model of plausible joint angles b (the pose vector without its 6 root
// entries), trained from motion capture:
//   C = (D - 1 mu)^T (D - 1 mu) / (N - 1) = U Sigma U^T,  M = the first p eigenvectors, sorted by
//   decreasing eigenvalue, p the fewest that explain `variance_fraction` of the trace of C;
//   E_proj = ||(b - mu) - M M^T (b - mu)||^2          Eq. (4), distance to the PCA subspace
//   E_dev  = ||Sigma^-1/2 M^T (b - mu)||^2            Eq. (5), Mahalanobis distance inside it
//   E_prior = lambda5 E_proj + lambda6 E_dev           Eq. (6)
// Without a trained prior, the neutral prior E = ||b||^2 of Eq. (7) keeps the angles near the
// rest pose. We divide C by N - 1 (the paper does not normalise) so that Sigma holds the sample
// variances and E_dev is in units of squared standard deviations, independent of the training
// set's size.
//
// PosePriorTerm's residual layout (PoseTerm over the joint-angle columns 6..P-1 only; the root is
// never penalised): trained, K + p residuals [sqrt(lambda5) (I - M M^T)(b - mu);
// sqrt(lambda6) Sigma^-1/2 M^T (b - mu)]; neutral, K residuals sqrt(lambda) b. The residuals are
// linear in b, so the term adds its constant Gram matrix H directly (J^T J = H, J^T r = H d).

#include <span>
#include <string>
#include <vector>

#include "energy/pose_term.h"

namespace bodies {

struct PosePriorTrainingOptions {
  // Fraction of the training variance the kept modes explain; the paper keeps 12 modes for 91 %.
  double variance_fraction = 0.9;
  // Variance floor (rad^2) of a kept mode, so that Sigma^-1/2 stays finite on degenerate data.
  double min_variance = 1e-8;
  void Check() const;
};

class PosePrior {
 public:
  // poses: full pose vectors (model.pose_size() each, > 6); entries 0..5 (root translation and
  // rotation) are ignored. InputError (naming "pose prior training set") for fewer than two
  // poses, unequal sizes or non-finite values.
  static PosePrior Train(std::span<const Eigen::VectorXd> poses,
                         const PosePriorTrainingOptions& options = {});

  // JSON {"format": "bodies-pose-prior/1", "dimension": K, "modes": [[K values] x p],
  // "variances": [p], "mean": [K], "explained_fraction": f, "training_poses": N,
  // "bone_names": [...]}; written atomically. Load throws InputError naming the file for a missing
  // file, bad JSON, wrong sizes, non-finite numbers, non-positive variances or modes that are not
  // orthonormal.
  void Save(const std::string& path) const;
  static PosePrior Load(const std::string& path);

  int dimension() const { return static_cast<int>(mean_.size()); }       // K = P - 6
  int num_modes() const { return static_cast<int>(variances_.size()); }  // p
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::MatrixXd& modes() const { return modes_; }          // K x p, orthonormal columns
  const Eigen::VectorXd& variances() const { return variances_; }  // p, decreasing
  double explained_fraction() const { return explained_fraction_; }
  int training_poses() const { return training_poses_; }
  // Where it came from, for error messages: the file it was loaded from, or "trained".
  const std::string& source() const { return source_; }
  // Optional: the tracked bones the angles belong to (model.tracked_bones' names), so a prior
  // trained for one rig is not used with another. Empty when unknown.
  std::vector<std::string> bone_names;

  // Eq. (4) and Eq. (5) at joint angles b (size K).
  double ProjectionEnergy(const Eigen::VectorXd& angles) const;
  double DeviationEnergy(const Eigen::VectorXd& angles) const;

 private:
  Eigen::VectorXd mean_;
  Eigen::MatrixXd modes_;
  Eigen::VectorXd variances_;
  double explained_fraction_ = 0;
  int training_poses_ = 0;
  std::string source_ = "trained";
};

struct PosePriorTermOptions {
  // lambda5, lambda6 of Eq. (6), per rad^2 and per squared standard deviation. Starting values
  // against the surface term (weight 1, m^2): 1 rad off the PCA subspace costs like ~400 surface
  // residuals of 5 mm; a pose 3 standard deviations out along one mode like ~40 of them.
  double projection_weight = 1e-2;
  double deviation_weight = 1e-3;
  // lambda of the neutral prior, Eq. (7), per rad^2 (used when no trained prior is given). On the
  // simulated 360-degree turn without landmarks, 1e-3 let the arm hidden behind the torso in the
  // side views drift away (mean joint error 225 mm over 150 frames), 1e-2 held it (16 mm), 3e-2
  // held the visible limbs back from their motion (55 mm).
  double neutral_weight = 1e-2;
  void Check() const;
};

class PosePriorTerm final : public PoseTerm {
 public:
  // prior: trained PCA prior (Eq. 4-6), or null for the neutral prior (Eq. 7); not owned, must
  // outlive the term. InputError (naming prior->source()) when its dimension is not
  // model.pose_size() - 6, or its bone names differ from the model's tracked bones.
  PosePriorTerm(const BodyModel& model, const PosePrior* prior,
                const PosePriorTermOptions& options = {});

  bool trained() const { return trained_; }
  // The constant Gram matrix H of the residuals above (K x K).
  const Eigen::MatrixXd& hessian() const { return hessian_; }

  std::string_view name() const override { return "pose_prior"; }
  bool active() const override { return active_; }
  double Cost(const Skinner& skinner) override;
  void Linearize(const Skinner& skinner, NormalEquations& equations) override;

 private:
  // d = b - mu (trained) or b (neutral), into offset_.
  void UpdateOffset(const Skinner& skinner);

  bool trained_ = false;
  bool active_ = false;   // some weight is positive
  Eigen::VectorXd mean_;  // mu, or zeros for the neutral prior
  Eigen::MatrixXd hessian_;
  Eigen::VectorXd offset_;
};

}  // namespace bodies
