#include "cad/feature_extraction.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "cad/triangle_mesh.h"
#include "cad/wireframe_model.h"
#include "tests/cad/test_meshes.h"

namespace palletlab::cad {
namespace {

using test_meshes::Box;
using test_meshes::Cylinder;
using test_meshes::HexPrismWithBore;
using test_meshes::LProfile;
using test_meshes::Prism;
using test_meshes::SteppedCylinder;
using test_meshes::TriangleSoup;

constexpr double kFeatureToleranceMm = 0.05;
using Segment = std::pair<Eigen::Vector3d, Eigen::Vector3d>;

// Every expected line is an extracted edge (end points within the tolerance, either order) and
// there are no others.
void ExpectLines(const WireframeModel& model, const std::vector<Segment>& expected) {
  ASSERT_EQ(model.edges.size(), expected.size()) << model;
  std::vector<bool> used(model.edges.size(), false);
  for (const Segment& line : expected) {
    bool found = false;
    for (size_t e = 0; e < model.edges.size() && !found; ++e) {
      const Eigen::Vector3d& p = model.vertices_mm[model.edges[e].start];
      const Eigen::Vector3d& q = model.vertices_mm[model.edges[e].end];
      const bool same = ((p - line.first).norm() <= kFeatureToleranceMm &&
                         (q - line.second).norm() <= kFeatureToleranceMm) ||
                        ((q - line.first).norm() <= kFeatureToleranceMm &&
                         (p - line.second).norm() <= kFeatureToleranceMm);
      if (same && !used[e]) found = used[e] = true;
    }
    EXPECT_TRUE(found) << "no extracted line (" << line.first.transpose() << ") - ("
                       << line.second.transpose() << ")";
  }
}

// Every expected circle is extracted (centre and radius within the tolerance, normal within
// 0.01°), and there are no others. Returns the largest centre or radius error.
double ExpectCircles(const WireframeModel& model, const std::vector<Circle3d>& expected) {
  EXPECT_EQ(model.circles.size(), expected.size()) << model;
  double worst_mm = 0.0;
  std::vector<bool> used(model.circles.size(), false);
  for (const Circle3d& circle : expected) {
    bool found = false;
    for (size_t c = 0; c < model.circles.size() && !found; ++c) {
      const Circle3d& got = model.circles[c];
      const double error_mm = std::max((got.centre_mm - circle.centre_mm).norm(),
                                       std::abs(got.radius_mm - circle.radius_mm));
      if (!used[c] && error_mm <= kFeatureToleranceMm &&
          std::abs(got.normal.dot(circle.normal)) >= std::cos(1e-4 * std::numbers::pi / 180)) {
        found = used[c] = true;
        worst_mm = std::max(worst_mm, error_mm);
      }
    }
    EXPECT_TRUE(found) << "no extracted circle like " << circle << " in " << model;
  }
  return worst_mm;
}

// The lines of the prism over `profile` from z = 0 to z = height: both outlines and the risers.
std::vector<Segment> PrismLines(const std::vector<Eigen::Vector2d>& profile, double height_mm) {
  std::vector<Segment> lines;
  const size_t n = profile.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p(profile[i].x(), profile[i].y(), 0);
    const Eigen::Vector3d q(profile[(i + 1) % n].x(), profile[(i + 1) % n].y(), 0);
    const Eigen::Vector3d up(0, 0, height_mm);
    lines.emplace_back(p, q);
    lines.emplace_back(p + up, q + up);
    lines.emplace_back(p, p + up);
  }
  return lines;
}

std::vector<Segment> BoxLines(const Eigen::Vector3d& size_mm) {
  std::vector<Segment> lines;
  for (const auto& [p, q] : PrismLines({{-size_mm.x() / 2, -size_mm.y() / 2},
                                        {size_mm.x() / 2, -size_mm.y() / 2},
                                        {size_mm.x() / 2, size_mm.y() / 2},
                                        {-size_mm.x() / 2, size_mm.y() / 2}},
                                       size_mm.z())) {
    const Eigen::Vector3d down(0, 0, size_mm.z() / 2);
    lines.emplace_back(p - down, q - down);
  }
  return lines;
}

std::vector<Eigen::Vector2d> Hexagon(double corner_radius_mm) {
  std::vector<Eigen::Vector2d> corners;
  for (int k = 0; k < 6; ++k) {
    corners.emplace_back(corner_radius_mm * std::cos(std::numbers::pi / 3 * k),
                         corner_radius_mm * std::sin(std::numbers::pi / 3 * k));
  }
  return corners;
}

Circle3d ZCircle(double z_mm, double radius_mm) {
  return Circle3d{
      .centre_mm = {0, 0, z_mm}, .normal = Eigen::Vector3d::UnitZ(), .radius_mm = radius_mm};
}

TEST(ExtractWireframe, BoxGivesTwelveLinesAndEightVertices) {
  const Eigen::Vector3d size(30, 20, 10);
  const TriangleMesh mesh = Box(size);
  ASSERT_TRUE(IsClosedManifold(mesh));
  const FeatureExtractionResult result = ExtractWireframe({}, mesh);
  EXPECT_EQ(result.lines, 12) << result;
  EXPECT_EQ(result.circles, 0) << result;
  EXPECT_EQ(result.crease_edges, 12) << result;
  EXPECT_EQ(result.model.vertices_mm.size(), 8u);
  ExpectLines(result.model, BoxLines(size));
}

TEST(ExtractWireframe, LPrismGivesEighteenLines) {
  const std::vector<Eigen::Vector2d> profile = LProfile(85, 57, 28.5);
  const TriangleMesh mesh = Prism(profile, 29, /*apex=*/3);
  ASSERT_TRUE(IsClosedManifold(mesh));
  ASSERT_GT(Volume(mesh), 0.0);
  const FeatureExtractionResult result = ExtractWireframe({}, mesh);
  EXPECT_EQ(result.lines, 18) << result;
  EXPECT_EQ(result.circles, 0) << result;
  ExpectLines(result.model, PrismLines(profile, 29));
}

TEST(ExtractWireframe, CylinderGivesTwoExactCircles) {
  for (int segments : {24, 48, 96}) {
    SCOPED_TRACE(segments);
    const TriangleMesh mesh = Cylinder(12.5, 40, segments);
    ASSERT_TRUE(IsClosedManifold(mesh));
    const FeatureExtractionResult result = ExtractWireframe({}, mesh);
    EXPECT_EQ(result.lines, 0) << result;
    EXPECT_EQ(result.circles, 2) << result;
    const double worst_mm = ExpectCircles(result.model, {ZCircle(0, 12.5), ZCircle(40, 12.5)});
    // The polygon's vertices lie on the circle, so the fit is exact up to rounding.
    EXPECT_LE(worst_mm, 1e-9);
  }
}

TEST(ExtractWireframe, HexPrismWithBoreGivesEighteenLinesAndTwoCircles) {
  const TriangleMesh mesh = HexPrismWithBore(20, 8, 15, 24);
  ASSERT_TRUE(IsClosedManifold(mesh));
  ASSERT_GT(Volume(mesh), 0.0);
  const FeatureExtractionResult result = ExtractWireframe({}, mesh);
  EXPECT_EQ(result.lines, 18) << result;
  EXPECT_EQ(result.circles, 2) << result;
  ExpectLines(result.model, PrismLines(Hexagon(20), 15));
  EXPECT_LE(ExpectCircles(result.model, {ZCircle(0, 8), ZCircle(15, 8)}), 1e-9);
}

TEST(ExtractWireframe, SteppedCylinderGivesFourCircles) {
  const TriangleMesh mesh = SteppedCylinder({15, 6}, {10, 25}, 36);
  ASSERT_TRUE(IsClosedManifold(mesh));
  ASSERT_GT(Volume(mesh), 0.0);
  const FeatureExtractionResult result = ExtractWireframe({}, mesh);
  EXPECT_EQ(result.lines, 0) << result;
  EXPECT_LE(ExpectCircles(result.model,
                          {ZCircle(0, 15), ZCircle(10, 15), ZCircle(10, 6), ZCircle(35, 6)}),
            1e-9);
}

TEST(ExtractWireframe, RigidMotionMovesTheFeatures) {
  std::mt19937 random(20240531);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    SCOPED_TRACE(trial);
    const Eigen::Isometry3d world_from_part =
        Eigen::Translation3d(100 * uniform(random), 100 * uniform(random), 100 * uniform(random)) *
        Eigen::AngleAxisd(
            std::numbers::pi * uniform(random),
            Eigen::Vector3d(uniform(random), uniform(random), uniform(random)).normalized());
    const TriangleMesh mesh = Transformed(HexPrismWithBore(20, 8, 15, 24), world_from_part);
    const FeatureExtractionResult result = ExtractWireframe({}, mesh);
    std::vector<Segment> lines;
    for (const auto& [p, q] : PrismLines(Hexagon(20), 15)) {
      lines.emplace_back(world_from_part * p, world_from_part * q);
    }
    ExpectLines(result.model, lines);
    std::vector<Circle3d> circles;
    for (double z : {0.0, 15.0}) {
      circles.push_back(Circle3d{.centre_mm = world_from_part * Eigen::Vector3d(0, 0, z),
                                 .normal = world_from_part.linear() * Eigen::Vector3d::UnitZ(),
                                 .radius_mm = 8});
    }
    EXPECT_LE(ExpectCircles(result.model, circles), 1e-9);
  }
}

