#include "sim/tracker_sim.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "model/body_model.h"

namespace bodies {
namespace {

// A standing person 2.5 m in front of the camera: joint j at a distinct, known place.
std::vector<Eigen::Vector3d> TrueJoints() {
  std::vector<Eigen::Vector3d> joints;
  for (std::size_t j = 0; j < TrackerJointNames().size(); ++j) {
    joints.emplace_back(0.05 * static_cast<double>(j) - 0.35, -0.1 * static_cast<double>(j % 5),
                        2.5);
  }
  return joints;
}

TrackerSimOptions Clean() {
  TrackerSimOptions options;
  options.noise_sigma_m = 0.0;
  options.dropout_probability = 0.0;
  options.outlier_probability = 0.0;
  return options;
}

TEST(TrackerSim, BiasIsConstantAndWithinItsRange) {
  const auto truth = TrueJoints();
  double sum = 0;
  int count = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    TrackerSimOptions options = Clean();
    options.seed = seed;
    TrackerSimulator tracker(TrackerJointNames(), options);
    LandmarksFrame frame;
    for (int f = 0; f < 3; ++f) {
      tracker.Track(f, truth, false, frame);
      for (std::size_t j = 0; j < truth.size(); ++j) {
        const Eigen::Vector3d offset = *frame.positions[j] - truth[j];
        EXPECT_TRUE(offset.isApprox(tracker.bias()[j], 1e-12));
        EXPECT_GE(offset.norm(), options.bias_min_m - 1e-12);
        EXPECT_LE(offset.norm(), options.bias_max_m + 1e-12);
        if (f == 0) {
          sum += offset.norm();
          ++count;
        }
      }
    }
  }
  // 300 lengths uniform in [2, 5] cm: mean 3.5 cm, standard error 0.05 cm.
  EXPECT_NEAR(sum / count, 0.035, 0.002);
}

TEST(TrackerSim, NoiseDropoutsAndOutliersHaveTheirRates) {
  TrackerSimOptions options;
  options.dropout_probability = 0.1;
  options.outlier_probability = 0.05;
  TrackerSimulator tracker(TrackerJointNames(), options);
  const auto truth = TrueJoints();
  LandmarksFrame frame;
  int dropouts = 0, outliers = 0, total = 0;
  double squared = 0;
  int inliers = 0;
  for (int f = 0; f < 400; ++f) {
    tracker.Track(f, truth, false, frame);
    for (std::size_t j = 0; j < truth.size(); ++j) {
      ++total;
      if (!frame.positions[j]) {
        EXPECT_EQ(frame.confidence[j], 0.0);
        ++dropouts;
        continue;
      }
      const Eigen::Vector3d noise = *frame.positions[j] - truth[j] - tracker.bias()[j];
      if (noise.norm() > options.outlier_offset_m / 2) {
        EXPECT_EQ(frame.confidence[j], options.outlier_confidence);
        ++outliers;
      } else {
        squared += noise.squaredNorm();
        ++inliers;
      }
    }
  }
  EXPECT_NEAR(static_cast<double>(dropouts) / total, 0.1, 0.015);
  EXPECT_NEAR(static_cast<double>(outliers) / total, 0.05 * 0.9, 0.01);
  EXPECT_NEAR(std::sqrt(squared / (3.0 * inliers)), options.noise_sigma_m, 0.0005);
}

TEST(TrackerSim, SwapsLeftAndRightOnlyWhenFacingAway) {
  TrackerSimOptions options = Clean();
  TrackerSimulator tracker(TrackerJointNames(), options);
  const auto truth = TrueJoints();
  const int left_hand = 5;
  const int right_hand = 8;
  ASSERT_EQ(TrackerJointNames()[left_hand], "left_hand");
  LandmarksFrame frame;
  int swapped_frames = 0;
  for (int f = 0; f < 300; ++f) {
    const bool away = (f / 50) % 2 == 1;  // 50 frames facing the camera, 50 away, ...
    tracker.Track(f, truth, away, frame);
    const bool swapped = (*frame.positions[left_hand] - tracker.bias()[left_hand])
                             .isApprox(truth[right_hand], 1e-12);
    EXPECT_EQ(swapped, tracker.swapped());
    if (!away) {
      EXPECT_FALSE(swapped) << f;
    }
    swapped_frames += swapped;
    // Centre joints never move to another label.
    EXPECT_TRUE((*frame.positions[0] - tracker.bias()[0]).isApprox(truth[0], 1e-12));
  }
  // 150 frames away; a swap starts with probability 0.25 per frame and then lasts.
  EXPECT_GT(swapped_frames, 120);
  EXPECT_LE(swapped_frames, 150);
}

TEST(TrackerSim, SameSeedGivesSameOutput) {
  const auto truth = TrueJoints();
  const auto run = [&](std::uint64_t seed) {
    TrackerSimOptions options;
    options.seed = seed;
    options.dropout_probability = 0.2;
    TrackerSimulator tracker(TrackerJointNames(), options);
    std::vector<double> values;
    LandmarksFrame frame;
    for (int f = 0; f < 20; ++f) {
      tracker.Track(f, truth, f > 10, frame);
      for (const auto& p : frame.positions) values.push_back(p ? p->sum() : -1.0);
    }
    return values;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

TEST(TrackerSim, OptionsRejectBadValues) {
  TrackerSimOptions options;
  options.bias_min_m = 0.06;
  EXPECT_THROW(options.Check(), InputError);
  options = TrackerSimOptions();
  options.dropout_probability = 1.5;
  EXPECT_THROW(TrackerSimulator(TrackerJointNames(), options), InputError);
  EXPECT_TRUE(FacesAwayFromCamera(Eigen::Vector3d(0.1, 0, 0.9)));
  EXPECT_FALSE(FacesAwayFromCamera(Eigen::Vector3d(0, 0, -1)));
}

}  // namespace
}  // namespace bodies
