#include "recog/rigid_fit.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/testing/eigen_matchers.h"

namespace palletlab::recog {
namespace {

using testing::IsometryNear;

Eigen::Isometry3d RandomPose(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
                      .normalized()
                      .toRotationMatrix();
  pose.translation() = 100.0 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  return pose;
}

TEST(FitRigidTransform, RecoversExactTransformFromNoiselessPairs) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-50.0, 50.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d truth = RandomPose(rng);
    std::vector<Eigen::Vector3d> source, target;
    for (int i = 0; i < 6; ++i) {
      source.emplace_back(coordinate(rng), coordinate(rng), coordinate(rng));
      target.push_back(truth * source.back());
    }
    const auto fit = FitRigidTransform(source, target);
    ASSERT_TRUE(fit.has_value());
    EXPECT_THAT(fit->target_from_source, IsometryNear(truth, 1e-9, 1e-9));
    EXPECT_LT(fit->rms_residual_mm, 1e-9);
  }
}

TEST(FitRigidTransform, WeightsPullTheFitTowardsHeavyPairs) {
  // Three exact pairs and one outlier: with the outlier weighted zero the fit is exact.
  const std::vector<Eigen::Vector3d> source = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 10}};
  std::vector<Eigen::Vector3d> target = source;
  target[3] += Eigen::Vector3d(5, 5, 5);
  const auto unweighted = FitRigidTransform(source, target);
  const auto weighted = FitRigidTransform(source, target, {1, 1, 1, 0});
  ASSERT_TRUE(unweighted && weighted);
  EXPECT_GT(unweighted->rms_residual_mm, 1.0);
  EXPECT_THAT(weighted->target_from_source,
              IsometryNear(Eigen::Isometry3d::Identity(), 1e-12, 1e-12));
}

TEST(FitRigidTransform, CollinearOrTooFewPointsGiveNothing) {
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  EXPECT_FALSE(FitRigidTransform(line, line).has_value());
  EXPECT_FALSE(FitRigidTransform({{0, 0, 0}, {1, 1, 1}}, {{0, 0, 0}, {1, 1, 1}}).has_value());
}

TEST(FitRigidTransform, MismatchedSizesAreAPreconditionError) {
  EXPECT_THROW(FitRigidTransform({{0, 0, 0}}, {}), std::invalid_argument);
  EXPECT_THROW(
      FitRigidTransform(
          {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {1.0, -1.0, 1.0}),
      std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::recog
