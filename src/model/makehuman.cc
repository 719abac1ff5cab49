#include "model/makehuman.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <utility>

#include "core/error.h"
#include "core/json_file.h"
#include "core/parallel.h"

namespace bodies {
namespace {

using Json = nlohmann::ordered_json;

// --- MakeHuman 1.1 macro factors (README, "Modifier -> target weights") ---

// Age: a = 0.5 is 25 years; MakeHuman's piecewise-linear age factors below that.
constexpr double kAgeYoungSlope = 3.2;
constexpr double kAgeYoungStart = 0.1875;
// Weights whose normalised value is at most this are dropped (MakeHuman's own cutoff).
constexpr double kMinSkinningWeight = 1e-4;
// A rotation plane this close to containing the bone gives no roll direction; use roll 0.
constexpr double kDegeneratePlane = 1e-9;

constexpr const char* kRaces[] = {"african", "asian", "caucasian"};
constexpr const char* kGenders[] = {"female", "male"};
constexpr const char* kLevels[] = {"min", "average", "max"};

// The per-token factors whose product is a macro target's weight.
std::map<std::string, double> MacroFactors(const MakeHumanSliders& s) {
  const auto check = [](double value, const char* name) {
    if (!(value >= 0.0 && value <= 1.0)) {
      ThrowInputError("MakeHuman sliders", std::string(name) + " must be in [0, 1]");
    }
  };
  check(s.gender, "gender");
  check(s.age, "age");
  check(s.muscle, "muscle");
  check(s.weight, "weight");
  check(s.height, "height");
  check(s.proportions, "proportions");
  check(s.african, "african");
  check(s.asian, "asian");
  check(s.caucasian, "caucasian");
  const double race_sum = s.african + s.asian + s.caucasian;
  if (!(race_sum > 0)) ThrowInputError("MakeHuman sliders", "race values must not all be 0");

  std::map<std::string, double> f;
  f["universal"] = 1.0;
  f["african"] = s.african / race_sum;
  f["asian"] = s.asian / race_sum;
  f["caucasian"] = s.caucasian / race_sum;
  f["male"] = s.gender;
  f["female"] = 1.0 - s.gender;
  if (s.age < 0.5) {
    // baby and child would take the rest, but their targets are not staged.
    f["young"] = std::max(0.0, kAgeYoungSlope * (s.age - kAgeYoungStart));
    f["old"] = 0.0;
  } else {
    f["old"] = 2.0 * s.age - 1.0;
    f["young"] = 1.0 - f["old"];
  }
  const auto levels = [&f](const std::string& what, double x, bool with_average) {
    const double max = std::max(0.0, 2.0 * x - 1.0);
    const double min = std::max(0.0, 1.0 - 2.0 * x);
    f["max" + what] = max;
    f["min" + what] = min;
    if (with_average) f["average" + what] = 1.0 - (max + min);
  };
  levels("muscle", s.muscle, true);
  levels("weight", s.weight, true);
  levels("height", s.height, false);
  f["idealproportions"] = std::max(0.0, 2.0 * s.proportions - 1.0);
  f["uncommonproportions"] = std::max(0.0, 1.0 - 2.0 * s.proportions);
  return f;
}

// The 42 staged macro targets, paths under targets/ without the extension.
const std::vector<std::string>& MacroTargetNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const char* race : kRaces) {
      for (const char* gender : kGenders) {
        for (const char* age : {"young", "old"}) {
          out.push_back(std::string("macrodetails/") + race + "-" + gender + "-" + age);
        }
      }
    }
    for (const char* gender : kGenders) {
      for (const char* muscle : kLevels) {
        for (const char* weight : kLevels) {
          out.push_back(std::string("macrodetails/universal-") + gender + "-young-" + muscle +
                        "muscle-" + weight + "weight");
        }
      }
    }
    for (const char* gender : kGenders) {
      for (const char* height : {"min", "max"}) {
        out.push_back(std::string("macrodetails/height/") + gender +
                      "-young-averagemuscle-averageweight-" + height + "height");
      }
    }
    for (const char* gender : kGenders) {
      for (const char* kind : {"ideal", "uncommon"}) {
        out.push_back(std::string("macrodetails/proportions/") + gender +
                      "-young-averagemuscle-averageweight-" + kind + "proportions");
      }
    }
    return out;
  }();
  return names;
}

