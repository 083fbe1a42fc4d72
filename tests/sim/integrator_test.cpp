// The shading frames of anisotropic materials: the per-triangle tangents the path tracer
// precomputes for a straight grain, and the per-point tangents of a turned grain.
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

TEST(ShadingFrameAt, TurnedGrainRunsAlongCirclesAroundTheAxis) {
  // A part turned about its z axis, stood on its side: the axis is world x, through (10, 20, 30).
  ShadingObject object{Bsdf(scenes::Material{})};
  object.grain_axis_world = Eigen::Vector3f::UnitX();
  object.grain_axis_origin_world = Eigen::Vector3d(10, 20, 30);
  // The precomputed straight-grain tangents must not be used for a turned grain.
  object.tangents_object =
      std::make_shared<const std::vector<Eigen::Vector3f>>(1, Eigen::Vector3f::UnitY());

  // On the end face (normal along the axis), 5 mm from the axis along world z: the marks run
  // along world y (a circle's tangent there), whichever triangle was hit.
  const Eigen::Vector3f end_normal = Eigen::Vector3f::UnitX();
  const ShadingFrame end = ShadingFrameAt(object, 0, Eigen::Vector3d(10, 20, 35), end_normal);
  EXPECT_NEAR(std::abs(end.s.y()), 1.0f, 1e-6f) << end.s.transpose();
  // A quarter turn round the axis, the tangent turns with the point: along world z.
  const ShadingFrame turned = ShadingFrameAt(object, 0, Eigen::Vector3d(15, 25, 30), end_normal);
  EXPECT_NEAR(std::abs(turned.s.z()), 1.0f, 1e-6f) << turned.s.transpose();

  // On the cylindrical side at the top (normal +z), the marks run round the part: along y.
  const ShadingFrame side =
      ShadingFrameAt(object, 0, Eigen::Vector3d(12, 20, 36), Eigen::Vector3f::UnitZ());
  EXPECT_NEAR(std::abs(side.s.y()), 1.0f, 1e-6f) << side.s.transpose();
  for (const ShadingFrame& f : {end, turned, side}) {
    EXPECT_NEAR(f.s.dot(f.n), 0.0f, 1e-6f);
    EXPECT_NEAR(f.t.dot(f.s), 0.0f, 1e-6f);
    EXPECT_NEAR(f.t.norm(), 1.0f, 1e-6f);
  }

  // On the axis the circle has no direction: any tangent in the surface, still a frame.
  const ShadingFrame centre = ShadingFrameAt(object, 0, Eigen::Vector3d(10, 20, 30), end_normal);
  EXPECT_NEAR(centre.s.dot(centre.n), 0.0f, 1e-6f);
  EXPECT_NEAR(centre.s.norm(), 1.0f, 1e-6f);
}

TEST(ShadingFrameAt, StraightGrainUsesThePrecomputedTangentRotatedIntoTheWorld) {
  ShadingObject object{Bsdf(scenes::Material{})};
  object.tangents_object =
      std::make_shared<const std::vector<Eigen::Vector3f>>(1, Eigen::Vector3f::UnitX());
  // The object turned 90° about z: its x axis is world y.
  object.world_from_object << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const ShadingFrame frame =
      ShadingFrameAt(object, 0, Eigen::Vector3d(3, 4, 5), Eigen::Vector3f::UnitZ());
  EXPECT_THAT(frame.s.cast<double>(), IsNear(Eigen::Vector3d(0, 1, 0), 1e-6));
}

}  // namespace
}  // namespace palletlab::sim
