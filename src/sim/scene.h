#pragma once

// The room a simulated person stands in: a floor, a back wall, seeded random clutter (boxes
// and cylinders) and, optionally, furniture beside the person (chairs, tables, boxes), all as
// meshes the Rasterizer draws, plus helpers that place the camera.
//
// World frame = the body model's frame (body_model.h): Y up, the floor is the plane y = 0, the
// person stands at the origin facing +Z, so the camera normally sits on the +Z side looking back
// towards -Z, and the wall is behind the person at z = -wall_distance_m.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/rasterizer.h"

namespace bodies {

// A mesh in the world frame with its colour and id, wound counter-clockwise seen from outside
// (the side facing the room for the floor and wall).
struct SceneObject {
  std::string name;              // "floor", "wall", "box", "cylinder", "chair", "table"
  std::vector<double> vertices;  // 3V, world frame, metres
  std::vector<Eigen::Vector3i> triangles;
  Rgb8 colour = {180, 180, 180};
  std::int16_t object_id = 1;  // > 0: the person is 0

  MeshView View() const;  // world_from_mesh = identity, back faces culled
};

// An axis-aligned box on the floor turned by yaw_rad about +Y: 12 triangles.
SceneObject MakeBox(const Eigen::Vector3d& base_centre, const Eigen::Vector3d& size_m,
                    double yaw_rad);
// An upright closed cylinder standing on base_centre: 4 * segments triangles.
SceneObject MakeCylinder(const Eigen::Vector3d& base_centre, double radius_m, double height_m,
                         int segments);
// Appends `part`'s vertices and triangles to `object` (a piece of furniture made of boxes).
void AppendMesh(SceneObject& object, const SceneObject& part);

struct SceneOptions {
  double wall_distance_m = 1.5;  // from the person (origin) to the back wall, along -Z
  double wall_height_m = 3.0;
  double half_width_m = 4.0;        // floor and wall extend to |x| <= half_width_m
  double floor_front_m = 6.0;       // the floor reaches z = +floor_front_m (behind the camera)
  int clutter_count = 4;            // boxes and cylinders, about half each
  double clutter_min_size_m = 0.2;  // each object's footprint and height drawn from
  double clutter_max_size_m = 0.7;  //   [min, max] (uniform)
  // No clutter within this distance of the person's vertical axis, nor in the corridor
  // |x| < corridor_half_width_m in front of the person (z > 0), where the camera looks at them.
  double keep_out_radius_m = 0.8;
  double corridor_half_width_m = 0.9;
  // Clutter stands within |x| <= clutter_half_width_m (inside the field of view at ~2.5 m).
  double clutter_half_width_m = 2.0;
  int cylinder_segments = 24;
  // Strips along X (at these z, |z - path| < path_half_depth_m) kept clear of clutter: where a
  // person walks across the room (SimulatorOptions' leaving and crossing).
  std::vector<double> path_z_m;
  double path_half_depth_m = 0.5;
  // Furniture beside the person, as in real recordings (DESIGN.md "Real recordings"): chairs
  // (seat, back, four legs) alternating with tables or boxes, each on the floor to the person's
  // left or right (seeded) with its nearest point furniture_min_gap_m..furniture_max_gap_m
  // (uniform) from the person's vertical axis, at most furniture_max_depth_m in front of or
  // behind it. Clutter keeps clear of it. A piece that finds no free place (a few fit in that
  // band) is left out; Scene::furniture lists those placed.
  int furniture_count = 0;
  double furniture_min_gap_m = 0.3;
  double furniture_max_gap_m = 1.0;
  double furniture_max_depth_m = 0.3;
  Rgb8 floor_colour = {150, 140, 120};
  Rgb8 wall_colour = {210, 205, 195};

  void Check() const;  // throws InputError("scene options", ...) on unusable values
};

// What MakeScene placed as furniture (for the ground truth).
struct FurniturePiece {
  std::string kind;                                       // "chair", "table" or "box"
  Eigen::Vector3d base_centre = Eigen::Vector3d::Zero();  // world frame, on the floor
  double yaw_rad = 0;
  double radius_m = 0;  // of the footprint's bounding circle about base_centre
  double gap_m = 0;     // from the person's vertical axis to the bounding circle
};

struct Scene {
  // floor (id 1), wall (id 2), clutter (ids 3, 4, ...), then furniture (the next ids).
  std::vector<SceneObject> objects;
  std::vector<FurniturePiece> furniture;  // in the order of the furniture objects

  // Views of every object, to append after the person's mesh view.
  void AppendViews(std::vector<MeshView>& views) const;
};

// Builds the room; clutter positions, sizes, kinds and colours come from `seed` alone.
Scene MakeScene(const SceneOptions& options, std::uint64_t seed);

// camera_from_world for a camera at `camera_in_world` looking at `target_in_world`, with the
// image's "down" (camera +y) in the vertical plane of the view direction and towards world -Y
// (no roll). The target must not be straight above or below the camera.
Eigen::Isometry3d CameraFromWorldLookingAt(const Eigen::Vector3d& camera_in_world,
                                           const Eigen::Vector3d& target_in_world);

// camera_from_world for a camera at height_m above the floor, distance_m in front of the person
// (at (0, height_m, distance_m)), looking towards -Z and pitched down by tilt_rad (0 = level,
// positive = looking down), no roll.
Eigen::Isometry3d CameraFromWorldAtHeight(double height_m, double distance_m, double tilt_rad);

// The tilt (radians, positive down) that makes a camera at height_m, distance_m in front of the
// person look at the point `target_height_m` above the floor on the person's axis.
double TiltToLookAt(double height_m, double distance_m, double target_height_m);

}  // namespace bodies