// Product of the factors named by the '-'-separated tokens of the file name (after the last '/').
double TargetWeight(const std::string& name, const std::map<std::string, double>& factors) {
  const std::string file = name.substr(name.rfind('/') + 1);
  double weight = 1.0;
  std::size_t begin = 0;
  while (begin <= file.size()) {
    std::size_t end = file.find('-', begin);
    if (end == std::string::npos) end = file.size();
    const auto it = factors.find(file.substr(begin, end - begin));
    BODIES_CHECK(it != factors.end(), "macro target token without a factor: " + name);
    weight *= it->second;
    begin = end + 1;
  }
  return weight;
}

// --- blendshape definitions ---

struct MacroBlendshape {
  const char* name;
  MakeHumanSliders sliders;
};

std::vector<MacroBlendshape> MacroBlendshapes() {
  const MakeHumanSliders defaults;
  std::vector<MacroBlendshape> out;
  // A slider's two extremes, all other sliders at their defaults.
  const auto extremes = [&](double MakeHumanSliders::*slider, const char* low, const char* high) {
    MakeHumanSliders s = defaults;
    s.*slider = 0.0;
    if (low) out.push_back({low, s});
    s.*slider = 1.0;
    out.push_back({high, s});
  };
  extremes(&MakeHumanSliders::gender, "gender-female", "gender-male");
  extremes(&MakeHumanSliders::age, nullptr, "age-old");  // no staged baby/child targets
  const std::pair<const char*, double MakeHumanSliders::*> races[] = {
      {"race-african", &MakeHumanSliders::african},
      {"race-asian", &MakeHumanSliders::asian},
      {"race-caucasian", &MakeHumanSliders::caucasian}};
  for (const auto& [name, race] : races) {
    MakeHumanSliders s = defaults;
    s.african = s.asian = s.caucasian = 0.0;
    s.*race = 1.0;
    out.push_back({name, s});
  }
  extremes(&MakeHumanSliders::muscle, "muscle-min", "muscle-max");
  extremes(&MakeHumanSliders::weight, "weight-min", "weight-max");
  extremes(&MakeHumanSliders::height, "height-min", "height-max");
  extremes(&MakeHumanSliders::proportions, "proportions-uncommon", "proportions-ideal");
  return out;
}

// The 8 staged measurement modifiers (README, "Targets"); each has a -decr and an -incr target.
constexpr const char* kMeasureModifiers[] = {"measure-bust-circ",       "measure-waist-circ",
                                             "measure-hips-circ",       "measure-thigh-circ",
                                             "measure-upperarm-circ",   "measure-shoulder-dist",
                                             "measure-upperarm-length", "measure-upperleg-height"};

// --- rigs ---

struct RigSpec {
  const char* skeleton_file;         // under rigs/
  const char* default_weights_file;  // under rigs/, when the skeleton names none
  // The body bones the tracker poses (fingers, toes and face stay at rest).
  std::vector<std::string> tracked;
  // Bones that carry the landmarks, per TrackerJointNames() entry; "" = the spine bone nearest to
  // the point (torso).
  std::vector<std::string> landmark_bones;
  std::vector<std::string> spine;  // candidates for the torso landmark
};

RigSpec GameEngineRig() {
  return {"game_engine.mhskel",
          "weights.game_engine.json",
          {"spine_01", "spine_02", "spine_03", "neck_01", "head", "clavicle_l", "clavicle_r",
           "upperarm_l", "upperarm_r", "lowerarm_l", "lowerarm_r", "hand_l", "hand_r", "thigh_l",
           "thigh_r", "calf_l", "calf_r", "foot_l", "foot_r"},
          {"head", "neck_01", "", "upperarm_l", "lowerarm_l", "hand_l", "upperarm_r", "lowerarm_r",
           "hand_r", "thigh_l", "calf_l", "foot_l", "thigh_r", "calf_r", "foot_r"},
          {"spine_01", "spine_02", "spine_03"}};
}

