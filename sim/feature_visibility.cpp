#include "sim/feature_visibility.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <vector>

namespace palletlab::sim {

void FeatureVisibilityOptions::Check() const {
  if (!(max_step_px > 0.0) || !std::isfinite(max_step_px))
    throw std::invalid_argument("FeatureVisibilityOptions::max_step_px must be positive");
  if (!(occlusion_epsilon_mm > 0.0) || !std::isfinite(occlusion_epsilon_mm))
    throw std::invalid_argument("FeatureVisibilityOptions::occlusion_epsilon_mm must be positive");
  if (min_run_samples < 1)
    throw std::invalid_argument("FeatureVisibilityOptions::min_run_samples must be >= 1");
}

Eigen::Vector3d CirclePoint(const cad::Circle3d& circle, double theta_rad) {
  const Eigen::Vector3d n = circle.normal.normalized();
  const Eigen::Vector3d u = n.unitOrthogonal();
  const Eigen::Vector3d v = n.cross(u);
  return circle.centre_mm + circle.radius_mm * (std::cos(theta_rad) * u + std::sin(theta_rad) * v);
}

Eigen::Matrix<double, 6, 1> CircleConic(const Eigen::Matrix3d& camera_matrix,
                                        const cad::Circle3d& circle_in_cam) {
  const Eigen::Vector3d n = circle_in_cam.normal.normalized();
  const Eigen::Vector3d u = n.unitOrthogonal();
  const Eigen::Vector3d v = n.cross(u);
  const Eigen::Vector3d h1 = camera_matrix * (circle_in_cam.radius_mm * u);
  const Eigen::Vector3d h2 = camera_matrix * (circle_in_cam.radius_mm * v);
  const Eigen::Vector3d h3 = camera_matrix * circle_in_cam.centre_mm;
  const Eigen::Vector3d a1 = h2.cross(h3);
  const Eigen::Vector3d a2 = h3.cross(h1);
  const Eigen::Vector3d a3 = h1.cross(h2);
  const Eigen::Matrix3d q = a1 * a1.transpose() + a2 * a2.transpose() - a3 * a3.transpose();
  Eigen::Matrix<double, 6, 1> conic;
  conic << q(0, 0), 2 * q(0, 1), q(1, 1), 2 * q(0, 2), 2 * q(1, 2), q(2, 2);
  const double norm = conic.norm();
  if (norm > 0) conic /= norm;
  if (conic[0] + conic[2] < 0) conic = -conic;
  return conic;
}

namespace {

constexpr int kCoarsePieces = 64;
constexpr int kMaxSamples = 1 << 18;

struct Sampler {
  const EmbreeScene& scene;
  const scenes::PinholeCamera& camera;
  Eigen::Isometry3d cam_from_world;
  Eigen::Vector3d centre_in_world;
  const FeatureVisibilityOptions& options;

  std::optional<Eigen::Vector2d> Pixel(const Eigen::Vector3d& point_in_world) const {
    return scenes::ProjectInCam(camera, cam_from_world * point_in_world);
  }

  // The visible pixel of a sample point, or nothing (see the header for the test).
  std::optional<Eigen::Vector2d> Visible(const Eigen::Vector3d& point_in_world) const {
    auto pixel = Pixel(point_in_world);
    if (!pixel || !scenes::IsInImage(camera, *pixel)) return std::nullopt;
    Ray ray;
    ray.origin_mm = centre_in_world;
    ray.direction = point_in_world - centre_in_world;
    const double length = ray.direction.norm();
    if (!(length > options.occlusion_epsilon_mm)) return std::nullopt;
    ray.t_near = 0.0;
    ray.t_far = 1.0 - options.occlusion_epsilon_mm / length;
    if (scene.Occluded(ray)) return std::nullopt;
    return pixel;
  }

