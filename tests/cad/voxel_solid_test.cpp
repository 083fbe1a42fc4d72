#include "cad/voxel_solid.h"

#include <gtest/gtest.h>

#include <numbers>
#include <stdexcept>

#include "tests/testing/eigen_matchers.h"
#include "tests/testing/solid_checks.h"

namespace palletlab::cad {
namespace {

using testing::IsNear;

constexpr double kCreaseRad = 30.0 * std::numbers::pi / 180.0;

void ExpectSymmetriesHold(const GeneratedSolid& solid) {
  for (const Eigen::Isometry3d& s : solid.wireframe.symmetries.discrete) {
    EXPECT_TRUE(testing::MapsVerticesOntoThemselves(solid.mesh, s, 1e-9)) << s.matrix();
    EXPECT_TRUE(testing::MapsFeaturesOntoThemselves(solid.wireframe, s, 1e-9)) << s.matrix();
  }
}

TEST(BuildVoxelSolid, CubeHasTwelveEdgesAndTwentyFourRotations) {
  const GeneratedSolid cube =
      BuildVoxelSolid(VoxelSolidOptions{.cells = {{0, 0, 0}}, .cell_size_mm = 10});
  EXPECT_TRUE(IsClosedManifold(cube.mesh));
  EXPECT_NEAR(Volume(cube.mesh), 1000.0, 1e-9);
  EXPECT_EQ(cube.wireframe.vertices_mm.size(), 8u);
  EXPECT_EQ(cube.wireframe.edges.size(), 12u);
  ASSERT_EQ(cube.wireframe.symmetries.discrete.size(), 24u);
  EXPECT_TRUE(cube.wireframe.symmetries.discrete.front().isApprox(Eigen::Isometry3d::Identity()));
  ExpectSymmetriesHold(cube);
}

TEST(BuildVoxelSolid, BarMergesCollinearCreasesIntoTwelveEdges) {
  const GeneratedSolid bar = BuildVoxelSolid(
      VoxelSolidOptions{.cells = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, .cell_size_mm = 10});
  EXPECT_TRUE(IsClosedManifold(bar.mesh));
  EXPECT_EQ(bar.wireframe.edges.size(), 12u);
  EXPECT_EQ(bar.wireframe.symmetries.discrete.size(),
            8u);  // 4 turns about the long axis × end flip
  EXPECT_TRUE(testing::FeaturesMatchCreases(bar.mesh, bar.wireframe, kCreaseRad, 0, 1e-9));
  ExpectSymmetriesHold(bar);
}

TEST(BuildVoxelSolid, SomaLObjectMatchesThesisSize) {
  // Thesis Fig. 7-2: the L-object is 85 × 57 × 29 mm, i.e. 3 × 2 × 1 cubes of 28.5 mm.
  const GeneratedSolid l =
      BuildVoxelSolid(VoxelSolidOptions{.cells = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}}});
  EXPECT_TRUE(IsClosedManifold(l.mesh));
  EXPECT_THAT(BoundingBox(l.mesh).Size(), IsNear(Eigen::Vector3d(85.5, 57.0, 28.5), 1e-9));
  EXPECT_NEAR(Volume(l.mesh), 4 * 28.5 * 28.5 * 28.5, 1e-6);
  EXPECT_THAT(CentreOfMass(l.mesh),
              IsNear(Eigen::Vector3d(1.25 * 28.5, 0.75 * 28.5, 0.5 * 28.5), 1e-9));
  EXPECT_EQ(l.wireframe.edges.size(), 18u);  // two L-shaped hexagons and six vertical edges
  EXPECT_EQ(l.wireframe.symmetries.discrete.size(), 1u);
  EXPECT_TRUE(testing::FeaturesMatchCreases(l.mesh, l.wireframe, kCreaseRad, 0, 1e-9));
}

TEST(BuildVoxelSolid, BranchHasThreeFoldSymmetry) {
  const GeneratedSolid p =
      BuildVoxelSolid(VoxelSolidOptions{.cells = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}});
  EXPECT_TRUE(IsClosedManifold(p.mesh));
  EXPECT_EQ(p.wireframe.symmetries.discrete.size(), 3u);
  EXPECT_TRUE(testing::FeaturesMatchCreases(p.mesh, p.wireframe, kCreaseRad, 0, 1e-9));
  ExpectSymmetriesHold(p);
}

TEST(VoxelSolidOptions, CheckRejectsBadCellSets) {
  EXPECT_THROW(BuildVoxelSolid(VoxelSolidOptions{}), std::invalid_argument);
  EXPECT_THROW(BuildVoxelSolid(VoxelSolidOptions{.cells = {{0, 0, 0}, {0, 0, 0}}}),
               std::invalid_argument);
  EXPECT_THROW(BuildVoxelSolid(VoxelSolidOptions{.cells = {{0, 0, 0}, {2, 0, 0}}}),
               std::invalid_argument);
  // Face-connected through the layer above, but (0,0,0) and (1,1,0) share only an edge.
  EXPECT_THROW(BuildVoxelSolid(VoxelSolidOptions{
                   .cells = {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}}}),
               std::invalid_argument);
  EXPECT_THROW(BuildVoxelSolid(VoxelSolidOptions{.cells = {{0, 0, 0}}, .cell_size_mm = 0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::cad
