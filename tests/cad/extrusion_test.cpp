#include "cad/extrusion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "tests/testing/eigen_matchers.h"
#include "tests/testing/solid_checks.h"

namespace palletlab::cad {
namespace {

using testing::IsNear;

constexpr double kCreaseRad = 30.0 * std::numbers::pi / 180.0;

TEST(Extrude, BoxIsClosedWithTwelveEdgesAndExactVolume) {
  const GeneratedSolid box = Extrude(ExtrusionOptions{
      .outer = SectionLoop{.polygon_mm = {{0, 0}, {30, 0}, {30, 20}, {0, 20}}}, .height_mm = 15});
  EXPECT_TRUE(IsClosedManifold(box.mesh));
  EXPECT_NEAR(Volume(box.mesh), 9000.0, 1e-9);
  EXPECT_NEAR(box.exact_volume_mm3, 9000.0, 1e-9);
  EXPECT_THAT(CentreOfMass(box.mesh), IsNear(Eigen::Vector3d(15, 10, 7.5), 1e-9));
  EXPECT_EQ(box.wireframe.vertices_mm.size(), 8u);
  EXPECT_EQ(box.wireframe.edges.size(), 12u);
  EXPECT_TRUE(box.wireframe.circles.empty());
  EXPECT_EQ(box.wireframe.symmetries.discrete.size(), 1u);
  EXPECT_TRUE(testing::FeaturesMatchCreases(box.mesh, box.wireframe, kCreaseRad, 0, 1e-9));
}

TEST(Extrude, ClockwiseSectionIsWoundOutwardToo) {
  const GeneratedSolid box = Extrude(ExtrusionOptions{
      .outer = SectionLoop{.polygon_mm = {{0, 20}, {30, 20}, {30, 0}, {0, 0}}}, .height_mm = 15});
  EXPECT_TRUE(IsClosedManifold(box.mesh));
  EXPECT_NEAR(Volume(box.mesh), 9000.0, 1e-9);
}

TEST(Extrude, HexagonWithBoreHasCircleFeaturesAndTessellationBoundedVolume) {
  std::vector<Eigen::Vector2d> hexagon;
  for (int k = 0; k < 6; ++k) {
    hexagon.emplace_back(20 * std::cos(k * std::numbers::pi / 3),
                         20 * std::sin(k * std::numbers::pi / 3));
  }
  for (const double sagitta_mm : {0.05, 0.005}) {
    const GeneratedSolid solid =
        Extrude(ExtrusionOptions{.outer = SectionLoop{.polygon_mm = hexagon},
                                 .holes = {SectionLoop{.radius_mm = 8}},
                                 .height_mm = 25,
                                 .max_sagitta_mm = sagitta_mm});
    EXPECT_TRUE(IsClosedManifold(solid.mesh));
    const double exact = (1.5 * std::sqrt(3.0) * 400.0 - std::numbers::pi * 64.0) * 25.0;
    EXPECT_NEAR(solid.exact_volume_mm3, exact, 1e-6);
    // The inscribed bore polygon removes less than the circle: the mesh is larger by at most the
    // bore wall area times the sagitta.
    const double bound = 2 * std::numbers::pi * 8 * 25 * sagitta_mm;
    EXPECT_GE(Volume(solid.mesh), exact);
    EXPECT_LE(Volume(solid.mesh) - exact, bound);
    EXPECT_EQ(solid.wireframe.edges.size(), 18u);
    ASSERT_EQ(solid.wireframe.circles.size(), 2u);
    EXPECT_NEAR(solid.wireframe.circles[1].centre_mm.z(), 25.0, 1e-12);
    EXPECT_TRUE(testing::FeaturesMatchCreases(
        solid.mesh, solid.wireframe, kCreaseRad, CircleSegments(8, sagitta_mm), 1e-9));
  }
}

TEST(Extrude, DiscWithSevenHolesIsManifold) {
  ExtrusionOptions plate{.outer = SectionLoop{.radius_mm = 40},
                         .holes = {SectionLoop{.radius_mm = 15}},
                         .height_mm = 12};
  for (int k = 0; k < 6; ++k) {
    const double a = k * std::numbers::pi / 3;
    plate.holes.push_back(
        SectionLoop{.centre_mm = 29 * Eigen::Vector2d(std::cos(a), std::sin(a)), .radius_mm = 4});
  }
  const GeneratedSolid solid = Extrude(plate);
  EXPECT_TRUE(IsClosedManifold(solid.mesh));
  EXPECT_EQ(solid.wireframe.circles.size(), 16u);
  EXPECT_TRUE(solid.wireframe.edges.empty());
  const double exact = std::numbers::pi * (1600 - 225 - 6 * 16) * 12;
  EXPECT_NEAR(solid.exact_volume_mm3, exact, 1e-6);
  EXPECT_NEAR(Volume(solid.mesh), exact, SurfaceArea(solid.mesh) * plate.max_sagitta_mm);
  EXPECT_TRUE(testing::FeaturesMatchCreases(solid.mesh, solid.wireframe, kCreaseRad, 24, 1e-9));
}

TEST(ExtrusionOptions, CheckRejectsBadFields) {
  EXPECT_THROW(Extrude(ExtrusionOptions{.outer = SectionLoop{.radius_mm = 0}}),
               std::invalid_argument);
  EXPECT_THROW(Extrude(ExtrusionOptions{
                   .outer = SectionLoop{.polygon_mm = {{0, 0}, {1, 0}, {2, 0}, {0, 1}}}}),
               std::invalid_argument);
  EXPECT_THROW(Extrude(ExtrusionOptions{.outer = SectionLoop{.radius_mm = 5}, .height_mm = 0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::cad