  // Number of equal parameter steps over [0, 1] of `curve` keeping image steps ≤ max_step_px:
  // from the longest projected piece of a coarse subdivision, with a margin of 25 % for the
  // variation of the projection's derivative within a piece.
  int Steps(const std::function<Eigen::Vector3d(double)>& curve) const {
    double longest = 0.0;
    std::optional<Eigen::Vector2d> previous = Pixel(curve(0.0));
    for (int i = 1; i <= kCoarsePieces; ++i) {
      const auto pixel = Pixel(curve(static_cast<double>(i) / kCoarsePieces));
      if (pixel && previous) longest = std::max(longest, (*pixel - *previous).norm());
      previous = pixel;
    }
    const double steps = std::ceil(1.25 * kCoarsePieces * longest / options.max_step_px);
    return static_cast<int>(std::clamp(steps, 1.0, static_cast<double>(kMaxSamples)));
  }
};

struct Run {
  int first = 0;
  int last = 0;  // inclusive sample indices
};

std::vector<Run> VisibleRuns(const std::vector<std::optional<Eigen::Vector2d>>& samples) {
  std::vector<Run> runs;
  for (int i = 0; i < static_cast<int>(samples.size()); ++i) {
    if (!samples[i]) continue;
    if (!runs.empty() && runs.back().last == i - 1) {
      runs.back().last = i;
    } else {
      runs.push_back({i, i});
    }
  }
  return runs;
}

}  // namespace

scenes::InstanceFeatures ProjectInstanceFeatures(const EmbreeScene& scene,
                                                 const cad::WireframeModel& model,
                                                 const Eigen::Isometry3d& world_from_part,
                                                 const scenes::PinholeCamera& camera,
                                                 const FeatureVisibilityOptions& options) {
  options.Check();
  const Sampler sampler{
      scene, camera, scenes::CamFromWorld(camera), scenes::CentreInWorld(camera), options};
  scenes::InstanceFeatures features;

  for (int e = 0; e < static_cast<int>(model.edges.size()); ++e) {
    const cad::WireframeEdge& edge = model.edges[e];
    if (edge.seam) continue;
    const Eigen::Vector3d a = world_from_part * model.vertices_mm.at(edge.start);
    const Eigen::Vector3d b = world_from_part * model.vertices_mm.at(edge.end);
    const auto curve = [&](double s) -> Eigen::Vector3d { return a + s * (b - a); };
    const int steps = sampler.Steps(curve);
    std::vector<std::optional<Eigen::Vector2d>> samples(steps + 1);
    for (int i = 0; i <= steps; ++i) {
      samples[i] = sampler.Visible(curve(static_cast<double>(i) / steps));
    }
    scenes::ProjectedEdge projected;
    projected.model_edge = e;
    for (const Run& run : VisibleRuns(samples)) {
      if (run.last - run.first + 1 < options.min_run_samples) continue;
      const Eigen::Vector2d& p0 = *samples[run.first];
      const Eigen::Vector2d& p1 = *samples[run.last];
      projected.segments_px.emplace_back(p0.x(), p0.y(), p1.x(), p1.y());
    }
    features.lines.push_back(std::move(projected));
  }

  const Eigen::Isometry3d cam_from_part = scenes::CamFromWorld(camera) * world_from_part;
  const Eigen::Matrix3d k = scenes::CameraMatrix(camera.intrinsics);
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  for (int c = 0; c < static_cast<int>(model.circles.size()); ++c) {
    const cad::Circle3d& circle = model.circles[c];
    cad::Circle3d in_cam;
    in_cam.centre_mm = cam_from_part * circle.centre_mm;
    in_cam.radius_mm = circle.radius_mm;
    // The parameterisation is the part frame's; in the camera frame the conic does not depend on
    // which orthogonal pair spans the plane.
    in_cam.normal = cam_from_part.linear() * circle.normal.normalized();
    scenes::ProjectedCircle projected;
    projected.model_circle = c;
    projected.conic = CircleConic(k, in_cam);
    const auto curve = [&](double s) -> Eigen::Vector3d {
      return world_from_part * CirclePoint(circle, kTwoPi * s);
    };
    const int steps = std::max(sampler.Steps(curve), 8);
    std::vector<std::optional<Eigen::Vector2d>> samples(steps);
    for (int i = 0; i < steps; ++i)
      samples[i] = sampler.Visible(curve(static_cast<double>(i) / steps));
    std::vector<Run> runs = VisibleRuns(samples);
    const double step_rad = kTwoPi / steps;
    if (runs.size() == 1 && runs.front().first == 0 && runs.front().last == steps - 1) {
      projected.visible_arcs_rad.emplace_back(0.0, kTwoPi);
    } else {
      // A run ending at the last sample continues into the run starting at sample 0.
      bool wraps = runs.size() >= 2 && runs.front().first == 0 && runs.back().last == steps - 1;
      const int first_run = wraps ? 1 : 0;
      for (size_t r = first_run; r < runs.size(); ++r) {
        int length = runs[r].last - runs[r].first + 1;
        double t1 = runs[r].last * step_rad;
        if (wraps && r + 1 == runs.size()) {
          length += runs.front().last + 1;
          t1 = kTwoPi + runs.front().last * step_rad;
        }
        if (length < options.min_run_samples) continue;
        projected.visible_arcs_rad.emplace_back(runs[r].first * step_rad, t1);
      }
      std::sort(projected.visible_arcs_rad.begin(),
                projected.visible_arcs_rad.end(),
                [](const Eigen::Vector2d& x, const Eigen::Vector2d& y) { return x[0] < y[0]; });
    }
    features.circles.push_back(std::move(projected));
  }
  return features;
}

std::ostream& operator<<(std::ostream& os, const FeatureVisibilityOptions& options) {
  return os << "FeatureVisibilityOptions{max_step_px=" << options.max_step_px
            << ", occlusion_epsilon_mm=" << options.occlusion_epsilon_mm
            << ", min_run_samples=" << options.min_run_samples << "}";
}

}  // namespace palletlab::sim
