#include "model/makehuman.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include "core/error.h"
#include "model/skinning.h"
#include "testing/shared_data.h"
#include "testing/skinning_checks.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

constexpr double kCentimetresPerMetre = 100.0;
// README heights are given to 0.1 cm; the brief allows 0.2 cm (default) and 0.3 cm (gender).
constexpr double kDefaultHeightToleranceCm = 0.2;
constexpr double kGenderHeightToleranceCm = 0.3;
// Blendshapes and the exact mesh are the same sums in a different order: only rounding differs.
constexpr double kExactTolerance = 1e-12;
// Same tolerance as skinning_test.cc: central differences are accurate to ~1e-10 on metre-sized
// bodies; a wrong term gives errors of order 0.01-1.
constexpr double kJacobianTolerance = 1e-7;
// About 300 of the 13,380 vertices.
constexpr double kSampledVertexFraction = 300.0 / kMakeHumanBodyVertexCount;

std::string SharedMakeHuman() { return testing::SharedPath("makehuman"); }

Eigen::VectorXd Body(const Eigen::VectorXd& full) {
  return full.head(3 * kMakeHumanBodyVertexCount);
}

double HeightOf(const Eigen::VectorXd& positions) {
  double lo = INFINITY;
  double hi = -INFINITY;
  for (int i = 0; i < positions.size() / 3; ++i) {
    lo = std::min(lo, positions[3 * i + 1]);
    hi = std::max(hi, positions[3 * i + 1]);
  }
  return hi - lo;
}

Eigen::VectorXd OneHot(const BodyModel& model, const std::string& name, double weight) {
  Eigen::VectorXd shape = Eigen::VectorXd::Zero(model.num_shapes());
  const int k = model.FindBlendshape(name);
  EXPECT_GE(k, 0) << name;
  if (k >= 0) shape[k] = weight;
  return shape;
}

// Every rest frame is a rotation whose +Y axis runs from the bone's head to its tail.
void ExpectRestFramesPointAlongBones(const BodyModel& m) {
  for (int j = 0; j < m.num_bones(); ++j) {
    const Eigen::Matrix3d& r = m.skeleton.rest_rotation[j];
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    const Eigen::Vector3d along = m.skeleton.tail_mean[j] - m.joint_mean.segment<3>(3 * j);
    if (along.norm() > 1e-6) {
      EXPECT_GT(r.col(1).dot(along.normalized()), 1.0 - 1e-12) << m.skeleton.bone_names[j];
    }
  }
}

// The models are loaded once per test process (CTest runs each test in its own process; the load
// takes about 0.2 s of CPU in Release).
class MakeHumanModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string dir = SharedMakeHuman();
    if (dir.empty()) return;
    macro_ = std::make_unique<MakeHumanMacroModel>(MakeHumanMacroModel::Load(dir));
    model_ = std::make_unique<BodyModel>(LoadMakeHumanModel(*macro_));
  }
  static void TearDownTestSuite() {
    model_.reset();
    macro_.reset();
  }
  static std::unique_ptr<MakeHumanMacroModel> macro_;
  static std::unique_ptr<BodyModel> model_;
};
std::unique_ptr<MakeHumanMacroModel> MakeHumanModelTest::macro_;
std::unique_ptr<BodyModel> MakeHumanModelTest::model_;

TEST_F(MakeHumanModelTest, BodyMeshHas13380VerticesAnd26756TrianglesWithUvs) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  const BodyModel& m = *model_;
  EXPECT_EQ(m.num_vertices(), 13380);
  EXPECT_EQ(m.num_triangles(), 26756);
  ASSERT_EQ(m.corner_uvs.size(), 3u * 26756u);
  for (const Eigen::Vector2f& uv : m.corner_uvs) {
    ASSERT_TRUE(uv.minCoeff() >= 0.0f && uv.maxCoeff() <= 1.0f) << uv.transpose();
  }
  EXPECT_EQ(m.name, "makehuman:" + dir);
  EXPECT_EQ(m.basis_name, "macro");
}

