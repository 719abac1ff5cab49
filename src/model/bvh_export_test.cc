#include "model/bvh_export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "core/error.h"
#include "core/rotation.h"
#include "model/primitive_models.h"
#include "model/skinning.h"
#include "testing/skinning_checks.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

BodyModel BranchedCylinder() {
  CylinderModelOptions o;
  o.with_branch = true;
  o.rings = 7;
  o.segments = 8;
  return MakeCylinderModel(o);
}

// Arbitrary rest bone frames (the frames only define the axes the Euler angles turn about), so
// that a missing or wrong conjugation R_rest E R_rest^T moves the joints below the bone.
void RandomizeRestFrames(BodyModel& model, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  for (Eigen::Matrix3d& r : model.skeleton.rest_rotation) {
    r = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
            .normalized()
            .toRotationMatrix();
  }
}

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("bodies_bvh_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

// A minimal BVH reader: the hierarchy, and per frame the global position of every joint by the
// usual BVH forward kinematics (rotation channels compose left to right in their listed order;
// position = parent position + parent rotation * OFFSET, plus position channels for the root).
struct Bvh {
  struct Joint {
    std::string name;
    int parent = -1;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    std::vector<std::string> channels;
  };
  std::vector<Joint> joints;
  int end_sites = 0;
  double frame_time = 0;
  std::vector<std::vector<double>> frames;

  // Global joint positions of one frame, in the file's units.
  std::vector<Eigen::Vector3d> Positions(int frame) const {
    std::vector<Eigen::Vector3d> position(joints.size());
    std::vector<Eigen::Matrix3d> rotation(joints.size());
    std::size_t value = 0;
    for (std::size_t j = 0; j < joints.size(); ++j) {
      Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
      Eigen::Vector3d moved = Eigen::Vector3d::Zero();
      for (const std::string& channel : joints[j].channels) {
        const double x = frames.at(frame).at(value++);
        const int axis = channel[0] - 'X';
        if (channel.substr(1) == "rotation") {
          local = local * ElementaryRotation(axis, x * M_PI / 180);
        } else {
          moved[axis] = x;
        }
      }
      const int up = joints[j].parent;
      if (up < 0) {
        position[j] = joints[j].offset + moved;
        rotation[j] = local;
      } else {
        position[j] = position[up] + rotation[up] * joints[j].offset;
        rotation[j] = rotation[up] * local;
      }
    }
    return position;
  }
};

Bvh ParseBvh(const std::string& path) {
  std::ifstream in(path);
  Bvh bvh;
  std::vector<int> stack;  // open joints; -2 marks an End Site block
  std::string token;
  bool end_site = false;
  while (in >> token && token != "MOTION") {
    if (token == "ROOT" || token == "JOINT") {
      Bvh::Joint joint;
      in >> joint.name;
      joint.parent = stack.empty() ? -1 : stack.back();
      bvh.joints.push_back(joint);
    } else if (token == "End") {
      in >> token;  // "Site"
      end_site = true;
      ++bvh.end_sites;
    } else if (token == "{") {
      stack.push_back(end_site ? -2 : static_cast<int>(bvh.joints.size()) - 1);
      end_site = false;
    } else if (token == "}") {
      stack.pop_back();
    } else if (token == "OFFSET") {
      Eigen::Vector3d offset;
      in >> offset.x() >> offset.y() >> offset.z();
      if (stack.back() >= 0) bvh.joints[stack.back()].offset = offset;
    } else if (token == "CHANNELS") {
      int count = 0;
      in >> count;
      for (int c = 0; c < count; ++c) {
        in >> token;
        bvh.joints.back().channels.push_back(token);
      }
    }
  }
  int frames = 0;
  in >> token >> frames;                   // "Frames:"
  in >> token >> token >> bvh.frame_time;  // "Frame Time:"
  std::size_t values = 0;
  for (const auto& j : bvh.joints) values += j.channels.size();
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::vector<double> frame;
    double x = 0;
    while (fields >> x) frame.push_back(x);
    EXPECT_EQ(frame.size(), values);
    bvh.frames.push_back(frame);
  }
  EXPECT_EQ(static_cast<int>(bvh.frames.size()), frames);
  return bvh;
}

// BVH joint positions (centimetres) against Skinner's posed bone heads, at every frame.
double MaxJointError(const BodyModel& model, const Eigen::VectorXd& shape,
                     const std::vector<Eigen::VectorXd>& poses, const Bvh& bvh) {
  Skinner skinner(model);
  skinner.SetShape(shape);
  double worst = 0;
  for (std::size_t f = 0; f < poses.size(); ++f) {
    skinner.SetPose(poses[f]);
    const std::vector<Eigen::Vector3d> positions = bvh.Positions(static_cast<int>(f));
    for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
      const int bone = model.skeleton.Find(bvh.joints[j].name);
      EXPECT_GE(bone, 0) << bvh.joints[j].name;
      worst = std::max(worst, (positions[j] / 100 - skinner.joint_position(bone)).norm());
    }
  }
  return worst;
}

