// Circle stereo (thesis §4.5) on exact and noisy ellipses of known 3-D circles seen by the default
// rig: the closed-form cone circles, both stereo methods on a tilted circle, the constraints.
#include "recog/circle_stereo.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "recog/stereo.h"
#include "scenes/circle_sheets.h"
#include "sim/printed_sheet.h"
#include "tests/recog/stereo_test_scene.h"
#include "tests/testing/eigen_matchers.h"

namespace palletlab::recog {
namespace {

using palletlab::testing::IsNear;
using testing::DefaultCameras;
using testing::LeftFromWorld;
using testing::NoisyEllipse;
using testing::ProjectCircle;
using testing::TiltedCircleOnPallet;
using testing::TrueCircle;

// A 15 mm circle 40 mm above the pallet, tilted 35° from horizontal about a skew axis.
TrueCircle TiltedCircle() { return TiltedCircleOnPallet({30, -20, 40}, 0.61, {1, 0.5, 0}, 15.0); }

double NormalAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized()))));
}

TEST(CirclesOfCone, OneCandidateIsTheTrueCircle) {
  const StereoCameras cameras = DefaultCameras();
  const TrueCircle truth = TiltedCircle();
  const Ellipse2d ellipse =
      ProjectCircle(cameras, StereoSide::kLeft, truth.centre, truth.normal, truth.radius);
  const auto circles = CirclesOfCone(cameras.rig.left.intrinsics, ellipse);
  ASSERT_TRUE(circles.has_value());
  double best = 1e9;
  const ConeCircle* match = nullptr;
  for (const ConeCircle& c : *circles) {
    if (NormalAngle(c.normal, truth.normal) < best) {
      best = NormalAngle(c.normal, truth.normal);
      match = &c;
    }
  }
  EXPECT_LT(best, 1e-9);
  EXPECT_THAT(match->centre_direction, IsNear(truth.centre.normalized(), 1e-9));
  EXPECT_NEAR(match->distance_per_radius, truth.centre.norm() / truth.radius, 1e-7);
  // The normal points towards the camera.
  EXPECT_LT(match->normal.dot(truth.centre), 0.0);
  // The other candidate is a different plane (the circle is tilted well away from face-on).
  EXPECT_GT(NormalAngle((*circles)[0].normal, (*circles)[1].normal), 0.2);
}

class BothMethods : public ::testing::TestWithParam<CircleStereoMethod> {};

TEST_P(BothMethods, ExactEllipsesGiveTheTiltedCircle) {
  const StereoCameras cameras = DefaultCameras();
  const TrueCircle truth = TiltedCircle();
  const Ellipse2d l =
      ProjectCircle(cameras, StereoSide::kLeft, truth.centre, truth.normal, truth.radius);
  const Ellipse2d r =
      ProjectCircle(cameras, StereoSide::kRight, truth.centre, truth.normal, truth.radius);
  const auto circle =
      ReconstructCirclePair(CircleStereoOptions{.method = GetParam()}, {}, cameras, l, r);
  ASSERT_TRUE(circle.has_value());
  EXPECT_THAT(circle->circle.centre_mm, IsNear(truth.centre, 1e-6)) << circle->circle;
  EXPECT_NEAR(circle->circle.radius_mm, truth.radius, 1e-6);
  EXPECT_LT(NormalAngle(circle->circle.normal, truth.normal), 1e-8);
  EXPECT_LT(circle->fit_residual, 1e-8);
}