TEST(ExtractWireframe, TriangleSoupGivesTheSameFeatures) {
  const TriangleMesh shared = HexPrismWithBore(20, 8, 15, 24);
  const TriangleMesh soup = TriangleSoup(shared);
  ASSERT_EQ(soup.vertices_mm.size(), 3 * shared.triangles.size());
  const FeatureExtractionResult result = ExtractWireframe({}, soup);
  EXPECT_EQ(result.lines, 18) << result;
  ExpectLines(result.model, PrismLines(Hexagon(20), 15));
  EXPECT_LE(ExpectCircles(result.model, {ZCircle(0, 8), ZCircle(15, 8)}), 1e-9);
  EXPECT_EQ(result.crease_edges, ExtractWireframe({}, shared).crease_edges);
}

TEST(ExtractWireframe, SoupWithJitterBelowTheMergeToleranceStillMerges) {
  TriangleMesh soup = TriangleSoup(Box({30, 20, 10}));
  std::mt19937 random(7);
  std::uniform_real_distribution<double> jitter(-1e-7, 1e-7);
  for (Eigen::Vector3d& v : soup.vertices_mm)
    v += Eigen::Vector3d(jitter(random), jitter(random), jitter(random));
  const FeatureExtractionResult result =
      ExtractWireframe({.vertex_merge_tolerance_mm = 1e-6}, soup);
  EXPECT_EQ(result.lines, 12) << result;
  ExpectLines(result.model, BoxLines({30, 20, 10}));
}