TEST_F(MakeHumanModelTest, DefaultHumanIs165Point9CmTall) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  EXPECT_NEAR(model_->Height({}) * kCentimetresPerMetre, 165.9, kDefaultHeightToleranceCm);
  // The mean is the exact default human (base + 1/6 of the six young race targets).
  EXPECT_LT((model_->vertex_mean - Body(macro_->Mesh({}))).cwiseAbs().maxCoeff(), kExactTolerance);
}

TEST_F(MakeHumanModelTest, GenderBlendshapesGiveReadmeHeightsAndTheExactMesh) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  const BodyModel& m = *model_;
  MakeHumanSliders female;
  female.gender = 0.0;
  MakeHumanSliders male;
  male.gender = 1.0;
  const Eigen::VectorXd female_rest = m.RestVertices(OneHot(m, "gender-female", 1.0));
  const Eigen::VectorXd male_rest = m.RestVertices(OneHot(m, "gender-male", 1.0));
  EXPECT_NEAR(HeightOf(female_rest) * kCentimetresPerMetre, 159.0, kGenderHeightToleranceCm);
  EXPECT_NEAR(HeightOf(male_rest) * kCentimetresPerMetre, 173.0, kGenderHeightToleranceCm);
  EXPECT_LT((female_rest - Body(macro_->Mesh(female))).cwiseAbs().maxCoeff(), kExactTolerance);
  EXPECT_LT((male_rest - Body(macro_->Mesh(male))).cwiseAbs().maxCoeff(), kExactTolerance);
}

TEST_F(MakeHumanModelTest, EveryMacroBlendshapeIsExactAtMidRange) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  const BodyModel& m = *model_;
  // Weight 0.5 of each blendshape is the exact mesh with that slider a quarter of the way.
  struct Case {
    const char* name;
    void (*set)(MakeHumanSliders&);
  };
  const Case cases[] = {
      {"gender-female", [](MakeHumanSliders& s) { s.gender = 0.25; }},
      {"gender-male", [](MakeHumanSliders& s) { s.gender = 0.75; }},
      {"age-old", [](MakeHumanSliders& s) { s.age = 0.75; }},
      {"race-african",
       [](MakeHumanSliders& s) { s.african = 2.0 / 3, s.asian = s.caucasian = 1.0 / 6; }},
      {"race-asian",
       [](MakeHumanSliders& s) { s.asian = 2.0 / 3, s.african = s.caucasian = 1.0 / 6; }},
      {"race-caucasian",
       [](MakeHumanSliders& s) { s.caucasian = 2.0 / 3, s.african = s.asian = 1.0 / 6; }},
      {"muscle-min", [](MakeHumanSliders& s) { s.muscle = 0.25; }},
      {"muscle-max", [](MakeHumanSliders& s) { s.muscle = 0.75; }},
      {"weight-min", [](MakeHumanSliders& s) { s.weight = 0.25; }},
      {"weight-max", [](MakeHumanSliders& s) { s.weight = 0.75; }},
      {"height-min", [](MakeHumanSliders& s) { s.height = 0.25; }},
      {"height-max", [](MakeHumanSliders& s) { s.height = 0.75; }},
      {"proportions-uncommon", [](MakeHumanSliders& s) { s.proportions = 0.25; }},
      {"proportions-ideal", [](MakeHumanSliders& s) { s.proportions = 0.75; }},
  };
  for (const Case& c : cases) {
    MakeHumanSliders sliders;
    c.set(sliders);
    const Eigen::VectorXd rest = m.RestVertices(OneHot(m, c.name, 0.5));
    EXPECT_LT((rest - Body(macro_->Mesh(sliders))).cwiseAbs().maxCoeff(), kExactTolerance)
        << c.name;
    // ... and it really moves the body (at least 5 mm somewhere).
    EXPECT_GT((rest - m.vertex_mean).cwiseAbs().maxCoeff(), 0.005) << c.name;
  }
}

TEST_F(MakeHumanModelTest, MacroBasisHas14NamedBlendshapes) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  const std::vector<std::string> expected = {
      "gender-female",        "gender-male",      "age-old",    "race-african",
      "race-asian",           "race-caucasian",   "muscle-min", "muscle-max",
      "weight-min",           "weight-max",       "height-min", "height-max",
      "proportions-uncommon", "proportions-ideal"};
  EXPECT_EQ(model_->blendshape_names, expected);
  EXPECT_EQ(model_->vertex_basis.cols(), 14);
}

