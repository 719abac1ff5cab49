#include "measure/measurements.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "model/default_model.h"
#include "model/makehuman.h"
#include "model/primitive_models.h"
#include "testing/shared_data.h"

namespace bodies {
namespace {

// Throws unless `call` raises an InputError whose message contains `expected`.
template <class Call>
void ExpectInputError(Call&& call, const std::string& expected) {
  try {
    call();
    ADD_FAILURE() << "no InputError; expected one containing '" << expected << "'";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(expected), std::string::npos) << error.what();
  }
}

TEST(Measurements, ModelWithoutTrackerLandmarksNamesTheMissingOne) {
  const BodyModel cylinder = MakeCylinderModel();
  ExpectInputError([&] { MeasureBody(cylinder, Eigen::VectorXd()); },
                   "cylinder: measurements need the landmark 'left_shoulder'");
}

// A cylinder given the anchor landmarks of a person: it has no legs, so the crotch scan must fail
// with a message, not a crash or NaN.
BodyModel CylinderWithPersonLandmarks() {
  BodyModel model = MakeCylinderModel();
  model.landmarks.clear();
  auto add = [&](const char* name, int bone, double x, double y) {
    Landmark landmark;
    landmark.name = name;
    landmark.bone = bone;
    landmark.mean = Eigen::Vector3d(x, y, 0);
    landmark.basis = BasisMatrix::Zero(3, model.num_shapes());
    model.landmarks.push_back(landmark);
  };
  add("left_shoulder", 2, 0.05, 0.85);
  add("right_shoulder", 2, -0.05, 0.85);
  add("left_elbow", 2, 0.05, 0.7);
  add("right_elbow", 2, -0.05, 0.7);
  add("left_hip", 1, 0.05, 0.5);
  add("right_hip", 1, -0.05, 0.5);
  add("left_knee", 0, 0.05, 0.2);
  add("right_knee", 0, -0.05, 0.2);
  return model;
}

TEST(Measurements, BodyWithoutLegsReportsThatTheCrotchWasNotFound) {
  const BodyModel model = CylinderWithPersonLandmarks();
  ExpectInputError([&] { MeasureBody(model, Eigen::VectorXd()); },
                   "cylinder: crotch height not found");
}

TEST(Measurements, WrongShapeSizeIsAnInputError) {
  const BodyModel model = CylinderWithPersonLandmarks();
  ExpectInputError([&] { MeasureBody(model, Eigen::VectorXd::Zero(5)); },
                   "shape has 5 weights, the model has 2");
}

TEST(Measurements, NonFiniteShapeIsAnInputError) {
  const BodyModel model = CylinderWithPersonLandmarks();
  const Eigen::VectorXd shape = Eigen::Vector2d(0.5, std::nan(""));
  ExpectInputError([&] { MeasureBody(model, shape); },
                   "cylinder: the rest vertices of this shape are not finite");
}

TEST(Measurements, ArmTrianglesFollowTheUpperArmBoneAndItsDescendants) {
  // The elbow sits on bone "top", whose head (y = 0.6) is the ancestor head nearest to the
  // shoulder: the top third of the cylinder is "arm".
  const BodyModel model = CylinderWithPersonLandmarks();
  BodyMeasurer measurer(model);
  int arm = 0;
  for (int t = 0; t < model.num_triangles(); ++t) {
    const Eigen::Vector3i& tri = model.triangles[t];
    double y = 0;
    for (int k = 0; k < 3; ++k) y += model.vertex_mean[3 * tri[k] + 1] / 3;
    const bool expected_arm = y > 0.6 + 0.03;  // clear of the skinning blend zone
    if (y > 0.6 + 0.03 || y < 0.6 - 0.03) {
      EXPECT_EQ(measurer.arm_triangles()[t], expected_arm);
    }
    arm += measurer.arm_triangles()[t];
  }
  EXPECT_GT(arm, model.num_triangles() / 4);
  EXPECT_LT(arm, model.num_triangles() / 2);
}

TEST(Measurements, JsonHasTheDesignKeysInCentimetres) {
  Measurements m;
  m.upper_arm_cm = 30;
  m.thigh_cm = 55;
  m.chest_cm = 95;
  m.waist_cm = 80;
  m.hips_cm = 100;
  m.height_cm = 170;
  m.crotch_height_cm = 78;
  m.armpit_height_cm = 125;
  m.buttock_height_cm = 88;
  const nlohmann::json j = MeasurementsToJson(m);
  EXPECT_EQ(j.size(), 6u);
  EXPECT_EQ(j.at("upper_arm"), 30.0);
  EXPECT_EQ(j.at("thigh"), 55.0);
  EXPECT_EQ(j.at("chest"), 95.0);
  EXPECT_EQ(j.at("waist"), 80.0);
  EXPECT_EQ(j.at("hips"), 100.0);
  EXPECT_EQ(j.at("height"), 170.0);
  const nlohmann::json landmarks = LandmarkHeightsToJson(m);
  EXPECT_EQ(landmarks.at("crotch"), 78.0);
  EXPECT_EQ(landmarks.at("armpit"), 125.0);
  EXPECT_EQ(landmarks.at("buttock"), 88.0);
}

// --- MakeHuman (shared data) ---

class MakeHumanMeasurements : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string dir = testing::SharedPath("makehuman");
    if (dir.empty()) return;
    MakeHumanOptions options;
    options.basis = "macro+measure";
    model_ = std::make_unique<BodyModel>(LoadMakeHumanModel(dir, options));
    measurer_ = std::make_unique<BodyMeasurer>(*model_);
  }
  static void TearDownTestSuite() {
    measurer_.reset();
    model_.reset();
  }
  Eigen::VectorXd Shape(const std::string& name, double weight) const {
    Eigen::VectorXd shape = Eigen::VectorXd::Zero(model_->num_shapes());
    const int k = model_->FindBlendshape(name);
    EXPECT_GE(k, 0) << name;
    if (k >= 0) shape[k] = weight;
    return shape;
  }
  static std::unique_ptr<BodyModel> model_;
  static std::unique_ptr<BodyMeasurer> measurer_;
};
std::unique_ptr<BodyModel> MakeHumanMeasurements::model_;
std::unique_ptr<BodyMeasurer> MakeHumanMeasurements::measurer_;

