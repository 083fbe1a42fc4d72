// Ground truth of one camera view of a rendered scene (DESIGN §3.2, BOP conventions): visible and
// full (unoccluded) instance masks, the depth PNG, BOP's scene_gt / scene_gt_info entries and the
// scene_camera entry. The full mask ray-casts pixel centres against one part alone; the exact
// visible fraction uses sub-pixel samples (thesis §6.3 scores recognition against visibility).
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <ostream>
#include <vector>

#include "scenes/dataset_layout.h"
#include "scenes/pinhole_camera.h"
#include "sim/embree_scene.h"
#include "sim/renderer.h"

namespace palletlab::sim {

struct GroundTruthOptions {
  // visib_fract_exact samples each pixel of the part's projected bounding box on a k × k grid of
  // sub-pixel positions (cell centres): the fraction of the samples that hit the part alone
  // which also see the part first in the full scene. k >= 1; 4 gives 16 samples per pixel.
  int exact_samples_per_axis = 4;
  // Depth PNG value = depth_mm / depth_scale, rounded; 0 where nothing is hit or the value
  // exceeds 65535. BOP's depth_scale, mm per unit, > 0.
  double depth_scale = 0.1;
  // Pixels added on each side of the projected bounding box of a part's mesh vertices before
  // ray-casting its full mask (covers the curvature of projected edges under lens distortion).
  int bbox_margin_px = 2;

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

// The ray-casting scenes of one RenderInput for ground truth: the full scene (every object, in
// RenderInput order) and one scene per part (objects with instance ids 1..part_count).
class GroundTruthScenes {
 public:
  // `part_count` = number of parts N; objects whose instance_id is in 1..N are the parts.
  // Throws std::invalid_argument when a part id is missing.
  GroundTruthScenes(const RenderInput& input, int part_count);
  ~GroundTruthScenes();
  GroundTruthScenes(const GroundTruthScenes&) = delete;
  GroundTruthScenes& operator=(const GroundTruthScenes&) = delete;

  int PartCount() const;
  // Every object of the input.
  const EmbreeScene& Full() const;
  // Part `gt_index` (instance id gt_index + 1) alone.
  const EmbreeScene& PartAlone(int gt_index) const;
  // The instance id of an instance index of Full() (−1 for an unknown one).
  int InstanceIdOfFullInstance(int instance) const;
  // The mesh (part frame) and pose of part `gt_index`.
  const cad::TriangleMesh& PartMesh(int gt_index) const;
  const Eigen::Isometry3d& WorldFromPart(int gt_index) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The part of a scenes::ViewTruth that ground truth fills (no grey image, no features).
struct ViewGroundTruth {
  scenes::SceneCamera camera;
  std::vector<scenes::GtPose> gt;              // gt index order
  std::vector<scenes::GtInfo> gt_info;         // gt index order
  scenes::DepthImage depth;                    // PNG values, depth_mm = value × depth_scale
  std::vector<scenes::GrayImage> masks;        // full silhouette, 0 / 255
  std::vector<scenes::GrayImage> masks_visib;  // visible pixels, 0 / 255
};

// The scene_camera entry of `camera` (K, cam_from_world, depth_scale).
scenes::SceneCamera SceneCameraOf(const scenes::PinholeCamera& camera, double depth_scale);

// Ground truth of `camera`'s view. `rendered` is the renderer's image of the same camera (its
// instance_id raster gives the visible masks, its depth_mm the depth PNG); `obj_ids[i]` is the
// BOP object id of part i. The full mask of a part is its visible mask united with the pixel
// centres whose ray hits the part alone, so mask_visib ⊆ mask always. Rows run in parallel (TBB);
// the result does not depend on the thread count.
ViewGroundTruth ComputeViewGroundTruth(const GroundTruthScenes& scenes,
                                       const std::vector<int>& obj_ids,
                                       const scenes::PinholeCamera& camera,
                                       const RenderedImage& rendered,
                                       const GroundTruthOptions& options = {});

std::ostream& operator<<(std::ostream& os, const GroundTruthOptions& options);
std::ostream& operator<<(std::ostream& os, const ViewGroundTruth& truth);

}  // namespace palletlab::sim
