#include "recog/hypothesis_testing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "cad/part_catalogue.h"
#include "recog/wireframe_matcher.h"

namespace palletlab::recog {
namespace {

TEST(HypothesisTesting, LowestHeightAboveTableOfABlockOnAndAboveTheTable) {
  const std::vector<MatcherModel> models =
      PrepareModels({*cad::FindCataloguePart({}, "stepped_block")});
  Eigen::Isometry3d cam_from_world = Eigen::Isometry3d::Identity();
  cam_from_world.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  cam_from_world.translation() = Eigen::Vector3d(0, 0, 650);
  const TablePlane table = TableInCamera(cam_from_world);
  for (const double z_mm : {15.0, 45.0, -5.0}) {  // the block is 30 mm high, centred
    Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
    world_from_part.translation() = Eigen::Vector3d(20, -10, z_mm);
    EXPECT_NEAR(LowestHeightAboveTable(models[0], cam_from_world * world_from_part, table),
                z_mm - 15.0,
                1e-9);
  }
}

TEST(HypothesisTesting, WithinTableLimitsAreEq85And86) {
  const MatcherOptions options;  // r = 4, 5 r below and 10 r above
  EXPECT_TRUE(WithinTableLimits(options, 0.0));
  EXPECT_TRUE(WithinTableLimits(options, -19.9));
  EXPECT_FALSE(WithinTableLimits(options, -20.1));
  EXPECT_TRUE(WithinTableLimits(options, 39.9));
  EXPECT_FALSE(WithinTableLimits(options, 40.1));
  MatcherOptions wider;
  wider.table_above_factor = 20.0;
  EXPECT_TRUE(WithinTableLimits(wider, 79.9));
}

}  // namespace
}  // namespace palletlab::recog

