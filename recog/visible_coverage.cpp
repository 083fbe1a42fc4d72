#include "recog/visible_coverage.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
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
// the same at about half the cost), binned by where they lie in a central projection from the
// camera. A ray from the camera can only hit a face whose projection holds the ray's own, so
// Hidden tests only the faces of the projected point's cell: the same verdicts as testing every
// face (the bins are conservative: each face goes to every cell its projected bounding box,
// slightly enlarged, touches), at a small fraction of the cost when the mesh has many faces
// (the ray tests were nearly all of the coverage's time, itself most of the removal's).
//
// Written by hand rather than with Embree: recog may not use the renderer's ray tracer (DESIGN
// §1, the recogniser runs on real images without sim's dependencies), and every ray here starts
// at one point, which a general ray tracer cannot exploit. With the origin fixed, the parts of
// the Möller–Trumbore test that depend only on the origin and the face are computed once per
// face (OccluderFace), and each ray costs three dot products and a division per face, not two
// cross products and three dot products (the test was a quarter of `palletlab recognize`).
class Occluders {
 public:
  Occluders(const MatcherModel& model, const Eigen::Vector3d& camera_in_part)
      : camera_(camera_in_part) {
    std::vector<cad::Triangle3d> triangles;  // the kept faces' corners, for the binning
    triangles.reserve(model.mesh.triangles.size());
    faces_.reserve(model.mesh.triangles.size());
    for (const Eigen::Vector3i& triangle : model.mesh.triangles) {
      const cad::Triangle3d face = {model.mesh.vertices_mm[triangle[0]],
                                    model.mesh.vertices_mm[triangle[1]],
                                    model.mesh.vertices_mm[triangle[2]]};
      const OccluderFace occluder = OccluderFace::Seen(face, camera_in_part);
      // occluder.numerator is (e1 × e2)·s, the outward normal (unnormalised) times the
      // vector to the camera.
      if (model.mesh_closed_outward && occluder.numerator < 0.0) continue;
      faces_.push_back(occluder);
      triangles.push_back(face);
    }
    Bin(triangles);
  }

  bool Hidden(const Eigen::Vector3d& point_in_part) const {
    const Eigen::Vector3d ray = point_in_part - camera_;
    const double distance = ray.norm();
    if (distance <= kSurfaceMarginMm) return false;
    // Hits are found as fractions of `ray`; those within kSurfaceMarginMm of the point do not
    // hide it.
    const double max_fraction = 1.0 - kSurfaceMarginMm / distance;
    const auto hits = [&](const OccluderFace& face) { return face.Hit(ray, max_fraction); };
    if (cells_ == 0) return std::any_of(faces_.begin(), faces_.end(), hits);
    // Every face lies in front of the camera: a ray going the other way meets none.
    const double depth = ray.dot(axis_);
    if (depth <= 0.0) return false;
    const int cx = Cell((ray.dot(u_) / depth - x_min_) / cell_x_);
    const int cy = Cell((ray.dot(w_) / depth - y_min_) / cell_y_);
    if (cx < 0 || cy < 0) return false;  // outside every face's projection
    const int cell = cy * cells_ + cx;
    for (int k = cell_begin_[cell]; k < cell_begin_[cell + 1]; ++k) {
      if (hits(faces_[cell_faces_[k]])) return true;
    }
    return false;
  }

 private:
  // Fewer faces than this are tested one by one (binning would cost more than it saves).
  static constexpr size_t kMinFacesToBin = 32;

  // One face's Möller–Trumbore test for rays from a fixed origin O. With e1 = v1 − v0,
  // e2 = v2 − v0, s = O − v0 and a ray d, the test's quantities are det = d·(e2 × e1),
  // u·det = d·(e2 × s), v·det = d·(s × e1) and t·det = e2·(s × e1): three vectors and a number
  // that do not depend on d. Its verdicts are cad::RayTriangleHit's, tolerances included.
  struct OccluderFace {
    Eigen::Vector3d det_axis;  // e2 × e1
    Eigen::Vector3d u_axis;    // e2 × s
    Eigen::Vector3d v_axis;    // s × e1
    double numerator = 0.0;    // e2·(s × e1), the distance to the face's plane times det / |d|

    static OccluderFace Seen(const cad::Triangle3d& face, const Eigen::Vector3d& origin) {
      const Eigen::Vector3d e1 = face[1] - face[0];
      const Eigen::Vector3d e2 = face[2] - face[0];
      const Eigen::Vector3d s = origin - face[0];
      OccluderFace seen;
      seen.det_axis = e2.cross(e1);
      seen.u_axis = e2.cross(s);
      seen.v_axis = s.cross(e1);
      seen.numerator = e2.dot(seen.v_axis);
      return seen;
    }

