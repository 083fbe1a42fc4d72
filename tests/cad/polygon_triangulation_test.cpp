#include "cad/polygon_triangulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace palletlab::cad {
namespace {

double TriangleArea(const std::vector<Eigen::Vector2d>& p, const Eigen::Vector3i& t) {
  return TwiceSignedArea(p, {t[0], t[1], t[2]}) / 2.0;
}

// Triangles all counter-clockwise, none degenerate, areas summing to the region's area.
void ExpectValidTriangulation(const std::vector<Eigen::Vector2d>& points,
                              const std::vector<int>& outer,
                              const std::vector<std::vector<int>>& holes) {
  const std::vector<Eigen::Vector3i> triangles = TriangulatePolygon(points, outer, holes);
  double area = TwiceSignedArea(points, outer) / 2.0;
  size_t vertex_count = outer.size();
  for (const auto& hole : holes) {
    area += TwiceSignedArea(points, hole) / 2.0;  // negative: holes are clockwise
    vertex_count += hole.size();
  }
  // Euler: a polygon with h holes and n vertices has n + 2h − 2 triangles.
  EXPECT_EQ(triangles.size(), vertex_count + 2 * holes.size() - 2);
  double sum = 0.0;
  for (const Eigen::Vector3i& t : triangles) {
    const double a = TriangleArea(points, t);
    EXPECT_GT(a, 1e-9) << "triangle " << t.transpose();
    sum += a;
  }
  EXPECT_NEAR(sum, area, 1e-9 * std::abs(area));
}

TEST(TriangulatePolygon, SquareGivesTwoTriangles) {
  const std::vector<Eigen::Vector2d> points{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  ExpectValidTriangulation(points, {0, 1, 2, 3}, {});
}

TEST(TriangulatePolygon, ConcaveCombIsCovered) {
  const std::vector<Eigen::Vector2d> points{{0, 0},
                                            {10, 0},
                                            {10, 10},
                                            {8, 10},
                                            {8, 2},
                                            {6, 2},
                                            {6, 10},
                                            {4, 10},
                                            {4, 2},
                                            {2, 2},
                                            {2, 10},
                                            {0, 10}};
  std::vector<int> outer(points.size());
  for (size_t i = 0; i < outer.size(); ++i) outer[i] = static_cast<int>(i);
  ExpectValidTriangulation(points, outer, {});
}

TEST(TriangulatePolygon, HexagonWithCircularHoleAndPlateWithSevenHoles) {
  std::vector<Eigen::Vector2d> points;
  std::vector<int> outer;
  for (int k = 0; k < 6; ++k) {
    outer.push_back(static_cast<int>(points.size()));
    points.emplace_back(20 * std::cos(k * std::numbers::pi / 3),
                        20 * std::sin(k * std::numbers::pi / 3));
  }
  const auto circle = [&](const Eigen::Vector2d& centre, double radius, int n) {
    std::vector<int> ring;
    for (int k = n - 1; k >= 0; --k) {  // clockwise
      ring.push_back(static_cast<int>(points.size()));
      const double angle = 2 * std::numbers::pi * k / n;
      points.push_back(centre + radius * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    }
    return ring;
  };
  const std::vector<int> bore = circle({0, 0}, 8, 36);
  ExpectValidTriangulation(points, outer, {bore});

  points.clear();
  std::vector<int> plate = circle({0, 0}, 40, 72);
  std::reverse(plate.begin(), plate.end());  // counter-clockwise
  std::vector<std::vector<int>> holes{circle({0, 0}, 15, 48)};
  for (int k = 0; k < 6; ++k) {
    const double angle = k * std::numbers::pi / 3;
    holes.push_back(circle({29 * std::cos(angle), 29 * std::sin(angle)}, 4, 24));
  }
  ExpectValidTriangulation(points, plate, holes);
}

TEST(TriangulatePolygon, RejectsWronglyOrientedRings) {
  const std::vector<Eigen::Vector2d> points{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_THROW(TriangulatePolygon(points, {3, 2, 1, 0}, {}), std::invalid_argument);
  EXPECT_THROW(TriangulatePolygon(points, {0, 1}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::cad