TEST_F(MakeHumanModelTest, MeasureBasisAddsTheSixteenRawTargets) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  MakeHumanOptions options;
  options.basis = "macro+measure";
  const BodyModel m = LoadMakeHumanModel(*macro_, options);
  ASSERT_EQ(m.num_shapes(), 30);
  EXPECT_EQ(m.basis_name, "macro+measure");
  for (int k = 0; k < 14; ++k) EXPECT_EQ(m.blendshape_names[k], model_->blendshape_names[k]);
  int decr = 0;
  int incr = 0;
  for (int k = 14; k < 30; ++k) {
    const std::string& name = m.blendshape_names[k];
    EXPECT_EQ(name.rfind("measure-", 0), 0u) << name;
    decr += name.ends_with("-decr") ? 1 : 0;
    incr += name.ends_with("-incr") ? 1 : 0;
  }
  EXPECT_EQ(decr, 8);
  EXPECT_EQ(incr, 8);
  // A raw target: its column is the file's deltas in metres.
  const int waist = m.FindBlendshape("measure-waist-circ-incr");
  ASSERT_GE(waist, 0);
  const Target target = ReadTargetFile(dir + "/targets/measure/measure-waist-circ-incr.target",
                                       kMakeHumanVertexCount);
  ASSERT_GT(target.size(), 0);
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(3 * kMakeHumanVertexCount);
  target.AddTo(1.0, kMetresPerDecimetre, expected);
  EXPECT_LT((m.vertex_basis.col(waist) - Body(expected)).cwiseAbs().maxCoeff(), kExactTolerance);
}

TEST_F(MakeHumanModelTest, JointsFollowShapeExactly) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  const BodyModel& m = *model_;
  const int head = m.skeleton.Find("head");
  ASSERT_GE(head, 0);
  const Eigen::VectorXd tall = OneHot(m, "height-max", 1.0);
  const Eigen::VectorXd joints = m.RestJoints(tall);
  // height-max makes the body about 30 % taller (README: 231 / 245 cm at full weight for one
  // gender), so the head joint rises by far more than 10 cm.
  EXPECT_GT(joints[3 * head + 1] - m.joint_mean[3 * head + 1], 0.1);
  MakeHumanSliders sliders;
  sliders.height = 1.0;
  const Eigen::VectorXd exact = MakeHumanBoneHeads(dir, {}, macro_->Mesh(sliders));
  EXPECT_LT((joints - exact).cwiseAbs().maxCoeff(), kExactTolerance);
  // Landmarks too: the left hand landmark follows the shape linearly.
  const Landmark& hand = m.landmarks[m.FindLandmark("left_hand")];
  EXPECT_GT((hand.basis * tall).norm(), 0.05);
}

TEST_F(MakeHumanModelTest, BoneHeadsOnTheBaseMeshMatchReadmeSpotValues) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  const Eigen::VectorXd base = kMetresPerDecimetre * macro_->obj().positions;
  const Eigen::VectorXd heads = MakeHumanBoneHeads(dir, {}, base);
  const Skeleton& s = model_->skeleton;
  // README values in dm, rounded to 0.001 dm: half of that, 0.05 mm, plus slack for float output.
  constexpr double kReadmeRounding = 0.6e-4;
  const auto expect_head = [&](const char* bone, double x, double y, double z) {
    const int j = s.Find(bone);
    ASSERT_GE(j, 0) << bone;
    const Eigen::Vector3d expected = kMetresPerDecimetre * Eigen::Vector3d(x, y, z);
    EXPECT_LT((heads.segment<3>(3 * j) - expected).cwiseAbs().maxCoeff(), kReadmeRounding) << bone;
  };
  expect_head("pelvis", 0, 0.727, 0.144);
  expect_head("head", 0, 6.975, 0.161);
  expect_head("thigh_l", 1.104, 0.486, 0.123);
  expect_head("upperarm_l", 1.677, 5.246, 0.146);
  expect_head("hand_l", 4.312, 2.452, 1.757);
}