    // Whether the ray origin + λ·ray meets the face at some 0 < λ < max_fraction.
    bool Hit(const Eigen::Vector3d& ray, double max_fraction) const {
      const double det = ray.dot(det_axis);
      if (std::abs(det) < 1e-300) return false;
      const double inv_det = 1.0 / det;
      const double u = ray.dot(u_axis) * inv_det;
      if (u < -1e-12 || u > 1.0 + 1e-12) return false;
      const double v = ray.dot(v_axis) * inv_det;
      if (v < -1e-12 || u + v > 1.0 + 1e-12) return false;
      const double fraction = numerator * inv_det;
      return fraction > 0.0 && fraction < max_fraction;
    }
  };

  // The cell index of a projected coordinate in cell units; −1 outside the grid.
  int Cell(double coordinate) const {
    if (!(coordinate >= 0.0)) return -1;
    const double cell = std::floor(coordinate);
    return cell < cells_ ? static_cast<int>(cell) : -1;
  }

  void Bin(const std::vector<cad::Triangle3d>& triangles) {
    if (triangles.size() < kMinFacesToBin) return;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const cad::Triangle3d& face : triangles) centre += face[0] + face[1] + face[2];
    centre /= 3.0 * static_cast<double>(triangles.size());
    axis_ = centre - camera_;
    const double centre_distance = axis_.norm();
    if (!(centre_distance > 0.0)) return;
    axis_ /= centre_distance;
    u_ = axis_.unitOrthogonal();
    w_ = axis_.cross(u_);
    // Projected bounding boxes; a face reaching to or behind the camera's plane (a camera close
    // to or inside the part) leaves every face to be tested.
    const double min_depth = 1e-3 * centre_distance;
    std::vector<Eigen::Vector4d> boxes;  // x_min, y_min, x_max, y_max
    boxes.reserve(triangles.size());
    x_min_ = y_min_ = std::numeric_limits<double>::infinity();
    double x_max = -x_min_;
    double y_max = -y_min_;
    for (const cad::Triangle3d& face : triangles) {
      Eigen::Vector4d box(x_min_, x_min_, -x_min_, -x_min_);
      for (const Eigen::Vector3d& vertex : face) {
        const Eigen::Vector3d offset = vertex - camera_;
        const double depth = offset.dot(axis_);
        if (depth < min_depth) return;
        const double x = offset.dot(u_) / depth;
        const double y = offset.dot(w_) / depth;
        box = Eigen::Vector4d(
            std::min(box[0], x), std::min(box[1], y), std::max(box[2], x), std::max(box[3], y));
      }
      boxes.push_back(box);
      x_min_ = std::min(x_min_, box[0]);
      y_min_ = std::min(y_min_, box[1]);
      x_max = std::max(x_max, box[2]);
      y_max = std::max(y_max, box[3]);
    }
    // The enlargement covers RayTriangleHit's tolerance at the edges of a face and rounding.
    const double margin = 1e-6 * std::max(x_max - x_min_, y_max - y_min_) + 1e-12;
    x_min_ -= 2.0 * margin;
    y_min_ -= 2.0 * margin;
    cells_ =
        std::clamp(static_cast<int>(std::sqrt(0.5 * static_cast<double>(triangles.size()))), 1, 64);
    cell_x_ = (x_max - x_min_ + 2.0 * margin) / cells_;
    cell_y_ = (y_max - y_min_ + 2.0 * margin) / cells_;
    const auto cell_range = [&](double low, double high, double origin, double size) {
      const int first = std::max(0, static_cast<int>(std::floor((low - margin - origin) / size)));
      const int last =
          std::min(cells_ - 1, static_cast<int>(std::floor((high + margin - origin) / size)));
      return std::pair<int, int>(first, last);
    };
    // Compressed rows: count, offsets, fill.
    std::vector<int> counts(static_cast<size_t>(cells_) * cells_ + 1, 0);
    for (const Eigen::Vector4d& box : boxes) {
      const auto [x0, x1] = cell_range(box[0], box[2], x_min_, cell_x_);
      const auto [y0, y1] = cell_range(box[1], box[3], y_min_, cell_y_);
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) ++counts[y * cells_ + x + 1];
      }
    }
    std::partial_sum(counts.begin(), counts.end(), counts.begin());
    cell_begin_ = counts;
    cell_faces_.resize(counts.back());
    for (size_t f = 0; f < boxes.size(); ++f) {
      const auto [x0, x1] = cell_range(boxes[f][0], boxes[f][2], x_min_, cell_x_);
      const auto [y0, y1] = cell_range(boxes[f][1], boxes[f][3], y_min_, cell_y_);
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) cell_faces_[counts[y * cells_ + x]++] = static_cast<int>(f);
      }
    }
  }

  Eigen::Vector3d camera_;
  std::vector<OccluderFace> faces_;
  int cells_ = 0;  // per side; 0: not binned
  Eigen::Vector3d axis_ = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d u_ = Eigen::Vector3d::UnitX();
  Eigen::Vector3d w_ = Eigen::Vector3d::UnitY();
  double x_min_ = 0.0;
  double y_min_ = 0.0;
  double cell_x_ = 1.0;
  double cell_y_ = 1.0;
  std::vector<int> cell_begin_;  // cells_² + 1 offsets into cell_faces_
  std::vector<int> cell_faces_;
};

