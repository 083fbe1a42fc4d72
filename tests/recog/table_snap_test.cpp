#include "recog/table_snap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "recog/rigid_fit.h"
#include "scenes/scene_geometry.h"
#include "tests/testing/eigen_matchers.h"

namespace palletlab::recog {
namespace {

using testing::IsometryNear;

// A table seen obliquely from a camera 600 mm away, as the thesis rig sees the pallet.
TablePlane ObliqueTable() {
  const Eigen::Vector3d up = Eigen::Vector3d(0.0, -0.8, -0.6).normalized();
  return TablePlane(up, Eigen::Vector3d(0.0, 50.0, 600.0));
}

// A frame on `table` (z up), for placing parts on it in the tests.
Eigen::Isometry3d CamFromTableFrame(const TablePlane& table) {
  const Eigen::Vector3d up = table.normal();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
  frame.linear() << x, up.cross(x), up;
  frame.translation() = table.projection(Eigen::Vector3d(10.0, 0.0, 600.0));
  return frame;
}

Eigen::Isometry3d RestingPose(const TablePlane& table,
                              const cad::StablePose& pose,
                              double yaw_rad,
                              const Eigen::Vector2d& position_mm) {
  Eigen::Isometry3d table_from_rest = Eigen::Isometry3d::Identity();
  table_from_rest.linear() =
      Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  table_from_rest.translation() << position_mm, 0.0;
  return CamFromTableFrame(table) * table_from_rest * pose.rest_from_part;
}

// Tilted about an axis in the table plane through the part's origin, and lifted.
Eigen::Isometry3d Disturbed(const TablePlane& table,
                            const Eigen::Isometry3d& cam_from_part,
                            double tilt_rad,
                            double lift_mm) {
  const Eigen::Vector3d axis = table.normal().unitOrthogonal();
  Eigen::Isometry3d disturbed = cam_from_part;
  disturbed.linear() = Eigen::AngleAxisd(tilt_rad, axis) * cam_from_part.linear();
  disturbed.translation() += lift_mm * table.normal();
  return disturbed;
}

class TableSnapTest : public ::testing::Test {
 protected:
  const cad::TriangleMesh box_ = scenes::BoxMesh(Eigen::Vector3d(60.0, 30.0, 12.0));
  const std::vector<cad::StablePose> poses_ = cad::ComputeStablePoses({}, box_);
  const TablePlane table_ = ObliqueTable();
};

TEST_F(TableSnapTest, FindsTheStablePoseOfASlightlyTiltedAndLiftedPart) {
  for (size_t i = 0; i < poses_.size(); ++i) {
    const Eigen::Isometry3d truth = RestingPose(table_, poses_[i], 0.7, {5.0, -8.0});
    const auto exact = NearestStablePose({}, poses_, table_, truth);
    ASSERT_TRUE(exact.has_value());
    EXPECT_EQ(exact->stable_pose, static_cast<int>(i));
    EXPECT_THAT(exact->part_from_turned, IsometryNear(Eigen::Isometry3d::Identity(), 0.0, 0.0));
    const auto disturbed =
        NearestStablePose({}, poses_, table_, Disturbed(table_, truth, 0.03, 1.5));
    ASSERT_TRUE(disturbed.has_value());
    EXPECT_EQ(disturbed->stable_pose, static_cast<int>(i));
  }
}

TEST_F(TableSnapTest, LeavesPartsThatAreTooTiltedTooHighOrWithTheSnapOff) {
  const Eigen::Isometry3d truth = RestingPose(table_, poses_[0], 0.2, {0.0, 0.0});
  EXPECT_FALSE(NearestStablePose({}, poses_, table_, Disturbed(table_, truth, 0.15, 0.0)));
  EXPECT_FALSE(NearestStablePose({}, poses_, table_, Disturbed(table_, truth, 0.0, 4.0)));
  EXPECT_FALSE(NearestStablePose({.max_tilt_rad = 0.0}, poses_, table_, truth));
  EXPECT_FALSE(NearestStablePose({}, {}, table_, truth));
}

// A lying cylinder turned about its axis by half a mantle facet (about 7.5°): no facet is within
// the 4° limit, but after the turn its symmetry allows, the nearest one is level, and the fit on
// the table gives the same cylinder.
TEST(TableSnap, ACylinderTurnedBetweenFacetsIsFoundThroughItsSymmetry) {
  const cad::TriangleMesh cylinder = scenes::CylinderMesh(20.0, 80.0, 0.1);
  const std::vector<cad::StablePose> poses = cad::ComputeStablePoses({}, cylinder);
  const TablePlane table = ObliqueTable();
  // The mantle facets (normals across the axis, z through 0).
  int mantle = -1, facets = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    if (std::abs(poses[i].face_normal_in_part.z()) > 1e-9) continue;
    if (mantle < 0) mantle = static_cast<int>(i);
    ++facets;
  }
  ASSERT_GE(mantle, 0);
  ASSERT_LE(facets, 40);  // half a facet is then at least 4.5°, beyond the limit
  const cad::ContinuousSymmetry symmetry{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero()};
  const Eigen::Isometry3d resting = RestingPose(table, poses[mantle], 0.4, {0.0, 0.0});
  const Eigen::Isometry3d turned =
      resting * Eigen::AngleAxisd(std::numbers::pi / facets, Eigen::Vector3d::UnitZ());
  EXPECT_FALSE(NearestStablePose({}, poses, table, turned));
  const auto near = NearestStablePose({}, poses, table, turned, symmetry);
  ASSERT_TRUE(near.has_value());
  // The turned pose is level after the turn found.
  const Eigen::Isometry3d level = turned * near->part_from_turned;
  const Eigen::Vector3d up = level.linear().transpose() * table.normal();
  EXPECT_NEAR(up.dot(-poses[near->stable_pose].face_normal_in_part), 1.0, 1e-9);
  // Pairs of the turned pose, mapped into the turned frame, fit on the table exactly: the same
  // axis and ends as the hypothesis.
  std::vector<Eigen::Vector3d> model, observed;
  for (const Eigen::Vector3d& vertex : cylinder.vertices_mm) {
    model.push_back(near->part_from_turned.inverse() * vertex);
    observed.push_back(turned * vertex);
  }
  const auto fit = FitOnTable(poses[near->stable_pose], table, model, observed, {});
  ASSERT_TRUE(fit.has_value());
  EXPECT_LT(fit->rms_residual_mm, 1e-9);
  for (const double z : {-40.0, 40.0}) {
    EXPECT_LT((fit->cam_from_part * (near->part_from_turned.inverse() * Eigen::Vector3d(0, 0, z)) -
               turned * Eigen::Vector3d(0, 0, z))
                  .norm(),
              1e-9);
  }
}

TEST_F(TableSnapTest, FitOnTableRecoversTheRestingPoseFromExactPairs) {
  for (size_t i = 0; i < poses_.size(); ++i) {
    const Eigen::Isometry3d truth = RestingPose(table_, poses_[i], -2.1, {-12.0, 30.0});
    std::vector<Eigen::Vector3d> observed;
    for (const Eigen::Vector3d& corner : box_.vertices_mm) observed.push_back(truth * corner);
    const auto fit = FitOnTable(poses_[i], table_, box_.vertices_mm, observed, {});
    ASSERT_TRUE(fit.has_value());
    EXPECT_THAT(fit->cam_from_part, IsometryNear(truth, 1e-9, 1e-9));
    EXPECT_LT(fit->rms_residual_mm, 1e-9);
  }
}

// Stereo errors lie mostly along the lines of sight: with the yaw and the position on the table
// left free, the part's rotation comes out far better than a free rigid fit of the same pairs.
TEST_F(TableSnapTest, DepthNoiseTiltsAFreeFitButNotTheFitOnTheTable) {
  std::mt19937 rng(11);
  std::normal_distribution<double> depth_noise(0.0, 0.5);
  double free_error_sum = 0.0, table_error_sum = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Isometry3d truth = RestingPose(table_, poses_[trial % 6], 0.1 * trial, {0, 0});
    std::vector<Eigen::Vector3d> observed;
    for (const Eigen::Vector3d& corner : box_.vertices_mm) {
      const Eigen::Vector3d point = truth * corner;
      observed.push_back(point + depth_noise(rng) * point.normalized());
    }
    const auto free = FitRigidTransform(box_.vertices_mm, observed);
    ASSERT_TRUE(free.has_value());
    const auto near = NearestStablePose({}, poses_, table_, free->target_from_source);
    ASSERT_TRUE(near.has_value());
    ASSERT_EQ(near->stable_pose, trial % 6);
    const auto fit = FitOnTable(poses_[near->stable_pose], table_, box_.vertices_mm, observed, {});
    ASSERT_TRUE(fit.has_value());
    const auto angle = [&](const Eigen::Isometry3d& pose_found) {
      return Eigen::AngleAxisd(pose_found.linear() * truth.linear().transpose()).angle();
    };
    free_error_sum += angle(free->target_from_source);
    table_error_sum += angle(fit->cam_from_part);
  }
  EXPECT_LT(table_error_sum, 0.5 * free_error_sum);
}