TEST_F(MakeHumanModelTest, SkeletonIsParentFirstWithPelvisAsRoot) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  const BodyModel& m = *model_;
  EXPECT_EQ(m.num_bones(), 52);
  EXPECT_EQ(m.skeleton.bone_names[0], "pelvis");
  EXPECT_EQ(m.skeleton.Find("Root"), -1);
  EXPECT_EQ(m.skeleton.parent[m.skeleton.Find("calf_l")], m.skeleton.Find("thigh_l"));
  EXPECT_EQ(m.skeleton.parent[m.skeleton.Find("upperarm_r")], m.skeleton.Find("clavicle_r"));
  std::vector<std::string> tracked;
  for (const int b : m.tracked_bones) tracked.push_back(m.skeleton.bone_names[b]);
  std::sort(tracked.begin(), tracked.end());
  const std::vector<std::string> expected = {
      "calf_l",   "calf_r",  "clavicle_l", "clavicle_r", "foot_l",    "foot_r",   "hand_l",
      "hand_r",   "head",    "lowerarm_l", "lowerarm_r", "neck_01",   "spine_01", "spine_02",
      "spine_03", "thigh_l", "thigh_r",    "upperarm_l", "upperarm_r"};
  EXPECT_EQ(tracked, expected);
  ExpectRestFramesPointAlongBones(m);
  EXPECT_EQ(m.pose_size(), 6 + 3 * 19);
}

TEST_F(MakeHumanModelTest, LandmarksAreAttachedToTheContractBones) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  const BodyModel& m = *model_;
  ASSERT_EQ(m.landmarks.size(), TrackerJointNames().size());
  const std::vector<std::pair<std::string, std::string>> contract = {
      {"head", "head"},
      {"neck", "neck_01"},
      {"left_shoulder", "upperarm_l"},
      {"left_elbow", "lowerarm_l"},
      {"left_hand", "hand_l"},
      {"right_shoulder", "upperarm_r"},
      {"right_elbow", "lowerarm_r"},
      {"right_hand", "hand_r"},
      {"left_hip", "thigh_l"},
      {"left_knee", "calf_l"},
      {"left_foot", "foot_l"},
      {"right_hip", "thigh_r"},
      {"right_knee", "calf_r"},
      {"right_foot", "foot_r"}};
  for (const auto& [landmark, bone] : contract) {
    const int l = m.FindLandmark(landmark);
    ASSERT_GE(l, 0) << landmark;
    EXPECT_EQ(m.skeleton.bone_names[m.landmarks[l].bone], bone) << landmark;
  }
  const std::string torso_bone = m.skeleton.bone_names[m.landmarks[m.FindLandmark("torso")].bone];
  EXPECT_EQ(torso_bone.rfind("spine_0", 0), 0u) << torso_bone;
  // Person's left is +X; the head is above the neck, above the torso.
  EXPECT_GT(m.landmarks[m.FindLandmark("left_shoulder")].mean.x(), 0.1);
  EXPECT_LT(m.landmarks[m.FindLandmark("right_hip")].mean.x(), -0.05);
  EXPECT_GT(m.landmarks[0].mean.y(), m.landmarks[1].mean.y());
  EXPECT_GT(m.landmarks[1].mean.y(), m.landmarks[2].mean.y());
  // The shoulder landmark is the joint cube the upperarm bone starts at.
  const int upperarm = m.skeleton.Find("upperarm_l");
  EXPECT_LT((m.landmarks[3].mean - m.joint_mean.segment<3>(3 * upperarm)).norm(), 1e-9);
}

TEST_F(MakeHumanModelTest, ZeroPoseReproducesTheRestMesh) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  std::mt19937 rng(3);
  Skinner skinner(*model_);
  skinner.SetShape(testing::RandomShape(*model_, rng));
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  EXPECT_LT((posed - skinner.rest_vertices()).cwiseAbs().maxCoeff(), 1e-14);
}

