#include "scenes/footprint.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "cad/part_catalogue.h"

namespace palletlab::scenes {
namespace {

PartRestShapes BuildRestShapes(const std::string& name) {
  const std::optional<cad::Part> part = cad::FindCataloguePart(cad::CatalogueOptions{}, name);
  if (!part) throw std::invalid_argument(cad::UnknownCataloguePartMessage(name));
  PartRestShapes shapes;
  shapes.name = name;
  shapes.material = part->material;
  shapes.poses = cad::ComputeStablePoses(cad::StablePoseOptions{}, part->mesh);
  for (const cad::StablePose& pose : shapes.poses) {
    std::vector<Eigen::Vector2d> projected;
    projected.reserve(part->mesh.vertices_mm.size());
    double top_mm = 0.0;
    for (const Eigen::Vector3d& v : part->mesh.vertices_mm) {
      const Eigen::Vector3d in_rest = pose.rest_from_part * v;
      projected.push_back(in_rest.head<2>());
      top_mm = std::max(top_mm, in_rest.z());
    }
    shapes.footprints_in_rest.push_back(ConvexFootprint(projected));
    shapes.heights_mm.push_back(top_mm);
  }
  shapes.positions = cad::GroupStablePositions(shapes.poses, part->wireframe.symmetries);
  return shapes;
}

// Distance from `p` to the segment [a, b].
double PointSegmentDistance(const Eigen::Vector2d& p,
                            const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length_sq = ab.squaredNorm();
  const double t = length_sq > 0.0 ? std::clamp((p - a).dot(ab) / length_sq, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Largest gap between the projections of `a` and `b` onto the outward edge normals of `a`.
double MaxGapAlongNormalsOf(const Footprint& a, const Footprint& b) {
  double best = -std::numeric_limits<double>::infinity();
  const size_t n = a.corners_mm.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d edge = a.corners_mm[(i + 1) % n] - a.corners_mm[i];
    if (edge.squaredNorm() == 0.0) continue;
    const Eigen::Vector2d normal = Eigen::Vector2d(edge.y(), -edge.x()).normalized();
    double max_a = -std::numeric_limits<double>::infinity();
    double min_b = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& p : a.corners_mm) max_a = std::max(max_a, normal.dot(p));
    for (const Eigen::Vector2d& p : b.corners_mm) min_b = std::min(min_b, normal.dot(p));
    best = std::max(best, min_b - max_a);
  }
  return best;
}

double MinCornerToEdgeDistance(const Footprint& a, const Footprint& b) {
  double best = std::numeric_limits<double>::infinity();
  const size_t n = b.corners_mm.size();
  for (const Eigen::Vector2d& p : a.corners_mm) {
    for (size_t i = 0; i < n; ++i) {
      best = std::min(best, PointSegmentDistance(p, b.corners_mm[i], b.corners_mm[(i + 1) % n]));
    }
  }
  return best;
}

}  // namespace

const PartRestShapes& CataloguePartRestShapes(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<PartRestShapes>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<PartRestShapes>& entry = cache[name];
  if (!entry) {
    try {
      entry = std::make_unique<PartRestShapes>(BuildRestShapes(name));
    } catch (...) {
      cache.erase(name);
      throw;
    }
  }
  return *entry;
}

Footprint ConvexFootprint(const std::vector<Eigen::Vector2d>& points_mm) {
  // cv::convexHull takes float points only; it picks the corners, which stay the exact doubles
  // (a point within float rounding, ~1e-5 mm, of the hull may be left out).
  std::vector<cv::Point2f> points;
  points.reserve(points_mm.size());
  for (const Eigen::Vector2d& p : points_mm) {
    points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  std::vector<int> hull_indices;
  if (!points.empty()) cv::convexHull(points, hull_indices, /*clockwise=*/false);
  Footprint footprint;
  for (const int i : hull_indices) footprint.corners_mm.push_back(points_mm[i]);
  // cv::convexHull's orientation flag refers to image axes (y down); make it counter-clockwise
  // in the pallet plane (y up) by the sign of the area.
  double twice_area = 0.0;
  const size_t n = footprint.corners_mm.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = footprint.corners_mm[i];
    const Eigen::Vector2d& q = footprint.corners_mm[(i + 1) % n];
    twice_area += p.x() * q.y() - q.x() * p.y();
  }
  if (twice_area < 0.0) std::reverse(footprint.corners_mm.begin(), footprint.corners_mm.end());
  return footprint;
}

Footprint PlaceFootprint(const Footprint& footprint_in_rest,
                         double yaw_rad,
                         const Eigen::Vector2d& xy_mm) {
  const Eigen::Rotation2Dd world_from_rest(yaw_rad);
  Footprint placed;
  placed.corners_mm.reserve(footprint_in_rest.corners_mm.size());
  for (const Eigen::Vector2d& p : footprint_in_rest.corners_mm) {
    placed.corners_mm.push_back(world_from_rest * p + xy_mm);
  }
  return placed;
}

double FootprintSeparation(const Footprint& a, const Footprint& b) {
  if (a.corners_mm.empty() || b.corners_mm.empty()) {
    throw std::invalid_argument("FootprintSeparation: empty footprint");
  }
  // Separating-axis test: for convex polygons, some edge normal separates them iff they are
  // disjoint; the largest gap is then a lower bound of the distance, which for disjoint convex
  // polygons is attained between a corner of one and an edge of the other. (Hand-written: OpenCV
  // works in float for pointPolygonTest and gives no signed penetration.)
  const double gap = std::max(MaxGapAlongNormalsOf(a, b), MaxGapAlongNormalsOf(b, a));
  if (gap <= 0.0) return gap;
  return std::min(MinCornerToEdgeDistance(a, b), MinCornerToEdgeDistance(b, a));
}

bool FootprintInsideRectangle(const Footprint& footprint,
                              const Eigen::Vector2d& centre_mm,
                              const Eigen::Vector2d& half_size_mm,
                              double margin_mm) {
  for (const Eigen::Vector2d& p : footprint.corners_mm) {
    const Eigen::Vector2d offset = (p - centre_mm).cwiseAbs();
    if (offset.x() > half_size_mm.x() - margin_mm || offset.y() > half_size_mm.y() - margin_mm) {
      return false;
    }
  }
  return true;
}

std::ostream& operator<<(std::ostream& os, const Footprint& footprint) {
  os << "Footprint{";
  for (size_t i = 0; i < footprint.corners_mm.size(); ++i) {
    os << (i ? ", " : "") << "(" << footprint.corners_mm[i].x() << ", "
       << footprint.corners_mm[i].y() << ")";
  }
  return os << "}";
}

}  // namespace palletlab::scenes