TEST_P(BothMethods, NoisyEllipsesWithinStatedBound) {
  // Ellipses refitted to 120 points with 0.2 px noise, as the detector fits edge pixels. The
  // bound: centre within 0.5 mm (3 % of the radius), radius within 0.3 mm (2 %), normal within
  // 1.5° (thesis Table 4-2/4-3: about 1–2 % and 1°), over five seeds.
  const StereoCameras cameras = DefaultCameras();
  const TrueCircle truth = TiltedCircle();
  const Ellipse2d l_exact =
      ProjectCircle(cameras, StereoSide::kLeft, truth.centre, truth.normal, truth.radius);
  const Ellipse2d r_exact =
      ProjectCircle(cameras, StereoSide::kRight, truth.centre, truth.normal, truth.radius);
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Ellipse2d l = NoisyEllipse(l_exact, 0.2, 120, seed);
    const Ellipse2d r = NoisyEllipse(r_exact, 0.2, 120, 100 + seed);
    const auto circle =
        ReconstructCirclePair(CircleStereoOptions{.method = GetParam()}, {}, cameras, l, r);
    ASSERT_TRUE(circle.has_value()) << "seed " << seed;
    EXPECT_LT((circle->circle.centre_mm - truth.centre).norm(), 0.5) << "seed " << seed;
    EXPECT_NEAR(circle->circle.radius_mm, truth.radius, 0.3) << "seed " << seed;
    EXPECT_LT(NormalAngle(circle->circle.normal, truth.normal), 1.5 * M_PI / 180)
        << "seed " << seed;
  }
}

TEST_P(BothMethods, ConstraintsRejectUnrelatedEllipses) {
  const StereoCameras cameras = DefaultCameras();
  const TrueCircle truth = TiltedCircle();
  const Ellipse2d l =
      ProjectCircle(cameras, StereoSide::kLeft, truth.centre, truth.normal, truth.radius);
  const Ellipse2d r =
      ProjectCircle(cameras, StereoSide::kRight, truth.centre, truth.normal, truth.radius);
  const CircleStereoOptions options{.method = GetParam()};
  // Off the epipolar line: the same circle 20 mm further along the image's vertical.
  const Eigen::Vector3d down = Eigen::Vector3d::UnitY();
  const Ellipse2d off = ProjectCircle(
      cameras, StereoSide::kRight, truth.centre + 20.0 * down, truth.normal, truth.radius);
  EXPECT_FALSE(ReconstructCirclePair(options, {}, cameras, l, off).has_value());
  // A much larger circle at the same centre fails the similarity constraint.
  const Ellipse2d large =
      ProjectCircle(cameras, StereoSide::kRight, truth.centre, truth.normal, 2.0 * truth.radius);
  EXPECT_FALSE(ReconstructCirclePair(options, {}, cameras, l, large).has_value());
  // Outside the region of interest.
  EXPECT_FALSE(ReconstructCirclePair(options, RegionOfInterest{.max_depth_mm = 500}, cameras, l, r)
                   .has_value());
}

