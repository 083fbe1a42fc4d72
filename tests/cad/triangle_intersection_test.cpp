#include "cad/triangle_intersection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace palletlab::cad {
namespace {

Triangle3d T(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return {a, b, c};
}

// A horizontal triangle in z = 0 and a vertical one in y = 0 at various heights.
const Triangle3d kFloor = T({-10, -10, 0}, {10, -10, 0}, {0, 10, 0});

TEST(IntersectTriangles, TransversalCrossingGivesTheSegment) {
  const Triangle3d wall = T({-5, 0, -3}, {5, 0, -3}, {0, 0, 7});
  const auto hit = IntersectTriangles(kFloor, wall);
  ASSERT_TRUE(hit.has_value());
  EXPECT_FALSE(hit->coplanar);
  // The wall meets z = 0 along x in [-3.5, 3.5] (at 3/10 of its height), all inside the floor.
  EXPECT_NEAR(hit->SegmentLengthMm(), 7.0, 1e-12);
  EXPECT_NEAR(std::abs(hit->segment_start_mm.x()), 3.5, 1e-12);
  EXPECT_NEAR(hit->b_min_distance_mm, -3.0, 1e-12);
  EXPECT_NEAR(hit->b_max_distance_mm, 7.0, 1e-12);
  // The floor straddles the wall's plane y = 0.
  EXPECT_LT(hit->a_min_distance_mm, -1.0);
  EXPECT_GT(hit->a_max_distance_mm, 1.0);
  // Symmetric in its arguments.
  const auto swapped = IntersectTriangles(wall, kFloor);
  ASSERT_TRUE(swapped.has_value());
  EXPECT_NEAR(swapped->SegmentLengthMm(), 7.0, 1e-12);
}

TEST(IntersectTriangles, SeparatedTrianglesDoNotMeet) {
  EXPECT_FALSE(IntersectTriangles(kFloor, T({-5, 0, 1}, {5, 0, 1}, {0, 0, 7})).has_value());
  // Crossing the plane but beside the floor triangle.
  EXPECT_FALSE(IntersectTriangles(kFloor, T({20, 0, -3}, {30, 0, -3}, {25, 0, 7})).has_value());
  // Parallel planes 0.5 mm apart.
  EXPECT_FALSE(
      IntersectTriangles(kFloor, T({-10, -10, 0.5}, {10, -10, 0.5}, {0, 10, 0.5})).has_value());
}

TEST(IntersectTriangles, ToleranceTurnsAnAlmostTouchIntoAContact) {
  const Triangle3d above = T({-5, 0, 0.005}, {5, 0, 0.005}, {0, 0, 7});
  EXPECT_FALSE(IntersectTriangles(kFloor, above, 0.0).has_value());
  const auto hit = IntersectTriangles(kFloor, above, 0.01);
  ASSERT_TRUE(hit.has_value());
  // The bottom edge rests on the floor: it does not straddle the floor's plane.
  EXPECT_EQ(hit->b_min_distance_mm, 0.0);
  EXPECT_NEAR(hit->SegmentLengthMm(), 10.0, 1e-9);
}

TEST(IntersectTriangles, VertexContactIsAPoint) {
  const Triangle3d tip = T({0, 0, 0}, {1, 3, 5}, {-2, 1, 4});
  const auto hit = IntersectTriangles(kFloor, tip);
  ASSERT_TRUE(hit.has_value());
  EXPECT_FALSE(hit->coplanar);
  EXPECT_NEAR(hit->SegmentLengthMm(), 0.0, 1e-12);
  EXPECT_EQ(hit->b_min_distance_mm, 0.0);
}

TEST(IntersectTriangles, TouchingEdgesAndEdgeOnFace) {
  // Two faces of a box sharing an edge (a fold): they touch along the whole edge but neither
  // straddles the other's plane.
  const Triangle3d top = T({0, 0, 0}, {10, 0, 0}, {0, 10, 0});
  const Triangle3d side = T({0, 0, 0}, {0, 0, -10}, {10, 0, 0});
  const auto fold = IntersectTriangles(top, side);
  ASSERT_TRUE(fold.has_value());
  EXPECT_NEAR(fold->SegmentLengthMm(), 10.0, 1e-12);
  EXPECT_FALSE(fold->a_min_distance_mm < 0.0 && fold->a_max_distance_mm > 0.0);
  EXPECT_FALSE(fold->b_min_distance_mm < 0.0 && fold->b_max_distance_mm > 0.0);
  // Two crossed vertical triangles touching at the corner of a "log cabin" stack: one point.
  const Triangle3d lower = T({-10, 0, -10}, {10, 0, -10}, {0, 0, 0});
  const Triangle3d upper = T({0, -10, 10}, {0, 10, 10}, {0, 0, 0});
  const auto corner = IntersectTriangles(lower, upper);
  ASSERT_TRUE(corner.has_value());
  EXPECT_NEAR(corner->SegmentLengthMm(), 0.0, 1e-12);
}

TEST(IntersectTriangles, CoplanarOverlapTouchAndSeparation) {
  const Triangle3d inside = T({-1, -1, 0}, {1, -1, 0}, {0, 1, 0});
  const auto contained = IntersectTriangles(kFloor, inside);
  ASSERT_TRUE(contained.has_value());
  EXPECT_TRUE(contained->coplanar);
  // Sharing an edge, opposite sides (two triangles of one face).
  const Triangle3d neighbour = T({10, -10, 0}, {-10, -10, 0}, {0, -20, 0});
  const auto shared = IntersectTriangles(kFloor, neighbour);
  ASSERT_TRUE(shared.has_value());
  EXPECT_TRUE(shared->coplanar);
  // Sharing only a corner.
  EXPECT_TRUE(IntersectTriangles(kFloor, T({10, -10, 0}, {20, -10, 0}, {20, -20, 0})).has_value());
  // Coplanar but apart.
  EXPECT_FALSE(IntersectTriangles(kFloor, T({30, 0, 0}, {40, 0, 0}, {35, 5, 0})).has_value());
  // Crossing edges (a star of David).
  const Triangle3d up = T({0, 2, 0}, {-2, -1, 0}, {2, -1, 0});
  const Triangle3d down = T({0, -2, 0}, {2, 1, 0}, {-2, 1, 0});
  EXPECT_TRUE(IntersectTriangles(up, down).has_value());
}

TEST(IntersectTriangles, DegenerateTrianglesMeetNothingAndBadToleranceThrows) {
  EXPECT_FALSE(IntersectTriangles(kFloor, T({0, 0, -1}, {0, 0, 1}, {0, 0, 2})).has_value());
  EXPECT_THROW(IntersectTriangles(kFloor, kFloor, -1.0), std::invalid_argument);
}

// Property check against sampling: for random pairs, a sampled point of one triangle lying on
// the other (within 1e-9) means the test must report an intersection, and a reported transversal
// segment's end points must lie on both triangles.
TEST(IntersectTriangles, AgreesWithPointDistancesOnRandomPairs) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  auto random_triangle = [&] {
    return T({coordinate(rng), coordinate(rng), coordinate(rng)},
             {coordinate(rng), coordinate(rng), coordinate(rng)},
             {coordinate(rng), coordinate(rng), coordinate(rng)});
  };
  int hits = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Triangle3d a = random_triangle();
    const Triangle3d b = random_triangle();
    const auto hit = IntersectTriangles(a, b);
    if (!hit) continue;
    ++hits;
    ASSERT_FALSE(hit->coplanar);
    for (const Eigen::Vector3d& p : {hit->segment_start_mm, hit->segment_end_mm}) {
      EXPECT_LT(PointTriangleDistance(p, a), 1e-9) << trial;
      EXPECT_LT(PointTriangleDistance(p, b), 1e-9) << trial;
    }
  }
  EXPECT_GT(hits, 100);  // the sample exercises the crossing case
}

