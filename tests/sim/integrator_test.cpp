// The per-triangle shading tangents the path tracer precomputes for anisotropic materials.
#include "sim/integrator.h"

#include <gtest/gtest.h>

#include "tests/testing/eigen_matchers.h"

namespace palletlab::sim {
namespace {

using testing::IsNear;

TEST(ShadingTangentsOfMesh, GrainAlongXProjectedOntoEachTriangle) {
  const double s = std::sqrt(0.5);
  cad::TriangleMesh mesh;
  mesh.vertices_mm = {{0, 0, 0},
                      {1, 0, 0},
                      {0, 1, 0},  // in z = 0: the tangent is x
                      {0, 0, 1},
                      {0, 1, 0},   // with 0: in x = 0, the grain is its normal
                      {1, 0, 1},   // with 0, 2: tilted 45° about y
                      {2, 0, 0}};  // with 0, 1: degenerate (collinear)
  mesh.triangles = {{0, 1, 2}, {0, 4, 3}, {0, 5, 2}, {0, 1, 6}};
  const std::vector<Eigen::Vector3f> tangents = ShadingTangentsOfMesh(mesh);
  ASSERT_EQ(tangents.size(), 4u);
  EXPECT_THAT(tangents[0].cast<double>(), IsNear(Eigen::Vector3d(1, 0, 0), 1e-6));
  EXPECT_FALSE(tangents[1].allFinite());
  EXPECT_THAT(tangents[2].cast<double>(), IsNear(Eigen::Vector3d(s, 0, s), 1e-6));
  EXPECT_FALSE(tangents[3].allFinite());
}

}  // namespace
}  // namespace palletlab::sim