TEST_F(TableSnapTest, WeightsChooseThePairsThatCount) {
  const Eigen::Isometry3d truth = RestingPose(table_, poses_[2], 1.0, {3.0, 4.0});
  std::vector<Eigen::Vector3d> observed;
  for (const Eigen::Vector3d& corner : box_.vertices_mm) observed.push_back(truth * corner);
  observed[0] += Eigen::Vector3d(6.0, -4.0, 2.0);
  std::vector<double> weights(observed.size(), 1.0);
  weights[0] = 0.0;
  const auto fit = FitOnTable(poses_[2], table_, box_.vertices_mm, observed, weights);
  ASSERT_TRUE(fit.has_value());
  EXPECT_THAT(fit->cam_from_part, IsometryNear(truth, 1e-9, 1e-9));
  EXPECT_NEAR(WeightedRmsResidual(truth, box_.vertices_mm, observed, weights), 0.0, 1e-9);
  EXPECT_GT(WeightedRmsResidual(truth, box_.vertices_mm, observed, {}), 1.0);
}

TEST_F(TableSnapTest, TooFewOrDegeneratePairsGiveNothing) {
  const std::vector<Eigen::Vector3d> one = {{0, 0, 0}};
  EXPECT_FALSE(FitOnTable(poses_[0], table_, one, one, {}));
  // Two model points on one vertical line of the resting part: the yaw is not determined.
  const Eigen::Vector3d up_in_part = -poses_[0].face_normal_in_part;
  const std::vector<Eigen::Vector3d> vertical = {Eigen::Vector3d::Zero(), 5.0 * up_in_part};
  EXPECT_FALSE(FitOnTable(poses_[0], table_, vertical, vertical, {}));
}

