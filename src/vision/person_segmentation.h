#pragma once

// Person mask in a cluttered scene, without a proprietary user mask: floor points are removed,
// then the person is the region of depth-continuous pixels grown from seeds (the previous
// pose's vertices, or the landmarks), optionally kept inside a 3D box around the seeds. For the
// first frame without landmarks, LabelBlobs splits the frame into depth-continuous regions and
// measures the evidence each one gives (height above the floor, extent, image borders, motion
// against a static background); pipeline/person_finder.h chooses among them with a body.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "core/image.h"
#include "vision/floor_plane.h"
#include "vision/organized_points.h"

namespace bodies {

struct SegmentationOptions {
  // Two 4-neighbours belong to one surface when their depths differ by at most
  // neighbour_jump_m + neighbour_jump_per_m2 * z^2: two Kinect v1 quantization steps
  // (z^2 / 348 m each) above a 2 cm floor, so that slanted surfaces far away stay connected.
  float neighbour_jump_m = 0.02f;
  float neighbour_jump_per_m2 = 2.0f / 348.0f;
  // Points less than this above the floor plane (or below it) are floor. Covers the floor's
  // noise band at 3 m; costs the soles of the feet.
  float floor_distance_m = 0.04f;
  // A seed is used only when the measured depth at its pixel is within this of the seed's z
  // (a projected vertex that lands on the background must not seed the background).
  float seed_depth_tolerance_m = 0.15f;
  // Growth crosses a gap of at most bridge_gap_px pixels WITHOUT data (a projector shadow, a
  // grazing dropout, the strip where a nearer part hides a farther one) along a row or column
  // when the pixel beyond it is farther, by at most bridge_depth_m: an arm raised behind the torso
  // reaches out from behind it across such a strip, 0.3-0.5 m farther than the torso's edge.
  // Only missing data is crossed, never measured background, and never towards a nearer
  // surface (a hand in front of the chest, ringed by its shadow, stays out: the tracker cannot
  // tell which way a foreshortened arm points and was pulled 1 m off by it); 0 disables.
  int bridge_gap_px = 16;
  float bridge_depth_m = 0.6f;
  // Growth stays inside the seeds' 3D bounding box grown by this margin; <= 0 disables the box.
  float seed_box_margin_m = 0.3f;
  // Seedless initialisation: a standing person's blob.
  float min_person_height_m = 1.0f;  // top of the blob above the floor
  float max_person_height_m = 2.2f;
  float max_person_width_m = 1.2f;  // horizontal extent across the view
  int min_person_pixels = 500;

  void Check() const;  // throws InputError
};

// One depth-continuous, non-floor region of a frame (LabelBlobs) and what it says about being a
// person. Heights are above the floor plane, or, without a floor, along the rough up (-y) from
// the camera's centre (only differences of heights then mean anything).
struct PersonBlob {
  int label = 0;  // in PersonSegmenter::labels()
  int pixels = 0;
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
  Eigen::Vector3d centroid_in_camera = Eigen::Vector3d::Zero();
  double median_depth_m = 0;
  float min_height_m = 0, max_height_m = 0;    // along up
  float min_lateral_m = 0, max_lateral_m = 0;  // across the view, perpendicular to up
  // Pixels on the frame's data bounds (the rows and columns that hold any depth: Kinect v1
  // leaves a few columns empty): the region is cut by the image there.
  int on_top = 0, on_bottom = 0, on_left = 0, on_right = 0;
  // Pixels nearer than the static background by more than StaticBackground::kForegroundMarginM
  // (0 without a background): what moves over the sequence.
  int moving = 0;
  float height_extent() const { return max_height_m - min_height_m; }
  float lateral_extent() const { return max_lateral_m - min_lateral_m; }
  double moving_fraction() const { return pixels > 0 ? static_cast<double>(moving) / pixels : 0; }
  bool cut_at_bottom() const { return on_bottom > 0; }
};

// Mask convention: 255 = person, 0 = not person (OpenCV's binary masks).
class PersonSegmenter {
 public:
  explicit PersonSegmenter(const SegmentationOptions& options = {});

  // Grows the person from the seeds (camera-frame points). `floor` may be null or not found
  // (no floor removal). Returns the pixel count of the mask; 0 when no seed lands on data.
  // With `background_m` (StaticBackground; may be null or empty), only pixels in front of it
  // are seeded, and they are never joined to the rest (MarkEligible): a moving person's mask.
  int SegmentFromSeeds(const OrganizedPoints& points, const FloorPlane* floor,
                       std::span<const Eigen::Vector3f> seeds_in_camera, Image<std::uint8_t>* mask,
                       const Image<float>* background_m = nullptr);

  // Seedless: of the non-floor depth-connected blobs of human size (top between
  // min_person_height_m and max_person_height_m above the floor, narrower than
  // max_person_width_m, so walls and furniture are out), the one whose centroid is nearest the
  // image centre. Without a found floor, heights are measured along the floor options' rough
  // up (-y) from the blob's lowest point. Returns the pixel count, 0 when no blob qualifies.
  int SegmentStandingPerson(const OrganizedPoints& points, const FloorPlane* floor,
                            Image<std::uint8_t>* mask);

  // Every non-floor depth-continuous region of at least min_pixels pixels, largest first, with
  // its evidence. `background_m` (may be null or empty): the static scene's depth per pixel
  // (StaticBackground), 0 where unknown; a region taller or wider than max_extent_m with pixels
  // in front of it is split into those and the rest (a walking person joined to the wall behind
  // them by the far floor's noise). labels() holds the regions until the next call.
  void LabelBlobs(const OrganizedPoints& points, const FloorPlane* floor,
                  const Image<float>* background_m, int min_pixels, float max_extent_m,
                  std::vector<PersonBlob>* blobs);
  // The mask (255 on the region) of a LabelBlobs region; returns its pixel count.
  int BlobMask(const PersonBlob& blob, Image<std::uint8_t>* mask) const;
  const Image<std::int32_t>& labels() const { return labels_; }

 private:
  // Labels every unlabelled eligible region in labels_ (next_label, next_label + 1, ...);
  // returns the next unused label.
  int LabelAll(const OrganizedPoints& points, int next_label);
  // Grow never joins pixels in front of the background to the rest (MarkEligible's 2 and 1).
  bool split_moving_ = true;
  // eligible_(x, y) = 1 where the pixel has data and is not floor, 2 where it is also in front
  // of `background_m` (may be null) by StaticBackground::kForegroundMarginM: regions never
  // join pixels of the two kinds, so a moving person is cut from the wall they walk along.
  void MarkEligible(const OrganizedPoints& points, const FloorPlane* floor,
                    const Image<float>* background_m = nullptr);
  // Region growing (4-connected, depth-continuous, eligible, inside the box) from the pixels
  // already in queue_, labelling them `label` in labels_. Returns the region's pixel count.
  int Grow(const OrganizedPoints& points, int label, const Eigen::Vector3f& box_min,
           const Eigen::Vector3f& box_max);

  SegmentationOptions options_;
  Image<std::uint8_t> eligible_;
  Image<std::int32_t> labels_;  // 0 = unlabelled
  std::vector<std::int32_t> queue_;
  struct Blob {
    int pixels = 0;
    double sum_u = 0, sum_v = 0;
    float min_height = 0, max_height = 0, min_lateral = 0, max_lateral = 0;
  };
  std::vector<Blob> blobs_;
};

}  // namespace bodies
