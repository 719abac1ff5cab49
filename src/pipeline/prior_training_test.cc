#include "pipeline/prior_training.h"

#include <gtest/gtest.h>

#include <Eigen/QR>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/error.h"
#include "model/model_spec.h"
#include "model/primitive_models.h"
#include "sim/bvh_retarget.h"
#include "testing/shared_data.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

// Four short CMU clips of different kinds (walk, jog, jump and balance, jump): 1354 frames at
// 120 Hz, 339 training poses at the default stride of 4.
const char* const kTrainingClips[] = {"02_01.bvh", "02_03.bvh", "02_04.bvh", "13_39.bvh"};
// Held out: another subject's walk.
const char* const kHeldOutClip = "07_01.bvh";

const BodyModel& DefaultModel() {
  static const BodyModel model = LoadModel("default");
  return model;
}

// Links the chosen clips into `folder` (links, not copies: the clips stay outside data), one of
// them in a subfolder to exercise the recursive search.
void LinkClips(const std::string& cmu, const fs::path& folder) {
  fs::create_directories(folder / "more");
  for (const char* name : kTrainingClips) {
    const fs::path target =
        name == std::string("13_39.bvh") ? folder / "more" / name : folder / name;
    fs::create_symlink(fs::path(cmu) / name, target);
  }
}

// The held-out clip's poses, at the training stride.
std::vector<Eigen::VectorXd> HeldOutPoses(const BodyModel& model, const std::string& cmu) {
  PriorTrainingOptions options;
  const BvhClip held_out = ReadBvh((fs::path(cmu) / kHeldOutClip).string());
  const int frames = (held_out.num_frames() - 2) / options.frame_stride + 1;
  return RetargetBvh(held_out, model, frames, held_out.fps() / options.frame_stride).poses;
}

// The share of the spread of `poses` about the prior's mean that the orthonormal columns of
// `modes` span: 1 - sum |d - M M^T d|^2 / sum |d|^2 with d = angles - mean.
double SpannedFraction(const PosePrior& prior, const Eigen::MatrixXd& modes,
                       const std::vector<Eigen::VectorXd>& poses) {
  double total = 0, residual = 0;
  for (const Eigen::VectorXd& pose : poses) {
    const Eigen::VectorXd d = pose.tail(prior.dimension()) - prior.mean();
    total += d.squaredNorm();
    residual += (d - modes * (modes.transpose() * d)).squaredNorm();
  }
  return total > 0 ? 1 - residual / total : 0;
}

// As many orthonormal directions as the prior has modes, drawn at random (seeded).
Eigen::MatrixXd RandomModes(const PosePrior& prior, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd gaussian(prior.dimension(), prior.num_modes());
  for (Eigen::Index i = 0; i < gaussian.size(); ++i) gaussian.data()[i] = normal(rng);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(gaussian);
  return qr.householderQ() * Eigen::MatrixXd::Identity(prior.dimension(), prior.num_modes());
}

double PriorEnergy(const PosePrior& prior, const Eigen::VectorXd& pose) {
  const Eigen::VectorXd angles = pose.tail(prior.dimension());
  return prior.ProjectionEnergy(angles) + prior.DeviationEnergy(angles);
}

