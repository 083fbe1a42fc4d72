#include "sim/vsd.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/embree_scene.h"

namespace palletlab::sim {
namespace {

void CheckSameSize(const DistanceMap& a, const DistanceMap& b, const char* what) {
  if (a.width != b.width || a.height != b.height)
    throw std::invalid_argument(std::string("VsdErrors: the ") + what +
                                " distance map differs in size from the test map");
}

}  // namespace

void VsdOptions::Check() const {
  if (!(delta_mm > 0.0)) throw std::invalid_argument("VsdOptions::delta_mm must be positive");
  if (taus.empty()) throw std::invalid_argument("VsdOptions::taus must not be empty");
  for (double tau : taus) {
    if (!(tau > 0.0)) throw std::invalid_argument("VsdOptions::taus must be positive");
  }
}

DistanceMap RenderDistanceMap(const CameraRays& rays,
                              const cad::TriangleMesh& mesh,
                              const Eigen::Isometry3d& cam_from_part) {
  const scenes::PinholeCamera& camera = rays.Camera();
  if (!camera.world_from_cam.isApprox(Eigen::Isometry3d::Identity(), 1e-12))
    throw std::invalid_argument("RenderDistanceMap: the camera's world_from_cam must be identity");
  EmbreeScene scene;
  scene.AddInstance(scene.AddMesh(mesh), cam_from_part);
  scene.Commit();
  DistanceMap map;
  map.width = camera.width_px;
  map.height = camera.height_px;
  map.distance_mm.assign(static_cast<size_t>(map.width) * map.height, 0.0f);
  // Only pixels inside the projected box of the vertices (plus a margin for the curvature of
  // distorted edges) can see the part; the whole image when a vertex is behind the camera.
  int x0 = map.width, y0 = map.height, x1 = -1, y1 = -1;
  bool whole_image = false;
  for (const Eigen::Vector3d& vertex : mesh.vertices_mm) {
    const std::optional<Eigen::Vector2d> pixel =
        scenes::ProjectInCam(camera, cam_from_part * vertex);
    if (!pixel || !pixel->allFinite()) {
      whole_image = true;
      break;
    }
    x0 = std::min(x0, static_cast<int>(std::floor(std::max(pixel->x(), -1e6))));
    y0 = std::min(y0, static_cast<int>(std::floor(std::max(pixel->y(), -1e6))));
    x1 = std::max(x1, static_cast<int>(std::ceil(std::min(pixel->x(), 1e6))));
    y1 = std::max(y1, static_cast<int>(std::ceil(std::min(pixel->y(), 1e6))));
  }
  constexpr int kMarginPx = 3;
  if (whole_image) {
    x0 = 0;
    y0 = 0;
    x1 = map.width - 1;
    y1 = map.height - 1;
  }
  x0 = std::max(0, x0 - kMarginPx);
  y0 = std::max(0, y0 - kMarginPx);
  x1 = std::min(map.width - 1, x1 + kMarginPx);
  y1 = std::min(map.height - 1, y1 + kMarginPx);
  if (x1 < x0 || y1 < y0) return map;
  tbb::parallel_for(tbb::blocked_range<int>(y0, y1 + 1), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y < r.end(); ++y) {
      for (int x = x0; x <= x1; ++x) {
        const std::optional<Ray> ray = rays.RayThrough(Eigen::Vector2d(x, y));
        if (!ray) continue;
        const std::optional<RayHit> hit = scene.Intersect(*ray);
        if (hit) {
          map.distance_mm[static_cast<size_t>(y) * map.width + x] =
              static_cast<float>(hit->t * ray->direction.norm());
        }
      }
    }
  });
  return map;
}

DistanceMap DistanceMapFromDepth(const CameraRays& rays,
                                 const scenes::DepthImage& depth,
                                 double depth_scale) {
  const scenes::PinholeCamera& camera = rays.Camera();
  if (depth.width_px != camera.width_px || depth.height_px != camera.height_px)
    throw std::invalid_argument(
        "DistanceMapFromDepth: the depth image is " + std::to_string(depth.width_px) + "x" +
        std::to_string(depth.height_px) + ", the camera " + std::to_string(camera.width_px) + "x" +
        std::to_string(camera.height_px));
  DistanceMap map;
  map.width = depth.width_px;
  map.height = depth.height_px;
  map.distance_mm.assign(static_cast<size_t>(map.width) * map.height, 0.0f);
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      const std::uint16_t value = depth.At(x, y);
      if (value == 0) continue;
      const std::optional<Eigen::Vector3d> direction = rays.DirectionInCam(Eigen::Vector2d(x, y));
      if (!direction || !(direction->z() > 0.0)) continue;
      // depth is z; the distance along the unit ray is z / cos(angle to the optical axis).
      map.distance_mm[static_cast<size_t>(y) * map.width + x] =
          static_cast<float>(value * depth_scale / (direction->z() / direction->norm()));
    }
  }
  return map;
}

std::vector<double> VsdErrors(const VsdOptions& options,
                              const DistanceMap& test,
                              const DistanceMap& estimate,
                              const DistanceMap& truth,
                              double diameter_mm) {
  options.Check();
  CheckSameSize(test, estimate, "estimate's");
  CheckSameSize(test, truth, "truth's");
  if (!(diameter_mm > 0.0)) throw std::invalid_argument("VsdErrors: diameter_mm must be positive");
  // BOP 2019 visibility: the model is visible where it is rendered and either no test depth
  // exists or the model is not behind the test surface by more than δ.
  auto visible = [&](float model, float scene) {
    return model > 0.0f && (scene == 0.0f || model - scene <= options.delta_mm);
  };
  std::vector<double> tau_mm;
  for (double tau : options.taus) tau_mm.push_back(tau * diameter_mm);
  std::vector<long> within(options.taus.size(), 0);
  long union_count = 0;
  for (size_t i = 0; i < test.distance_mm.size(); ++i) {
    const float d_test = test.distance_mm[i];
    const float d_est = estimate.distance_mm[i];
    const float d_gt = truth.distance_mm[i];
    const bool visib_gt = visible(d_gt, d_test);
    // BOP: the estimate is also visible where the truth is and the estimate is rendered.
    const bool visib_est = visible(d_est, d_test) || (visib_gt && d_est > 0.0f);
    if (!visib_gt && !visib_est) continue;
    ++union_count;
    if (!(visib_gt && visib_est)) continue;
    const double difference = std::abs(static_cast<double>(d_est) - d_gt);
    for (size_t k = 0; k < tau_mm.size(); ++k) {
      if (difference < tau_mm[k]) ++within[k];
    }
  }
  std::vector<double> errors(options.taus.size(), 1.0);
  if (union_count == 0) return errors;
  for (size_t k = 0; k < errors.size(); ++k)
    errors[k] = 1.0 - static_cast<double>(within[k]) / static_cast<double>(union_count);
  return errors;
}

std::ostream& operator<<(std::ostream& os, const VsdOptions& options) {
  os << "VsdOptions{delta_mm=" << options.delta_mm << ", taus=[";
  for (size_t i = 0; i < options.taus.size(); ++i) os << (i ? ", " : "") << options.taus[i];
  return os << "]}";
}

std::ostream& operator<<(std::ostream& os, const DistanceMap& map) {
  return os << "DistanceMap{" << map.width << "x" << map.height << "}";
}

}  // namespace palletlab::sim