TEST(ExtractWireframe, FeaturesBelowTheSizeThresholdAreRemoved) {
  // A box, a 1 mm cube and a cylinder 1.5 mm across, apart from each other.
  TriangleMesh mesh = Box({30, 20, 10});
  Append(Transformed(Box({1, 1, 1}), Eigen::Isometry3d(Eigen::Translation3d(50, 0, 0))), mesh);
  Append(Transformed(Cylinder(0.75, 5, 24), Eigen::Isometry3d(Eigen::Translation3d(-50, 0, 0))),
         mesh);
  const FeatureExtractionResult result = ExtractWireframe({.min_feature_length_mm = 2.0}, mesh);
  EXPECT_EQ(result.lines, 12) << result;
  EXPECT_EQ(result.circles, 0) << result;
  EXPECT_EQ(result.short_features_removed, 12 + 2) << result;
  ExpectLines(result.model, BoxLines({30, 20, 10}));

  const FeatureExtractionResult all = ExtractWireframe({.min_feature_length_mm = 0.5}, mesh);
  EXPECT_EQ(all.lines, 24) << all;
  EXPECT_EQ(all.circles, 2) << all;
  EXPECT_EQ(all.short_features_removed, 0) << all;
}

TEST(ExtractWireframe, HalfDiscArcsBecomeFullCirclesOrAreDropped) {
  // A D-shaped prism: half a disc of radius 10 (12 segments on the arc) over 20 mm.
  std::vector<Eigen::Vector2d> profile;
  for (int i = 0; i <= 12; ++i) {
    profile.emplace_back(10 * std::cos(std::numbers::pi * i / 12),
                         10 * std::sin(std::numbers::pi * i / 12));
  }
  const TriangleMesh mesh = Prism(profile, 20);
  ASSERT_TRUE(IsClosedManifold(mesh));
  const FeatureExtractionResult result = ExtractWireframe({.min_arc_span_deg = 180}, mesh);
  // The flat side: two diameters and the two risers where it meets the curved side.
  ExpectLines(result.model,
              {{{-10, 0, 0}, {10, 0, 0}},
               {{-10, 0, 20}, {10, 0, 20}},
               {{-10, 0, 0}, {-10, 0, 20}},
               {{10, 0, 0}, {10, 0, 20}}});
  EXPECT_LE(ExpectCircles(result.model, {ZCircle(0, 10), ZCircle(20, 10)}), 1e-9);
  EXPECT_EQ(result.arcs_dropped, 0);

  const FeatureExtractionResult strict = ExtractWireframe({.min_arc_span_deg = 200}, mesh);
  EXPECT_EQ(strict.circles, 0) << strict;
  EXPECT_EQ(strict.arcs_dropped, 2) << strict;
  EXPECT_EQ(strict.lines, 4) << strict;
}

