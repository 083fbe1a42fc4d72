#include "recog/visible_coverage.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "cad/triangle_intersection.h"

namespace palletlab::recog {
namespace {

// A sample this close to the surface along its viewing ray (mm) is not hidden by the faces that
// meet at it.
constexpr double kSurfaceMarginMm = 0.25;

bool Hidden(const cad::TriangleMesh& mesh,
            const Eigen::Vector3d& camera_in_part,
            const Eigen::Vector3d& point_in_part) {
  const Eigen::Vector3d ray = point_in_part - camera_in_part;
  const double distance = ray.norm();
  if (distance <= kSurfaceMarginMm) return false;
  const Eigen::Vector3d direction = ray / distance;
  const double t_max = distance - kSurfaceMarginMm;
  for (const Eigen::Vector3i& triangle : mesh.triangles) {
    const std::optional<double> t = cad::RayTriangleHit(camera_in_part,
                                                        direction,
                                                        {mesh.vertices_mm[triangle[0]],
                                                         mesh.vertices_mm[triangle[1]],
                                                         mesh.vertices_mm[triangle[2]]});
    if (t && *t < t_max) return true;
  }
  return false;
}

bool Supported(const MatcherOptions& options,
               const PreparedObservation& observation,
               const Eigen::Vector3d& point_in_cam) {
  const double r = options.scale_mm;
  for (size_t e = 0; e < observation.edge_starts_mm.size(); ++e) {
    const Eigen::Vector3d& a = observation.edge_starts_mm[e];
    const Eigen::Vector3d ab = observation.edge_ends_mm[e] - a;
    const double length_sq = ab.squaredNorm();
    const double t =
        length_sq > 0.0 ? std::clamp((point_in_cam - a).dot(ab) / length_sq, 0.0, 1.0) : 0.0;
    if ((point_in_cam - (a + t * ab)).norm() < r) return true;
  }
  for (size_t c = 0; c < observation.circle_centres_mm.size(); ++c) {
    const Eigen::Vector3d offset = point_in_cam - observation.circle_centres_mm[c];
    const double d1 = observation.circle_normals[c].dot(offset);
    const double d3 =
        (offset - d1 * observation.circle_normals[c]).norm() - observation.circle_radii_mm[c];
    if (d1 * d1 + d3 * d3 < r * r) return true;
  }
  return false;
}

}  // namespace

double VisibleCoverage::Fraction() const {
  return predicted_visible_mm > 0.0 ? observed_mm / predicted_visible_mm : 1.0;
}

VisibleCoverage ComputeVisibleCoverage(const MatcherOptions& options,
                                       const PreparedObservation& observation,
                                       const MatcherModel& model,
                                       const Eigen::Isometry3d& cam_from_part) {
  const Eigen::Vector3d camera_in_part = cam_from_part.inverse().translation();
  VisibleCoverage coverage;
  // Only wireframe features are predicted: silhouette lines of curved surfaces (LimbLines) are
  // supporting evidence when observed, but stereo recovers them too unreliably (a smooth
  // shading edge, a different generator in each camera) for their absence to count against.
  for (const FeatureSample& sample : model.samples) {
    if (!model.mesh.triangles.empty() && Hidden(model.mesh, camera_in_part, sample.point_mm)) {
      continue;
    }
    coverage.predicted_visible_mm += sample.length_mm;
    if (Supported(options, observation, cam_from_part * sample.point_mm)) {
      coverage.observed_mm += sample.length_mm;
    }
  }
  return coverage;
}

std::ostream& operator<<(std::ostream& os, const VisibleCoverage& coverage) {
  return os << "VisibleCoverage{predicted visible " << coverage.predicted_visible_mm
            << " mm, observed " << coverage.observed_mm << " mm, fraction " << coverage.Fraction()
            << "}";
}

}  // namespace palletlab::recog
