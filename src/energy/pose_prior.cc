#include "energy/pose_prior.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_file.h"

namespace bodies {
namespace {

constexpr const char* kFormat = "bodies-pose-prior/1";
constexpr const char* kTrainingSet = "pose prior training set";
// Entries of the pose vector before the joint angles: root translation and rotation.
constexpr int kRootSize = 6;
// Loaded modes must be orthonormal to this tolerance (JSON keeps 17 significant digits, so a
// saved prior is orthonormal to ~1e-15; anything beyond 1e-6 was edited or corrupted).
constexpr double kOrthonormalTolerance = 1e-6;

std::vector<double> ToVector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

// Reads a finite number array of the expected size from json[key].
Eigen::VectorXd ReadArray(const nlohmann::json& json, const char* key, int size,
                          const std::string& path) {
  if (!json.contains(key) || !json[key].is_array())
    ThrowInputError(path, std::string("missing array \"") + key + "\"");
  const nlohmann::json& array = json[key];
  if (static_cast<int>(array.size()) != size) {
    ThrowInputError(path, std::string("\"") + key + "\" has " + std::to_string(array.size()) +
                              " values, expected " + std::to_string(size));
  }
  Eigen::VectorXd out(size);
  for (int i = 0; i < size; ++i) {
    if (!array[i].is_number() || !std::isfinite(array[i].get<double>())) {
      ThrowInputError(
          path, std::string("\"") + key + "\"[" + std::to_string(i) + "] is not a finite number");
    }
    out[i] = array[i].get<double>();
  }
  return out;
}

int ReadPositiveInt(const nlohmann::json& json, const char* key, const std::string& path) {
  if (!json.contains(key) || !json[key].is_number_integer() || json[key].get<long>() <= 0) {
    ThrowInputError(path, std::string("\"") + key + "\" must be a positive integer");
  }
  return json[key].get<int>();
}

}  // namespace

void PosePriorTrainingOptions::Check() const {
  if (!(variance_fraction > 0 && variance_fraction <= 1 && min_variance > 0 &&
        std::isfinite(min_variance))) {
    ThrowInputError("PosePriorTrainingOptions",
                    "need variance_fraction in (0, 1] and min_variance > 0");
  }
}

void PosePriorTermOptions::Check() const {
  const bool ok = std::isfinite(projection_weight) && projection_weight >= 0 &&
                  std::isfinite(deviation_weight) && deviation_weight >= 0 &&
                  std::isfinite(neutral_weight) && neutral_weight >= 0;
  if (!ok) ThrowInputError("PosePriorTermOptions", "weights must be finite and >= 0");
}

PosePrior PosePrior::Train(std::span<const Eigen::VectorXd> poses,
                           const PosePriorTrainingOptions& options) {
  options.Check();
  if (poses.size() < 2) ThrowInputError(kTrainingSet, "needs at least two poses");
  const Eigen::Index pose_size = poses[0].size();
  if (pose_size <= kRootSize) ThrowInputError(kTrainingSet, "poses have no joint angles");
  const int k = static_cast<int>(pose_size - kRootSize);
  const int n = static_cast<int>(poses.size());
  // D: one row of joint angles per training pose (§2.5).
  Eigen::MatrixXd data(n, k);
  for (int i = 0; i < n; ++i) {
    if (poses[i].size() != pose_size) {
      ThrowInputError(kTrainingSet, "pose " + std::to_string(i) + " has " +
                                        std::to_string(poses[i].size()) + " values, expected " +
                                        std::to_string(pose_size));
    }
    if (!poses[i].allFinite())
      ThrowInputError(kTrainingSet, "pose " + std::to_string(i) + " is not finite");
    data.row(i) = poses[i].tail(k).transpose();
  }
  PosePrior prior;
  prior.mean_ = data.colwise().mean().transpose();
  data.rowwise() -= prior.mean_.transpose();
  const Eigen::MatrixXd covariance = data.transpose() * data / (n - 1);
  // Eigen sorts eigenvalues in increasing order; the modes are taken from the top.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  const Eigen::VectorXd values = eigen.eigenvalues().cwiseMax(0.0);
  const double total = values.sum();
  int p = 0;
  double explained = 0;
  while (p < k && (p == 0 || explained < options.variance_fraction * total)) {
    explained += values[k - 1 - p];
    ++p;
  }
  prior.modes_.resize(k, p);
  prior.variances_.resize(p);
  for (int m = 0; m < p; ++m) {
    prior.modes_.col(m) = eigen.eigenvectors().col(k - 1 - m);
    prior.variances_[m] = std::max(values[k - 1 - m], options.min_variance);
  }
  prior.explained_fraction_ = total > 0 ? explained / total : 1.0;
  prior.training_poses_ = n;
  return prior;
}

double PosePrior::ProjectionEnergy(const Eigen::VectorXd& angles) const {
  BODIES_CHECK(angles.size() == dimension(), "joint angle vector size");
  const Eigen::VectorXd d = angles - mean_;
  return (d - modes_ * (modes_.transpose() * d)).squaredNorm();
}

double PosePrior::DeviationEnergy(const Eigen::VectorXd& angles) const {
  BODIES_CHECK(angles.size() == dimension(), "joint angle vector size");
  const Eigen::VectorXd coefficients = modes_.transpose() * (angles - mean_);
  return coefficients.cwiseAbs2().cwiseQuotient(variances_).sum();
}

void PosePrior::Save(const std::string& path) const {
  nlohmann::json json;
  json["format"] = kFormat;
  json["dimension"] = dimension();
  json["explained_fraction"] = explained_fraction_;
  json["training_poses"] = training_poses_;
  json["mean"] = ToVector(mean_);
  json["variances"] = ToVector(variances_);
  nlohmann::json modes = nlohmann::json::array();
  for (int m = 0; m < num_modes(); ++m) modes.push_back(ToVector(modes_.col(m)));
  json["modes"] = modes;
  json["bone_names"] = bone_names;
  WriteFileAtomically(path, json.dump(1) + "\n");
}

PosePrior PosePrior::Load(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path, "pose prior file");
  if (!json.is_object() || !json.contains("format") || json["format"] != kFormat) {
    ThrowInputError(path,
                    std::string("not a pose prior (expected \"format\": \"") + kFormat + "\")");
  }
  const int k = ReadPositiveInt(json, "dimension", path);
  PosePrior prior;
  prior.source_ = path;
  prior.mean_ = ReadArray(json, "mean", k, path);
  if (!json.contains("variances") || !json["variances"].is_array() || json["variances"].empty() ||
      static_cast<int>(json["variances"].size()) > k) {
    ThrowInputError(path, "\"variances\" must hold 1 to dimension values");
  }
  const int p = static_cast<int>(json["variances"].size());
  prior.variances_ = ReadArray(json, "variances", p, path);
  if (prior.variances_.minCoeff() <= 0) ThrowInputError(path, "\"variances\" must be > 0");
  if (!json.contains("modes") || !json["modes"].is_array() ||
      static_cast<int>(json["modes"].size()) != p) {
    ThrowInputError(path, "\"modes\" must hold one array per variance");
  }
  prior.modes_.resize(k, p);
  for (int m = 0; m < p; ++m) {
    nlohmann::json holder;
    holder["mode"] = json["modes"][m];
    prior.modes_.col(m) = ReadArray(holder, "mode", k, path + " mode " + std::to_string(m));
  }
  const double orthonormality =
      (prior.modes_.transpose() * prior.modes_ - Eigen::MatrixXd::Identity(p, p))
          .cwiseAbs()
          .maxCoeff();
  if (orthonormality > kOrthonormalTolerance)
    ThrowInputError(path, "\"modes\" are not orthonormal");
  if (json.contains("explained_fraction") && json["explained_fraction"].is_number()) {
    prior.explained_fraction_ = json["explained_fraction"].get<double>();
  }
  if (json.contains("training_poses") && json["training_poses"].is_number_integer()) {
    prior.training_poses_ = json["training_poses"].get<int>();
  }
  if (json.contains("bone_names")) {
    if (!json["bone_names"].is_array())
      ThrowInputError(path, "\"bone_names\" must be an array of strings");
    for (const auto& name : json["bone_names"]) {
      if (!name.is_string()) ThrowInputError(path, "\"bone_names\" must be an array of strings");
      prior.bone_names.push_back(name.get<std::string>());
    }
  }
  return prior;
}