// The observed edges and circles that can pass within r of some point of a ball (centre, radius):
// those whose distance from the centre is less than radius + r. A point of the ball is at most
// `radius` from the centre, so by the triangle inequality no other feature comes within r of it:
// Supported over these alone gives the verdicts of Supported over all of them. The samples of one
// pose lie within a ball about as large as the part, and a cluttered scene's observation holds
// hundreds of features, most of them elsewhere on the pallet (testing every feature for every
// sample was a third of `palletlab recognize` on random_pallet).
struct NearbyFeatures {
  std::vector<int> edges;
  std::vector<int> circles;
};

// Distance of `point` from the segment [a, a + ab].
double SegmentDistance(const Eigen::Vector3d& point,
                       const Eigen::Vector3d& a,
                       const Eigen::Vector3d& ab) {
  const double length_sq = ab.squaredNorm();
  const double t = length_sq > 0.0 ? std::clamp((point - a).dot(ab) / length_sq, 0.0, 1.0) : 0.0;
  return (point - (a + t * ab)).norm();
}

// Distance of `point` from circle c of the observation (its curve, not its disc).
double CircleDistance(const PreparedObservation& observation,
                      size_t c,
                      const Eigen::Vector3d& point) {
  const Eigen::Vector3d& n = observation.circle_normals[c];
  const Eigen::Vector3d offset = point - observation.circle_centres_mm[c];
  const double d1 = n.dot(offset);
  const double d3 = (offset - d1 * n).norm() - observation.circle_radii_mm[c];
  return std::sqrt(d1 * d1 + d3 * d3);
}

NearbyFeatures FeaturesNear(const MatcherOptions& options,
                            const PreparedObservation& observation,
                            const std::vector<Eigen::Vector3d>& points_in_cam) {
  NearbyFeatures nearby;
  if (points_in_cam.empty()) return nearby;
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& point : points_in_cam) box.extend(point);
  const Eigen::Vector3d centre = box.center();
  double radius = 0.0;
  for (const Eigen::Vector3d& point : points_in_cam)
    radius = std::max(radius, (point - centre).norm());
  // The margin covers rounding in the distances (a micrometre; features are millimetres apart).
  const double reach = radius + options.scale_mm + 1e-3;
  for (size_t e = 0; e < observation.edge_starts_mm.size(); ++e) {
    const Eigen::Vector3d& a = observation.edge_starts_mm[e];
    if (SegmentDistance(centre, a, observation.edge_ends_mm[e] - a) < reach)
      nearby.edges.push_back(static_cast<int>(e));
  }
  for (size_t c = 0; c < observation.circle_centres_mm.size(); ++c) {
    if (CircleDistance(observation, c, centre) < reach)
      nearby.circles.push_back(static_cast<int>(c));
  }
  return nearby;
}