RigSpec DefaultRig() {
  return {
      "default.mhskel",
      "default_weights.mhw",
      {"spine05",      "spine04",    "spine03",    "spine02",      "spine01",      "neck01",
       "head",         "clavicle.L", "clavicle.R", "upperarm01.L", "upperarm01.R", "lowerarm01.L",
       "lowerarm01.R", "wrist.L",    "wrist.R",    "upperleg01.L", "upperleg01.R", "lowerleg01.L",
       "lowerleg01.R", "foot.L",     "foot.R"},
      {"head", "neck01", "", "upperarm01.L", "lowerarm01.L", "wrist.L", "upperarm01.R",
       "lowerarm01.R", "wrist.R", "upperleg01.L", "lowerleg01.L", "foot.L", "upperleg01.R",
       "lowerleg01.R", "foot.R"},
      {"spine05", "spine04", "spine03", "spine02", "spine01"}};
}

// The base.obj joint cubes that define the 15 tracker joints (DESIGN.md), in TrackerJointNames()
// order; head is the midpoint of two cubes.
const std::vector<std::vector<std::string>>& LandmarkGroups() {
  static const std::vector<std::vector<std::string>> groups = {
      {"joint-head", "joint-head-2"}, {"joint-neck"},    {"joint-spine-2"},
      {"joint-l-shoulder"},           {"joint-l-elbow"}, {"joint-l-hand"},
      {"joint-r-shoulder"},           {"joint-r-elbow"}, {"joint-r-hand"},
      {"joint-l-upper-leg"},          {"joint-l-knee"},  {"joint-l-ankle"},
      {"joint-r-upper-leg"},          {"joint-r-knee"},  {"joint-r-ankle"}};
  return groups;
}

Json ReadJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, "cannot open file");
  try {
    return Json::parse(in, JsonDepthLimit<Json>(path));
  } catch (const Json::exception& e) {
    ThrowInputError(path, std::string("invalid JSON: ") + e.what());
  }
}

const Json& Member(const Json& object, const std::string& key, const std::string& path,
                   const std::string& where) {
  if (!object.is_object() || !object.contains(key)) {
    ThrowInputError(path, where + " lacks the key '" + key + "'");
  }
  return object[key];
}

std::string StringMember(const Json& object, const std::string& key, const std::string& path,
                         const std::string& where) {
  const Json& value = Member(object, key, path, where);
  if (!value.is_string()) ThrowInputError(path, where + ": '" + key + "' must be a string");
  return value.get<std::string>();
}

struct RigBone {
  std::string name;
  std::string parent;  // "" for a root
  std::string head;    // joint names
  std::string tail;
  double roll = 0;    // game_engine style
  std::string plane;  // default style (rotation_plane), "" when none
};

struct Rig {
  std::vector<RigBone> bones;  // parent-first
  std::map<std::string, std::vector<int>> joints;
  std::map<std::string, std::vector<std::string>> planes;
  std::string weights_file;
};