void Print(const char* label, const Measurements& m) {
  std::printf(
      "%s: height %.1f chest %.1f waist %.1f hips %.1f thigh %.1f (L %.1f R %.1f) "
      "upper_arm %.1f (L %.1f R %.1f) | y_c %.1f y_b %.1f y_a %.1f waist@ %.1f cm\n",
      label, m.height_cm, m.chest_cm, m.waist_cm, m.hips_cm, m.thigh_cm, m.thigh_left_cm,
      m.thigh_right_cm, m.upper_arm_cm, m.upper_arm_left_cm, m.upper_arm_right_cm,
      m.crotch_height_cm, m.buttock_height_cm, m.armpit_height_cm, m.waist_height_cm);
}

TEST_F(MakeHumanMeasurements, DefaultHumanIsPlausibleWithOrderedLandmarks) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  const auto start = std::chrono::steady_clock::now();
  const Measurements m = measurer_->Measure(Eigen::VectorXd());
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  Print("MakeHuman default human", m);
  std::printf("BodyMeasurer::Measure took %.1f ms\n", ms);
  // The README's base-mesh figures: the default human is 165.9 cm tall.
  EXPECT_NEAR(m.height_cm, 165.9, 0.2);
  EXPECT_LT(m.crotch_height_cm, m.buttock_height_cm);
  EXPECT_LT(m.buttock_height_cm, m.waist_height_cm);
  EXPECT_LT(m.waist_height_cm, m.chest_height_cm);
  EXPECT_LT(m.chest_height_cm, m.armpit_height_cm);
  // Adult proportions: crotch near 0.45 of the stature, armpit near 0.72.
  EXPECT_NEAR(m.crotch_height_cm / m.height_cm, 0.45, 0.05);
  EXPECT_NEAR(m.armpit_height_cm / m.height_cm, 0.73, 0.05);
  EXPECT_GT(m.chest_cm, 75);
  EXPECT_LT(m.chest_cm, 115);
  EXPECT_GT(m.waist_cm, 60);
  EXPECT_LT(m.waist_cm, m.chest_cm);
  EXPECT_LT(m.waist_cm, m.hips_cm);
  EXPECT_GT(m.hips_cm, 80);
  EXPECT_LT(m.hips_cm, 115);
  EXPECT_GT(m.thigh_cm, 40);
  EXPECT_LT(m.thigh_cm, 65);
  EXPECT_GT(m.upper_arm_cm, 20);
  EXPECT_LT(m.upper_arm_cm, 35);
  // The mesh is left/right symmetric.
  EXPECT_NEAR(m.thigh_left_cm, m.thigh_right_cm, 0.3);
  EXPECT_NEAR(m.upper_arm_left_cm, m.upper_arm_right_cm, 0.3);
}

// Each measure-*-circ-incr target must raise its own measurement more than any other.
struct TargetCase {
  const char* blendshape;
  const char* measurement;
};