// Whether an observed edge or circle of `nearby` passes within r of the point and, with
// max_angle_rad > 0, runs along `tangent_in_cam` there (within that angle): an observed line
// crossing a predicted silhouette line (a spool's disc face seen edge-on across a pin's outline)
// supports only the few millimetres at the crossing, not the outline. 0 tests the distance alone.
bool Supported(const MatcherOptions& options,
               const PreparedObservation& observation,
               const NearbyFeatures& nearby,
               const Eigen::Vector3d& point_in_cam,
               const Eigen::Vector3d& tangent_in_cam,
               double max_angle_rad) {
  const double r = options.scale_mm;
  const bool check_direction = max_angle_rad > 0.0;
  const double min_cosine = std::cos(max_angle_rad);
  const auto along = [&](const Eigen::Vector3d& direction) {
    return !check_direction || std::abs(direction.normalized().dot(tangent_in_cam)) >= min_cosine;
  };
  for (const int e : nearby.edges) {
    const Eigen::Vector3d& a = observation.edge_starts_mm[e];
    const Eigen::Vector3d ab = observation.edge_ends_mm[e] - a;
    if (SegmentDistance(point_in_cam, a, ab) < r && (ab.squaredNorm() == 0.0 || along(ab)))
      return true;
  }
  for (const int c : nearby.circles) {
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
  const Occluders occluders(model, camera_in_part);
  for (const FeatureSample& sample : model.samples) {
    if (!occluders.Hidden(sample.point_mm)) {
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
  std::vector<Eigen::Vector3d> points_in_cam;
  points_in_cam.reserve(samples.size());
  for (const FeatureSample* sample : samples)
    points_in_cam.push_back(cam_from_part * sample->point_mm);
  const NearbyFeatures nearby = FeaturesNear(options, observation, points_in_cam);
  for (size_t k = 0; k < samples.size(); ++k) {
    coverage.predicted_visible_mm += samples[k]->length_mm;
    if (Supported(options,
                  observation,
                  nearby,
                  points_in_cam[k],
                  Eigen::Vector3d::Zero(),
                  /*max_angle_rad=*/0.0)) {
      coverage.observed_mm += samples[k]->length_mm;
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

VisibleCoverage ComputeDistinctiveCoverage(const MatcherOptions& options,
                                           const PreparedObservation& observation,
                                           const MatcherModel& model,
                                           const Eigen::Isometry3d& cam_from_part,
                                           const MatcherModel& rival,
                                           const Eigen::Isometry3d& rival_cam_from_part) {
  std::vector<Eigen::Vector3d> rival_points_in_cam;
  for (const FeatureSample* sample :
       VisibleFeatureSamples(rival, rival_cam_from_part.inverse().translation())) {
    rival_points_in_cam.push_back(rival_cam_from_part * sample->point_mm);
  }
  const double r_sq = options.scale_mm * options.scale_mm;
  std::vector<const FeatureSample*> distinctive;
  for (const FeatureSample* sample :
       VisibleFeatureSamples(model, cam_from_part.inverse().translation())) {
    const Eigen::Vector3d point = cam_from_part * sample->point_mm;
    if (std::none_of(rival_points_in_cam.begin(),
                     rival_points_in_cam.end(),
                     [&](const Eigen::Vector3d& q) { return (q - point).squaredNorm() < r_sq; })) {
      distinctive.push_back(sample);
    }
  }
  return CoverageOfSamples(options, observation, distinctive, cam_from_part);
}

VisibleCoverage ComputeLimbCoverage(const MatcherOptions& options,
                                    const PreparedObservation& observation,
                                    const MatcherModel& model,
                                    const Eigen::Isometry3d& cam_from_part) {
  VisibleCoverage coverage;
  if (model.cylinders.empty()) return coverage;
  const Eigen::Isometry3d part_from_cam = cam_from_part.inverse();
  const Eigen::Vector3d viewpoint_in_part = part_from_cam * observation.viewpoint_mm;
  const Occluders occluders(model, viewpoint_in_part);
  const std::vector<ModelLine> limbs = LimbLines(model, viewpoint_in_part);
  // Every sample lies on a limb, so within the ball of the limbs' ends (a ball is convex).
  std::vector<Eigen::Vector3d> ends_in_cam;
  for (const ModelLine& limb : limbs) {
    ends_in_cam.push_back(cam_from_part * limb.start_mm);
    ends_in_cam.push_back(cam_from_part * limb.end_mm);
  }
  const NearbyFeatures nearby = FeaturesNear(options, observation, ends_in_cam);
  for (const ModelLine& limb : limbs) {
    const int count =
        std::max(1, static_cast<int>(std::ceil(limb.length_mm / kFeatureSampleSpacingMm)));
    const Eigen::Vector3d along = limb.end_mm - limb.start_mm;
    for (int k = 0; k < count; ++k) {
      const Eigen::Vector3d point = limb.start_mm + (k + 0.5) / count * along;
      // Tested for other parts of the solid in front of it (a spool's disc before its axle)
      // from a point kLimbLiftMm off the surface: on the faceted mesh the generator itself
      // lies a little inside, and a tangent ray grazes the facets next to it.
      const Eigen::Vector3d lifted = point + kLimbLiftMm * RadialDirection(model, point);
      if (occluders.Hidden(lifted)) {
        continue;
      }
      coverage.predicted_visible_mm += limb.length_mm / count;
      if (Supported(options,
                    observation,
                    nearby,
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
