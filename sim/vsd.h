// BOP's Visible Surface Discrepancy (Hodaň et al. 2016; BOP 2019 variant): the distance maps of
// the part rendered at the estimated and the true pose are compared where the part is visible
// in the test depth image. Rendering is ray casting with our Embree scene (sim/embree_scene.h)
// through the same distorted camera rays as the dataset's depth (sim/camera_rays.h), so the
// maps line up pixel for pixel with depth_left/.
#pragma once

#include <Eigen/Geometry>
#include <ostream>
#include <vector>

#include "cad/triangle_mesh.h"
#include "scenes/image_png.h"
#include "scenes/pinhole_camera.h"
#include "sim/camera_rays.h"

namespace palletlab::sim {

// Distance from the camera centre along the viewing ray of each pixel centre, mm (BOP's
// "distance image"); 0 where nothing is. Row-major, width × height.
struct DistanceMap {
  int width = 0;
  int height = 0;
  std::vector<float> distance_mm;
};

struct VsdOptions {
  double delta_mm = 15.0;  // BOP's visibility tolerance δ, mm, > 0
  // Misalignment tolerances τ as fractions of the part diameter (BOP 2019: 0.05, 0.10, …, 0.50).
  std::vector<double> taus = {0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50};

  void Check() const;  // throws std::invalid_argument naming the field
};

// The part alone at `cam_from_part` (mm), ray cast through every pixel centre of `rays`'s camera
// (whose world_from_cam must be the identity: everything is in the camera frame). Rows in
// parallel (TBB); the map does not depend on the thread count.
DistanceMap RenderDistanceMap(const CameraRays& rays,
                              const cad::TriangleMesh& mesh,
                              const Eigen::Isometry3d& cam_from_part);

// The dataset's depth PNG (depth_mm = value × depth_scale, z in the camera frame) as distances
// along the rays of `rays`. Throws std::invalid_argument when the sizes differ.
DistanceMap DistanceMapFromDepth(const CameraRays& rays,
                                 const scenes::DepthImage& depth,
                                 double depth_scale);

// VSD error for each τ of options.taus (τ·diameter_mm in mm), each in [0, 1]: with the BOP 2019
// visibility masks (a pixel without test depth counts as visible), the fraction of the union of
// the visible masks where the part is visible in only one, or where the distances differ by τ
// or more. 1 when neither mask has a pixel. Throws std::invalid_argument for maps of different
// sizes.
std::vector<double> VsdErrors(const VsdOptions& options,
                              const DistanceMap& test,
                              const DistanceMap& estimate,
                              const DistanceMap& truth,
                              double diameter_mm);

std::ostream& operator<<(std::ostream& os, const VsdOptions& options);
std::ostream& operator<<(std::ostream& os, const DistanceMap& map);

}  // namespace palletlab::sim