// Parses a .mhskel and orders its bones parent-first (depth first, children in file order),
// checking joint, plane and parent names and rejecting cycles.
Rig ReadRigFile(const std::string& path) {
  const Json root = ReadJson(path);
  Rig rig;
  const Json& joints = Member(root, "joints", path, "the skeleton");
  if (!joints.is_object()) ThrowInputError(path, "'joints' must be an object");
  for (const auto& [name, list] : joints.items()) {
    if (!list.is_array() || list.empty()) {
      ThrowInputError(path, "joint '" + name + "' must be a non-empty list of vertex indices");
    }
    std::vector<int> indices;
    for (const Json& v : list) {
      if (!v.is_number_integer() || v.get<long>() < 0 || v.get<long>() >= kMakeHumanVertexCount) {
        ThrowInputError(path, "joint '" + name + "' has a vertex index outside [0, " +
                                  std::to_string(kMakeHumanVertexCount) + ")");
      }
      indices.push_back(v.get<int>());
    }
    rig.joints[name] = std::move(indices);
  }
  if (root.contains("planes")) {
    for (const auto& [name, list] : root["planes"].items()) {
      std::vector<std::string> names;
      if (!list.is_array() || list.size() != 3) {
        ThrowInputError(path, "plane '" + name + "' must list 3 joint names");
      }
      for (const Json& j : list) {
        if (!j.is_string() || !rig.joints.count(j.get<std::string>())) {
          ThrowInputError(path, "plane '" + name + "' names an unknown joint");
        }
        names.push_back(j.get<std::string>());
      }
      rig.planes[name] = std::move(names);
    }
  }
  if (root.contains("weights_file") && root["weights_file"].is_string()) {
    rig.weights_file = root["weights_file"].get<std::string>();
  }
  const Json& bones = Member(root, "bones", path, "the skeleton");
  if (!bones.is_object() || bones.empty())
    ThrowInputError(path, "'bones' must be a non-empty object");
  std::vector<RigBone> file_order;
  for (const auto& [name, b] : bones.items()) {
    const std::string where = "bone '" + name + "'";
    RigBone bone;
    bone.name = name;
    const Json& parent = Member(b, "parent", path, where);
    if (parent.is_string()) {
      bone.parent = parent.get<std::string>();
    } else if (!parent.is_null()) {
      ThrowInputError(path, where + ": 'parent' must be a bone name or null");
    }
    bone.head = StringMember(b, "head", path, where);
    bone.tail = StringMember(b, "tail", path, where);
    for (const std::string* joint : {&bone.head, &bone.tail}) {
      if (!rig.joints.count(*joint)) {
        ThrowInputError(path, where + " names the unknown joint '" + *joint + "'");
      }
    }
    if (b.contains("roll")) {
      if (!b["roll"].is_number() || !std::isfinite(b["roll"].get<double>())) {
        ThrowInputError(path, where + ": 'roll' must be a finite number");
      }
      bone.roll = b["roll"].get<double>();
    }
    if (b.contains("rotation_plane") && b["rotation_plane"].is_string()) {
      bone.plane = b["rotation_plane"].get<std::string>();
      if (!rig.planes.count(bone.plane)) {
        ThrowInputError(path, where + " names the unknown plane '" + bone.plane + "'");
      }
    }
    file_order.push_back(std::move(bone));
  }
  // Parent-first order by a depth-first walk from the roots; bones never reached sit on a cycle.
  std::map<std::string, int> index_of;
  for (int i = 0; i < static_cast<int>(file_order.size()); ++i) index_of[file_order[i].name] = i;
  std::vector<std::vector<int>> children(file_order.size());
  std::vector<int> roots;
  for (int i = 0; i < static_cast<int>(file_order.size()); ++i) {
    const RigBone& bone = file_order[i];
    if (bone.parent.empty()) {
      roots.push_back(i);
      continue;
    }
    const auto it = index_of.find(bone.parent);
    if (it == index_of.end()) {
      ThrowInputError(path,
                      "bone '" + bone.name + "' has the unknown parent '" + bone.parent + "'");
    }
    children[it->second].push_back(i);
  }
  std::vector<int> stack(roots.rbegin(), roots.rend());
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    rig.bones.push_back(file_order[i]);
    for (auto c = children[i].rbegin(); c != children[i].rend(); ++c) stack.push_back(*c);
  }
  if (rig.bones.size() != file_order.size()) {
    for (const RigBone& bone : file_order) {
      if (std::none_of(rig.bones.begin(), rig.bones.end(),
                       [&](const RigBone& b) { return b.name == bone.name; })) {
        ThrowInputError(path, "the bone hierarchy has a cycle through '" + bone.name + "'");
      }
    }
  }
  return rig;
}

// weights: {bone: [[vertex, weight], ...]} (.mhw and MPFB2 JSON share this shape).
std::map<std::string, std::vector<std::pair<int, double>>> ReadWeights(const std::string& path) {
  const Json root = ReadJson(path);
  const Json& weights = Member(root, "weights", path, "the weights file");
  if (!weights.is_object()) ThrowInputError(path, "'weights' must be an object");
  std::map<std::string, std::vector<std::pair<int, double>>> out;
  for (const auto& [bone, list] : weights.items()) {
    auto& entries = out[bone];
    if (!list.is_array()) ThrowInputError(path, "weights of '" + bone + "' must be a list");
    for (const Json& pair : list) {
      if (!pair.is_array() || pair.size() != 2 || !pair[0].is_number_integer() ||
          !pair[1].is_number()) {
        ThrowInputError(path, "weights of '" + bone + "' must be [vertex, weight] pairs");
      }
      const long v = pair[0].get<long>();
      const double w = pair[1].get<double>();
      if (v < 0 || v >= kMakeHumanVertexCount) {
        ThrowInputError(path, "weights of '" + bone + "' name a vertex outside [0, " +
                                  std::to_string(kMakeHumanVertexCount) + ")");
      }
      if (!(std::isfinite(w) && w >= 0)) {
        ThrowInputError(path, "weights of '" + bone + "' must be finite and non-negative");
      }
      entries.emplace_back(static_cast<int>(v), w);
    }
  }
  return out;
}

