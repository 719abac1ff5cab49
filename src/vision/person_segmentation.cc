#include "vision/person_segmentation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "vision/static_background.h"

namespace bodies {
namespace {

constexpr std::uint8_t kMaskOn = 255;

float ContinuityThreshold(const SegmentationOptions& options, float z) {
  return options.neighbour_jump_m + options.neighbour_jump_per_m2 * z * z;
}

bool InsideBox(const Eigen::Vector3f& p, const Eigen::Vector3f& box_min,
               const Eigen::Vector3f& box_max) {
  return (p.array() >= box_min.array()).all() && (p.array() <= box_max.array()).all();
}

}  // namespace

void SegmentationOptions::Check() const {
  if (!(neighbour_jump_m > 0.0f && neighbour_jump_per_m2 >= 0.0f)) {
    ThrowInputError("segmentation options", "neighbour jump must be > 0");
  }
  if (!(floor_distance_m >= 0.0f && seed_depth_tolerance_m > 0.0f)) {
    ThrowInputError("segmentation options", "floor_distance_m >= 0 and seed_depth_tolerance_m > 0");
  }
  if (!(bridge_gap_px >= 0 && bridge_depth_m >= 0.0f)) {
    ThrowInputError("segmentation options", "bridge_gap_px and bridge_depth_m must be >= 0");
  }
  if (!(min_person_height_m > 0.0f && max_person_height_m > min_person_height_m &&
        max_person_width_m > 0.0f && min_person_pixels > 0)) {
    ThrowInputError("segmentation options", "person size limits must be positive and ordered");
  }
}

PersonSegmenter::PersonSegmenter(const SegmentationOptions& options) : options_(options) {
  options_.Check();
}

void PersonSegmenter::MarkEligible(const OrganizedPoints& points, const FloorPlane* floor,
                                   const Image<float>* background_m) {
  const int width = points.width();
  const int height = points.height();
  if (eligible_.width() != width || eligible_.height() != height) {
    eligible_.Resize(width, height);
    labels_.Resize(width, height);
  }
  labels_.Fill(0);
  queue_.reserve(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  const bool remove_floor = floor != nullptr && floor->found();
  const bool has_background =
      background_m != nullptr && background_m->width() == width && background_m->height() == height;
  for (int y = 0; y < height; ++y) {
    const float* z_row = points.depth_m().row(y);
    const Eigen::Vector3f* p_row = points.points().row(y);
    std::uint8_t* e_row = eligible_.row(y);
    const float* b_row = has_background ? background_m->row(y) : nullptr;
    for (int x = 0; x < width; ++x) {
      bool eligible = z_row[x] > 0.0f;
      if (eligible && remove_floor)
        eligible = floor->HeightOf(p_row[x]) > options_.floor_distance_m;
      e_row[x] = eligible ? 1 : 0;
      if (eligible && b_row != nullptr && b_row[x] > 0.0f &&
          z_row[x] < b_row[x] - StaticBackground::kForegroundMarginM)
        e_row[x] = 2;
    }
  }
}

int PersonSegmenter::Grow(const OrganizedPoints& points, int label, const Eigen::Vector3f& box_min,
                          const Eigen::Vector3f& box_max) {
  const int width = points.width();
  const int height = points.height();
  const float* depth = points.depth_m().data();
  const Eigen::Vector3f* cloud = points.points().data();
  std::int32_t* labels = labels_.data();
  const std::uint8_t* eligible = eligible_.data();
  std::size_t head = 0;
  while (head < queue_.size()) {
    const std::int32_t index = queue_[head++];
    const int x = index % width;
    const int y = index / width;
    const float z = depth[index];
    const float threshold = ContinuityThreshold(options_, z);
    const auto accept = [&](std::int32_t neighbour, float max_jump) {
      // Eligible pixels in front of the background (2) and the rest (1) are never joined.
      if (labels[neighbour] != 0 || eligible[neighbour] == 0) return;
      if (split_moving_ && eligible[neighbour] != eligible[index]) return;
      if (std::abs(depth[neighbour] - z) > max_jump) return;
      if (!InsideBox(cloud[neighbour], box_min, box_max)) return;
      labels[neighbour] = label;
      queue_.push_back(neighbour);
    };
    // Steps from the pixel in one direction (steps pixels available): the neighbour, or across
    // a strip of missing data to the first pixel with data.
    const auto visit = [&](std::int32_t step, int steps) {
      if (steps <= 0) return;
      std::int32_t neighbour = index + step;
      if (depth[neighbour] > 0.0f || options_.bridge_gap_px == 0) {
        accept(neighbour, threshold);
        return;
      }
      const int reach = std::min(steps, options_.bridge_gap_px + 1);
      for (int k = 2; k <= reach; ++k) {
        neighbour += step;
        if (depth[neighbour] > 0.0f) {
          // Only to a farther surface: a part reaching out from behind a nearer one.
          if (depth[neighbour] > z) accept(neighbour, options_.bridge_depth_m);
          return;
        }
      }
    };
    visit(-1, x);
    visit(1, width - 1 - x);
    visit(-width, y);
    visit(width, height - 1 - y);
  }
  const int count = static_cast<int>(queue_.size());
  queue_.clear();
  return count;
}

int PersonSegmenter::SegmentFromSeeds(const OrganizedPoints& points, const FloorPlane* floor,
                                      std::span<const Eigen::Vector3f> seeds_in_camera,
                                      Image<std::uint8_t>* mask, const Image<float>* background_m) {
  BODIES_CHECK(mask != nullptr, "null output");
  MarkEligible(points, floor, background_m);
  const bool has_background = background_m != nullptr && background_m->size() == labels_.size();
  const PinholeCamera& camera = points.camera();
  constexpr float kInfinity = std::numeric_limits<float>::infinity();
  Eigen::Vector3f box_min = Eigen::Vector3f::Constant(kInfinity);
  Eigen::Vector3f box_max = Eigen::Vector3f::Constant(-kInfinity);
  constexpr int kLabel = 1;
  queue_.clear();
  for (const Eigen::Vector3f& seed : seeds_in_camera) {
    if (!seed.allFinite() || !(seed.z() > 0.0f)) continue;
    box_min = box_min.cwiseMin(seed);
    box_max = box_max.cwiseMax(seed);
    const Eigen::Vector2d pixel = camera.Project(seed.cast<double>());
    const auto x = static_cast<int>(std::lround(pixel.x()));
    const auto y = static_cast<int>(std::lround(pixel.y()));
    if (!points.depth_m().InBounds(x, y)) continue;
    if (eligible_(x, y) == 0 || labels_(x, y) != 0) continue;
    // A moving person's seeds that land on the static scene (a wall right behind them) do not
    // seed it.
    if (has_background && eligible_(x, y) != 2) continue;
    if (std::abs(points.depth_m()(x, y) - seed.z()) > options_.seed_depth_tolerance_m) continue;
    labels_(x, y) = kLabel;
    queue_.push_back(y * points.width() + x);
  }
  if (options_.seed_box_margin_m > 0.0f) {
    box_min.array() -= options_.seed_box_margin_m;
    box_max.array() += options_.seed_box_margin_m;
  } else {
    box_min.setConstant(-kInfinity);
    box_max.setConstant(kInfinity);
  }
  mask->Resize(points.width(), points.height());
  if (queue_.empty()) return 0;
  const int count = Grow(points, kLabel, box_min, box_max);
  for (std::size_t i = 0; i < labels_.size(); ++i)
    mask->data()[i] = labels_.data()[i] == kLabel ? kMaskOn : 0;
  return count;
}

int PersonSegmenter::LabelAll(const OrganizedPoints& points, int next_label) {
  constexpr float kInfinity = std::numeric_limits<float>::infinity();
  const Eigen::Vector3f no_min = Eigen::Vector3f::Constant(-kInfinity);
  const Eigen::Vector3f no_max = Eigen::Vector3f::Constant(kInfinity);
  for (int y = 0; y < points.height(); ++y) {
    for (int x = 0; x < points.width(); ++x) {
      if (eligible_(x, y) == 0 || labels_(x, y) != 0) continue;
      labels_(x, y) = next_label;
      queue_.push_back(y * points.width() + x);
      Grow(points, next_label, no_min, no_max);
      ++next_label;
    }
  }
  return next_label;
}

void PersonSegmenter::LabelBlobs(const OrganizedPoints& points, const FloorPlane* floor,
                                 const Image<float>* background_m, int min_pixels,
                                 float max_extent_m, std::vector<PersonBlob>* blobs) {
  BODIES_CHECK(blobs != nullptr, "null output");
  MarkEligible(points, floor, background_m);
  const int width = points.width();
  const int height = points.height();
  // The data bounds: Kinect v1 and others leave border columns or rows without depth.
  int x0 = width, x1 = -1, y0 = height, y1 = -1;
  for (int y = 0; y < height; ++y) {
    const float* z_row = points.depth_m().row(y);
    for (int x = 0; x < width; ++x) {
      if (z_row[x] <= 0.0f) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  const bool has_floor = floor != nullptr && floor->found();
  const Eigen::Vector3f up =
      has_floor ? floor->normal_in_camera : Eigen::Vector3f(0.0f, -1.0f, 0.0f);
  const Eigen::Vector3f lateral = (Eigen::Vector3f::UnitX() - up.x() * up).normalized();
  constexpr float kInfinity = std::numeric_limits<float>::infinity();
  std::vector<PersonBlob> all;
  const auto measure = [&](int labels) {
    all.assign(static_cast<std::size_t>(std::max(labels - 1, 0)), PersonBlob());
    for (std::size_t i = 0; i < all.size(); ++i) {
      all[i].label = static_cast<int>(i) + 1;
      all[i].min_height_m = all[i].min_lateral_m = kInfinity;
      all[i].max_height_m = all[i].max_lateral_m = -kInfinity;
    }
    for (int y = 0; y < height; ++y) {
      const std::int32_t* l_row = labels_.row(y);
      const Eigen::Vector3f* p_row = points.points().row(y);
      const std::uint8_t* e_row = eligible_.row(y);
      for (int x = 0; x < width; ++x) {
        if (l_row[x] == 0) continue;
        PersonBlob& blob = all[static_cast<std::size_t>(l_row[x] - 1)];
        const Eigen::Vector3f& p = p_row[x];
        const float h = has_floor ? floor->HeightOf(p) : up.dot(p);
        const float s = lateral.dot(p);
        ++blob.pixels;
        blob.centroid_px += Eigen::Vector2d(x, y);
        blob.centroid_in_camera += p.cast<double>();
        blob.min_height_m = std::min(blob.min_height_m, h);
        blob.max_height_m = std::max(blob.max_height_m, h);
        blob.min_lateral_m = std::min(blob.min_lateral_m, s);
        blob.max_lateral_m = std::max(blob.max_lateral_m, s);
        blob.on_top += y <= y0;
        blob.on_bottom += y >= y1;
        blob.on_left += x <= x0;
        blob.on_right += x >= x1;
        blob.moving += e_row[x] == 2;
      }
    }
  };
  // Regions of continuous depth, whatever moved; a region larger than any body that holds
  // moving pixels (a person joined to the wall behind them by the far floor's noise) is then
  // split into its moving and static parts.
  split_moving_ = false;
  int labels = LabelAll(points, 1);
  split_moving_ = true;
  measure(labels);
  std::vector<std::uint8_t> split(all.size() + 1, 0);
  bool any_split = false;
  for (const PersonBlob& blob : all) {
    const bool oversized =
        blob.height_extent() > max_extent_m || blob.lateral_extent() > max_extent_m;
    if (oversized && blob.moving >= min_pixels && blob.moving < blob.pixels) {
      split[static_cast<std::size_t>(blob.label)] = 1;
      any_split = true;
    }
  }
  if (any_split) {
    for (std::size_t i = 0; i < labels_.size(); ++i)
      if (split[static_cast<std::size_t>(labels_.data()[i])] != 0) labels_.data()[i] = 0;
    labels = LabelAll(points, labels);
    measure(labels);
  }
  blobs->clear();
  for (PersonBlob& blob : all) {
    if (blob.pixels < min_pixels) continue;
    blob.centroid_px /= blob.pixels;
    blob.centroid_in_camera /= blob.pixels;
    blobs->push_back(blob);
  }
  std::sort(blobs->begin(), blobs->end(),
            [](const PersonBlob& a, const PersonBlob& b) { return a.pixels > b.pixels; });
  // The median depth of each kept region (one pass per region over its own pixels).
  std::vector<float> depths;
  for (PersonBlob& blob : *blobs) {
    depths.clear();
    for (int y = 0; y < height; ++y) {
      const std::int32_t* l_row = labels_.row(y);
      const float* z_row = points.depth_m().row(y);
      for (int x = 0; x < width; ++x)
        if (l_row[x] == blob.label) depths.push_back(z_row[x]);
    }
    std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
    blob.median_depth_m = depths[depths.size() / 2];
  }
}

int PersonSegmenter::BlobMask(const PersonBlob& blob, Image<std::uint8_t>* mask) const {
  BODIES_CHECK(mask != nullptr, "null output");
  mask->Resize(labels_.width(), labels_.height());
  int count = 0;
  for (std::size_t i = 0; i < labels_.size(); ++i) {
    const bool on = labels_.data()[i] == blob.label;
    mask->data()[i] = on ? kMaskOn : 0;
    count += on;
  }
  return count;
}

int PersonSegmenter::SegmentStandingPerson(const OrganizedPoints& points, const FloorPlane* floor,
                                           Image<std::uint8_t>* mask) {
  BODIES_CHECK(mask != nullptr, "null output");
  MarkEligible(points, floor);
  const int width = points.width();
  const int height = points.height();
  constexpr float kInfinity = std::numeric_limits<float>::infinity();
  // Label every blob; label k lives in blobs_[k - 1].
  const int next_label = LabelAll(points, 1);
  const bool has_floor = floor != nullptr && floor->found();
  const Eigen::Vector3f up =
      has_floor ? floor->normal_in_camera : Eigen::Vector3f(0.0f, -1.0f, 0.0f);
  // The horizontal direction across the view: the camera's x axis made perpendicular to up.
  const Eigen::Vector3f lateral = (Eigen::Vector3f::UnitX() - up.x() * up).normalized();
  blobs_.assign(static_cast<std::size_t>(next_label - 1),
                Blob{0, 0.0, 0.0, kInfinity, -kInfinity, kInfinity, -kInfinity});
  for (int y = 0; y < height; ++y) {
    const std::int32_t* l_row = labels_.row(y);
    const Eigen::Vector3f* p_row = points.points().row(y);
    for (int x = 0; x < width; ++x) {
      if (l_row[x] == 0) continue;
      Blob& blob = blobs_[static_cast<std::size_t>(l_row[x] - 1)];
      const Eigen::Vector3f& p = p_row[x];
      const float h = has_floor ? floor->HeightOf(p) : up.dot(p);
      const float s = lateral.dot(p);
      ++blob.pixels;
      blob.sum_u += x;
      blob.sum_v += y;
      blob.min_height = std::min(blob.min_height, h);
      blob.max_height = std::max(blob.max_height, h);
      blob.min_lateral = std::min(blob.min_lateral, s);
      blob.max_lateral = std::max(blob.max_lateral, s);
    }
  }
  const double centre_u = 0.5 * (width - 1);
  const double centre_v = 0.5 * (height - 1);
  int chosen = 0;
  double chosen_distance2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < blobs_.size(); ++i) {
    const Blob& blob = blobs_[i];
    if (blob.pixels < options_.min_person_pixels) continue;
    // With a floor the top is measured from it; without, from the blob's own lowest point.
    const float top = has_floor ? blob.max_height : blob.max_height - blob.min_height;
    if (top < options_.min_person_height_m || top > options_.max_person_height_m) continue;
    if (blob.max_lateral - blob.min_lateral > options_.max_person_width_m) continue;
    const double du = blob.sum_u / blob.pixels - centre_u;
    const double dv = blob.sum_v / blob.pixels - centre_v;
    const double distance2 = du * du + dv * dv;
    if (distance2 < chosen_distance2) {
      chosen_distance2 = distance2;
      chosen = static_cast<int>(i) + 1;
    }
  }
  mask->Resize(width, height);
  if (chosen == 0) return 0;
  for (std::size_t i = 0; i < labels_.size(); ++i)
    mask->data()[i] = labels_.data()[i] == chosen ? kMaskOn : 0;
  return blobs_[static_cast<std::size_t>(chosen - 1)].pixels;
}

}  // namespace bodies