PosePriorTerm::PosePriorTerm(const BodyModel& model, const PosePrior* prior,
                             const PosePriorTermOptions& options) {
  options.Check();
  const int k = model.pose_size() - kRootSize;
  trained_ = prior != nullptr;
  if (prior == nullptr) {
    // Eq. (7): H = lambda I around b = 0.
    mean_ = Eigen::VectorXd::Zero(k);
    hessian_ = options.neutral_weight * Eigen::MatrixXd::Identity(k, k);
  } else {
    if (prior->dimension() != k) {
      ThrowInputError(prior->source(), "pose prior has " + std::to_string(prior->dimension()) +
                                           " joint angles, the model " + std::to_string(k));
    }
    if (!prior->bone_names.empty()) {
      bool same = prior->bone_names.size() == model.tracked_bones.size();
      for (std::size_t m = 0; same && m < model.tracked_bones.size(); ++m) {
        same = prior->bone_names[m] == model.skeleton.bone_names[model.tracked_bones[m]];
      }
      if (!same) ThrowInputError(prior->source(), "pose prior was trained for other tracked bones");
    }
    mean_ = prior->mean();
    const Eigen::MatrixXd& m = prior->modes();
    // Gram matrices of Eq. (4) and (5): (I - M M^T)^T (I - M M^T) = I - M M^T (M orthonormal),
    // and (Sigma^-1/2 M^T)^T (Sigma^-1/2 M^T) = M Sigma^-1 M^T.
    hessian_ = options.projection_weight * (Eigen::MatrixXd::Identity(k, k) - m * m.transpose()) +
               options.deviation_weight *
                   (m * prior->variances().cwiseInverse().asDiagonal() * m.transpose());
  }
  active_ = hessian_.size() > 0 && hessian_.cwiseAbs().maxCoeff() > 0;
  offset_.resize(k);
}

void PosePriorTerm::UpdateOffset(const Skinner& skinner) {
  offset_ = skinner.pose().tail(offset_.size()) - mean_;
}

double PosePriorTerm::Cost(const Skinner& skinner) {
  UpdateOffset(skinner);
  double cost = 0;
  for (Eigen::Index j = 0; j < offset_.size(); ++j)
    cost += offset_[j] * hessian_.col(j).dot(offset_);
  return cost;
}

void PosePriorTerm::Linearize(const Skinner& skinner, NormalEquations& equations) {
  UpdateOffset(skinner);
  equations.AddQuadraticToBlock(kRootSize, hessian_, offset_, 1.0);
}

}  // namespace bodies