TEST_F(TableSnapTest, ATableNormalOfAnyLengthGivesTheSameFit) {
  const Eigen::Isometry3d truth = RestingPose(table_, poses_[1], 0.3, {2.0, 1.0});
  std::vector<Eigen::Vector3d> observed;
  for (const Eigen::Vector3d& corner : box_.vertices_mm) observed.push_back(truth * corner);
  const TablePlane scaled(3.0 * table_.normal(), 3.0 * table_.offset());
  const auto near = NearestStablePose({}, poses_, scaled, Disturbed(table_, truth, 0.0, 2.0));
  ASSERT_TRUE(near.has_value());  // 2 mm high, within 3 mm: measured in mm, not in 1/3 mm
  EXPECT_EQ(near->stable_pose, 1);
  const auto fit = FitOnTable(poses_[1], scaled, box_.vertices_mm, observed, {});
  ASSERT_TRUE(fit.has_value());
  EXPECT_THAT(fit->cam_from_part, IsometryNear(truth, 1e-9, 1e-9));
}

TEST_F(TableSnapTest, ObservedPointsInOnePlaceGiveNothing) {
  const std::vector<Eigen::Vector3d> model = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}};
  const std::vector<Eigen::Vector3d> observed(3, Eigen::Vector3d(0, 0, 600));
  EXPECT_FALSE(FitOnTable(poses_[0], table_, model, observed, {}));
}

TEST_F(TableSnapTest, BadInputIsAPreconditionError) {
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(FitOnTable(poses_[0], table_, two, {{0, 0, 0}}, {}), std::invalid_argument);
  EXPECT_THROW(FitOnTable(poses_[0], table_, two, two, {1.0}), std::invalid_argument);
  EXPECT_THROW(FitOnTable(poses_[0], table_, two, two, {1.0, -1.0}), std::invalid_argument);
  EXPECT_THROW(WeightedRmsResidual(Eigen::Isometry3d::Identity(), two, two, {1.0, std::nan("")}),
               std::invalid_argument);
  EXPECT_THROW(FitOnTable(poses_[0], TablePlane(Eigen::Vector3d::Zero(), 0.0), two, two, {}),
               std::invalid_argument);
  EXPECT_THROW(TableSnapOptions{.max_tilt_rad = -0.1}.Check(), std::invalid_argument);
  EXPECT_THROW(TableSnapOptions{.max_height_mm = std::nan("")}.Check(), std::invalid_argument);
  EXPECT_THROW(TableSnapOptions{.max_rms_increase_mm = -1.0}.Check(), std::invalid_argument);
  EXPECT_THROW(TableSnapOptions{.min_resting_support_fraction = 1.5}.Check(),
               std::invalid_argument);
  EXPECT_THROW(TableSnapOptions{.min_resting_support_fraction = -0.1}.Check(),
               std::invalid_argument);
  EXPECT_THROW(TableSnapOptions{.min_resting_support_fraction = std::nan("")}.Check(),
               std::invalid_argument);
  EXPECT_NO_THROW(TableSnapOptions{}.Check());
}

TEST(TableSnapPrinting, NamesEveryOptionAndTheResult) {
  std::ostringstream options;
  options << TableSnapOptions{.min_resting_support_fraction = 0.75};
  EXPECT_EQ(options.str(),
            "TableSnapOptions{max_tilt=0.07 rad, max_height=3 mm, max_rms_increase=0.5 mm, "
            "min_resting_support=0.75}");
  TableSnapResult result;
  result.cam_from_part.translation() = Eigen::Vector3d(1.0, 2.0, 600.0);
  result.stable_pose = 2;
  result.rms_residual_mm = 0.25;
  std::ostringstream text;
  text << result;
  EXPECT_EQ(text.str(),
            "TableSnapResult{stable_pose=2, t=(1, 2, 600) mm, rotation 0 rad, rms=0.25 mm}");
  StablePoseMatch match{
      .stable_pose = 1,
      .part_from_turned = Eigen::Isometry3d(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()))};
  std::ostringstream turned;
  turned << match;
  EXPECT_EQ(turned.str(), "StablePoseMatch{stable_pose=1, turned 0.5 rad}");
}

}  // namespace
}  // namespace palletlab::recog
