// The association of reconstructed lines and circles across noise renders and their spread
// (tools/stereo_precision.h), on hand-made renders of two edges and one circle.
#include "tools/stereo_precision.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace palletlab::tools {
namespace {

using Line = std::array<Eigen::Vector3d, 2>;

// Two truth edges: one along x at y = 0, one along y at x = 100, both 100 mm long, z = 500.
std::vector<PrecisionTruthSegment> Truth() {
  return {{Eigen::Vector3d(0, 0, 500), Eigen::Vector3d(100, 0, 500)},
          {Eigen::Vector3d(100, 10, 500), Eigen::Vector3d(100, 110, 500)}};
}

TEST(AssociateLines, KeysByNearestEdgeOrientsAndKeepsOnePerEdge) {
  const std::vector<Line> lines = {
      {Eigen::Vector3d(99, 0.5, 500), Eigen::Vector3d(1, -0.5, 500)},       // edge 0, reversed
      {Eigen::Vector3d(2, 1.5, 500), Eigen::Vector3d(98, 1.5, 500)},        // edge 0, farther
      {Eigen::Vector3d(100.2, 12, 500), Eigen::Vector3d(100.2, 108, 500)},  // edge 1
      {Eigen::Vector3d(50, 50, 500), Eigen::Vector3d(60, 60, 500)}};        // nothing within 3 mm
  const std::vector<RenderedLine> associated =
      AssociateLines(4, Truth(), lines, {1.0, 2.0, 80.0, 45.0}, 3.0);
  ASSERT_EQ(associated.size(), 2u);
  EXPECT_EQ(associated[0].truth, 0);
  EXPECT_EQ(associated[0].render, 4);
  EXPECT_DOUBLE_EQ(associated[0].epipolar_angle_deg, 1.0);  // the nearer of the two on edge 0
  EXPECT_NEAR((associated[0].start_mm - Eigen::Vector3d(1, -0.5, 500)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(associated[0].distance_mm, 1.0, 1e-12);
  EXPECT_EQ(associated[1].truth, 1);
  EXPECT_DOUBLE_EQ(associated[1].epipolar_angle_deg, 80.0);
}

TEST(LineSpreads, StandardDeviationOfEndPointsAcrossRenders) {
  // Edge 0 seen in 4 renders with the line shifted by ±0.3 mm across (y) and ±1 mm along (x);
  // edge 1 in one render only (below min_renders).
  std::vector<RenderedLine> lines;
  const double across[] = {0.3, -0.3, 0.3, -0.3};
  const double along[] = {1.0, 1.0, -1.0, -1.0};
  for (int r = 0; r < 4; ++r) {
    const std::vector<Line> render = {{Eigen::Vector3d(along[r], across[r], 500),
                                       Eigen::Vector3d(100 + along[r], across[r], 500)}};
    const auto found = AssociateLines(r, Truth(), render, {2.0 + r}, 3.0);
    lines.insert(lines.end(), found.begin(), found.end());
  }
  const std::vector<Line> one = {{Eigen::Vector3d(100, 10, 500), Eigen::Vector3d(100, 110, 500)}};
  const auto single = AssociateLines(0, Truth(), one, {70.0}, 3.0);
  lines.insert(lines.end(), single.begin(), single.end());

  const std::vector<LineSpread> spreads = LineSpreads(lines, Truth(), 2);
  ASSERT_EQ(spreads.size(), 1u);
  EXPECT_EQ(spreads[0].truth, 0);
  EXPECT_EQ(spreads[0].renders, 4);
  EXPECT_NEAR(spreads[0].epipolar_angle_deg, 3.5, 1e-12);
  // Sample variances (n − 1 = 3): across 4 · 0.09 / 3, along 4 · 1 / 3.
  EXPECT_NEAR(spreads[0].end_point_across_sd_mm, std::sqrt(0.36 / 3), 1e-12);
  EXPECT_NEAR(spreads[0].end_point_sd_mm, std::sqrt(4.36 / 3), 1e-12);
  EXPECT_EQ(PrecisionAngleBin(spreads[0].epipolar_angle_deg), 0);
  EXPECT_EQ(PrecisionAngleBin(5.0), 1);
  EXPECT_EQ(PrecisionAngleBin(44.9), 2);
  EXPECT_EQ(PrecisionAngleBin(90.0), 3);
}

TEST(CircleSpreads, CentreRadiusAndNormal) {
  cad::Circle3d truth;
  truth.centre_mm = Eigen::Vector3d(0, 0, 600);
  truth.normal = Eigen::Vector3d::UnitZ();
  truth.radius_mm = 20.0;
  std::vector<RenderedCircle> found;
  for (int r = 0; r < 2; ++r) {
    cad::Circle3d c = truth;
    c.centre_mm.x() += r == 0 ? 0.1 : -0.1;
    c.radius_mm += r == 0 ? 0.2 : -0.2;
    const double tilt = (r == 0 ? 1.0 : -1.0) * M_PI / 180.0;
    // The sign of a reconstructed normal has no meaning: the second points down.
    c.normal = (r == 0 ? 1.0 : -1.0) * Eigen::Vector3d(std::sin(tilt), 0, std::cos(tilt));
    cad::Circle3d far = truth;
    far.centre_mm.x() += 50.0;  // not on the truth circle
    const auto associated = AssociateCircles(r, {truth}, {far, c});
    ASSERT_EQ(associated.size(), 1u);
    found.push_back(associated[0]);
  }
  const std::vector<CircleSpread> spreads = CircleSpreads(found, {truth}, 2);
  ASSERT_EQ(spreads.size(), 1u);
  EXPECT_NEAR(spreads[0].centre_sd_mm, std::sqrt(0.02), 1e-12);
  EXPECT_NEAR(spreads[0].radius_sd_mm, std::sqrt(0.08), 1e-12);
  EXPECT_NEAR(spreads[0].normal_sd_deg, std::sqrt(2.0), 1e-9);
}

}  // namespace
}  // namespace palletlab::tools