namespace palletlab::recog {
namespace {

// The sleeve (Ø40 × 50) 650 mm down the camera axis, seen along its own axis (no silhouette
// lines then), and one observed straight edge: a 40° chord of a Ø40 rim circle, 1.2 mm off the
// circle at its middle, as the 2-D stage gives a rim seen at a slant.
TEST(HypothesisTesting, AnObservedChordSupportsAModelCircleWithEdgesOnCircles) {
  const cad::Part sleeve = *cad::FindCataloguePart({}, "sleeve");
  const MatcherModel model =
      PrepareModel(sleeve.name, sleeve.obj_id, sleeve.wireframe, sleeve.mesh);
  const auto rim = std::find_if(
      model.wireframe.circles.begin(), model.wireframe.circles.end(), [](const cad::Circle3d& c) {
        return std::abs(c.radius_mm - 20.0) < 1e-6;
      });
  ASSERT_NE(rim, model.wireframe.circles.end());
  Eigen::Isometry3d cam_from_part = Eigen::Isometry3d::Identity();
  cam_from_part.translation() = Eigen::Vector3d(0.0, 0.0, 650.0);
  const Eigen::Vector3d n = rim->normal.normalized();
  const Eigen::Vector3d u = n.unitOrthogonal();
  const Eigen::Vector3d w = n.cross(u);
  const double angle = 40.0 * M_PI / 180.0;
  ObservedWireframe observed;
  observed.vertices_mm = {
      cam_from_part * (rim->centre_mm + 20.0 * u),
      cam_from_part * (rim->centre_mm + 20.0 * (std::cos(angle) * u + std::sin(angle) * w))};
  observed.edges = {{0, 1}};

  MatcherOptions thesis;
  thesis.edges_on_circles = false;
  const PreparedObservation prepared = PrepareObservation(thesis, observed);
  EXPECT_EQ(TestHypothesis(thesis, prepared, model, cam_from_part, std::nullopt).support_mm, 0.0);

  const MatcherOptions options;  // edges_on_circles by default
  ASSERT_TRUE(options.edges_on_circles);
  const HypothesisMatch match =
      TestHypothesis(options, prepared, model, cam_from_part, std::nullopt);
  EXPECT_NEAR(match.support_mm, 40.0 * std::sin(0.5 * angle), 1e-9) << match;  // its length
  EXPECT_EQ(match.matched_edges, 1) << match;
  EXPECT_EQ(match.limb_support_mm, 0.0) << match;
  // Mean distance: the end points on the circle, the middle 20 (1 − cos 20°) mm off it, twice.
  EXPECT_NEAR(match.mean_distance_mm, 20.0 * (1.0 - std::cos(0.5 * angle)), 1e-9) << match;
  // Its end points are paired with themselves on the circle (they lie on it).
  ASSERT_EQ(match.model_points_mm.size(), 2u);
  EXPECT_NEAR(
      (cam_from_part * match.model_points_mm[0] - observed.vertices_mm[0]).norm(), 0.0, 1e-9);
  EXPECT_NEAR(
      (cam_from_part * match.model_points_mm[1] - observed.vertices_mm[1]).norm(), 0.0, 1e-9);

  // A 60° chord (a side of the inscribed hexagon) is 2.7 mm off the circle at its middle, more
  // than 0.6 r: no support.
  ObservedWireframe hexagon_side = observed;
  hexagon_side.vertices_mm[1] =
      cam_from_part * (rim->centre_mm + 20.0 * (0.5 * u + std::sqrt(0.75) * w));
  EXPECT_EQ(
      TestHypothesis(
          options, PrepareObservation(options, hexagon_side), model, cam_from_part, std::nullopt)
          .support_mm,
      0.0);
  // A chord 5 mm off the rim's plane lies outside the torus (r = 4): no support.
  ObservedWireframe off_plane = observed;
  for (Eigen::Vector3d& v : off_plane.vertices_mm) v += 5.0 * (cam_from_part.linear() * n);
  EXPECT_EQ(TestHypothesis(
                options, PrepareObservation(options, off_plane), model, cam_from_part, std::nullopt)
                .support_mm,
            0.0);
}

// Eq. 69–70 let an observed edge run past the model edge's ends, from −0.3 to 1.2 of its length
// (Table 5-1): such an edge at the far end of a part is matched (TestHypothesis skips only the
// observed edges that cannot reach any model feature), and hundreds of edges elsewhere on the
// pallet change nothing.
TEST(HypothesisTesting, AnEdgeRunningPastAModelEdgeWithinTheLimitsIsMatchedAndClutterIsNot) {
  const cad::Part block = *cad::FindCataloguePart({}, "small_block");
  const MatcherModel model = PrepareModel(block.name, block.obj_id, block.wireframe, block.mesh);
  const MatcherOptions options;
  const double r = options.scale_mm;
  Eigen::Isometry3d cam_from_part = Eigen::Isometry3d::Identity();
  cam_from_part.linear() =
      Eigen::AngleAxisd(0.6, Eigen::Vector3d(1.0, 2.0, 0.5).normalized()).toRotationMatrix();
  cam_from_part.translation() = Eigen::Vector3d(10.0, -20.0, 650.0);
  const ModelLine longest = *std::max_element(
      model.lines.begin(), model.lines.end(), [](const ModelLine& a, const ModelLine& b) {
        return a.length_mm < b.length_mm;
      });
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();
  for (const ModelLine& line : model.lines) middle += line.start_mm + line.end_mm;
  middle /= 2.0 * static_cast<double>(model.lines.size());
  const Eigen::Vector3d v = (longest.end_mm - longest.start_mm) / longest.length_mm;
  // 0.9 r off the edge, away from the part's middle.
  const Eigen::Vector3d off_line = longest.start_mm - middle;
  const Eigen::Vector3d out = (off_line - off_line.dot(v) * v).normalized();
  const auto at = [&](double t) {
    return cam_from_part * (longest.start_mm + t * longest.length_mm * v + 0.9 * r * out);
  };
  const auto support = [&](const ObservedWireframe& observed) {
    return TestHypothesis(
        options, PrepareObservation(options, observed), model, cam_from_part, std::nullopt);
  };
  for (const auto& [t0, t1] : {std::pair{0.6, 1.19}, std::pair{-0.29, 0.4}}) {
    ObservedWireframe observed;
    observed.vertices_mm = {at(t0), at(t1)};
    observed.edges = {{0, 1}};
    const HypothesisMatch alone = support(observed);
    EXPECT_EQ(alone.matched_edges, 1) << t0 << " " << t1 << ": " << alone;
    EXPECT_NEAR(alone.support_mm, (std::min(t1, 1.0) - std::max(t0, 0.0)) * longest.length_mm, 1e-9)
        << alone;

    std::mt19937 random(11);
    std::uniform_real_distribution<double> uniform(-300.0, 300.0);
    ObservedWireframe cluttered = observed;
    for (int k = 0; k < 300; ++k) {
      Eigen::Vector3d a(uniform(random), uniform(random), 650.0 + uniform(random));
      if ((a - cam_from_part * middle).norm() < 150.0) continue;
      cluttered.vertices_mm.push_back(a);
      cluttered.vertices_mm.push_back(a + Eigen::Vector3d(30.0, 10.0, -5.0));
      const int n = static_cast<int>(cluttered.vertices_mm.size());
      cluttered.edges.push_back({n - 2, n - 1});
    }
    const HypothesisMatch with_clutter = support(cluttered);
    EXPECT_EQ(with_clutter.support_mm, alone.support_mm) << with_clutter;
    EXPECT_EQ(with_clutter.matched_edges, 1) << with_clutter;
    EXPECT_EQ(with_clutter.model_points_mm, alone.model_points_mm);
    EXPECT_EQ(with_clutter.mean_distance_mm, alone.mean_distance_mm);
  }
  // Past the limit (1.2) nothing matches, as eq. 70 says.
  ObservedWireframe beyond;
  beyond.vertices_mm = {at(0.6), at(1.25)};
  beyond.edges = {{0, 1}};
  EXPECT_EQ(support(beyond).matched_edges, 0);
}

}  // namespace
}  // namespace palletlab::recog
