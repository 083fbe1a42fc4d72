#include "cad/convex_hull.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

namespace palletlab::cad {
namespace {

// Every input point lies on or below every face plane.
double LargestOutsideDistance(const ConvexHull& hull, const std::vector<Eigen::Vector3d>& points) {
  double largest = -std::numeric_limits<double>::infinity();
  for (const ConvexHullFace& face : hull.faces) {
    for (const Eigen::Vector3d& p : points) {
      largest = std::max(largest, face.normal.dot(p) - face.offset_mm);
    }
  }
  return largest;
}

int EulerCharacteristic(const ConvexHull& hull) {
  int corner_count = 0;
  for (const ConvexHullFace& face : hull.faces) {
    corner_count += static_cast<int>(face.vertex_indices.size());
  }
  // Each edge is shared by two faces.
  return static_cast<int>(hull.vertices_mm.size()) - corner_count / 2 +
         static_cast<int>(hull.faces.size());
}

// Faces convex (every corner turns left about the normal), planar, and neighbours mutual.
void ExpectWellFormed(const ConvexHull& hull, double tolerance_mm) {
  for (size_t f = 0; f < hull.faces.size(); ++f) {
    const ConvexHullFace& face = hull.faces[f];
    const size_t n = face.vertex_indices.size();
    ASSERT_GE(n, 3u);
    ASSERT_EQ(face.neighbour_faces.size(), n);
    EXPECT_NEAR(face.normal.norm(), 1.0, 1e-12);
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d& a = hull.vertices_mm[face.vertex_indices[k]];
      const Eigen::Vector3d& b = hull.vertices_mm[face.vertex_indices[(k + 1) % n]];
      const Eigen::Vector3d& c = hull.vertices_mm[face.vertex_indices[(k + 2) % n]];
      EXPECT_GT((b - a).cross(c - b).dot(face.normal), 0.0) << "face " << f << " corner " << k;
      EXPECT_NEAR(face.normal.dot(a), face.offset_mm, tolerance_mm) << "face " << f;
      const ConvexHullFace& other = hull.faces[face.neighbour_faces[k]];
      bool mutual = false;
      for (size_t m = 0; m < other.vertex_indices.size(); ++m) {
        mutual |=
            other.vertex_indices[m] == face.vertex_indices[(k + 1) % n] &&
            other.vertex_indices[(m + 1) % other.vertex_indices.size()] == face.vertex_indices[k] &&
            other.neighbour_faces[m] == static_cast<int>(f);
      }
      EXPECT_TRUE(mutual) << "face " << f << " edge " << k;
    }
  }
}

TEST(ConvexHull, CubeWithFaceGridDuplicatesAndInteriorPointsHasSixSquares) {
  std::vector<Eigen::Vector3d> points;
  // A 5x5x5 grid over a 40 mm cube: corners, points on edges and faces, interior points.
  for (int i = 0; i <= 4; ++i) {
    for (int j = 0; j <= 4; ++j) {
      for (int k = 0; k <= 4; ++k) points.emplace_back(10.0 * i - 5.0, 10.0 * j, 10.0 * k + 3.0);
    }
  }
  const std::vector<Eigen::Vector3d> copy = points;
  points.insert(points.end(), copy.begin(), copy.end());  // every point twice
  const ConvexHull hull = ComputeConvexHull({}, points);
  EXPECT_EQ(hull.faces.size(), 6u) << hull;
  EXPECT_EQ(hull.vertices_mm.size(), 8u) << hull;
  for (const ConvexHullFace& face : hull.faces) {
    EXPECT_EQ(face.vertex_indices.size(), 4u) << face;
    EXPECT_NEAR(FaceArea(hull, static_cast<int>(&face - hull.faces.data())), 1600.0, 1e-9);
  }
  EXPECT_EQ(EulerCharacteristic(hull), 2);
  EXPECT_LE(LargestOutsideDistance(hull, points), 1e-9);
  ExpectWellFormed(hull, 1e-9);
}

TEST(ConvexHull, RandomPointsInABallAreAllInside) {
  std::mt19937 rng(20240611);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d direction(normal(rng), normal(rng), normal(rng));
    points.push_back(Eigen::Vector3d(100.0, -20.0, 50.0) +
                     80.0 * std::cbrt(uniform(rng)) * direction.normalized());
  }
  const ConvexHull hull = ComputeConvexHull({}, points);
  EXPECT_GT(hull.faces.size(), 100u) << hull;
  EXPECT_EQ(EulerCharacteristic(hull), 2);
  EXPECT_LE(LargestOutsideDistance(hull, points), 1e-6);
  ExpectWellFormed(hull, 1e-6);
  // The hull's corners are input points with the recorded source index.
  for (size_t v = 0; v < hull.vertices_mm.size(); ++v) {
    EXPECT_EQ(hull.vertices_mm[v], points[hull.source_indices[v]]);
  }
}

TEST(ConvexHull, TessellatedCylinderHasOneFacePerSegmentAndTwoCaps) {
  constexpr int kSegments = 40;
  std::vector<Eigen::Vector3d> points;
  for (double z : {0.0, 25.0}) {
    points.emplace_back(0.0, 0.0, z);  // cap centres: coplanar with the cap rim
    for (int k = 0; k < kSegments; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / kSegments;
      points.emplace_back(12.0 * std::cos(angle), 12.0 * std::sin(angle), z);
      points.emplace_back(12.0 * std::cos(angle), 12.0 * std::sin(angle), z);  // duplicate
    }
  }
  const ConvexHull hull = ComputeConvexHull({}, points);
  EXPECT_EQ(hull.faces.size(), static_cast<size_t>(kSegments + 2)) << hull;
  EXPECT_EQ(hull.vertices_mm.size(), static_cast<size_t>(2 * kSegments)) << hull;
  int caps = 0;
  for (const ConvexHullFace& face : hull.faces) {
    if (face.vertex_indices.size() == static_cast<size_t>(kSegments)) ++caps;
  }
  EXPECT_EQ(caps, 2);
  EXPECT_EQ(EulerCharacteristic(hull), 2);
  EXPECT_LE(LargestOutsideDistance(hull, points), 1e-9);
  ExpectWellFormed(hull, 1e-9);
}

TEST(ConvexHull, FlatPointSetsAreRejected) {
  const std::vector<Eigen::Vector3d> square{
      {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, {0.5, 0.5, 1}};
  EXPECT_THROW(ComputeConvexHull({}, square), std::invalid_argument);
  const std::vector<Eigen::Vector3d> three{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(ComputeConvexHull({}, three), std::invalid_argument);
}

TEST(ConvexHullOptions, CheckRejectsNonPositiveTolerance) {
  EXPECT_THROW(ConvexHullOptions{.coplanar_tolerance_mm = 0.0}.Check(), std::invalid_argument);
  EXPECT_NO_THROW(ConvexHullOptions{}.Check());
}

}  // namespace
}  // namespace palletlab::cad