TEST(PriorTraining, CmuClipsGiveAFewModesThatSpanAHeldOutClip) {
  BODIES_REQUIRE_SHARED(cmu, "mocap/cmu");
  testing::TempFolder temp;
  LinkClips(cmu, temp.path());
  PriorTrainingSummary summary;
  const PosePrior prior = TrainPriorFromBvh(DefaultModel(), temp.path().string(), {}, &summary);
  ASSERT_EQ(summary.clips.size(), 4u);
  EXPECT_TRUE(summary.skipped.empty());
  // Clips in sorted path order, the subfolder's after the top level's ("02_..." < "more/...").
  EXPECT_EQ(fs::path(summary.clips.back()).filename(), "13_39.bvh");
  // (frames - 1 skipped - 1) / 4 + 1 per clip: 86 + 44 + 121 + 88.
  EXPECT_EQ(summary.poses, 339);
  EXPECT_EQ(prior.training_poses(), 339);
  EXPECT_EQ(prior.dimension(), DefaultModel().pose_size() - 6);
  EXPECT_GE(prior.num_modes(), 3);
  EXPECT_LE(prior.num_modes(), 30);
  EXPECT_EQ(prior.bone_names, TrackedBoneNames(DefaultModel()));
  // On the training poses the modes span explained_fraction() >= variance_fraction (0.9) by
  // construction of PosePrior::Train. What can fail: how much of another subject's walk, never
  // seen in training, they span, against as many random directions. Modes fitted to their own
  // clips' noise would do no better than random ones. Measured: 0.538 held out against 0.119
  // for random directions (seeds 1-7: 0.07-0.18); the training poses 0.914.
  const std::vector<Eigen::VectorXd> walk = HeldOutPoses(DefaultModel(), cmu);
  EXPECT_NEAR(SpannedFraction(prior, prior.modes(),
                              PosesFromBvhFolder(DefaultModel(), temp.path().string())),
              prior.explained_fraction(), 1e-9);
  const double held_out = SpannedFraction(prior, prior.modes(), walk);
  const double random = SpannedFraction(prior, RandomModes(prior, 5), walk);
  std::printf(
      "[ numbers  ] held-out walk: %.3f of its spread spanned (random modes %.3f, "
      "training %.3f)\n",
      held_out, random, prior.explained_fraction());
  EXPECT_GE(held_out, 0.45);
  EXPECT_GT(held_out, 3 * random);
}

TEST(PriorTraining, HeldOutClipIsMoreLikelyThanRandomPosesInTheTrainingRange) {
  BODIES_REQUIRE_SHARED(cmu, "mocap/cmu");
  testing::TempFolder temp;
  LinkClips(cmu, temp.path());
  const BodyModel& model = DefaultModel();
  const std::vector<Eigen::VectorXd> poses = PosesFromBvhFolder(model, temp.path().string());
  const PosePrior prior = PosePrior::Train(poses);

  const std::vector<Eigen::VectorXd> walk = HeldOutPoses(model, cmu);
  double held_out_energy = 0;
  for (const Eigen::VectorXd& pose : walk) held_out_energy += PriorEnergy(prior, pose);
  held_out_energy /= static_cast<double>(walk.size());

  // Random poses uniform in the per-angle range seen in training (the joint limits the data
  // shows): every angle is plausible on its own, their combination is not.
  Eigen::VectorXd low = poses.front(), high = poses.front();
  for (const Eigen::VectorXd& pose : poses) {
    low = low.cwiseMin(pose);
    high = high.cwiseMax(pose);
  }
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int random_count = 200;
  double random_energy = 0;
  for (int n = 0; n < random_count; ++n) {
    Eigen::VectorXd pose(low.size());
    for (Eigen::Index i = 0; i < pose.size(); ++i)
      pose[i] = low[i] + unit(rng) * (high[i] - low[i]);
    random_energy += PriorEnergy(prior, pose);
  }
  random_energy /= random_count;
  // Measured: 8.9 (of which 7.7 is E_dev, close to its expected value p = 7 for poses from the
  // training distribution) against 13.2. A box this tight is a hard comparison: each random
  // angle stays within what the clips do, only their combination is implausible.
  EXPECT_LT(held_out_energy, 0.8 * random_energy)
      << "held out " << held_out_energy << ", random " << random_energy;
}

