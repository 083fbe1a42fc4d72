// ReconstructWireframe: the 2-D primitives of a pair (two edges meeting in a corner, a circle)
// → the observed wireframe in the left camera frame, and its checks of the options.
#include "recog/stereo.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/recog/stereo_test_scene.h"
#include "tests/testing/eigen_matchers.h"

namespace palletlab::recog {
namespace {

using palletlab::testing::IsNear;
using testing::DefaultCameras;
using testing::LeftFromWorld;
using testing::ProjectCircle;
using testing::ProjectSegment;

ImagePrimitives CornerAndCircle(const StereoCameras& cameras, StereoSide side) {
  const Eigen::Isometry3d left_from_world = LeftFromWorld();
  const Eigen::Vector3d corner = left_from_world * Eigen::Vector3d(-40, -30, 25);
  const Eigen::Vector3d a = left_from_world * Eigen::Vector3d(-40, 30, 25);    // along world y
  const Eigen::Vector3d b = left_from_world * Eigen::Vector3d(-40, -30, 0);    // down
  const Eigen::Vector3d face = left_from_world * Eigen::Vector3d(-30, 0, 12);  // bright side
  ImagePrimitives primitives;
  primitives.lines.segments.push_back(ProjectSegment(cameras, side, corner, a, face));
  primitives.lines.segments.push_back(ProjectSegment(cameras, side, corner, b, face));
  Junction2d junction;
  junction.position_px = primitives.lines.segments[0].start_px;
  junction.ends = {{0, 0}, {1, 0}};
  primitives.lines.junctions.push_back(junction);
  primitives.ellipses.push_back(ProjectCircle(cameras,
                                              side,
                                              left_from_world * Eigen::Vector3d(50, 20, 30),
                                              left_from_world.linear() * Eigen::Vector3d::UnitZ(),
                                              12.0));
  return primitives;
}

TEST(ReconstructWireframe, CornerAndCircleInTheLeftCameraFrame) {
  const StereoCameras cameras = DefaultCameras();
  const ObservedWireframe wireframe =
      ReconstructWireframe({},
                           cameras,
                           CornerAndCircle(cameras, StereoSide::kLeft),
                           CornerAndCircle(cameras, StereoSide::kRight));
  ASSERT_EQ(wireframe.edges.size(), 2u) << wireframe;
  ASSERT_EQ(wireframe.vertices_mm.size(), 3u) << wireframe;  // the corner is shared
  EXPECT_EQ(wireframe.edges[0].start, wireframe.edges[1].start);
  EXPECT_THAT(wireframe.vertices_mm[wireframe.edges[0].start],
              IsNear(Eigen::Vector3d(LeftFromWorld() * Eigen::Vector3d(-40, -30, 25)), 1e-6));
  ASSERT_EQ(wireframe.circles.size(), 1u);
  EXPECT_THAT(wireframe.circles[0].circle.centre_mm,
              IsNear(Eigen::Vector3d(LeftFromWorld() * Eigen::Vector3d(50, 20, 30)), 1e-6));
  EXPECT_NEAR(wireframe.circles[0].circle.radius_mm, 12.0, 1e-6);
  EXPECT_EQ(wireframe.circles[0].left_ellipse, 0);
  EXPECT_EQ(wireframe.circles[0].right_ellipse, 0);
}

TEST(ReconstructWireframe, TimesAndOptionChecks) {
  const StereoCameras cameras = DefaultCameras();
  const StereoResult result = ReconstructStereo({},
                                                cameras,
                                                CornerAndCircle(cameras, StereoSide::kLeft),
                                                CornerAndCircle(cameras, StereoSide::kRight));
  EXPECT_GE(result.times.TotalSeconds(), 0.0);
  EXPECT_EQ(result.lines.lines.size(), result.wireframe.edges.size());
  StereoOptions bad;
  bad.circles.window_points = 1;
  EXPECT_THROW(ReconstructWireframe(bad, cameras, {}, {}), std::invalid_argument);
}

TEST(RecognitionStereoOptions, KeepsTheShortLinesTheAccuracyDefaultsDrop) {
  // A free 4 mm edge across the baseline (about 7 px): too short for the accuracy defaults, kept
  // for the matcher.
  const StereoCameras cameras = DefaultCameras();
  const Eigen::Isometry3d left_from_world = LeftFromWorld();
  const Eigen::Vector3d a = left_from_world * Eigen::Vector3d(-40, -30, 25);
  const Eigen::Vector3d b = left_from_world * Eigen::Vector3d(-40, -26, 25);
  const Eigen::Vector3d face = left_from_world * Eigen::Vector3d(-30, -28, 25);
  const auto short_edge = [&](StereoSide side) {
    ImagePrimitives primitives;
    primitives.lines.segments.push_back(ProjectSegment(cameras, side, a, b, face));
    return primitives;
  };
  const ImagePrimitives left = short_edge(StereoSide::kLeft);
  const ImagePrimitives right = short_edge(StereoSide::kRight);
  ASSERT_LT((left.lines.segments[0].end_px - left.lines.segments[0].start_px).norm(), 15.0);
  const StereoOptions accuracy = PalletStereoOptions(scenes::DefaultRig());
  const StereoOptions recognition = RecognitionStereoOptions(scenes::DefaultRig());
  EXPECT_TRUE(ReconstructWireframe(accuracy, cameras, left, right).edges.empty());
  StereoOptions long_enough = accuracy;
  long_enough.lines.min_length_px = 5.0;
  EXPECT_EQ(ReconstructWireframe(long_enough, cameras, left, right).edges.size(), 1u);
  const ObservedWireframe kept = ReconstructWireframe(recognition, cameras, left, right);
  ASSERT_EQ(kept.edges.size(), 1u) << kept;
  EXPECT_FALSE(recognition.lines.near_epipolar_needs_corners);
  EXPECT_TRUE(recognition.region.use_box);
  EXPECT_EQ(recognition.lines.uniqueness, LineStereoOptions::Uniqueness::kAssignment);
  EXPECT_EQ(accuracy.lines.uniqueness, LineStereoOptions::Uniqueness::kMutualBest);
}

}  // namespace
}  // namespace palletlab::recog