TEST(ExtractWireframe, RegularPolygonsWithFewSidesStayPolygons) {
  // A dodecagon turns by 30° per corner (not more than the corner angle): at 12 segments the
  // chain would be a circle; an octagon (45°) must stay eight lines per outline.
  std::vector<Eigen::Vector2d> octagon;
  for (int k = 0; k < 8; ++k) {
    octagon.emplace_back(10 * std::cos(std::numbers::pi / 4 * k),
                         10 * std::sin(std::numbers::pi / 4 * k));
  }
  const FeatureExtractionResult result = ExtractWireframe({}, Prism(octagon, 5));
  EXPECT_EQ(result.lines, 24) << result;
  EXPECT_EQ(result.circles, 0) << result;
}

TEST(ExtractWireframe, FreeFormCurvesAreRemovedAsPolylines) {
  // A prism over a 60 × 30 ellipse in 48 segments (about 3 mm each): no corners and no circle,
  // so its outlines are polylines of a curve the model cannot hold (near the ends of the major
  // axis a few runs fit small arcs of the osculating circle; those are dropped as arcs).
  std::vector<Eigen::Vector2d> ellipse;
  for (int k = 0; k < 48; ++k) {
    ellipse.emplace_back(30 * std::cos(std::numbers::pi / 24 * k),
                         15 * std::sin(std::numbers::pi / 24 * k));
  }
  const TriangleMesh mesh = Prism(ellipse, 10);
  const FeatureExtractionResult result = ExtractWireframe({}, mesh);
  EXPECT_EQ(result.lines, 0) << result;
  EXPECT_EQ(result.circles, 0) << result;
  EXPECT_GE(result.polyline_runs_removed, 2 * 12) << result;
  const FeatureExtractionResult kept = ExtractWireframe({.min_polyline_runs = 0}, mesh);
  EXPECT_GT(kept.lines, 0) << kept;
}

TEST(ExtractWireframe, OpenMeshBoundaryIsACrease) {
  // A flat 10 × 10 square of two triangles: its outline.
  TriangleMesh square;
  square.vertices_mm = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  const FeatureExtractionResult result = ExtractWireframe({}, square);
  EXPECT_EQ(result.lines, 4) << result;
  EXPECT_EQ(result.crease_edges, 4) << result;
}

TEST(ExtractWireframe, RejectsBadOptionsAndMeshes) {
  EXPECT_THROW(ExtractWireframe({.crease_angle_deg = 0}, Box({1, 1, 1})), std::invalid_argument);
  EXPECT_THROW(ExtractWireframe({.min_circle_segments = 2}, Box({1, 1, 1})), std::invalid_argument);
  TriangleMesh broken = Box({1, 1, 1});
  broken.triangles.emplace_back(0, 1, 99);
  EXPECT_THROW(ExtractWireframe({}, broken), std::invalid_argument);
  broken = Box({1, 1, 1});
  broken.vertices_mm[0].x() = std::nan("");
  EXPECT_THROW(ExtractWireframe({}, broken), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::cad
