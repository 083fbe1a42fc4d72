#include "scenes/footprint.h"

#include <gtest/gtest.h>

#include <numbers>

#include "scenes/frame_random.h"

namespace palletlab::scenes {
namespace {

Footprint Square(double x, double y, double side) {
  return ConvexFootprint(
      {{x, y}, {x + side, y}, {x + side, y + side}, {x, y + side}, {x + 1, y + 1}});
}

TEST(Footprint, ConvexFootprintIsCounterClockwiseHull) {
  const Footprint f = Square(0, 0, 10);
  ASSERT_EQ(f.corners_mm.size(), 4u) << f;
  double twice_area = 0;
  for (size_t i = 0; i < 4; ++i) {
    const Eigen::Vector2d& p = f.corners_mm[i];
    const Eigen::Vector2d& q = f.corners_mm[(i + 1) % 4];
    twice_area += p.x() * q.y() - q.x() * p.y();
  }
  EXPECT_NEAR(twice_area, 200.0, 1e-12);
}

TEST(Footprint, SeparationOfSquares) {
  const Footprint a = Square(0, 0, 10);
  EXPECT_NEAR(FootprintSeparation(a, Square(13, 0, 10)), 3.0, 1e-12);   // side by side
  EXPECT_NEAR(FootprintSeparation(a, Square(13, 14, 10)), 5.0, 1e-12);  // corner to corner
  EXPECT_NEAR(FootprintSeparation(a, Square(10, 0, 10)), 0.0, 1e-12);   // touching
  EXPECT_NEAR(FootprintSeparation(a, Square(8, 0, 10)), -2.0, 1e-12);   // overlapping
  const Footprint turned = PlaceFootprint(Square(-5, -5, 10), std::numbers::pi / 4, {0, 0});
  EXPECT_NEAR(FootprintSeparation(turned, Square(5 * std::sqrt(2.0) + 1, -5, 10)), 1.0, 1e-12);
}

TEST(Footprint, StablePositionsGroupACylinderMantle) {
  const PartRestShapes& pin = CataloguePartRestShapes("pin");
  ASSERT_EQ(pin.positions.size(), 2u);  // lying and standing
  double sum = 0;
  for (const cad::StablePosition& p : pin.positions) sum += p.probability;
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_GT(pin.positions[0].poses.size(), 8u);
  EXPECT_THROW(CataloguePartRestShapes("no_such_part"), std::invalid_argument);
}

TEST(FrameRandom, StreamsDependOnSeedFrameAndPurposeOnly) {
  std::mt19937_64 a = FrameRandom(7, 3, "placement");
  std::mt19937_64 b = FrameRandom(7, 3, "placement");
  EXPECT_EQ(a(), b());
  EXPECT_NE(FrameStreamKey(7, 3, "placement"), FrameStreamKey(7, 4, "placement"));
  EXPECT_NE(FrameStreamKey(7, 3, "placement"), FrameStreamKey(8, 3, "placement"));
  EXPECT_NE(FrameStreamKey(7, 3, "placement"), FrameStreamKey(7, 3, "part_choice"));
  std::mt19937_64 r = FrameRandom(1, 0, "test");
  std::vector<int> counts(5, 0);
  for (int i = 0; i < 5000; ++i) {
    const double u = UniformReal(r, -2.0, 3.0);
    EXPECT_GE(u, -2.0);
    EXPECT_LT(u, 3.0);
    ++counts[UniformIndex(r, 5)];
  }
  for (const int c : counts) EXPECT_NEAR(c, 1000, 150);  // ~5 σ
  std::vector<int> weighted(3, 0);
  for (int i = 0; i < 4000; ++i) ++weighted[WeightedIndex(r, {1.0, 0.0, 3.0})];
  EXPECT_EQ(weighted[1], 0);
  EXPECT_NEAR(weighted[2], 3000, 150);
}

}  // namespace
}  // namespace palletlab::scenes
