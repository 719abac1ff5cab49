#include "sim/scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "core/error.h"

namespace bodies {
namespace {

// Uniform in [lo, hi) from the top 53 bits of a 64-bit Mersenne twister: unlike
// std::uniform_real_distribution, the same on every standard library, so a seed gives the same
// scene everywhere.
double Uniform(std::mt19937_64& rng, double lo, double hi) {
  constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * kTwoToMinus53;
}

constexpr int kPlacementAttempts = 200;  // per clutter object, before it is left out
// Clutter colours: muted furniture tones, picked per object.
constexpr std::array<Rgb8, 6> kClutterColours = {
    {{120, 90, 60}, {90, 110, 140}, {150, 60, 50}, {70, 120, 80}, {160, 150, 90}, {100, 100, 110}}};

int AddVertex(SceneObject& object, const Eigen::Vector3d& p) {
  object.vertices.insert(object.vertices.end(), {p.x(), p.y(), p.z()});
  return static_cast<int>(object.vertices.size() / 3) - 1;
}

struct Footprint {
  double x, z, radius;
};

bool Overlaps(const std::vector<Footprint>& placed, double x, double z, double radius) {
  for (const Footprint& f : placed)
    if (std::hypot(x - f.x, z - f.z) < radius + f.radius) return true;
  return false;
}

// Furniture sizes (metres), drawn uniformly from these ranges: a dining chair, a small table, a
// carton; board and leg thicknesses are fixed.
constexpr double kChairSeatMin = 0.40, kChairSeatMax = 0.50;  // width and depth
constexpr double kChairSeatHeightMin = 0.42, kChairSeatHeightMax = 0.48;
constexpr double kChairBackMin = 0.35, kChairBackMax = 0.50;  // above the seat
constexpr double kTableWidthMin = 0.6, kTableWidthMax = 1.0;
constexpr double kTableDepthMin = 0.5, kTableDepthMax = 0.8;
constexpr double kTableHeightMin = 0.70, kTableHeightMax = 0.76;
constexpr double kCartonMin = 0.3, kCartonMax = 0.6;
constexpr double kBoardM = 0.04;  // seat, back and table top thickness
constexpr double kLegM = 0.04;    // square legs
// A table, not a carton, for this share of the pieces that are not chairs.
constexpr double kTableProbability = 0.5;

// Boxes of one piece of furniture: base centre (local frame of the piece, y up) and size.
struct Part {
  Eigen::Vector3d base, size;
};

// Four legs under a top of `width` x `depth` standing `height` high (the legs' height).
void AddLegs(std::vector<Part>& parts, double width, double depth, double height) {
  for (const double sx : {-1.0, 1.0})
    for (const double sz : {-1.0, 1.0})
      parts.push_back(
          {{sx * 0.5 * (width - kLegM), 0, sz * 0.5 * (depth - kLegM)}, {kLegM, height, kLegM}});
}

// The parts and the footprint's bounding radius of one piece of furniture of `kind`.
std::vector<Part> FurnitureParts(const std::string& kind, std::mt19937_64& rng, double& radius_m) {
  std::vector<Part> parts;
  if (kind == "chair") {
    const double width = Uniform(rng, kChairSeatMin, kChairSeatMax);
    const double depth = Uniform(rng, kChairSeatMin, kChairSeatMax);
    const double seat = Uniform(rng, kChairSeatHeightMin, kChairSeatHeightMax);
    const double back = Uniform(rng, kChairBackMin, kChairBackMax);
    AddLegs(parts, width, depth, seat - kBoardM);
    parts.push_back({{0, seat - kBoardM, 0}, {width, kBoardM, depth}});
    parts.push_back({{0, seat, -0.5 * (depth - kBoardM)}, {width, back, kBoardM}});
    radius_m = 0.5 * std::hypot(width, depth);
  } else if (kind == "table") {
    const double width = Uniform(rng, kTableWidthMin, kTableWidthMax);
    const double depth = Uniform(rng, kTableDepthMin, kTableDepthMax);
    const double height = Uniform(rng, kTableHeightMin, kTableHeightMax);
    AddLegs(parts, width, depth, height - kBoardM);
    parts.push_back({{0, height - kBoardM, 0}, {width, kBoardM, depth}});
    radius_m = 0.5 * std::hypot(width, depth);
  } else {
    const Eigen::Vector3d size(Uniform(rng, kCartonMin, kCartonMax),
                               Uniform(rng, kCartonMin, kCartonMax),
                               Uniform(rng, kCartonMin, kCartonMax));
    parts.push_back({Eigen::Vector3d::Zero(), size});
    radius_m = 0.5 * std::hypot(size.x(), size.z());
  }
  return parts;
}

// Places options.furniture_count pieces beside the person (SceneOptions), appending their
// footprints to `placed`; each piece that finds no free place in kPlacementAttempts is left out.
void PlaceFurniture(const SceneOptions& options, std::mt19937_64& rng,
                    std::vector<Footprint>& placed, std::vector<SceneObject>& objects,
                    std::vector<FurniturePiece>& pieces) {
  for (int i = 0; i < options.furniture_count; ++i) {
    FurniturePiece piece;
    piece.kind = i % 2 == 0 ? "chair" : Uniform(rng, 0, 1) < kTableProbability ? "table" : "box";
    const std::vector<Part> parts = FurnitureParts(piece.kind, rng, piece.radius_m);
    piece.yaw_rad = Uniform(rng, 0, 2 * std::numbers::pi);
    const Rgb8 colour = kClutterColours[static_cast<std::size_t>(rng() % kClutterColours.size())];
    for (int attempt = 0; attempt < kPlacementAttempts; ++attempt) {
      const double side = Uniform(rng, 0, 1) < 0.5 ? -1.0 : 1.0;
      const double gap = Uniform(rng, options.furniture_min_gap_m, options.furniture_max_gap_m);
      const double reach = gap + piece.radius_m;  // axis to the footprint's centre
      const double z = std::min(Uniform(rng, -1, 1) * options.furniture_max_depth_m, reach);
      const double x = side * std::sqrt(reach * reach - z * z);
      if (Overlaps(placed, x, z, piece.radius_m)) continue;
      placed.push_back({x, z, piece.radius_m});
      piece.base_centre = {x, 0, z};
      piece.gap_m = gap;
      const Eigen::Matrix3d rotation =
          Eigen::AngleAxisd(piece.yaw_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
      SceneObject object;
      object.name = piece.kind;
      object.colour = colour;
      for (const Part& part : parts)
        AppendMesh(object,
                   MakeBox(piece.base_centre + rotation * part.base, part.size, piece.yaw_rad));
      objects.push_back(std::move(object));
      pieces.push_back(piece);
      break;
    }
  }
}

// The furniture's own random stream, so that the clutter draws stay those of a scene without it.
constexpr std::uint64_t kFurnitureSeedSalt = 0x9e3779b97f4a7c15ULL;

}  // namespace

MeshView SceneObject::View() const {
  MeshView view;
  view.vertices = vertices;
  view.triangles = triangles;
  view.object_id = object_id;
  view.colour = colour;
  view.cull_back_faces = true;
  return view;
}

SceneObject MakeBox(const Eigen::Vector3d& base_centre, const Eigen::Vector3d& size_m,
                    double yaw_rad) {
  SceneObject box;
  box.name = "box";
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (int k = 0; k < 8; ++k) {
    // Corner k: bit 0 = +x, bit 1 = +y, bit 2 = +z.
    const Eigen::Vector3d local((k & 1 ? 0.5 : -0.5) * size_m.x(), (k & 2 ? 1.0 : 0.0) * size_m.y(),
                                (k & 4 ? 0.5 : -0.5) * size_m.z());
    AddVertex(box, base_centre + rotation * local);
  }
  // Two triangles per face, counter-clockwise seen from outside.
  box.triangles = {{0, 4, 6}, {0, 6, 2},   // -x
                   {1, 3, 7}, {1, 7, 5},   // +x
                   {0, 1, 5}, {0, 5, 4},   // -y
                   {2, 6, 7}, {2, 7, 3},   // +y
                   {0, 2, 3}, {0, 3, 1},   // -z
                   {4, 5, 7}, {4, 7, 6}};  // +z
  return box;
}

void AppendMesh(SceneObject& object, const SceneObject& part) {
  const int offset = static_cast<int>(object.vertices.size() / 3);
  object.vertices.insert(object.vertices.end(), part.vertices.begin(), part.vertices.end());
  for (const Eigen::Vector3i& t : part.triangles)
    object.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

SceneObject MakeCylinder(const Eigen::Vector3d& base_centre, double radius_m, double height_m,
                         int segments) {
  BODIES_CHECK(segments >= 3 && radius_m > 0 && height_m > 0, "cylinder size");
  SceneObject cylinder;
  cylinder.name = "cylinder";
  for (int ring = 0; ring < 2; ++ring) {
    for (int s = 0; s < segments; ++s) {
      const double angle = 2 * std::numbers::pi * s / segments;
      AddVertex(cylinder, base_centre + Eigen::Vector3d(radius_m * std::cos(angle), ring * height_m,
                                                        -radius_m * std::sin(angle)));
    }
  }
  const int bottom = AddVertex(cylinder, base_centre);
  const int top = AddVertex(cylinder, base_centre + Eigen::Vector3d(0, height_m, 0));
  // Angles run counter-clockwise seen from above (+x towards -z), so (s, s+1, top ring) is
  // counter-clockwise seen from outside.
  for (int s = 0; s < segments; ++s) {
    const int s1 = (s + 1) % segments;
    cylinder.triangles.push_back({s, s1, segments + s1});
    cylinder.triangles.push_back({s, segments + s1, segments + s});
    cylinder.triangles.push_back({bottom, s1, s});
    cylinder.triangles.push_back({top, segments + s, segments + s1});
  }
  return cylinder;
}

void SceneOptions::Check() const {
  const bool ok = wall_distance_m > 0 && wall_height_m > 0 && half_width_m > 0 &&
                  floor_front_m > 0 && clutter_count >= 0 && clutter_min_size_m > 0 &&
                  clutter_max_size_m >= clutter_min_size_m && keep_out_radius_m >= 0 &&
                  corridor_half_width_m >= 0 && clutter_half_width_m > 0 &&
                  cylinder_segments >= 3 && path_half_depth_m >= 0;
  if (!ok) ThrowInputError("scene options", "sizes must be positive, with min <= max clutter size");
  if (furniture_count < 0)
    ThrowInputError("--furniture",
                    "must be a number of pieces >= 0, got " + std::to_string(furniture_count));
  if (!(furniture_min_gap_m >= 0 && furniture_min_gap_m <= furniture_max_gap_m &&
        furniture_max_depth_m >= 0)) {
    ThrowInputError("scene options", "furniture gaps must satisfy 0 <= min <= max, depth >= 0");
  }
}

void Scene::AppendViews(std::vector<MeshView>& views) const {
  for (const SceneObject& object : objects) views.push_back(object.View());
}

Scene MakeScene(const SceneOptions& options, std::uint64_t seed) {
  options.Check();
  Scene scene;
  const double hw = options.half_width_m;
  const double back = -options.wall_distance_m;

  SceneObject floor;
  floor.name = "floor";
  floor.object_id = 1;
  floor.colour = options.floor_colour;
  AddVertex(floor, {-hw, 0, back});
  AddVertex(floor, {hw, 0, back});
  AddVertex(floor, {hw, 0, options.floor_front_m});
  AddVertex(floor, {-hw, 0, options.floor_front_m});
  floor.triangles = {{0, 2, 1}, {0, 3, 2}};  // facing +Y
  scene.objects.push_back(std::move(floor));

  SceneObject wall;
  wall.name = "wall";
  wall.object_id = 2;
  wall.colour = options.wall_colour;
  AddVertex(wall, {-hw, 0, back});
  AddVertex(wall, {hw, 0, back});
  AddVertex(wall, {hw, options.wall_height_m, back});
  AddVertex(wall, {-hw, options.wall_height_m, back});
  wall.triangles = {{0, 1, 2}, {0, 2, 3}};  // facing +Z, into the room
  scene.objects.push_back(std::move(wall));

  std::mt19937_64 furniture_rng(seed ^ kFurnitureSeedSalt);
  std::vector<Footprint> placed;
  std::vector<SceneObject> furniture;
  PlaceFurniture(options, furniture_rng, placed, furniture, scene.furniture);

  std::mt19937_64 rng(seed);
  for (int i = 0; i < options.clutter_count; ++i) {
    const bool is_box = Uniform(rng, 0, 1) < 0.5;
    const Eigen::Vector3d size(
        Uniform(rng, options.clutter_min_size_m, options.clutter_max_size_m),
        Uniform(rng, options.clutter_min_size_m, options.clutter_max_size_m),
        Uniform(rng, options.clutter_min_size_m, options.clutter_max_size_m));
    const double yaw = Uniform(rng, 0, std::numbers::pi);
    const Rgb8 colour = kClutterColours[static_cast<std::size_t>(rng() % kClutterColours.size())];
    // Bounding circle of the footprint (a box's half diagonal, a cylinder's radius).
    const double radius = is_box ? 0.5 * std::hypot(size.x(), size.z()) : 0.5 * size.x();
    for (int attempt = 0; attempt < kPlacementAttempts; ++attempt) {
      const double x = Uniform(rng, -options.clutter_half_width_m, options.clutter_half_width_m);
      const double z = Uniform(rng, back + radius, options.keep_out_radius_m + radius);
      const bool near_person = std::hypot(x, z) < options.keep_out_radius_m + radius;
      const bool in_corridor =
          z + radius > 0 && std::abs(x) < options.corridor_half_width_m + radius;
      const bool on_path = std::any_of(
          options.path_z_m.begin(), options.path_z_m.end(),
          [&](double path_z) { return std::abs(z - path_z) < options.path_half_depth_m + radius; });
      if (near_person || in_corridor || on_path || Overlaps(placed, x, z, radius)) continue;
      placed.push_back({x, z, radius});
      SceneObject object =
          is_box ? MakeBox({x, 0, z}, size, yaw)
                 : MakeCylinder({x, 0, z}, 0.5 * size.x(), size.y(), options.cylinder_segments);
      object.colour = colour;
      object.object_id = static_cast<std::int16_t>(scene.objects.size() + 1);
      scene.objects.push_back(std::move(object));
      break;
    }
  }
  for (SceneObject& object : furniture) {
    object.object_id = static_cast<std::int16_t>(scene.objects.size() + 1);
    scene.objects.push_back(std::move(object));
  }
  return scene;
}

Eigen::Isometry3d CameraFromWorldLookingAt(const Eigen::Vector3d& camera_in_world,
                                           const Eigen::Vector3d& target_in_world) {
  const Eigen::Vector3d forward = (target_in_world - camera_in_world).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitY());
  BODIES_CHECK(right.norm() > 1e-9, "looking straight up or down: roll is undefined");
  Eigen::Matrix3d world_from_camera_rotation;
  world_from_camera_rotation.col(0) = right.normalized();                 // image x: right
  world_from_camera_rotation.col(1) = forward.cross(right.normalized());  // image y: down
  world_from_camera_rotation.col(2) = forward;                            // optical axis
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  world_from_camera.linear() = world_from_camera_rotation;
  world_from_camera.translation() = camera_in_world;
  return world_from_camera.inverse();
}

Eigen::Isometry3d CameraFromWorldAtHeight(double height_m, double distance_m, double tilt_rad) {
  const Eigen::Vector3d camera(0, height_m, distance_m);
  const Eigen::Vector3d forward(0, -std::sin(tilt_rad), -std::cos(tilt_rad));
  return CameraFromWorldLookingAt(camera, camera + forward);
}

double TiltToLookAt(double height_m, double distance_m, double target_height_m) {
  return std::atan2(height_m - target_height_m, distance_m);
}

}  // namespace bodies
