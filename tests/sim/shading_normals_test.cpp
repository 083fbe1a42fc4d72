#include "sim/shading_normals.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "sim/integrator.h"
#include "tests/cad/test_meshes.h"

namespace palletlab::sim {
namespace {

using cad::test_meshes::Box;
using cad::test_meshes::Cylinder;

// Unit normal of triangle t of the mesh.
Eigen::Vector3d FaceNormal(const cad::TriangleMesh& mesh, size_t t) {
  const Eigen::Vector3i& i = mesh.triangles[t];
  const Eigen::Vector3d& a = mesh.vertices_mm[i[0]];
  return (mesh.vertices_mm[i[1]] - a).cross(mesh.vertices_mm[i[2]] - a).normalized();
}

// A tessellated cylinder's side is shaded as the exact cylinder (corner normals radial at their
// vertex), its caps stay flat (the 90° rim is a crease), and between two corners the interpolated
// normal turns smoothly, where the facets' normals jump by a segment's angle.
TEST(SmoothCornerNormals, ACylinderSideIsRoundAndItsCapsStayFlat) {
  const cad::TriangleMesh cylinder = Cylinder(10.0, 40.0, 48);
  const std::vector<CornerNormals> normals = SmoothCornerNormals(cylinder);
  ASSERT_EQ(normals.size(), cylinder.triangles.size());
  int side = 0, cap = 0;
  for (size_t t = 0; t < cylinder.triangles.size(); ++t) {
    const Eigen::Vector3d face = FaceNormal(cylinder, t);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = cylinder.vertices_mm[cylinder.triangles[t][k]];
      const Eigen::Vector3d n = normals[t][k].cast<double>();
      if (std::abs(face.z()) > 0.99) {
        EXPECT_NEAR((n - face).norm(), 0.0, 1e-6) << t;
        ++cap;
      } else {
        EXPECT_NEAR((n - Eigen::Vector3d(p.x(), p.y(), 0.0).normalized()).norm(), 0.0, 1e-6) << t;
        ++side;
      }
    }
  }
  EXPECT_GT(side, 0);
  EXPECT_GT(cap, 0);
}

TEST(SmoothCornerNormals, CornersOfABoxKeepTheirFacesNormalsUnlessTheCreaseAngleIsWide) {
  const cad::TriangleMesh box = Box(Eigen::Vector3d(30.0, 20.0, 10.0));
  const std::vector<CornerNormals> sharp = SmoothCornerNormals(box);
  for (size_t t = 0; t < box.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR((sharp[t][k].cast<double>() - FaceNormal(box, t)).norm(), 0.0, 1e-6);
  }
  // With every face smoothed together a corner's normal points out of the box along its
  // diagonal of faces: each of the three faces there weighs the same angle (90° per face in all,
  // however the faces are split into triangles).
  const std::vector<CornerNormals> round = SmoothCornerNormals(box, std::numbers::pi);
  for (size_t t = 0; t < box.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = box.vertices_mm[box.triangles[t][k]];
      const Eigen::Vector3d expected = p.cwiseSign().normalized();  // the box is centred
      EXPECT_NEAR((round[t][k].cast<double>() - expected).norm(), 0.0, 1e-6) << p.transpose();
    }
  }
}

// Vertices are matched by position: a mesh whose triangles each have their own copies of the
// vertices (as many STL files) is smoothed as the shared one.
TEST(SmoothCornerNormals, DuplicatedVerticesAreSmoothedAsShared) {
  const cad::TriangleMesh shared = Cylinder(10.0, 40.0, 24);
  cad::TriangleMesh soup;
  for (const Eigen::Vector3i& t : shared.triangles) {
    const int first = static_cast<int>(soup.vertices_mm.size());
    for (int k = 0; k < 3; ++k) soup.vertices_mm.push_back(shared.vertices_mm[t[k]]);
    soup.triangles.emplace_back(first, first + 1, first + 2);
  }
  const std::vector<CornerNormals> a = SmoothCornerNormals(shared);
  const std::vector<CornerNormals> b = SmoothCornerNormals(soup);
  ASSERT_EQ(a.size(), b.size());
  for (size_t t = 0; t < a.size(); ++t) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a[t][k], b[t][k]) << t << " " << k;
  }
}

