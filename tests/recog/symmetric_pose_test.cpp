#include "recog/symmetric_pose.h"

#include <gtest/gtest.h>

#include <numbers>

namespace palletlab::recog {
namespace {

Eigen::Isometry3d Rotation(const Eigen::Vector3d& axis, double angle_rad) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  return pose;
}

TEST(MinimalPoseDifference, DiscreteSymmetryMakesTheQuarterTurnZero) {
  cad::SymmetryGroup group;
  for (int k = 1; k < 4; ++k) {
    group.discrete.push_back(Rotation(Eigen::Vector3d::UnitZ(), k * std::numbers::pi / 2));
  }
  Eigen::Isometry3d a = Rotation(Eigen::Vector3d(1, 2, 3), 0.7);
  a.translation() = Eigen::Vector3d(10, -20, 600);
  const Eigen::Isometry3d b = a * Rotation(Eigen::Vector3d::UnitZ(), std::numbers::pi / 2);
  const PoseDifference same = MinimalPoseDifference(group, a, b);
  EXPECT_NEAR(same.rotation_rad, 0.0, 1e-7);
  EXPECT_NEAR(same.translation_mm, 0.0, 1e-9);
  const PoseDifference without = MinimalPoseDifference(cad::SymmetryGroup{}, a, b);
  EXPECT_NEAR(without.rotation_rad, std::numbers::pi / 2, 1e-9);
}

TEST(MinimalPoseDifference, ContinuousAxisLeavesOnlyTheTiltOfTheAxis) {
  cad::SymmetryGroup group;
  group.continuous.push_back({Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero()});
  Eigen::Isometry3d a = Rotation(Eigen::Vector3d(0.3, -1, 0.2), 1.1);
  a.translation() = Eigen::Vector3d(5, 6, 700);
  // Any spin about the axis, then a tilt of 0.05 rad about x.
  const Eigen::Isometry3d b =
      a * Rotation(Eigen::Vector3d::UnitX(), 0.05) * Rotation(Eigen::Vector3d::UnitZ(), 2.3);
  const PoseDifference difference = MinimalPoseDifference(group, a, b);
  EXPECT_NEAR(difference.rotation_rad, 0.05, 1e-9);
  EXPECT_NEAR(difference.translation_mm, 0.0, 1e-9);
}

}  // namespace
}  // namespace palletlab::recog
