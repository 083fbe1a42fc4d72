#include "sim/embree_scene.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "tests/testing/eigen_matchers.h"

namespace palletlab::sim {
namespace {

using testing::IsNear;

// A square [-h,h]² in the plane z = 0 facing +z.
cad::TriangleMesh Square(double h) {
  return {{{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}}, {{0, 1, 2}, {0, 2, 3}}};
}

TEST(EmbreeScene, DepthOfATiltedPlaneIsExactToMicrometres) {
  EmbreeScene scene;
  const int mesh = scene.AddMesh(Square(500.0));
  Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
  world_from_part.translation() << 3, -7, 40;
  world_from_part.rotate(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 0.5, 0).normalized()));
  const int instance = scene.AddInstance(mesh, world_from_part);
  scene.Commit();

  const Eigen::Vector3d normal = world_from_part.linear() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d on_plane = world_from_part.translation();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> spread(-0.2, 0.2);
  for (int i = 0; i < 1000; ++i) {
    const Ray ray{Eigen::Vector3d(0, 0, 650), Eigen::Vector3d(spread(rng), spread(rng), -1.0)};
    const auto hit = scene.Intersect(ray);
    ASSERT_TRUE(hit.has_value());
    const double exact_t = normal.dot(on_plane - ray.origin_mm) / normal.dot(ray.direction);
    EXPECT_NEAR(hit->t, exact_t, 1e-6);
    EXPECT_EQ(hit->instance, instance);
    EXPECT_THAT(hit->normal_world, IsNear(normal, 1e-12));
    // Path vertices take Embree's float t (about 1e-7 relative): far inside the ray offset.
    const auto unrefined = scene.IntersectUnrefined(ray);
    ASSERT_TRUE(unrefined.has_value());
    EXPECT_NEAR(unrefined->t, exact_t, 1e-3);
    EXPECT_EQ(unrefined->instance, instance);
    EXPECT_THAT(unrefined->normal_world, IsNear(normal, 1e-12));
  }
}

TEST(EmbreeScene, RaysThatMissOrAreBlockedAreReported) {
  EmbreeScene scene;
  scene.AddInstance(scene.AddMesh(Square(10.0)), Eigen::Isometry3d::Identity());
  scene.Commit();
  EXPECT_FALSE(
      scene.Intersect({Eigen::Vector3d(50, 0, 10), Eigen::Vector3d(0, 0, -1)}).has_value());
  EXPECT_TRUE(scene.Occluded({Eigen::Vector3d(0, 0, 10), Eigen::Vector3d(0, 0, -1)}));
  EXPECT_FALSE(scene.Occluded({Eigen::Vector3d(0, 0, 10), Eigen::Vector3d(0, 0, -1), 0.0, 5.0}));
}

TEST(EmbreeScene, InvalidRaysThrowInsteadOfAbortingEmbree) {
  EmbreeScene scene;
  scene.AddInstance(scene.AddMesh(Square(10.0)), Eigen::Isometry3d::Identity());
  scene.Commit();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(scene.Intersect({Eigen::Vector3d(nan, 0, 1), Eigen::Vector3d(0, 0, -1)}),
               std::invalid_argument);
  EXPECT_THROW(scene.Intersect({Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero()}),
               std::invalid_argument);
  EXPECT_THROW(scene.Occluded({Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, -1), -1.0}),
               std::invalid_argument);
}

TEST(EmbreeScene, DegenerateTrianglesAreDroppedAndCounted) {
  cad::TriangleMesh mesh = Square(10.0);
  mesh.vertices_mm.emplace_back(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  mesh.triangles.emplace_back(0, 1, 4);   // NaN vertex
  mesh.triangles.emplace_back(0, 0, 1);   // zero area
  mesh.triangles.emplace_back(0, 1, 99);  // index out of range
  EmbreeScene scene;
  scene.AddInstance(scene.AddMesh(mesh), Eigen::Isometry3d::Identity());
  scene.Commit();
  EXPECT_EQ(scene.Stats().dropped_triangles, 3);
  const auto hit = scene.Intersect({Eigen::Vector3d(1, 2, 10), Eigen::Vector3d(0, 0, -1)});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 10.0, 1e-9);
  EXPECT_LT(hit->triangle, 2);

  EmbreeScene empty;
  EXPECT_THROW(empty.AddMesh(cad::TriangleMesh{{{0, 0, 0}}, {{0, 0, 0}}}), std::invalid_argument);
  EXPECT_THROW(empty.AddInstance(7, Eigen::Isometry3d::Identity()), std::invalid_argument);
}

TEST(EmbreeVersion, ReportsTheLinkedLibrary) { EXPECT_EQ(EmbreeVersion().rfind("3.", 0), 0u); }

}  // namespace
}  // namespace palletlab::sim