TEST(SmoothCornerNormals, DegenerateTrianglesGetNoNormalAndTheCreaseAngleIsChecked) {
  cad::TriangleMesh mesh = Box(Eigen::Vector3d(10.0, 10.0, 10.0));
  mesh.triangles.emplace_back(0, 0, 1);   // zero area
  mesh.triangles.emplace_back(0, 1, 99);  // bad index
  const std::vector<CornerNormals> normals = SmoothCornerNormals(mesh);
  ASSERT_EQ(normals.size(), mesh.triangles.size());
  EXPECT_TRUE(normals[normals.size() - 2][0].array().isNaN().all());
  EXPECT_TRUE(normals.back()[2].array().isNaN().all());
  EXPECT_TRUE(normals.front()[0].allFinite());
  EXPECT_THROW(SmoothCornerNormals(mesh, -0.1), std::invalid_argument);
  EXPECT_THROW(SmoothCornerNormals(mesh, 4.0), std::invalid_argument);
}

TEST(InterpolatedNormal, WeighsTheCornersByTheirBarycentricWeights) {
  const CornerNormals corners = {
      Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), Eigen::Vector3f::UnitZ()};
  EXPECT_EQ(InterpolatedNormal(corners, 0.0f, 0.0f), Eigen::Vector3f::UnitX());
  EXPECT_EQ(InterpolatedNormal(corners, 1.0f, 0.0f), Eigen::Vector3f::UnitY());
  EXPECT_EQ(InterpolatedNormal(corners, 0.0f, 1.0f), Eigen::Vector3f::UnitZ());
  const Eigen::Vector3f middle = InterpolatedNormal(corners, 1.0f / 3.0f, 1.0f / 3.0f);
  EXPECT_NEAR((middle - Eigen::Vector3f::Constant(1.0f / std::sqrt(3.0f))).norm(), 0.0f, 1e-6f);
  const CornerNormals opposite = {
      Eigen::Vector3f::UnitX(), -Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitX()};
  EXPECT_TRUE(InterpolatedNormal(opposite, 0.5f, 0.0f).array().isNaN().all());
}

// The path tracer's view of them: the object's rotation applied, nothing without them.
TEST(ShadingObject, SmoothNormalAtRotatesTheObjectsNormalsIntoTheWorld) {
  const cad::TriangleMesh cylinder = Cylinder(10.0, 40.0, 48);
  ShadingObject object{Bsdf(scenes::Material{})};
  EXPECT_FALSE(object.SmoothNormalAt(0, 0.2f, 0.3f).has_value());
  object.normals_object =
      std::make_shared<const std::vector<CornerNormals>>(SmoothCornerNormals(cylinder));
  object.world_from_object =
      Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1.0f, 2.0f, 3.0f).normalized()).toRotationMatrix();
  const std::vector<CornerNormals>& normals = *object.normals_object;
  for (const int t : {0, 5, 17, static_cast<int>(normals.size()) - 1}) {
    const std::optional<Eigen::Vector3f> n = object.SmoothNormalAt(t, 0.25f, 0.5f);
    ASSERT_TRUE(n.has_value());
    EXPECT_NEAR(
        (*n - object.world_from_object * InterpolatedNormal(normals[t], 0.25f, 0.5f)).norm(),
        0.0f,
        1e-6f);
  }
  EXPECT_FALSE(object.SmoothNormalAt(-1, 0.2f, 0.3f).has_value());
  EXPECT_FALSE(object.SmoothNormalAt(static_cast<int>(normals.size()), 0.2f, 0.3f).has_value());
}

}  // namespace
}  // namespace palletlab::sim
