#pragma once

// The MakeHuman body model (paper §2.1): the hm08 base mesh, its macro targets and a rig, loaded
// from a folder laid out like ../shared/makehuman/ (its README documents every format).
//
// Shape space. MakeHuman 1.1 is multilinear in its macro sliders: a macro target's weight is the
// product of per-slider factors (README, "Modifier -> target weights"), e.g.
// `universal-male-young-maxmuscle-minweight` has weight male * young * maxmuscle * minweight.
// BodyModel needs a linear basis (v = mean + B s, s in [0, 1]), so:
//   mean shape      = MakeHuman's default human (every slider 0.5, each race 1/3), which is
//                     base + 1/6 * sum of the six young race targets;
//   blendshape "X-max" (or "X-min", "gender-female", ...) = MakeHumanMesh(slider X at that
//                     extreme, others at their defaults) - MakeHumanMesh(defaults).
// With the other sliders fixed, every factor is linear on each half-range of one slider
// ([0, 0.5] or [0.5, 1]), so weight w of "X-max" is exactly the mesh at X = 0.5 + 0.5 w, and
// weight w of "X-min" the mesh at X = 0.5 - 0.5 w. Race blendshapes move that race from 1/3 to 1
// (the others to 0); a weight w is then exactly the mesh with race values (1/3 + 2w/3, ...).
//
// The paper's "18 macro meshes": §3 fits a basis of 18 MakeHuman (1.0) meshes of macro body
// variation without listing them. MakeHuman's macro
// targets are files per combination of slider extremes (race x gender x age, gender x age x
// muscle x weight, ...) whose weights are products of slider factors, and exported macro meshes
// are such combinations. Our 14 "macro" blendshapes span the same semantic directions one slider
// at a time: 2 gender + 1 age (older) + 3 race + 2 muscle + 2 weight + 2 height + 2 proportions.
// What a linear span of one-slider differences cannot reproduce are the product (interaction)
// terms of the multilinear model: e.g. gender x muscle (a muscular female body is not "female" +
// "muscular"), race x gender, age x muscle; those bodies are only approximated. Younger-than-
// default ages need the baby/child targets, which are not staged, so there is no "age-young"
// blendshape. Basis "macro+measure" adds the 16 raw `measure-*-{decr,incr}` targets (MakeHuman
// applies those linearly, weight = |slider value|).
//
// Rigs. "game_engine" (default): rigs/game_engine.mhskel (53 bones) with the MPFB2 weights
// rigs/weights.game_engine.json; the weightless `Root` bone is dropped so that `pelvis` is the
// root. "default": rigs/default.mhskel (163 bones, root `root`) with default_weights.mhw,
// normalised as MakeHuman does. Tracked (posed) bones: game_engine spine_01-03, neck_01, head,
// clavicle, upperarm, lowerarm, hand, thigh, calf, foot (19); default spine05-01, neck01, head,
// clavicle, upperarm01, lowerarm01, wrist, upperleg01, lowerleg01, foot (21). Fingers, toes,
// face and twist bones (upperarm02, ...) stay at rest relative to their parents. Joint (bone head)
// positions are means of base-mesh vertex sets (mostly the `joint-*` helper cubes), so they are
// computed on all 19,158 vertices and are linear in the shape weights.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/body_model.h"
#include "model/obj_reader.h"
#include "model/target_file.h"

namespace bodies {

// All base.obj vertices (body, helpers and joint cubes) and the body-group vertices 0..13379.
constexpr int kMakeHumanVertexCount = 19158;
constexpr int kMakeHumanBodyVertexCount = 13380;
// base.obj and the targets are in decimetres.
constexpr double kMetresPerDecimetre = 0.1;

struct MakeHumanOptions {
  std::string basis = "macro";      // "macro" (14 blendshapes) or "macro+measure" (30)
  std::string rig = "game_engine";  // "game_engine" or "default"
  // InputError for an unknown basis or rig.
  void Check() const;
};

// MakeHuman's macro sliders, each in [0, 1]; the defaults are MakeHuman's default human. Race
// values are normalised to sum to 1 when the mesh is built.
struct MakeHumanSliders {
  double gender = 0.5;  // 0 female, 1 male
  double age = 0.5;     // 0.5 = 25 years, 1 = 90 years
  double muscle = 0.5;
  double weight = 0.5;
  double height = 0.5;
  double proportions = 0.5;  // 0 uncommon, 1 ideal
  double african = 1.0 / 3.0;
  double asian = 1.0 / 3.0;
  double caucasian = 1.0 / 3.0;
};

// One staged macro target and its weight for some sliders.
struct WeightedTarget {
  std::string name;  // path under targets/ without ".target", e.g. "macrodetails/asian-male-old"
  double weight = 0;
};

// Weights of the 42 staged macro targets (12 race x gender x age, 18 universal muscle/weight,
// 4 height, 4 proportions) by MakeHuman 1.1's formulas, including those with weight 0. Throws
// InputError for a slider outside [0, 1] or races that do not sum to a positive value.
std::vector<WeightedTarget> MacroTargetWeights(const MakeHumanSliders& sliders);

// base.obj and the staged macro targets, loaded once, to build exact (nonlinear) MakeHuman meshes.
class MakeHumanMacroModel {
 public:
  // Reads DIR/base/base.obj and DIR/targets/macrodetails/**; InputError when one is missing or bad.
  static MakeHumanMacroModel Load(const std::string& dir);

  // All 19,158 vertices (3N, metres) of MakeHuman's mesh for these sliders:
  // base + sum_t weight_t * delta_t over MacroTargetWeights(sliders).
  Eigen::VectorXd Mesh(const MakeHumanSliders& sliders) const;

  const ObjMesh& obj() const { return obj_; }  // positions in decimetres, as in the file
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  ObjMesh obj_;
  std::vector<std::string> target_names_;  // MacroTargetWeights order
  std::vector<Target> targets_;            // decimetres
};

// Convenience: MakeHumanMacroModel::Load(dir).Mesh(sliders).
Eigen::VectorXd MakeHumanMesh(const std::string& dir, const MakeHumanSliders& sliders);

// Bone heads (3J, metres, in LoadMakeHumanModel's bone order) of options.rig for any full mesh
// `positions` (3 x 19,158, metres): the means of each head joint's vertex set.
Eigen::VectorXd MakeHumanBoneHeads(const std::string& dir, const MakeHumanOptions& options,
                                   const Eigen::VectorXd& positions);

// The BodyModel of the folder `dir` (layout of ../shared/makehuman/): 13,380 body vertices,
// 26,756 triangles with per-corner UVs, the blendshapes of options.basis (names in the header
// comment: gender-female, gender-male, age-old, race-african, race-asian, race-caucasian,
// muscle-min, muscle-max, weight-min, weight-max, height-min, height-max, proportions-uncommon,
// proportions-ideal, then for "macro+measure" the measure-*-{decr,incr} target names), the rig of
// options.rig, the 15 tracker landmarks. Throws InputError (one line naming the file and, where
// it applies, the line) for a missing folder or file, malformed data, unknown joint or parent
// names, or a cycle in the bone hierarchy.
BodyModel LoadMakeHumanModel(const std::string& dir, const MakeHumanOptions& options = {});
// Same, reusing already loaded base mesh and macro targets (e.g. to build several bases or rigs).
BodyModel LoadMakeHumanModel(const MakeHumanMacroModel& macro,
                             const MakeHumanOptions& options = {});

}  // namespace bodies
