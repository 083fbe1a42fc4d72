#include "cad/wireframe_model.h"

#include <gtest/gtest.h>

#include <numbers>

#include "tests/testing/eigen_matchers.h"

namespace palletlab::cad {
namespace {

using testing::IsNear;
using testing::IsometryNear;

WireframeModel SquareWithCircleAndSeam() {
  WireframeModel model;
  model.vertices_mm = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}};
  model.edges = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2, true}};
  model.circles = {{{5, 5, 0}, {0, 0, 1}, 2.0}};
  return model;
}

TEST(WireframeModel, VisibleLengthCountsEdgesAndCirclesButNotSeams) {
  EXPECT_NEAR(
      VisibleFeatureLength(SquareWithCircleAndSeam()), 40.0 + 4.0 * std::numbers::pi, 1e-12);
}

TEST(WireframeModel, TransformMovesFeaturesAndConjugatesSymmetries) {
  WireframeModel model = SquareWithCircleAndSeam();
  Eigen::Isometry3d quarter_turn = Eigen::Isometry3d::Identity();
  quarter_turn.translate(Eigen::Vector3d(5, 5, 0));
  quarter_turn.rotate(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()));
  quarter_turn.translate(Eigen::Vector3d(-5, -5, 0));
  model.symmetries.discrete.push_back(quarter_turn);
  model.symmetries.continuous.push_back({Eigen::Vector3d::UnitZ(), Eigen::Vector3d(5, 5, 0)});

  Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
  world_from_part.translation() << 100, 200, 300;
  world_from_part.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()));
  const WireframeModel moved = Transformed(model, world_from_part);

  EXPECT_THAT(moved.vertices_mm[2], IsNear(world_from_part * model.vertices_mm[2], 1e-12));
  EXPECT_THAT(moved.circles[0].centre_mm,
              IsNear(world_from_part * Eigen::Vector3d(5, 5, 0), 1e-12));
  EXPECT_THAT(moved.circles[0].normal,
              IsNear(world_from_part.linear() * Eigen::Vector3d::UnitZ(), 1e-12));
  // The conjugated quarter turn maps the moved square onto itself: vertex 0 goes to vertex 1.
  EXPECT_THAT(moved.symmetries.discrete[1] * moved.vertices_mm[0],
              IsNear(moved.vertices_mm[1], 1e-9));
  EXPECT_THAT(moved.symmetries.discrete[0],
              IsometryNear(Eigen::Isometry3d::Identity(), 1e-12, 1e-12));
  EXPECT_THAT(moved.symmetries.continuous[0].offset_mm,
              IsNear(world_from_part * Eigen::Vector3d(5, 5, 0), 1e-12));
}

}  // namespace
}  // namespace palletlab::cad