Eigen::Vector3d Centroid(const Eigen::VectorXd& positions, const std::vector<int>& indices) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const int i : indices) sum += positions.segment<3>(3 * i);
  return sum / static_cast<double>(indices.size());
}

// Roll (radians about the bone's +Y) that turns the bone's X axis into the one MakeHuman derives
// from a rotation plane (skeleton.py getMatrix: z = y x n, x = y x z, with n the plane normal).
double RollFromPlane(const Eigen::Vector3d& head, const Eigen::Vector3d& tail,
                     const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                     const Eigen::Vector3d& p3) {
  const Eigen::Vector3d y = (tail - head).normalized();
  const Eigen::Vector3d normal = (p3 - p2).normalized().cross((p2 - p1).normalized());
  const Eigen::Vector3d z = y.cross(normal);
  if (!(z.norm() > kDegeneratePlane) || !y.allFinite()) return 0.0;
  const Eigen::Vector3d x = y.cross(z.normalized());
  const Eigen::Matrix3d unrolled = BoneFrameFromHeadTailRoll(head, tail, 0.0);
  // Rolling by r about Y turns X into cos r X0 - sin r Z0 (ElementaryRotation about Y).
  return std::atan2(-x.dot(unrolled.col(2)), x.dot(unrolled.col(0)));
}

std::string Join(const std::string& a, const std::string& b) {
  return (std::filesystem::path(a) / b).string();
}

RigSpec SpecOf(const MakeHumanOptions& options) {
  return options.rig == "default" ? DefaultRig() : GameEngineRig();
}

struct LoadedRig {
  Rig rig;
  std::map<std::string, std::vector<std::pair<int, double>>> weights;
  std::string skeleton_path;
  std::string weights_path;
};

// Reads the skeleton and its weights and drops weightless roots with a single child
// (game_engine's `Root`), so that the pelvis is the root.
LoadedRig LoadRig(const std::string& dir, const RigSpec& spec) {
  LoadedRig out;
  const std::string rigs_dir = Join(dir, "rigs");
  out.skeleton_path = Join(rigs_dir, spec.skeleton_file);
  out.rig = ReadRigFile(out.skeleton_path);
  Rig& rig = out.rig;
  out.weights_path =
      Join(rigs_dir, rig.weights_file.empty() ? spec.default_weights_file : rig.weights_file);
  out.weights = ReadWeights(out.weights_path);
  while (!rig.bones.empty()) {
    const std::string root = rig.bones[0].name;
    const auto it = out.weights.find(root);
    const bool weightless = it == out.weights.end() || it->second.empty();
    const auto child_count = std::count_if(rig.bones.begin(), rig.bones.end(),
                                           [&](const RigBone& b) { return b.parent == root; });
    if (!weightless || child_count != 1) break;
    rig.bones.erase(rig.bones.begin());
    for (RigBone& b : rig.bones) {
      if (b.parent == root) b.parent.clear();
    }
  }
  const auto root_count = std::count_if(rig.bones.begin(), rig.bones.end(),
                                        [](const RigBone& b) { return b.parent.empty(); });
  if (root_count != 1) {
    ThrowInputError(out.skeleton_path, std::to_string(root_count) + " root bones; expected one");
  }
  return out;
}

}  // namespace

void MakeHumanOptions::Check() const {
  if (basis != "macro" && basis != "macro+measure") {
    ThrowInputError("MakeHuman options", "unknown basis '" + basis + "' (macro, macro+measure)");
  }
  if (rig != "game_engine" && rig != "default") {
    ThrowInputError("MakeHuman options", "unknown rig '" + rig + "' (game_engine, default)");
  }
}

std::vector<WeightedTarget> MacroTargetWeights(const MakeHumanSliders& sliders) {
  const std::map<std::string, double> factors = MacroFactors(sliders);
  std::vector<WeightedTarget> out;
  for (const std::string& name : MacroTargetNames())
    out.push_back({name, TargetWeight(name, factors)});
  return out;
}

