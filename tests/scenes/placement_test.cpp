#include "scenes/placement.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "tests/testing/eigen_matchers.h"

namespace palletlab::scenes {
namespace {

using testing::IsNear;

TEST(WorldFromPartOnPallet, YawsAboutWorldZAndTranslatesInThePlane) {
  Eigen::Isometry3d rest_from_part = Eigen::Isometry3d::Identity();
  rest_from_part.linear() =
      Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  rest_from_part.translation() << 0, 0, 5;
  const Eigen::Isometry3d world_from_part =
      WorldFromPartOnPallet(rest_from_part, std::numbers::pi / 2, Eigen::Vector2d(10, 20));
  // The part's origin sits 5 mm above (10, 20); its z axis (mapped to -y by the rest pose) is
  // turned to +x by the yaw.
  EXPECT_THAT(world_from_part.translation(), IsNear(Eigen::Vector3d(10, 20, 5), 1e-12));
  EXPECT_THAT(world_from_part.linear() * Eigen::Vector3d::UnitZ(),
              IsNear(Eigen::Vector3d(1, 0, 0), 1e-12));
}

TEST(RotationAngle, MatchesAngleAxisEverywhereIncludingNearZeroAndPi) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const double angle :
       {0.0, 1e-9, 1e-4, 0.5, 2.0, std::numbers::pi - 1e-7, std::numbers::pi}) {
    const Eigen::Vector3d axis = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
    const Eigen::Matrix3d rotation = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    EXPECT_NEAR(RotationAngle(rotation), angle, 1e-12) << "angle " << angle;
  }
}

}  // namespace
}  // namespace palletlab::scenes