TEST_F(MakeHumanModelTest, RotatingUpperarmMovesOnlyItsWeightedSubtree) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  const BodyModel& m = *model_;
  const int upperarm = m.skeleton.Find("upperarm_l");
  std::vector<bool> in_subtree(m.num_bones(), false);
  in_subtree[upperarm] = true;
  for (int j = upperarm + 1; j < m.num_bones(); ++j)
    in_subtree[j] = in_subtree[m.skeleton.parent[j]];
  const auto column = std::find(m.tracked_bones.begin(), m.tracked_bones.end(), upperarm);
  ASSERT_NE(column, m.tracked_bones.end());
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(m.pose_size());
  pose[6 + 3 * (column - m.tracked_bones.begin()) + 2] = 0.6;
  Skinner skinner(m);
  skinner.SetPose(pose);
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  int moved = 0;
  for (int i = 0; i < m.num_vertices(); ++i) {
    bool weighted = false;
    for (int k = m.weight_offset[i]; k < m.weight_offset[i + 1]; ++k)
      weighted |= in_subtree[m.weight_bone[k]];
    const double displacement =
        (posed.segment<3>(3 * i) - skinner.rest_vertices().segment<3>(3 * i)).norm();
    if (weighted) {
      moved += displacement > 1e-6 ? 1 : 0;
    } else {
      // Not exactly 0: the weights sum to 1 only up to rounding, so a vertex at rest moves by ulps.
      ASSERT_LT(displacement, 1e-14) << "vertex " << i;
    }
  }
  // The left arm and hand: about a tenth of the body's vertices.
  EXPECT_GT(moved, 1000);
}

void ExpectJacobiansMatch(const BodyModel& model, const Eigen::VectorXd& pose,
                          const Eigen::VectorXd& shape, std::mt19937& rng) {
  const std::vector<int> vertices = testing::SampleVertices(model, rng, kSampledVertexFraction);
  testing::ExpectJacobianErrorsBelow(testing::CompareJacobians(model, pose, shape, vertices),
                                     kJacobianTolerance);
}

TEST_F(MakeHumanModelTest, JacobiansMatchFiniteDifferencesAtRandomPosesAndShapes) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  std::mt19937 rng(11);
  for (int trial = 0; trial < 2; ++trial) {
    const Eigen::VectorXd pose = testing::RandomPose(*model_, rng);
    ExpectJacobiansMatch(*model_, pose, testing::RandomShape(*model_, rng), rng);
  }
}

TEST_F(MakeHumanModelTest, JacobiansMatchFiniteDifferencesNearEulerSingularity) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  std::mt19937 rng(12);
  Eigen::VectorXd pose = testing::RandomPose(*model_, rng);
  testing::PutAtEulerSingularity(*model_, pose);
  ExpectJacobiansMatch(*model_, pose, testing::RandomShape(*model_, rng), rng);
}

TEST(MakeHumanDefaultRig, LoadsRootFirstAndPassesTheSkinningChecks) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  MakeHumanOptions options;
  options.rig = "default";
  const BodyModel m = LoadMakeHumanModel(dir, options);
  EXPECT_EQ(m.skeleton.bone_names[0], "root");
  EXPECT_EQ(m.num_bones(), 163);
  EXPECT_EQ(m.tracked_bones.size(), 21u);
  ExpectRestFramesPointAlongBones(m);
  EXPECT_EQ(m.skeleton.bone_names[m.landmarks[m.FindLandmark("left_elbow")].bone], "lowerarm01.L");
  EXPECT_EQ(m.skeleton.bone_names[m.landmarks[m.FindLandmark("right_knee")].bone], "lowerleg01.R");
  std::mt19937 rng(13);
  Skinner skinner(m);
  skinner.SetShape(testing::RandomShape(m, rng));
  Eigen::VectorXd posed;
  skinner.PoseVertices(posed);
  EXPECT_LT((posed - skinner.rest_vertices()).cwiseAbs().maxCoeff(), 1e-14);
  ExpectJacobiansMatch(m, testing::RandomPose(m, rng), testing::RandomShape(m, rng), rng);
}

// --- bad input ---

