#include "sim/ground_truth.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sim/camera_rays.h"

namespace palletlab::sim {

void GroundTruthOptions::Check() const {
  if (exact_samples_per_axis < 1 || exact_samples_per_axis > 64)
    throw std::invalid_argument("GroundTruthOptions::exact_samples_per_axis must be in [1, 64]");
  if (!(depth_scale > 0.0) || !std::isfinite(depth_scale))
    throw std::invalid_argument("GroundTruthOptions::depth_scale must be positive");
  if (bbox_margin_px < 0)
    throw std::invalid_argument("GroundTruthOptions::bbox_margin_px must be >= 0");
}

struct GroundTruthScenes::Impl {
  EmbreeScene full;
  std::vector<int> full_instance_id;  // instance index of `full` → instance id
  std::vector<std::unique_ptr<EmbreeScene>> alone;
  std::vector<cad::TriangleMesh> part_meshes;
  std::vector<Eigen::Isometry3d> world_from_part;
};

GroundTruthScenes::GroundTruthScenes(const RenderInput& input, int part_count)
    : impl_(std::make_unique<Impl>()) {
  input.Check();
  if (part_count < 0) throw std::invalid_argument("GroundTruthScenes: negative part count");
  std::vector<int> mesh_ids;
  for (const cad::TriangleMesh& mesh : input.meshes) mesh_ids.push_back(impl_->full.AddMesh(mesh));
  std::vector<int> object_of_part(part_count, -1);
  for (size_t i = 0; i < input.objects.size(); ++i) {
    const RenderObject& object = input.objects[i];
    const int instance = impl_->full.AddInstance(mesh_ids[object.mesh], object.world_from_object);
    if (static_cast<int>(impl_->full_instance_id.size()) <= instance)
      impl_->full_instance_id.resize(instance + 1, -1);
    impl_->full_instance_id[instance] = object.instance_id;
    if (object.instance_id >= 1 && object.instance_id <= part_count)
      object_of_part[object.instance_id - 1] = static_cast<int>(i);
  }
  impl_->full.Commit();
  for (int p = 0; p < part_count; ++p) {
    if (object_of_part[p] < 0)
      throw std::invalid_argument("GroundTruthScenes: no object has instance id " +
                                  std::to_string(p + 1));
    const RenderObject& object = input.objects[object_of_part[p]];
    auto scene = std::make_unique<EmbreeScene>();
    scene->AddInstance(scene->AddMesh(input.meshes[object.mesh]), object.world_from_object);
    scene->Commit();
    impl_->alone.push_back(std::move(scene));
    impl_->part_meshes.push_back(input.meshes[object.mesh]);
    impl_->world_from_part.push_back(object.world_from_object);
  }
}

GroundTruthScenes::~GroundTruthScenes() = default;

int GroundTruthScenes::PartCount() const { return static_cast<int>(impl_->alone.size()); }
const EmbreeScene& GroundTruthScenes::Full() const { return impl_->full; }
const EmbreeScene& GroundTruthScenes::PartAlone(int gt_index) const {
  return *impl_->alone.at(gt_index);
}
int GroundTruthScenes::InstanceIdOfFullInstance(int instance) const {
  if (instance < 0 || instance >= static_cast<int>(impl_->full_instance_id.size())) return -1;
  return impl_->full_instance_id[instance];
}
const cad::TriangleMesh& GroundTruthScenes::PartMesh(int gt_index) const {
  return impl_->part_meshes.at(gt_index);
}
const Eigen::Isometry3d& GroundTruthScenes::WorldFromPart(int gt_index) const {
  return impl_->world_from_part.at(gt_index);
}

scenes::SceneCamera SceneCameraOf(const scenes::PinholeCamera& camera, double depth_scale) {
  const Eigen::Isometry3d cam_from_world = scenes::CamFromWorld(camera);
  scenes::SceneCamera scene_camera;
  scene_camera.cam_K = scenes::CameraMatrix(camera.intrinsics);
  scene_camera.cam_R_w2c = cam_from_world.linear();
  scene_camera.cam_t_w2c_mm = cam_from_world.translation();
  scene_camera.depth_scale = depth_scale;
  return scene_camera;
}

namespace {

struct PixelBox {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // inclusive; empty when x1 < x0
  bool Empty() const { return x1 < x0 || y1 < y0; }
};

// The pixels that can see part `p`: the bounding box of its projected mesh vertices plus a
// margin, clipped to the image; the whole image when a vertex is on or behind the camera plane.
PixelBox ProjectedBox(const GroundTruthScenes& scenes,
                      int p,
                      const scenes::PinholeCamera& camera,
                      int margin) {
  const Eigen::Isometry3d cam_from_part = scenes::CamFromWorld(camera) * scenes.WorldFromPart(p);
  double u0 = std::numeric_limits<double>::infinity(), v0 = u0, u1 = -u0, v1 = -u0;
  bool behind = false;
  for (const Eigen::Vector3d& vertex : scenes.PartMesh(p).vertices_mm) {
    const auto pixel = scenes::ProjectInCam(camera, cam_from_part * vertex);
    if (!pixel) {
      behind = true;
      break;
    }
    u0 = std::min(u0, pixel->x());
    u1 = std::max(u1, pixel->x());
    v0 = std::min(v0, pixel->y());
    v1 = std::max(v1, pixel->y());
  }
  PixelBox box;
  if (behind) return {0, 0, camera.width_px - 1, camera.height_px - 1};
  if (!(u0 <= u1)) return box;
  const auto clamp = [](double value, int low, int high) {
    return static_cast<int>(std::clamp(value, static_cast<double>(low), static_cast<double>(high)));
  };
  box.x0 = clamp(std::floor(u0) - margin, 0, camera.width_px);
  box.x1 = clamp(std::ceil(u1) + margin, -1, camera.width_px - 1);
  box.y0 = clamp(std::floor(v0) - margin, 0, camera.height_px);
  box.y1 = clamp(std::ceil(v1) + margin, -1, camera.height_px - 1);
  return box;
}

Eigen::Vector4i MaskBox(const scenes::GrayImage& mask) {
  int x0 = mask.width_px, y0 = mask.height_px, x1 = -1, y1 = -1;
  for (int y = 0; y < mask.height_px; ++y) {
    for (int x = 0; x < mask.width_px; ++x) {
      if (mask.At(x, y) == 0) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  if (x1 < 0) return Eigen::Vector4i(-1, -1, -1, -1);
  return Eigen::Vector4i(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}

}  // namespace

ViewGroundTruth ComputeViewGroundTruth(const GroundTruthScenes& scenes,
                                       const std::vector<int>& obj_ids,
                                       const scenes::PinholeCamera& camera,
                                       const RenderedImage& rendered,
                                       const GroundTruthOptions& options) {
  options.Check();
  const int width = camera.width_px;
  const int height = camera.height_px;
  const int parts = scenes.PartCount();
  if (rendered.width != width || rendered.height != height ||
      rendered.instance_id.size() != static_cast<size_t>(width) * height ||
      rendered.depth_mm.size() != rendered.instance_id.size())
    throw std::invalid_argument("ComputeViewGroundTruth: rendered image does not match the camera");
  if (static_cast<int>(obj_ids.size()) != parts)
    throw std::invalid_argument("ComputeViewGroundTruth: obj_ids must have one entry per part");

  ViewGroundTruth truth;
  truth.camera = SceneCameraOf(camera, options.depth_scale);
  const Eigen::Isometry3d cam_from_world = scenes::CamFromWorld(camera);

  truth.depth = scenes::MakeImage<std::uint16_t>(width, height);
  for (size_t i = 0; i < rendered.depth_mm.size(); ++i) {
    const double value = std::round(rendered.depth_mm[i] / options.depth_scale);
    if (rendered.instance_id[i] >= 0 && value > 0.0 && value <= 65535.0)
      truth.depth.pixels[i] = static_cast<std::uint16_t>(value);
  }

  const CameraRays rays(camera);
  const int k = options.exact_samples_per_axis;
  for (int p = 0; p < parts; ++p) {
    const Eigen::Isometry3d cam_from_part = cam_from_world * scenes.WorldFromPart(p);
    truth.gt.push_back({obj_ids[p], cam_from_part.linear(), cam_from_part.translation()});

    scenes::GrayImage mask = scenes::MakeImage<std::uint8_t>(width, height);
    scenes::GrayImage visib = scenes::MakeImage<std::uint8_t>(width, height);
    for (size_t i = 0; i < rendered.instance_id.size(); ++i) {
      if (rendered.instance_id[i] == p + 1) visib.pixels[i] = mask.pixels[i] = 255;
    }
    const PixelBox box = ProjectedBox(scenes, p, camera, options.bbox_margin_px);
    // Sub-pixel sample counts per row of the box: (hitting the part alone, seeing it first).
    std::vector<std::int64_t> row_all(height, 0), row_visible(height, 0);
    if (!box.Empty()) {
      const EmbreeScene& alone = scenes.PartAlone(p);
      tbb::parallel_for(tbb::blocked_range<int>(box.y0, box.y1 + 1), [&](const auto& range) {
        for (int y = range.begin(); y != range.end(); ++y) {
          for (int x = box.x0; x <= box.x1; ++x) {
            if (const auto ray = rays.RayThrough(Eigen::Vector2d(x, y))) {
              if (alone.Occluded(*ray)) mask.At(x, y) = 255;
            }
            for (int s = 0; s < k * k; ++s) {
              const int column = s % k;
              const int row = s / k;
              const Eigen::Vector2d position(x - 0.5 + (column + 0.5) / k,
                                             y - 0.5 + (row + 0.5) / k);
              const auto ray = rays.RayThrough(position);
              if (!ray || !alone.Occluded(*ray)) continue;
              ++row_all[y];
              const auto hit = scenes.Full().Intersect(*ray);
              if (hit && scenes.InstanceIdOfFullInstance(hit->instance) == p + 1) ++row_visible[y];
            }
          }
        }
      });
    }
    scenes::GtInfo info;
    std::int64_t samples_all = 0, samples_visible = 0;
    for (int y = 0; y < height; ++y) {
      samples_all += row_all[y];
      samples_visible += row_visible[y];
    }
    for (size_t i = 0; i < mask.pixels.size(); ++i) {
      if (mask.pixels[i] != 0) {
        ++info.px_count_all;
        if (truth.depth.pixels[i] != 0) ++info.px_count_valid;
      }
      if (visib.pixels[i] != 0) ++info.px_count_visib;
    }
    info.bbox_obj = MaskBox(mask);
    info.bbox_visib = MaskBox(visib);
    info.visib_fract =
        info.px_count_all > 0 ? static_cast<double>(info.px_count_visib) / info.px_count_all : 0.0;
    info.visib_fract_exact =
        samples_all > 0 ? static_cast<double>(samples_visible) / static_cast<double>(samples_all)
                        : 0.0;
    truth.gt_info.push_back(info);
    truth.masks.push_back(std::move(mask));
    truth.masks_visib.push_back(std::move(visib));
  }
  return truth;
}

std::ostream& operator<<(std::ostream& os, const GroundTruthOptions& options) {
  return os << "GroundTruthOptions{exact_samples_per_axis=" << options.exact_samples_per_axis
            << ", depth_scale=" << options.depth_scale
            << ", bbox_margin_px=" << options.bbox_margin_px << "}";
}

std::ostream& operator<<(std::ostream& os, const ViewGroundTruth& truth) {
  os << "ViewGroundTruth{" << truth.gt.size() << " instances, depth " << truth.depth;
  for (size_t i = 0; i < truth.gt_info.size(); ++i) os << ", [" << i << "] " << truth.gt_info[i];
  return os << "}";
}

}  // namespace palletlab::sim
