#include "cad/triangle_mesh.h"

#include <gtest/gtest.h>

#include "tests/testing/eigen_matchers.h"

namespace palletlab::cad {
namespace {

using testing::IsNear;

// An axis-aligned box [0,a]×[0,b]×[0,c], outward-wound, vertices shared.
TriangleMesh Box(double a, double b, double c) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices_mm.emplace_back(i & 1 ? a : 0.0, i & 2 ? b : 0.0, i & 4 ? c : 0.0);
  }
  const int quads[6][4] = {
      {0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.triangles.emplace_back(q[0], q[1], q[2]);
    mesh.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return mesh;
}

TEST(TriangleMesh, BoxHasAnalyticAreaVolumeAndCentre) {
  const TriangleMesh box = Box(10.0, 20.0, 30.0);
  EXPECT_NEAR(SurfaceArea(box), 2.0 * (200.0 + 300.0 + 600.0), 1e-9);
  EXPECT_NEAR(Volume(box), 6000.0, 1e-9);
  EXPECT_THAT(CentreOfMass(box), IsNear(Eigen::Vector3d(5, 10, 15), 1e-12));
  EXPECT_NEAR(Diameter(box), std::sqrt(100.0 + 400.0 + 900.0), 1e-12);
  EXPECT_TRUE(IsClosedManifold(box));
}

TEST(TriangleMesh, MomentsSurviveFarTranslation) {
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 1e6, -2e6, 3e6;
  far.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  const TriangleMesh moved = Transformed(Box(10.0, 20.0, 30.0), far);
  EXPECT_NEAR(Volume(moved), 6000.0, 1e-6);
  EXPECT_THAT(CentreOfMass(moved), IsNear(far * Eigen::Vector3d(5, 10, 15), 1e-6));
}

TEST(TriangleMesh, InwardWindingGivesNegativeVolumeAndNoCentre) {
  TriangleMesh box = Box(1.0, 1.0, 1.0);
  for (Eigen::Vector3i& t : box.triangles) std::swap(t[1], t[2]);
  EXPECT_NEAR(Volume(box), -1.0, 1e-12);
  EXPECT_THROW(CentreOfMass(box), std::invalid_argument);
}

TEST(TriangleMesh, OpenOrInconsistentMeshIsNotClosedManifold) {
  TriangleMesh open = Box(1.0, 1.0, 1.0);
  open.triangles.pop_back();
  EXPECT_FALSE(IsClosedManifold(open));
  TriangleMesh flipped = Box(1.0, 1.0, 1.0);
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  EXPECT_FALSE(IsClosedManifold(flipped));
  EXPECT_FALSE(IsClosedManifold(TriangleMesh{}));
}

TEST(TriangleMesh, AppendReindexesTriangles) {
  TriangleMesh mesh = Box(1.0, 1.0, 1.0);
  Append(Box(2.0, 2.0, 2.0), mesh);
  EXPECT_EQ(mesh.vertices_mm.size(), 16u);
  EXPECT_EQ(mesh.triangles.size(), 24u);
  EXPECT_NEAR(Volume(mesh), 9.0, 1e-12);
  EXPECT_THAT(BoundingBox(mesh).Size(), IsNear(Eigen::Vector3d(2, 2, 2), 0.0));
}

TEST(TriangleMesh, NormalsPointOutwardAndDegenerateIsZero) {
  const TriangleMesh box = Box(1.0, 1.0, 1.0);
  EXPECT_THAT(TriangleNormal(box, 0), IsNear(Eigen::Vector3d(0, 0, -1), 1e-15));
  TriangleMesh degenerate{{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}}};
  EXPECT_THAT(TriangleNormal(degenerate, 0), IsNear(Eigen::Vector3d::Zero(), 0.0));
  EXPECT_THROW(BoundingBox(TriangleMesh{}), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::cad