// A scratch copy of the shared folder made of symbolic links, so that a test can replace one file
// without copying 17 MB.
class ScratchFolder {
 public:
  ScratchFolder(const std::string& source, const std::string& tag)
      : path_(fs::temp_directory_path() /
              ("bodies_makehuman_" + tag + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
    for (const auto& entry : fs::recursive_directory_iterator(source)) {
      const fs::path target = path_ / fs::relative(entry.path(), source);
      if (entry.is_directory()) {
        fs::create_directories(target);
      } else {
        fs::create_symlink(fs::absolute(entry.path()), target);
      }
    }
  }
  ~ScratchFolder() { fs::remove_all(path_); }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;

  std::string path() const { return path_.string(); }
  void Remove(const std::string& relative) const { fs::remove(path_ / relative); }
  // Replaces the link `relative` by a file holding the original text with `edit` applied.
  void Edit(const std::string& relative,
            const std::function<std::string(std::string)>& edit) const {
    const fs::path file = path_ / relative;
    std::ifstream in(file, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    fs::remove(file);
    std::ofstream(file, std::ios::binary) << edit(std::move(text));
  }

 private:
  fs::path path_;
};

std::string LoadError(const std::string& dir, const MakeHumanOptions& options = {}) {
  try {
    LoadMakeHumanModel(dir, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

constexpr const char* kTargetFile = "targets/macrodetails/asian-male-young.target";

// Line number of the first data line (after the 18-line CC0 header) of a staged target.
long FirstDataLine(const std::string& text) {
  long line = 1;
  for (std::size_t at = 0; at < text.size() && text[at] == '#'; at = text.find('\n', at) + 1)
    ++line;
  return line;
}

TEST(MakeHumanBadInput, MissingFolderIsNamed) {
  EXPECT_EQ(LoadError("/nonexistent/makehuman"), "/nonexistent/makehuman: no such folder");
}

TEST(MakeHumanBadInput, MissingBaseObjIsNamed) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  ScratchFolder scratch(dir, "no_obj");
  scratch.Remove("base/base.obj");
  const std::string message = LoadError(scratch.path());
  EXPECT_NE(message.find("base.obj: cannot open file"), std::string::npos) << message;
}

TEST(MakeHumanBadInput, TruncatedTargetLineNamesFileAndLine) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  ScratchFolder scratch(dir, "truncated");
  long line = 0;
  scratch.Edit(kTargetFile, [&line](std::string text) {
    line = FirstDataLine(text) + 2;
    // Cut the third data line after its second number: "<index> <dx>".
    std::size_t at = 0;
    for (long l = 1; l < line; ++l) at = text.find('\n', at) + 1;
    const std::size_t second_space = text.find(' ', text.find(' ', at) + 1);
    return text.substr(0, second_space) + "\n" + text.substr(text.find('\n', at) + 1);
  });
  const std::string message = LoadError(scratch.path());
  EXPECT_NE(message.find("asian-male-young.target:" + std::to_string(line) + ": "),
            std::string::npos)
      << message;
}

TEST(MakeHumanBadInput, TargetIndexOutOfRangeNamesFileAndLine) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  ScratchFolder scratch(dir, "index");
  long line = 0;
  scratch.Edit(kTargetFile, [&line](std::string text) {
    line = FirstDataLine(text);
    std::size_t at = 0;
    for (long l = 1; l < line; ++l) at = text.find('\n', at) + 1;
    return text.substr(0, at) + "19158 .1 .2 .3\n" + text.substr(at);
  });
  const std::string message = LoadError(scratch.path());
  EXPECT_NE(
      message.find("asian-male-young.target:" + std::to_string(line) + ": vertex index 19158"),
      std::string::npos)
      << message;
}

TEST(MakeHumanBadInput, MalformedSkeletonJsonIsNamed) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  ScratchFolder scratch(dir, "json");
  scratch.Edit("rigs/game_engine.mhskel",
               [](std::string text) { return text.substr(0, text.size() / 2); });
  const std::string message = LoadError(scratch.path());
  EXPECT_NE(message.find("game_engine.mhskel: invalid JSON"), std::string::npos) << message;
}

TEST(MakeHumanBadInput, UnknownJointNameIsNamed) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  ScratchFolder scratch(dir, "joint");
  scratch.Edit("rigs/game_engine.mhskel", [](std::string text) {
    const std::string from = "\"calf_l____tail\"";
    const std::size_t at = text.find(from, text.find("\"bones\""));
    return text.replace(at, from.size(), "\"no_such_joint\"");
  });
  const std::string message = LoadError(scratch.path());
  EXPECT_NE(message.find("game_engine.mhskel: bone "), std::string::npos) << message;
  EXPECT_NE(message.find("unknown joint 'no_such_joint'"), std::string::npos) << message;
}