TEST_F(MakeHumanMeasurements, EachCircumferenceTargetRaisesItsOwnMeasurementMost) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  const nlohmann::json base = MeasurementsToJson(measurer_->Measure(Eigen::VectorXd()));
  const TargetCase cases[] = {{"measure-waist-circ-incr", "waist"},
                              {"measure-hips-circ-incr", "hips"},
                              {"measure-thigh-circ-incr", "thigh"},
                              {"measure-upperarm-circ-incr", "upper_arm"},
                              {"measure-bust-circ-incr", "chest"}};
  for (const TargetCase& c : cases) {
    const Measurements m = measurer_->Measure(Shape(c.blendshape, 1.0));
    Print(c.blendshape, m);
    const nlohmann::json shaped = MeasurementsToJson(m);
    std::string largest;
    double largest_gain = -1e9;
    for (const auto& [key, value] : shaped.items()) {
      const double gain = value.get<double>() - base.at(key).get<double>();
      if (gain > largest_gain) {
        largest_gain = gain;
        largest = key;
      }
    }
    EXPECT_EQ(largest, c.measurement) << c.blendshape;
    EXPECT_GT(largest_gain, 1.0) << c.blendshape;  // cm
  }
}

// Planes are placed from the soles and sites from landmarks, so moving the whole body changes
// nothing; a tolerance of 0.1 cm allows a bisection step decided the other way by rounding.
TEST_F(MakeHumanMeasurements, MovingTheBodyLeavesMeasurementsUnchanged) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  BodyModel moved = *model_;
  const Eigen::Vector3d offset(0.31, 0.87, -0.42);
  for (int i = 0; i < moved.num_vertices(); ++i) moved.vertex_mean.segment<3>(3 * i) += offset;
  for (Landmark& landmark : moved.landmarks) landmark.mean += offset;
  const Eigen::VectorXd shape = Shape("weight-max", 0.6);
  const nlohmann::json original = MeasurementsToJson(measurer_->Measure(shape));
  const nlohmann::json shifted = MeasurementsToJson(MeasureBody(moved, shape));
  for (const auto& [key, value] : original.items()) {
    EXPECT_NEAR(shifted.at(key).get<double>(), value.get<double>(), 0.1) << key;
  }
}

// No measurement jumps (a landmark switching to another contour or plateau would): along
// gender-male in steps of 0.05, each value moves less than 1 cm per step (the largest smooth
// change, height, is about 0.35 cm per step).
TEST_F(MakeHumanMeasurements, MeasurementsChangeSmoothlyWithShape) {
  BODIES_REQUIRE_SHARED(dir, "makehuman");
  auto values = [](const Measurements& m) {
    return std::vector<double>{m.upper_arm_cm,     m.thigh_cm,         m.chest_cm,
                               m.waist_cm,         m.hips_cm,          m.height_cm,
                               m.crotch_height_cm, m.armpit_height_cm, m.buttock_height_cm};
  };
  std::vector<double> previous = values(measurer_->Measure(Shape("gender-male", 0.0)));
  for (int step = 1; step <= 10; ++step) {
    const std::vector<double> current =
        values(measurer_->Measure(Shape("gender-male", 0.05 * step)));
    for (std::size_t i = 0; i < current.size(); ++i) {
      EXPECT_LT(std::abs(current[i] - previous[i]), 1.0) << "value " << i << " at step " << step;
    }
    previous = current;
  }
}

// --- the embedded default model ---

TEST(DefaultModelMeasurements, LieInPlausibleAdultRanges) {
  const Measurements m = MeasureBody(DefaultBodyModel(), Eigen::VectorXd());
  Print("default model", m);
  EXPECT_GT(m.height_cm, 160);
  EXPECT_LT(m.height_cm, 185);
  EXPECT_GT(m.chest_cm, 85);
  EXPECT_LT(m.chest_cm, 110);
  EXPECT_GT(m.waist_cm, 70);
  EXPECT_LT(m.waist_cm, 95);
  EXPECT_GT(m.hips_cm, 90);
  EXPECT_LT(m.hips_cm, 110);
  EXPECT_GT(m.thigh_cm, 50);
  EXPECT_LT(m.thigh_cm, 62);
  EXPECT_GT(m.upper_arm_cm, 26);
  EXPECT_LT(m.upper_arm_cm, 34);
  EXPECT_LT(m.crotch_height_cm, m.buttock_height_cm);
  EXPECT_LT(m.buttock_height_cm, m.armpit_height_cm);
}

}  // namespace
}  // namespace bodies