TEST_P(BothMethods, EveryPairThenUniqueness) {
  const StereoCameras cameras = DefaultCameras();
  const Eigen::Isometry3d left_from_world = LeftFromWorld();
  const Eigen::Vector3d up = left_from_world.linear() * Eigen::Vector3d::UnitZ();
  // Three horizontal circles on the pallet at different places and sizes.
  const std::vector<TrueCircle> truths = {
      {left_from_world * Eigen::Vector3d(-60, 0, 20), up, 12.0},
      {left_from_world * Eigen::Vector3d(50, 40, 35), up, 20.0},
      {left_from_world * Eigen::Vector3d(10, -70, 10), up, 8.0}};
  std::vector<Ellipse2d> left, right;
  for (const TrueCircle& t : truths) {
    left.push_back(ProjectCircle(cameras, StereoSide::kLeft, t.centre, t.normal, t.radius));
  }
  for (auto it = truths.rbegin(); it != truths.rend(); ++it) {
    right.push_back(ProjectCircle(cameras, StereoSide::kRight, it->centre, it->normal, it->radius));
  }
  const std::vector<ObservedCircle> circles =
      ReconstructCircles(CircleStereoOptions{.method = GetParam()}, {}, cameras, left, right);
  ASSERT_EQ(circles.size(), truths.size());
  for (const ObservedCircle& c : circles) {
    EXPECT_EQ(c.right_ellipse, 2 - c.left_ellipse);
    EXPECT_THAT(c.circle.centre_mm, IsNear(truths[c.left_ellipse].centre, 1e-6));
    EXPECT_NEAR(c.circle.radius_mm, truths[c.left_ellipse].radius, 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(CircleStereo,
                         BothMethods,
                         ::testing::Values(CircleStereoMethod::kThesis,
                                           CircleStereoMethod::kClosedForm),
                         [](const auto& param_info) {
                           return param_info.param == CircleStereoMethod::kThesis ? "Thesis"
                                                                                  : "ClosedForm";
                         });

TEST(CircleStereo, OptionsAreChecked) {
  EXPECT_THROW(CircleStereoOptions{.section_points = 4}.Check(), std::invalid_argument);
  EXPECT_THROW(CircleStereoOptions{.window_points = 2}.Check(), std::invalid_argument);
  EXPECT_THROW(CircleStereoOptions{.plane_thickness_mm = 0}.Check(), std::invalid_argument);
  EXPECT_THROW(CircleStereoOptions{.min_section_coverage = 1.5}.Check(), std::invalid_argument);
  EXPECT_NO_THROW(CircleStereoOptions{}.Check());
}

}  // namespace
}  // namespace palletlab::recog

namespace palletlab::recog {
namespace {

// A pair the 2-D stage detected on the circle-sheet experiment (placement 7, a 24.75 mm disk;
// conics in undistorted pixels, copied from a run). The slab of the other interpretation holds
// a short arc whose circle fit has a smaller ε than the true plane's (0.0019 against 0.0059):
// ranked by ε alone the thesis method returned a circle 28° off. The coverage rule keeps it.
TEST(ThesisCircle, ShortArcOfTheOtherInterpretationDoesNotWin) {
  const scenes::CircleSheetFrame frame = scenes::CircleSheetFrames()[7];
  const StereoCameras cameras = StereoCamerasFromRig(frame.scene.rig);
  const auto ellipse = [](const Eigen::Matrix<double, 6, 1>& conic) {
    const std::optional<Ellipse2d> e = EllipseFromConic(conic);
    EXPECT_TRUE(e.has_value());
    return e.value_or(Ellipse2d{});
  };
  Eigen::Matrix<double, 6, 1> left_conic, right_conic;
  left_conic << 7.6946530364523856e-06, -3.3035201259958507e-07, 1.0262487256598145e-05,
      -0.0032140430533977144, -0.0051750778284695752, 0.99998144399387956;
  right_conic << 7.1130105625149074e-06, 1.2342730342617963e-06, 9.3182925281180359e-06,
      -0.0033734067070901957, -0.0050283061665484458, 0.9999816678946345;
  const StereoOptions stereo = PalletStereoOptions(frame.scene.rig);
  const auto circle =
      ReconstructCirclePair(CircleStereoOptions{.method = CircleStereoMethod::kThesis},
                            stereo.region,
                            cameras,
                            ellipse(left_conic),
                            ellipse(right_conic));
  ASSERT_TRUE(circle.has_value());
  // The printed disk nearest the reconstruction, in the left camera frame.
  const Eigen::Isometry3d left_from_world = frame.scene.rig.left.world_from_cam.inverse();
  double nearest = 1e9;
  cad::Circle3d truth;
  for (const cad::Circle3d& disk : sim::PrintedCirclesInWorld(frame.scene.printed_sheets[0])) {
    const Eigen::Vector3d centre = left_from_world * disk.centre_mm;
    if ((centre - circle->circle.centre_mm).norm() < nearest) {
      nearest = (centre - circle->circle.centre_mm).norm();
      truth = disk;
      truth.centre_mm = centre;
      truth.normal = left_from_world.linear() * disk.normal;
    }
  }
  EXPECT_NEAR(truth.radius_mm, 24.75, 1e-9);
  EXPECT_LT(nearest, 0.01 * truth.radius_mm) << circle->circle;
  EXPECT_LT(NormalAngle(circle->circle.normal, truth.normal), 1.0 * M_PI / 180) << circle->circle;
}

}  // namespace
}  // namespace palletlab::recog
