#include "cad/revolution.h"

#include <gtest/gtest.h>

#include <numbers>
#include <stdexcept>

#include "tests/testing/eigen_matchers.h"
#include "tests/testing/solid_checks.h"

namespace palletlab::cad {
namespace {

using testing::IsNear;

constexpr double kCreaseRad = 30.0 * std::numbers::pi / 180.0;

TEST(Revolve, CylinderHasTwoCirclesOneSeamAndTheFlip) {
  const RevolutionOptions options{.profile_rz_mm = {{0, 0}, {6, 0}, {6, 140}, {0, 140}}};
  const GeneratedSolid solid = Revolve(options);
  EXPECT_TRUE(IsClosedManifold(solid.mesh));
  const double exact = std::numbers::pi * 36 * 140;
  EXPECT_NEAR(solid.exact_volume_mm3, exact, 1e-6);
  EXPECT_LE(exact - Volume(solid.mesh), SurfaceArea(solid.mesh) * options.max_sagitta_mm);
  EXPECT_GE(exact, Volume(solid.mesh));
  EXPECT_THAT(CentreOfMass(solid.mesh), IsNear(Eigen::Vector3d(0, 0, 70), 1e-9));
  EXPECT_EQ(solid.wireframe.circles.size(), 2u);
  ASSERT_EQ(solid.wireframe.edges.size(), 1u);
  EXPECT_TRUE(solid.wireframe.edges[0].seam);
  ASSERT_EQ(solid.wireframe.symmetries.continuous.size(), 1u);
  ASSERT_EQ(solid.wireframe.symmetries.discrete.size(), 2u);
  EXPECT_TRUE(testing::MapsVerticesOntoThemselves(
      solid.mesh, solid.wireframe.symmetries.discrete[1], 1e-9));
  EXPECT_TRUE(testing::MapsFeaturesOntoThemselves(
      solid.wireframe, solid.wireframe.symmetries.discrete[1], 1e-9));
  EXPECT_TRUE(testing::FeaturesMatchCreases(solid.mesh, solid.wireframe, kCreaseRad, 24, 1e-9));
}

TEST(Revolve, ReversedProfileGivesTheSameSolid) {
  const GeneratedSolid solid =
      Revolve(RevolutionOptions{.profile_rz_mm = {{0, 140}, {6, 140}, {6, 0}, {0, 0}}});
  EXPECT_TRUE(IsClosedManifold(solid.mesh));
  EXPECT_GT(Volume(solid.mesh), 0.0);
}

TEST(Revolve, SleeveHasNoFlipAndItsCircles) {
  const RevolutionOptions options{
      .profile_rz_mm = {{0, 0}, {20, 0}, {20, 50}, {12, 50}, {12, 6}, {0, 6}},
      .max_sagitta_mm = 0.02};
  const GeneratedSolid solid = Revolve(options);
  EXPECT_TRUE(IsClosedManifold(solid.mesh));
  const double exact = std::numbers::pi * (400.0 * 50 - 144.0 * 44);
  EXPECT_NEAR(solid.exact_volume_mm3, exact, 1e-6);
  EXPECT_NEAR(Volume(solid.mesh), exact, SurfaceArea(solid.mesh) * options.max_sagitta_mm);
  EXPECT_EQ(solid.wireframe.circles.size(), 4u);
  EXPECT_EQ(solid.wireframe.edges.size(), 2u);  // seams on the outer wall and the bore
  EXPECT_EQ(solid.wireframe.symmetries.discrete.size(), 1u);
  EXPECT_TRUE(testing::FeaturesMatchCreases(
      solid.mesh, solid.wireframe, kCreaseRad, RevolutionSegments(options), 1e-9));
  // Continuous symmetry: a turn by one segment keeps the mesh; any turn keeps the circles.
  const ContinuousSymmetry& axis = solid.wireframe.symmetries.continuous.at(0);
  const int n = RevolutionSegments(options);
  EXPECT_TRUE(testing::MapsVerticesOntoThemselves(
      solid.mesh, testing::AboutAxis(axis, 2 * std::numbers::pi / n), 1e-9));
  WireframeModel circles_only = solid.wireframe;
  circles_only.edges.clear();
  EXPECT_TRUE(
      testing::MapsFeaturesOntoThemselves(circles_only, testing::AboutAxis(axis, 0.37), 1e-9));
  // The seams break it, as in the thesis (Fig. 5-10).
  EXPECT_FALSE(
      testing::MapsFeaturesOntoThemselves(solid.wireframe, testing::AboutAxis(axis, 0.37), 1e-9));
}

TEST(Revolve, TubeAwayFromTheAxisAndConeWithApex) {
  const GeneratedSolid tube =
      Revolve(RevolutionOptions{.profile_rz_mm = {{13, 0}, {15, 0}, {15, 100}, {13, 100}}});
  EXPECT_TRUE(IsClosedManifold(tube.mesh));
  EXPECT_NEAR(tube.exact_volume_mm3, std::numbers::pi * (225 - 169) * 100, 1e-6);
  EXPECT_EQ(tube.wireframe.symmetries.discrete.size(), 2u);
  const GeneratedSolid cone =
      Revolve(RevolutionOptions{.profile_rz_mm = {{0, 0}, {10, 0}, {0, 30}}});
  EXPECT_TRUE(IsClosedManifold(cone.mesh));
  EXPECT_NEAR(cone.exact_volume_mm3, std::numbers::pi * 100 * 30 / 3, 1e-6);
  EXPECT_NEAR(Volume(cone.mesh), cone.exact_volume_mm3, SurfaceArea(cone.mesh) * 0.05);
  EXPECT_EQ(cone.wireframe.circles.size(), 1u);
  EXPECT_EQ(cone.wireframe.edges.size(), 1u);
}

TEST(Revolve, SeamsCanBeLeftOut) {
  const GeneratedSolid solid = Revolve(
      RevolutionOptions{.profile_rz_mm = {{0, 0}, {6, 0}, {6, 10}, {0, 10}}, .seams = false});
  EXPECT_TRUE(solid.wireframe.edges.empty());
  EXPECT_TRUE(solid.wireframe.vertices_mm.empty());
}

TEST(RevolutionOptions, CheckRejectsBadProfiles) {
  EXPECT_THROW(Revolve(RevolutionOptions{.profile_rz_mm = {{0, 0}, {1, 0}}}),
               std::invalid_argument);
  EXPECT_THROW(Revolve(RevolutionOptions{.profile_rz_mm = {{0, 0}, {-1, 0}, {0, 1}}}),
               std::invalid_argument);
  EXPECT_THROW(Revolve(RevolutionOptions{.profile_rz_mm = {{0, 0}, {5, 0}, {10, 0}, {0, 5}}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::cad
