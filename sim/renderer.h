// Rendering one camera image of a scene (DESIGN §4.2): the Embree scene of pallet, parts
// (instances of one mesh per part type) and clutter, path traced per sub-pixel sample over 16 × 16
// tiles in parallel (TBB), then the sensor model; plus ground-truth rasters from primary rays at
// pixel centres (depth, instance id). The output is identical for any thread count: every pixel
// has its own random streams and is written by one task. The renderer's input is its own struct,
// so that it does not depend on how scenes resolve part meshes.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <ostream>
#include <vector>

#include "cad/triangle_mesh.h"
#include "scenes/material.h"
#include "scenes/pinhole_camera.h"
#include "scenes/scene.h"
#include "sim/camera_rays.h"
#include "sim/printed_sheet.h"

namespace palletlab::sim {

// One placed object: an instance of meshes[mesh] with its material.
struct RenderObject {
  int mesh = 0;  // index into RenderInput::meshes
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  scenes::Material material;
  // Id in the instance raster: 0 the pallet (background), 1..N the parts, then clutter, then
  // the printed sheets.
  int instance_id = 0;
  // Printed sheets: the ink disks on the paper `material`, in the object frame; null otherwise.
  std::shared_ptr<const PrintedPattern> pattern = nullptr;
};

struct RenderInput {
  std::vector<cad::TriangleMesh> meshes;  // object frame, mm; shared by instances
  std::vector<RenderObject> objects;
  std::vector<scenes::Light> lights;
  scenes::Sensor sensor;
  scenes::RenderSettings render;

  // Throws std::invalid_argument naming the field: a mesh index out of range, an invalid
  // material, non-positive samples per pixel or a negative depth.
  void Check() const;
};

// A part mesh placed in the world, for BuildRenderInput.
struct PlacedMesh {
  const cad::TriangleMesh* mesh = nullptr;  // part frame, mm; parts sharing a mesh share a pointer
  Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
  scenes::Material material;
};

// The slab of the pallet (top at z = 0, centred on the origin) and a clutter item's box or
// cylinder (centred on its local origin), as closed meshes in mm.
cad::TriangleMesh PalletMesh(const scenes::Pallet& pallet);
cad::TriangleMesh ClutterMesh(const scenes::ClutterItem& item);

// The render input of `scene` with these parts: the pallet (instance id 0), the parts in order
// (ids 1..N; one mesh per distinct pointer), the clutter (ids N + 1, ...), the printed sheets
// (after the clutter; paper material with the ink pattern), the scene's lights,
// sensor and render settings. Pallet and clutter materials are resolved by name against
// scene.materials and the presets. Throws std::invalid_argument for a null mesh or an unknown
// material.
RenderInput BuildRenderInput(const scenes::Scene& scene, const std::vector<PlacedMesh>& parts);

// Ray counts are summed per tile (no shared counters), so they do not depend on the thread count.
struct RenderStats {
  std::int64_t camera_rays = 0;  // primary rays of the path tracer (samples)
  std::int64_t scene_rays = 0;   // closest-hit queries, including the primary and ground-truth rays
  std::int64_t shadow_rays = 0;  // occlusion queries
  std::int64_t ground_truth_rays = 0;  // of scene_rays, the rays through pixel centres
  double seconds = 0.0;                // wall-clock time of path tracing and the sensor
};

struct RenderedImage {
  int width = 0;
  int height = 0;
  int channels = 1;                  // of `pixels`: 1 grey, 3 RGB
  std::vector<float> radiance_rgb;   // linear radiance, width × height × 3, row-major
  std::vector<std::uint8_t> pixels;  // after the sensor, width × height × channels
  // Ground truth from the ray through each pixel centre: z of the first hit in the camera frame
  // (mm; 0 where nothing is hit) and the instance id of the object hit (−1 where nothing is).
  std::vector<float> depth_mm;
  std::vector<std::int32_t> instance_id;
  RenderStats stats;
};

// At most this many camera rays of a pixel are traced together (EmbreeScene::IntersectCoherent):
// a pixel's samples in consecutive groups of this size.
inline constexpr int kCameraRayBatch = 16;

struct RendererOptions {
  CameraRayOptions camera_rays;  // undistortion table
  int tile_size_px = 16;         // side of the square tiles rendered in parallel

  void Check() const;  // throws std::invalid_argument for a tile size < 1
};

// Holds the Embree scene of one RenderInput, so the two cameras of a stereo pair share it.
class Renderer {
 public:
  explicit Renderer(const RenderInput& input, const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // The image of `camera` (world_from_cam in the world frame, mm). `camera_index` keys the random
  // streams, so the two cameras of a pair get independent noise.
  RenderedImage Render(const scenes::PinholeCamera& camera, int camera_index) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Adaptive sampling (scenes::RenderSettings::adaptive_max_samples_per_pixel): each pixel's
// number of samples in all, from the sums of its first samples_per_pixel samples' grey values
// (linear radiance, Luminance) and of their squares, width × height, row-major: the count that
// brings the standard error of its grey level to adaptive_noise_grey, within
// [samples_per_pixel, adaptive_max_samples_per_pixel] (a cap below samples_per_pixel asks for
// nothing more), from the variance averaged over its 3 × 3 neighbourhood.
std::vector<int> AdaptiveSampleCounts(const scenes::RenderSettings& render,
                                      const scenes::Sensor& sensor,
                                      int width,
                                      int height,
                                      const std::vector<double>& grey_sum,
                                      const std::vector<double>& grey_sum_sq);

// Renderer(input).Render(camera, camera_index).
RenderedImage RenderImage(const RenderInput& input,
                          const scenes::PinholeCamera& camera,
                          int camera_index);

std::ostream& operator<<(std::ostream& os, const RenderStats& stats);

}  // namespace palletlab::sim