TEST(BvhExport, RoundTripReproducesSkinnerJointPositions) {
  BodyModel model = BranchedCylinder();
  std::mt19937 rng(21);
  RandomizeRestFrames(model, rng);
  const Eigen::VectorXd shape = testing::RandomShape(model, rng);
  std::vector<Eigen::VectorXd> poses;
  for (int k = 0; k < 6; ++k) poses.push_back(testing::RandomPose(model, rng, 1.2));
  const std::string path = TempPath("motion.bvh");
  WriteBvh(path, model, shape, poses, 30.0);
  const Bvh bvh = ParseBvh(path);
  fs::remove(path);

  ASSERT_EQ(bvh.joints.size(), 4u);  // base (root), middle, top, branch
  EXPECT_EQ(bvh.joints[0].name, "base");
  EXPECT_EQ(bvh.joints[0].channels.size(), 6u);
  EXPECT_EQ(bvh.joints[0].channels[3], "Yrotation");
  EXPECT_EQ(bvh.end_sites, 2);  // top and branch are leaves
  EXPECT_NEAR(bvh.frame_time, 1.0 / 30, 1e-9);
  ASSERT_EQ(bvh.frames.size(), poses.size());
  // Offsets in centimetres: "middle" sits L/3 (x 1.3 with length-incr) above the root.
  EXPECT_NEAR(bvh.joints[1].offset.y(), 100 * model.RestJoints(shape)[4], 1e-5);
  // 1e-6 cm and 1e-6 degree rounding over lever arms below 1.2 m.
  EXPECT_LT(MaxJointError(model, shape, poses, bvh), 1e-6);
}

TEST(BvhExport, UntrackedBonesFoldIntoTheirTrackedChildrensOffsets) {
  BodyModel model = BranchedCylinder();
  model.tracked_bones = {2, 3};  // "middle" untracked: "top" and "branch" hang off the root
  model.CheckConsistent();
  std::mt19937 rng(22);
  RandomizeRestFrames(model, rng);
  const Eigen::VectorXd shape = testing::RandomShape(model, rng);
  std::vector<Eigen::VectorXd> poses;
  for (int k = 0; k < 4; ++k) poses.push_back(testing::RandomPose(model, rng));
  const std::string path = TempPath("folded.bvh");
  WriteBvh(path, model, shape, poses, 24.0);
  const Bvh bvh = ParseBvh(path);
  fs::remove(path);

  ASSERT_EQ(bvh.joints.size(), 3u);
  EXPECT_EQ(bvh.joints[1].name, "top");
  EXPECT_EQ(bvh.joints[1].parent, 0);
  EXPECT_EQ(bvh.joints[2].name, "branch");
  EXPECT_EQ(bvh.joints[2].parent, 0);
  EXPECT_LT(MaxJointError(model, shape, poses, bvh), 1e-6);
}

TEST(BvhExport, ChannelsAreUnwrappedBetweenFrames) {
  const BodyModel model = BranchedCylinder();
  // "branch" rest frame maps bone +Y to model +X; turning it about its own Y past 180 degrees
  // makes the re-decomposed X angle wrap unless it is unwrapped.
  std::vector<Eigen::VectorXd> poses;
  for (int k = 0; k < 8; ++k) {
    Eigen::VectorXd pose = Eigen::VectorXd::Zero(model.pose_size());
    pose[6 + 3 * 2 + 1] = 2.6 + 0.2 * k;  // crosses pi
    poses.push_back(pose);
  }
  const std::string path = TempPath("unwrap.bvh");
  WriteBvh(path, model, Eigen::VectorXd(), poses, 30.0);
  const Bvh bvh = ParseBvh(path);
  fs::remove(path);
  for (std::size_t f = 1; f < bvh.frames.size(); ++f) {
    for (std::size_t c = 0; c < bvh.frames[f].size(); ++c) {
      // 0.2 rad per frame is 11.5 degrees: no channel may jump by more.
      EXPECT_LT(std::abs(bvh.frames[f][c] - bvh.frames[f - 1][c]), 12.0)
          << "frame " << f << " value " << c;
    }
  }
  EXPECT_LT(MaxJointError(model, Eigen::VectorXd(), poses, bvh), 1e-6);
}

TEST(BvhExport, BadInputThrowsInputErrorNamingThePath) {
  const BodyModel model = BranchedCylinder();
  const std::vector<Eigen::VectorXd> poses = {Eigen::VectorXd::Zero(model.pose_size())};
  const std::string path = TempPath("bad.bvh");
  EXPECT_THROW(WriteBvh(path, model, Eigen::VectorXd(), poses, 0.0), InputError);
  EXPECT_THROW(WriteBvh(path, model, Eigen::VectorXd(), {Eigen::VectorXd::Zero(3)}, 30.0),
               InputError);
  EXPECT_FALSE(fs::exists(path));
  const std::string missing = "/nonexistent-bodies-folder/motion.bvh";
  try {
    WriteBvh(missing, model, Eigen::VectorXd(), poses, 30.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bodies