TEST(PriorTraining, SavedPriorLoadsBackWithItsBones) {
  BODIES_REQUIRE_SHARED(cmu, "mocap/cmu");
  testing::TempFolder temp;
  LinkClips(cmu, temp.path() / "clips");
  PriorTrainingOptions options;
  options.frame_stride = 8;
  const PosePrior prior = TrainPriorFromBvh(DefaultModel(), temp.File("clips"), options);
  const std::string path = temp.File("prior.json");
  prior.Save(path);
  const PosePrior loaded = PosePrior::Load(path);
  EXPECT_EQ(loaded.num_modes(), prior.num_modes());
  EXPECT_EQ(loaded.training_poses(), prior.training_poses());
  EXPECT_EQ(loaded.bone_names, prior.bone_names);
  EXPECT_LT((loaded.mean() - prior.mean()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((loaded.modes() - prior.modes()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((loaded.variances() - prior.variances()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(PriorTraining, StrideSubsamplesTheFrames) {
  BODIES_REQUIRE_SHARED(clip, "mocap/cmu/02_03.bvh");
  testing::TempFolder temp;
  fs::create_symlink(clip, temp.path() / "02_03.bvh");
  PriorTrainingOptions options;
  options.frame_stride = 1;
  const auto every = PosesFromBvhFolder(DefaultModel(), temp.path().string(), options);
  options.frame_stride = 4;
  const auto fourth = PosesFromBvhFolder(DefaultModel(), temp.path().string(), options);
  ASSERT_EQ(every.size(), 173u);  // 174 frames, the T-pose frame 0 skipped
  ASSERT_EQ(fourth.size(), 44u);
  for (std::size_t i = 0; i < fourth.size(); ++i)
    EXPECT_LT((fourth[i] - every[4 * i]).cwiseAbs().maxCoeff(), 1e-9) << i;
}

TEST(PriorTraining, AnglesAreInThePrincipalEulerRange) {
  // RetargetBvh's frame-to-frame unwrapping leaves this clip's angles up to 4.9 rad outside
  // the principal range; the training set must hold one representation per rotation.
  BODIES_REQUIRE_SHARED(clip, "mocap/bandai/dataset-2_raise-up-both-hands_active_043.bvh");
  testing::TempFolder temp;
  fs::create_symlink(clip, temp.path() / "raise.bvh");
  PriorTrainingOptions options;
  options.frame_stride = 1;
  const auto poses = PosesFromBvhFolder(DefaultModel(), temp.path().string(), options);
  ASSERT_EQ(poses.size(), 59u);
  const double tolerance = 1e-9;  // MatrixToEuler's atan2 / asin land exactly on the range
  for (const Eigen::VectorXd& pose : poses) {
    for (Eigen::Index c = 6; c < pose.size(); c += 3) {
      EXPECT_LE(std::abs(pose[c]), M_PI + tolerance) << c;
      EXPECT_LE(std::abs(pose[c + 1]), M_PI / 2 + tolerance) << c;
      EXPECT_LE(std::abs(pose[c + 2]), M_PI + tolerance) << c;
    }
  }
}

TEST(PriorTraining, MissingOrEmptyFolderNamesIt) {
  testing::TempFolder temp;
  const BodyModel model = MakeCylinderModel();  // never reached: the folder is checked first
  const std::string missing = temp.File("no_such_folder");
  try {
    PosesFromBvhFolder(model, missing);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), missing + ": no such folder");
  }
  std::ofstream(temp.File("notes.txt")) << "not a clip\n";
  try {
    PosesFromBvhFolder(model, temp.path().string());
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(temp.path().string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no .bvh file"), std::string::npos) << e.what();
  }
}

TEST(PriorTraining, BadClipFailsNamingItOrIsSkippedOnRequest) {
  BODIES_REQUIRE_SHARED(clip, "mocap/cmu/02_03.bvh");
  testing::TempFolder temp;
  fs::create_symlink(clip, temp.path() / "02_03.bvh");
  const std::string bad = temp.File("broken.bvh");
  std::ofstream(bad) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n";
  try {
    PosesFromBvhFolder(DefaultModel(), temp.path().string());
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(bad, 0), 0u) << e.what();
  }
  PriorTrainingOptions options;
  options.skip_bad_files = true;
  PriorTrainingSummary summary;
  const auto poses = PosesFromBvhFolder(DefaultModel(), temp.path().string(), options, &summary);
  EXPECT_EQ(poses.size(), 44u);
  ASSERT_EQ(summary.skipped.size(), 1u);
  EXPECT_EQ(summary.skipped[0].rfind(bad, 0), 0u) << summary.skipped[0];
  ASSERT_EQ(summary.clips.size(), 1u);
}

TEST(PriorTraining, OptionsRejectAZeroStride) {
  PriorTrainingOptions options;
  options.frame_stride = 0;
  EXPECT_THROW(options.Check(), InputError);
}

}  // namespace
}  // namespace bodies