MakeHumanMacroModel MakeHumanMacroModel::Load(const std::string& dir) {
  if (!std::filesystem::is_directory(dir)) ThrowInputError(dir, "no such folder");
  MakeHumanMacroModel model;
  model.dir_ = dir;
  const std::string obj_path = Join(dir, "base/base.obj");
  model.obj_ = ReadObj(obj_path);
  if (model.obj_.num_vertices() != kMakeHumanVertexCount) {
    ThrowInputError(obj_path, "expected " + std::to_string(kMakeHumanVertexCount) +
                                  " vertices (hm08), found " +
                                  std::to_string(model.obj_.num_vertices()));
  }
  model.target_names_ = MacroTargetNames();
  // Parsing dominates the load, and the files are independent: read them in parallel. Errors are
  // collected per file and the first in file order is reported, so the message is deterministic.
  const std::size_t count = model.target_names_.size();
  model.targets_.resize(count);
  std::vector<std::string> errors(count);
  ParallelFor(count, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t t = begin; t < end; ++t) {
      try {
        model.targets_[t] = ReadTargetFile(
            Join(dir, "targets/" + model.target_names_[t] + ".target"), kMakeHumanVertexCount);
      } catch (const InputError& e) {
        errors[t] = e.what();
      }
    }
  });
  for (const std::string& error : errors) {
    if (!error.empty()) throw InputError(error);
  }
  return model;
}

Eigen::VectorXd MakeHumanMacroModel::Mesh(const MakeHumanSliders& sliders) const {
  Eigen::VectorXd mesh = kMetresPerDecimetre * obj_.positions;
  const std::vector<WeightedTarget> weights = MacroTargetWeights(sliders);
  for (std::size_t t = 0; t < targets_.size(); ++t) {
    targets_[t].AddTo(weights[t].weight, kMetresPerDecimetre, mesh);
  }
  return mesh;
}

Eigen::VectorXd MakeHumanMesh(const std::string& dir, const MakeHumanSliders& sliders) {
  return MakeHumanMacroModel::Load(dir).Mesh(sliders);
}

Eigen::VectorXd MakeHumanBoneHeads(const std::string& dir, const MakeHumanOptions& options,
                                   const Eigen::VectorXd& positions) {
  options.Check();
  if (positions.size() != 3 * kMakeHumanVertexCount) {
    ThrowInputError("MakeHumanBoneHeads",
                    "positions must hold 3 x " + std::to_string(kMakeHumanVertexCount) + " values");
  }
  const LoadedRig loaded = LoadRig(dir, SpecOf(options));
  Eigen::VectorXd heads(3 * loaded.rig.bones.size());
  for (std::size_t j = 0; j < loaded.rig.bones.size(); ++j) {
    heads.segment<3>(3 * j) = Centroid(positions, loaded.rig.joints.at(loaded.rig.bones[j].head));
  }
  return heads;
}

