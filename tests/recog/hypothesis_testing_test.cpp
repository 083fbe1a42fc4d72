#include "recog/hypothesis_testing.h"

#include <gtest/gtest.h>

#include <cmath>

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