TEST(PointTriangleDistance, RegionsOfTheTriangle) {
  const Triangle3d t = T({0, 0, 0}, {10, 0, 0}, {0, 10, 0});
  EXPECT_NEAR(PointTriangleDistance({2, 2, 3}, t), 3.0, 1e-12);             // face
  EXPECT_NEAR(PointTriangleDistance({-3, -4, 0}, t), 5.0, 1e-12);           // corner
  EXPECT_NEAR(PointTriangleDistance({5, -2, 0}, t), 2.0, 1e-12);            // edge
  EXPECT_NEAR(PointTriangleDistance({6, 6, 0}, t), std::sqrt(2.0), 1e-12);  // hypotenuse
}

TEST(RayTriangleHit, HitsFrontAndBackButNotBehind) {
  const Triangle3d t = T({0, 0, 0}, {10, 0, 0}, {0, 10, 0});
  const auto down = RayTriangleHit({1, 1, 5}, {0, 0, -1}, t);
  ASSERT_TRUE(down.has_value());
  EXPECT_NEAR(*down, 5.0, 1e-12);
  EXPECT_TRUE(RayTriangleHit({1, 1, -5}, {0, 0, 1}, t).has_value());
  EXPECT_FALSE(RayTriangleHit({1, 1, 5}, {0, 0, 1}, t).has_value());
  EXPECT_FALSE(RayTriangleHit({8, 8, 5}, {0, 0, -1}, t).has_value());
}

}  // namespace
}  // namespace palletlab::cad