namespace {

BodyModel BuildModel(const MakeHumanMacroModel& macro, const LoadedRig& loaded,
                     const MakeHumanOptions& options) {
  const std::string& dir = macro.dir();
  const RigSpec spec = SpecOf(options);
  const ObjMesh& obj = macro.obj();
  const std::string obj_path = Join(dir, "base/base.obj");
  constexpr int kBody = kMakeHumanBodyVertexCount;

  BodyModel model;
  model.name = "makehuman:" + dir;
  model.basis_name = options.basis;

  // --- shape space: the mean (default human) and one full 19,158-vertex delta per blendshape ---
  const Eigen::VectorXd mean = macro.Mesh(MakeHumanSliders{});
  std::vector<Eigen::VectorXd> deltas;
  for (const MacroBlendshape& b : MacroBlendshapes()) {
    model.blendshape_names.push_back(b.name);
    deltas.push_back(macro.Mesh(b.sliders) - mean);
  }
  if (options.basis == "macro+measure") {
    for (const char* modifier : kMeasureModifiers) {
      for (const char* side : {"-decr", "-incr"}) {
        const std::string name = std::string(modifier) + side;
        const Target target =
            ReadTargetFile(Join(dir, "targets/measure/" + name + ".target"), kMakeHumanVertexCount);
        Eigen::VectorXd delta = Eigen::VectorXd::Zero(3 * kMakeHumanVertexCount);
        target.AddTo(1.0, kMetresPerDecimetre, delta);
        model.blendshape_names.push_back(name);
        deltas.push_back(std::move(delta));
      }
    }
  }
  const int num_shapes = static_cast<int>(deltas.size());
  model.vertex_mean = mean.head(3 * kBody);
  model.vertex_basis.resize(3 * kBody, num_shapes);
  for (int k = 0; k < num_shapes; ++k) model.vertex_basis.col(k) = deltas[k].head(3 * kBody);

  // --- mesh: the `body` group, each quad split along its 0-2 diagonal ---
  const int body_group = obj.FindGroup("body");
  if (body_group < 0) ThrowInputError(obj_path, "no 'body' group");
  for (int f = 0; f < obj.num_faces(); ++f) {
    if (obj.face_group[f] != body_group) continue;
    const int first = obj.face_offset[f];
    const int corners = obj.face_offset[f + 1] - first;
    for (int c = 0; c < corners; ++c) {
      if (obj.corner_vertex[first + c] >= kBody) {
        ThrowInputError(obj_path,
                        "a 'body' face uses a vertex outside 0.." + std::to_string(kBody - 1));
      }
    }
    for (int c = 1; c + 1 < corners; ++c) {
      const int corner[3] = {first, first + c, first + c + 1};
      model.triangles.emplace_back(obj.corner_vertex[corner[0]], obj.corner_vertex[corner[1]],
                                   obj.corner_vertex[corner[2]]);
      for (const int k : corner) {
        const int t = obj.corner_texcoord[k];
        model.corner_uvs.push_back(t >= 0 ? obj.texcoords[t] : Eigen::Vector2f::Zero());
      }
    }
  }

  // --- skeleton (its files were read before the mesh work) ---
  const Rig& rig = loaded.rig;
  const auto& weights = loaded.weights;
  const std::string& skeleton_path = loaded.skeleton_path;
  const std::string& weights_path = loaded.weights_path;
  const int num_bones = static_cast<int>(rig.bones.size());
  Skeleton& skeleton = model.skeleton;
  model.joint_mean.resize(3 * num_bones);
  model.joint_basis.resize(3 * num_bones, num_shapes);
  for (int j = 0; j < num_bones; ++j) {
    const RigBone& bone = rig.bones[j];
    skeleton.bone_names.push_back(bone.name);
    skeleton.parent.push_back(bone.parent.empty() ? -1 : skeleton.Find(bone.parent));
    const std::vector<int>& head = rig.joints.at(bone.head);
    const Eigen::Vector3d head_mean = Centroid(mean, head);
    const Eigen::Vector3d tail_mean = Centroid(mean, rig.joints.at(bone.tail));
    model.joint_mean.segment<3>(3 * j) = head_mean;
    for (int k = 0; k < num_shapes; ++k) {
      model.joint_basis.block<3, 1>(3 * j, k) = Centroid(deltas[k], head);
    }
    double roll = bone.roll;
    if (!bone.plane.empty()) {
      const auto& p = rig.planes.at(bone.plane);
      roll =
          RollFromPlane(head_mean, tail_mean, Centroid(mean, rig.joints.at(p[0])),
                        Centroid(mean, rig.joints.at(p[1])), Centroid(mean, rig.joints.at(p[2])));
    }
    skeleton.rest_rotation.push_back(BoneFrameFromHeadTailRoll(head_mean, tail_mean, roll));
    skeleton.tail_mean.push_back(tail_mean);
  }

  // --- skinning weights: body vertices, normalised, small ones dropped, orphans to the root ---
  std::vector<std::vector<std::pair<int, double>>> influences(kBody);
  for (const auto& [bone_name, entries] : weights) {
    const int bone = skeleton.Find(bone_name);
    if (bone < 0) {
      if (entries.empty()) continue;  // e.g. the dropped weightless root
      ThrowInputError(weights_path, "weights for the unknown bone '" + bone_name + "'");
    }
    for (const auto& [vertex, w] : entries) {
      if (vertex >= kBody || w <= 0) continue;
      auto& list = influences[vertex];
      const auto same =
          std::find_if(list.begin(), list.end(), [&](const auto& e) { return e.first == bone; });
      if (same == list.end()) {
        list.emplace_back(bone, w);
      } else {
        same->second += w;
      }
    }
  }
  model.weight_offset.push_back(0);
  for (int i = 0; i < kBody; ++i) {
    auto& list = influences[i];
    std::sort(list.begin(), list.end());
    double sum = 0;
    for (const auto& e : list) sum += e.second;
    double kept = 0;
    const std::size_t start = model.weight_bone.size();
    for (const auto& [bone, w] : list) {
      if (w / sum <= kMinSkinningWeight) continue;
      model.weight_bone.push_back(bone);
      model.weight_value.push_back(w);
      kept += w;
    }
    if (model.weight_bone.size() == start) {
      model.weight_bone.push_back(0);
      model.weight_value.push_back(1.0);
    } else {
      for (std::size_t k = start; k < model.weight_value.size(); ++k) model.weight_value[k] /= kept;
    }
    model.weight_offset.push_back(static_cast<int>(model.weight_bone.size()));
  }

  // --- tracked bones ---
  for (const std::string& name : spec.tracked) {
    const int bone = skeleton.Find(name);
    if (bone <= 0) {
      ThrowInputError(skeleton_path, "lacks the body bone '" + name + "' (or it is the root)");
    }
    model.tracked_bones.push_back(bone);
  }
  std::sort(model.tracked_bones.begin(), model.tracked_bones.end());

  // --- landmarks: the 15 tracker joints as centroids of base.obj joint cubes ---
  const std::vector<std::string>& landmark_names = TrackerJointNames();
  for (std::size_t l = 0; l < landmark_names.size(); ++l) {
    std::vector<std::vector<int>> cubes;
    for (const std::string& group : LandmarkGroups()[l]) {
      const int g = obj.FindGroup(group);
      if (g < 0) ThrowInputError(obj_path, "no '" + group + "' group (a tracker joint cube)");
      cubes.push_back(obj.GroupVertices(g));
    }
    Landmark landmark;
    landmark.name = landmark_names[l];
    const auto average = [&cubes](const Eigen::VectorXd& positions) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (const auto& cube : cubes) sum += Centroid(positions, cube);
      return Eigen::Vector3d(sum / static_cast<double>(cubes.size()));
    };
    landmark.mean = average(mean);
    landmark.basis.resize(3, num_shapes);
    for (int k = 0; k < num_shapes; ++k) landmark.basis.col(k) = average(deltas[k]);
    std::string bone_name = spec.landmark_bones[l];
    if (bone_name.empty()) {
      // The spine bone whose head-tail segment passes nearest to the point.
      double best = INFINITY;
      for (const std::string& candidate : spec.spine) {
        const int b = skeleton.Find(candidate);
        if (b < 0) continue;
        const Eigen::Vector3d head = model.joint_mean.segment<3>(3 * b);
        const Eigen::Vector3d axis = skeleton.tail_mean[b] - head;
        const double t =
            std::clamp((landmark.mean - head).dot(axis) / axis.squaredNorm(), 0.0, 1.0);
        const double distance = (landmark.mean - head - t * axis).norm();
        if (distance < best) {
          best = distance;
          bone_name = candidate;
        }
      }
    }
    landmark.bone = skeleton.Find(bone_name);
    if (landmark.bone < 0) {
      ThrowInputError(skeleton_path,
                      "lacks the bone '" + bone_name + "' for the " + landmark.name + " landmark");
    }
    model.landmarks.push_back(std::move(landmark));
  }

  model.CheckConsistent();
  return model;
}

}  // namespace

BodyModel LoadMakeHumanModel(const std::string& dir, const MakeHumanOptions& options) {
  options.Check();
  if (!std::filesystem::is_directory(dir)) ThrowInputError(dir, "no such folder");
  // The rig first: a bad rig file is reported before the slower mesh and target parsing.
  const LoadedRig rig = LoadRig(dir, SpecOf(options));
  return BuildModel(MakeHumanMacroModel::Load(dir), rig, options);
}

BodyModel LoadMakeHumanModel(const MakeHumanMacroModel& macro, const MakeHumanOptions& options) {
  options.Check();
  return BuildModel(macro, LoadRig(macro.dir(), SpecOf(options)), options);
}

}  // namespace bodies
