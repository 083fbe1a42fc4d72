#include "cad/mesh_repair.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

namespace palletlab::cad {
namespace {

// A unit cube (mm) as 12 triangles over 24 vertices (each face has its own 4 corners, as STL
// files do), outward-wound.
TriangleMesh CubeWithSplitFaces() {
  const Eigen::Vector3d corners[8] = {
      {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int quads[6][4] = {
      {0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  TriangleMesh mesh;
  for (const auto& quad : quads) {
    const int base = static_cast<int>(mesh.vertices_mm.size());
    for (const int corner : quad) mesh.vertices_mm.push_back(corners[corner]);
    mesh.triangles.emplace_back(base, base + 1, base + 2);
    mesh.triangles.emplace_back(base, base + 2, base + 3);
  }
  return mesh;
}

TEST(RepairMesh, MergesSplitCubeIntoClosedManifold) {
  const MeshRepairResult result = RepairMesh({}, CubeWithSplitFaces());
  EXPECT_EQ(result.mesh.vertices_mm.size(), 8u);
  EXPECT_EQ(result.mesh.triangles.size(), 12u);
  EXPECT_EQ(result.merged_vertices, 16);
  EXPECT_EQ(result.DroppedTriangles(), 0);
  EXPECT_TRUE(result.edges.IsClosedManifold()) << result.edges;
  EXPECT_TRUE(IsClosedManifold(result.mesh));
  EXPECT_NEAR(Volume(result.mesh), 1.0, 1e-12);
  ASSERT_EQ(result.repairs.size(), 1u);
  EXPECT_THAT(result.repairs[0], ::testing::HasSubstr("merged 16 duplicate vertices"));
}

TEST(RepairMesh, CleanMeshIsUnchangedAndReportsNothing) {
  const MeshRepairResult merged = RepairMesh({}, CubeWithSplitFaces());
  const MeshRepairResult again = RepairMesh({}, merged.mesh);
  EXPECT_TRUE(again.repairs.empty());
  EXPECT_EQ(again.mesh.vertices_mm, merged.mesh.vertices_mm);
  EXPECT_EQ(again.mesh.triangles, merged.mesh.triangles);
}

TEST(RepairMesh, DropsNanOutOfRangeAndZeroAreaTrianglesWithCounts) {
  TriangleMesh mesh = RepairMesh({}, CubeWithSplitFaces()).mesh;  // 8 vertices, 12 triangles
  const double nan = std::numeric_limits<double>::quiet_NaN();
  mesh.vertices_mm.emplace_back(nan, 0, 0);      // 8: NaN
  mesh.vertices_mm.emplace_back(0.5, 0.5, 0.0);  // 9: on the edge 0-2 → collinear
  mesh.vertices_mm.emplace_back(5, 5, 5);        // 10: unused
  mesh.triangles.emplace_back(0, 1, 8);          // NaN vertex
  mesh.triangles.emplace_back(0, 1, 42);         // out of range
  mesh.triangles.emplace_back(0, -1, 2);         // negative index
  mesh.triangles.emplace_back(0, 9, 2);          // zero area (collinear)
  mesh.triangles.emplace_back(3, 3, 4);          // repeated vertex
  const MeshRepairResult result = RepairMesh({}, mesh);
  EXPECT_EQ(result.non_finite_triangles, 1);
  EXPECT_EQ(result.out_of_range_triangles, 2);
  EXPECT_EQ(result.degenerate_triangles, 2);
  EXPECT_EQ(result.DroppedTriangles(), 5);
  EXPECT_EQ(result.unused_vertices, 2);  // vertices 9 and 10
  EXPECT_EQ(result.mesh.triangles.size(), 12u);
  EXPECT_EQ(result.mesh.vertices_mm.size(), 8u);
  EXPECT_TRUE(result.edges.IsClosedManifold()) << result.edges;
  EXPECT_EQ(result.repairs.size(), 5u);
}

TEST(RepairMesh, ToleranceMergesNearbyVertices) {
  TriangleMesh mesh = CubeWithSplitFaces();
  for (std::size_t i = 0; i < mesh.vertices_mm.size(); ++i) {
    mesh.vertices_mm[i] += Eigen::Vector3d::Constant(1e-7 * static_cast<double>(i % 3));
  }
  EXPECT_GT(RepairMesh({}, mesh).mesh.vertices_mm.size(), 8u);
  const MeshRepairResult result = RepairMesh({.merge_tolerance_mm = 1e-3}, mesh);
  EXPECT_EQ(result.mesh.vertices_mm.size(), 8u);
  EXPECT_TRUE(result.edges.IsClosedManifold()) << result.edges;
}

TEST(AnalyseEdges, ReportsBoundaryNonManifoldAndInconsistentEdges) {
  TriangleMesh fin = RepairMesh({}, CubeWithSplitFaces()).mesh;
  // A fin on the edge 0-1 of the cube: that edge now has three triangles, the fin two open edges.
  fin.vertices_mm.emplace_back(0.5, -1.0, -1.0);
  fin.triangles.emplace_back(0, 1, 8);
  const MeshEdgeReport fin_report = AnalyseEdges(fin);
  EXPECT_EQ(fin_report.non_manifold_edges, 1);
  EXPECT_EQ(fin_report.boundary_edges, 2);

  TriangleMesh flipped = RepairMesh({}, CubeWithSplitFaces()).mesh;
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  const MeshEdgeReport flipped_report = AnalyseEdges(flipped);
  EXPECT_EQ(flipped_report.inconsistently_wound_edges, 3);
  EXPECT_EQ(flipped_report.boundary_edges, 0);
  const MeshRepairResult repaired = RepairMesh({}, fin);
  EXPECT_THAT(repaired.repairs, ::testing::Contains(::testing::HasSubstr("1 non-manifold edge")));
}

TEST(MeshRepairOptions, CheckRejectsNegativeTolerance) {
  EXPECT_THROW((MeshRepairOptions{.merge_tolerance_mm = -1.0}.Check()), std::invalid_argument);
  EXPECT_THROW((MeshRepairOptions{.degenerate_relative_area = 2.0}.Check()), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::cad
