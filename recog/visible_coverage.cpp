#include "recog/visible_coverage.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "cad/triangle_intersection.h"

namespace palletlab::recog {
namespace {

// A sample this close to the surface along its viewing ray (mm) is not hidden by the faces that
// meet at it.
constexpr double kSurfaceMarginMm = 0.25;
// How far a silhouette-line sample is moved off the surface for the visibility test, mm: more
// than the sagitta of the catalogue's faceted cylinders.
constexpr double kLimbLiftMm = 0.5;

// The faces of the model's mesh that can hide a point from `camera_in_part`, gathered once per
// viewpoint: all of them, or for a closed outward mesh (MatcherModel::mesh_closed_outward) only
// those turned towards the camera (a ray from outside meets one of them first, so the test is
// the same at about half the cost; the ray tests are nearly all of the coverage's time).
std::vector<cad::Triangle3d> Occluders(const MatcherModel& model,
                                       const Eigen::Vector3d& camera_in_part) {
  std::vector<cad::Triangle3d> faces;
  faces.reserve(model.mesh.triangles.size());
  for (const Eigen::Vector3i& triangle : model.mesh.triangles) {
    const cad::Triangle3d face = {model.mesh.vertices_mm[triangle[0]],
                                  model.mesh.vertices_mm[triangle[1]],
                                  model.mesh.vertices_mm[triangle[2]]};
    const Eigen::Vector3d normal = (face[1] - face[0]).cross(face[2] - face[0]);
    if (model.mesh_closed_outward && normal.dot(camera_in_part - face[0]) < 0.0) continue;
    faces.push_back(face);
  }
  return faces;
}

bool Hidden(const std::vector<cad::Triangle3d>& occluders,
            const Eigen::Vector3d& camera_in_part,
            const Eigen::Vector3d& point_in_part) {
  const Eigen::Vector3d ray = point_in_part - camera_in_part;
  const double distance = ray.norm();
  if (distance <= kSurfaceMarginMm) return false;
  const Eigen::Vector3d direction = ray / distance;
  const double t_max = distance - kSurfaceMarginMm;
  for (const cad::Triangle3d& face : occluders) {
    const std::optional<double> t = cad::RayTriangleHit(camera_in_part, direction, face);
    if (t && *t < t_max) return true;
  }
  return false;
}

// Whether an observed edge or circle passes within r of the point and, with max_angle_rad > 0,
// runs along `tangent_in_cam` there (within that angle): an observed line crossing a predicted
// silhouette line (a spool's disc face seen edge-on across a pin's outline) supports only the
// few millimetres at the crossing, not the outline. 0 tests the distance alone.
bool Supported(const MatcherOptions& options,
               const PreparedObservation& observation,
               const Eigen::Vector3d& point_in_cam,
               const Eigen::Vector3d& tangent_in_cam,
               double max_angle_rad) {
  const double r = options.scale_mm;
  const bool check_direction = max_angle_rad > 0.0;
  const double min_cosine = std::cos(max_angle_rad);
  const auto along = [&](const Eigen::Vector3d& direction) {
    return !check_direction || std::abs(direction.normalized().dot(tangent_in_cam)) >= min_cosine;
  };
  for (size_t e = 0; e < observation.edge_starts_mm.size(); ++e) {
    const Eigen::Vector3d& a = observation.edge_starts_mm[e];
    const Eigen::Vector3d ab = observation.edge_ends_mm[e] - a;
    const double length_sq = ab.squaredNorm();
    const double t =
        length_sq > 0.0 ? std::clamp((point_in_cam - a).dot(ab) / length_sq, 0.0, 1.0) : 0.0;
    if ((point_in_cam - (a + t * ab)).norm() < r && (length_sq == 0.0 || along(ab))) return true;
  }
  for (size_t c = 0; c < observation.circle_centres_mm.size(); ++c) {
    const Eigen::Vector3d& n = observation.circle_normals[c];
    const Eigen::Vector3d offset = point_in_cam - observation.circle_centres_mm[c];
    const double d1 = n.dot(offset);
    const Eigen::Vector3d radial = offset - d1 * n;
    const double d3 = radial.norm() - observation.circle_radii_mm[c];
    if (d1 * d1 + d3 * d3 < r * r && (radial.isZero() || along(n.cross(radial)))) return true;
  }
  return false;
}

// Unit direction from the axis of the model cylinder nearest `point_in_part` to it: of the
// cylinders whose axial extent holds the point (within kLimbLiftMm), the one whose surface is
// nearest; of all cylinders when none holds it. Without the extent test a point on one
// cylinder could be lifted off another of the same radius elsewhere on the part.
Eigen::Vector3d RadialDirection(const MatcherModel& model, const Eigen::Vector3d& point_in_part) {
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  double best_error = std::numeric_limits<double>::infinity();
  bool best_holds = false;
  for (const ModelCylinder& cylinder : model.cylinders) {
    const Eigen::Vector3d offset = point_in_part - cylinder.start_mm;
    const double axial_mm = offset.dot(cylinder.axis);
    const Eigen::Vector3d radial = offset - axial_mm * cylinder.axis;
    if (radial.norm() <= 0.0) continue;
    const bool holds = axial_mm >= -kLimbLiftMm && axial_mm <= cylinder.length_mm + kLimbLiftMm;
    const double error = std::abs(radial.norm() - cylinder.radius_mm);
    if ((holds && !best_holds) || (holds == best_holds && error < best_error)) {
      best_error = error;
      best_holds = holds;
      best = radial.normalized();
    }
  }
  return best;
}

}  // namespace

double VisibleCoverage::Fraction() const {
  return predicted_visible_mm > 0.0 ? observed_mm / predicted_visible_mm : 1.0;
}

std::vector<const FeatureSample*> VisibleFeatureSamples(const MatcherModel& model,
                                                        const Eigen::Vector3d& camera_in_part) {
  // Only wireframe features are predicted: silhouette lines of curved surfaces (LimbLines) are
  // supporting evidence when observed, but stereo recovers them too unreliably (a smooth
  // shading edge, a different generator in each camera) for their absence to count against.
  std::vector<const FeatureSample*> visible;
  visible.reserve(model.samples.size());
  const std::vector<cad::Triangle3d> occluders = Occluders(model, camera_in_part);
  for (const FeatureSample& sample : model.samples) {
    if (!Hidden(occluders, camera_in_part, sample.point_mm)) {
      visible.push_back(&sample);
    }
  }
  return visible;
}

VisibleCoverage CoverageOfSamples(const MatcherOptions& options,
                                  const PreparedObservation& observation,
                                  const std::vector<const FeatureSample*>& samples,
                                  const Eigen::Isometry3d& cam_from_part) {
  VisibleCoverage coverage;
  for (const FeatureSample* sample : samples) {
    coverage.predicted_visible_mm += sample->length_mm;
    if (Supported(options,
                  observation,
                  cam_from_part * sample->point_mm,
                  Eigen::Vector3d::Zero(),
                  /*max_angle_rad=*/0.0)) {
      coverage.observed_mm += sample->length_mm;
    }
  }
  return coverage;
}

VisibleCoverage ComputeVisibleCoverage(const MatcherOptions& options,
                                       const PreparedObservation& observation,
                                       const MatcherModel& model,
                                       const Eigen::Isometry3d& cam_from_part) {
  return CoverageOfSamples(options,
                           observation,
                           VisibleFeatureSamples(model, cam_from_part.inverse().translation()),
                           cam_from_part);
}

VisibleCoverage ComputeLimbCoverage(const MatcherOptions& options,
                                    const PreparedObservation& observation,
                                    const MatcherModel& model,
                                    const Eigen::Isometry3d& cam_from_part) {
  VisibleCoverage coverage;
  if (model.cylinders.empty()) return coverage;
  const Eigen::Isometry3d part_from_cam = cam_from_part.inverse();
  const Eigen::Vector3d viewpoint_in_part = part_from_cam * observation.viewpoint_mm;
  const std::vector<cad::Triangle3d> occluders = Occluders(model, viewpoint_in_part);
  for (const ModelLine& limb : LimbLines(model, viewpoint_in_part)) {
    const int count =
        std::max(1, static_cast<int>(std::ceil(limb.length_mm / kFeatureSampleSpacingMm)));
    const Eigen::Vector3d along = limb.end_mm - limb.start_mm;
    for (int k = 0; k < count; ++k) {
      const Eigen::Vector3d point = limb.start_mm + (k + 0.5) / count * along;
      // Tested for other parts of the solid in front of it (a spool's disc before its axle)
      // from a point kLimbLiftMm off the surface: on the faceted mesh the generator itself
      // lies a little inside, and a tangent ray grazes the facets next to it.
      const Eigen::Vector3d lifted = point + kLimbLiftMm * RadialDirection(model, point);
      if (Hidden(occluders, viewpoint_in_part, lifted)) {
        continue;
      }
      coverage.predicted_visible_mm += limb.length_mm / count;
      if (Supported(options,
                    observation,
                    cam_from_part * point,
                    cam_from_part.linear() * along.normalized(),
                    options.silhouette_max_angle_rad)) {
        coverage.observed_mm += limb.length_mm / count;
      }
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