TEST(MakeHumanBadInput, UnknownParentIsNamed) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  ScratchFolder scratch(dir, "parent");
  scratch.Edit("rigs/game_engine.mhskel", [](std::string text) {
    const std::string from = "\"parent\": \"thigh_l\"";
    const std::size_t at = text.find(from);
    return at == std::string::npos ? text : text.replace(at, from.size(), "\"parent\": \"tail_l\"");
  });
  const std::string message = LoadError(scratch.path());
  EXPECT_NE(message.find("game_engine.mhskel: bone 'calf_l' has the unknown parent 'tail_l'"),
            std::string::npos)
      << message;
}

TEST(MakeHumanBadInput, MissingBoneKeyIsNamed) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  ScratchFolder scratch(dir, "key");
  scratch.Edit("rigs/game_engine.mhskel", [](std::string text) {
    const std::string from = "\"head\": \"calf_l____head\"";
    const std::size_t at = text.find(from);
    return at == std::string::npos ? text : text.replace(at, from.size(), "\"hed\": 0");
  });
  const std::string message = LoadError(scratch.path());
  EXPECT_NE(message.find("game_engine.mhskel: bone 'calf_l' lacks the key 'head'"),
            std::string::npos)
      << message;
}

TEST(MakeHumanBadInput, BoneCycleIsNamed) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  ScratchFolder scratch(dir, "cycle");
  // pelvis -> spine_03 -> ... -> pelvis: the whole body hangs off no root.
  scratch.Edit("rigs/game_engine.mhskel", [](std::string text) {
    const std::string from = "\"parent\": \"Root\"";
    const std::size_t at = text.find(from);
    return at == std::string::npos ? text
                                   : text.replace(at, from.size(), "\"parent\": \"spine_03\"");
  });
  const std::string message = LoadError(scratch.path());
  EXPECT_NE(message.find("game_engine.mhskel: the bone hierarchy has a cycle through '"),
            std::string::npos)
      << message;
}

TEST(MakeHumanBadInput, UnknownBasisAndRigAreRejected) {
  MakeHumanOptions options;
  options.basis = "pca";
  EXPECT_THROW(options.Check(), InputError);
  options.basis = "macro";
  options.rig = "cmu";
  EXPECT_THROW(options.Check(), InputError);
}

TEST(MakeHumanSliders, DefaultWeightsAreTheSixYoungRaceTargets) {
  int nonzero = 0;
  for (const WeightedTarget& t : MacroTargetWeights({})) {
    if (t.weight == 0) continue;
    ++nonzero;
    EXPECT_NE(t.name.find("-young"), std::string::npos) << t.name;
    // The avg/avg universal targets (weight 1/2 each) are empty files upstream.
    EXPECT_NEAR(t.weight, t.name.find("universal") != std::string::npos ? 0.5 : 1.0 / 6.0, 1e-15)
        << t.name;
  }
  EXPECT_EQ(nonzero, 8);
  MakeHumanSliders bad;
  bad.height = 1.5;
  EXPECT_THROW(MacroTargetWeights(bad), InputError);
}

TEST(TargetFile, ReadsSparseDeltasAndRejectsBadLines) {
  const fs::path file =
      fs::temp_directory_path() / ("bodies_target_" + std::to_string(::getpid()) + ".target");
  std::ofstream(file) << "# comment\n3 .5 -.25 1\n\n7 -1e-2 0 +2\n";
  const Target t = ReadTargetFile(file.string(), 10);
  ASSERT_EQ(t.size(), 2);
  EXPECT_EQ(t.indices[1], 7);
  EXPECT_EQ(t.deltas[0], Eigen::Vector3d(0.5, -0.25, 1.0));
  EXPECT_EQ(t.deltas[1], Eigen::Vector3d(-0.01, 0.0, 2.0));
  std::ofstream(file) << "3 .5 -.25 1\n4 .5 nan 1\n";
  try {
    ReadTargetFile(file.string(), 10);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              file.string() + ":2: expected 3 finite deltas after the vertex index");
  }
  fs::remove(file);
}

}  // namespace
}  // namespace bodies
