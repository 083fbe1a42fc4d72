#include "recog/dlt_calibration.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <stdexcept>
#include <vector>

#include "scenes/default_rig.h"
#include "tests/testing/eigen_matchers.h"

namespace palletlab::recog {
namespace {

using ::testing::HasSubstr;
using testing::IsNear;

// The 3 × 3 × 3 cube of thesis §4.6, 160 mm side, above the pallet centre.
std::vector<Eigen::Vector3d> Cube() {
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) points.emplace_back(-80 + 80 * i, -80 + 80 * j, 80 * k);
  return points;
}

std::vector<Eigen::Vector2d> Project(const scenes::PinholeCamera& camera,
                                     const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector3d& p : points) pixels.push_back(*scenes::Project(camera, p));
  return pixels;
}

TEST(CalibrateDlt, ExactCorrespondencesGiveTheTrueMatrixUpToScale) {
  const scenes::StereoRig rig = scenes::DefaultRig();
  for (const scenes::PinholeCamera* camera : {&rig.left, &rig.right}) {
    const std::vector<Eigen::Vector3d> points = Cube();
    const CameraCalibrationResult result = CalibrateDlt(points, Project(*camera, points));
    EXPECT_LT(ProjectionMatrixDistance(result.P, scenes::ProjectionMatrix(*camera)), 1e-9)
        << result;
    EXPECT_LT(result.mean_reprojection_px, 1e-9);
    EXPECT_NEAR(result.P.norm(), 1.0, 1e-12);
    // In front of the camera: positive depth.
    EXPECT_GT((result.P * Eigen::Vector4d(0, 0, 0, 1)).z(), 0.0);
  }
}

TEST(CalibrateDlt, SixGeneralPointsSuffice) {
  const scenes::PinholeCamera camera = scenes::DefaultRig().left;
  const std::vector<Eigen::Vector3d> points = {
      {-80, -80, 0}, {80, -70, 10}, {70, 80, 0}, {-60, 75, 30}, {0, 0, 160}, {40, -30, 90}};
  const CameraCalibrationResult result = CalibrateDlt(points, Project(camera, points));
  EXPECT_LT(ProjectionMatrixDistance(result.P, scenes::ProjectionMatrix(camera)), 1e-8);
}

TEST(CalibrateDlt, NoisyPixelsStayWithinTheStatedBoundAndRefinementDoesNotHurt) {
  const scenes::PinholeCamera camera = scenes::DefaultRig().left;
  const std::vector<Eigen::Vector3d> points = Cube();
  std::vector<Eigen::Vector2d> pixels = Project(camera, points);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);  // px
  for (Eigen::Vector2d& p : pixels) p += Eigen::Vector2d(noise(rng), noise(rng));
  const CameraCalibrationResult dlt = CalibrateDlt(points, pixels);
  const CameraCalibrationResult refined = RefineCalibration(dlt.P, points, pixels);
  // Residuals of a 11-parameter fit to 54 coordinates with σ = 0.1 px: mean distance about
  // σ √(π/2) √(1 − 11/54) ≈ 0.11 px.
  EXPECT_LT(dlt.mean_reprojection_px, 0.16);
  EXPECT_GT(dlt.mean_reprojection_px, 0.05);
  EXPECT_LE(refined.rms_reprojection_px, dlt.rms_reprojection_px + 1e-12);
  EXPECT_GT(refined.iterations, 0);
  // The calibrated matrix predicts the true projections of new points within 0.25 px (2.5 σ; the
  // prediction error grows from about 0.06 px at the cube's centre towards its corners).
  const scenes::PinholeCamera& c = camera;
  for (const Eigen::Vector3d& q :
       {Eigen::Vector3d(10, 20, 30), Eigen::Vector3d(-70, 60, 140), Eigen::Vector3d(75, -75, 5)}) {
    for (const CameraCalibrationResult* r : {&dlt, &refined}) {
      EXPECT_LT((ProjectWithMatrix(r->P, q) - *scenes::Project(c, q)).norm(), 0.25);
    }
  }
}

TEST(RefineCalibration, ConvergesFromAPerturbedMatrix) {
  const scenes::PinholeCamera camera = scenes::DefaultRig().right;
  const std::vector<Eigen::Vector3d> points = Cube();
  const std::vector<Eigen::Vector2d> pixels = Project(camera, points);
  ProjectionMatrix start = scenes::ProjectionMatrix(camera);
  start /= start.norm();
  start(0, 3) *= 1.001;
  start(2, 0) += 1e-5;
  const CameraCalibrationResult refined =
      RefineCalibration(start, points, pixels, RefineOptions{.max_iterations = 50});
  EXPECT_LT(refined.mean_reprojection_px, 1e-6) << refined;
  EXPECT_LT(ProjectionMatrixDistance(refined.P, scenes::ProjectionMatrix(camera)), 1e-8);
}

TEST(CalibrateDlt, DegenerateInputIsAnInvalidArgument) {
  const scenes::PinholeCamera camera = scenes::DefaultRig().left;
  std::vector<Eigen::Vector3d> plane;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) plane.emplace_back(-60 + 40 * i, -60 + 40 * j, 25);
  try {
    CalibrateDlt(plane, Project(camera, plane));
    FAIL() << "coplanar points accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("coplanar"));
  }
  const std::vector<Eigen::Vector3d> cube8 = Cube();
  const std::vector<Eigen::Vector3d> five(cube8.begin(), cube8.begin() + 5);
  try {
    CalibrateDlt(five, Project(camera, five));
    FAIL() << "five points accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("at least 6"));
  }
  const std::vector<Eigen::Vector3d> cube = Cube();
  std::vector<Eigen::Vector2d> short_pixels = Project(camera, cube);
  short_pixels.pop_back();
  EXPECT_THROW(CalibrateDlt(cube, short_pixels), std::invalid_argument);
  std::vector<Eigen::Vector2d> nan_pixels = Project(camera, cube);
  nan_pixels[3].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(CalibrateDlt(cube, nan_pixels), std::invalid_argument);
  EXPECT_THROW(RefineCalibration(ProjectionMatrix::Identity(),
                                 plane,
                                 Project(camera, plane),
                                 RefineOptions{.max_iterations = -1}),
               std::invalid_argument);
}

TEST(TriangulateLinear, RecoversPointsAndAgreesWithOpenCv) {
  const scenes::StereoRig rig = scenes::DefaultRig();
  const ProjectionMatrix Pl = scenes::ProjectionMatrix(rig.left);
  const ProjectionMatrix Pr = scenes::ProjectionMatrix(rig.right);
  cv::Mat cv_pl(3, 4, CV_64F), cv_pr(3, 4, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      cv_pl.at<double>(r, c) = Pl(r, c);
      cv_pr.at<double>(r, c) = Pr(r, c);
    }
  for (const Eigen::Vector3d& X : Cube()) {
    const Eigen::Vector2d ul = ProjectWithMatrix(Pl, X);
    const Eigen::Vector2d ur = ProjectWithMatrix(Pr, X);
    EXPECT_THAT(TriangulateLinear(Pl, Pr, ul, ur), IsNear(X, 1e-8));
    // With a disparity error the point is off the rays' intersection; the same linear method as
    // cv::triangulatePoints gives the same point.
    const Eigen::Vector2d ur_off = ur + Eigen::Vector2d(0.3, -0.2);
    cv::Mat hom;
    cv::triangulatePoints(cv_pl,
                          cv_pr,
                          cv::Mat(cv::Point2d(ul.x(), ul.y())),
                          cv::Mat(cv::Point2d(ur_off.x(), ur_off.y())),
                          hom);
    const Eigen::Vector3d cv_point(hom.at<double>(0) / hom.at<double>(3),
                                   hom.at<double>(1) / hom.at<double>(3),
                                   hom.at<double>(2) / hom.at<double>(3));
    EXPECT_THAT(TriangulateLinear(Pl, Pr, ul, ur_off), IsNear(cv_point, 1e-6));
  }
}

TEST(DecomposeProjectionMatrix, RecoversIntrinsicsAndPose) {
  const scenes::PinholeCamera camera = scenes::DefaultRig().right;
  const DecomposedCamera d = DecomposeProjectionMatrix(-3.0 * scenes::ProjectionMatrix(camera));
  EXPECT_NEAR(d.intrinsics.fx, camera.intrinsics.fx, 1e-6);
  EXPECT_NEAR(d.intrinsics.fy, camera.intrinsics.fy, 1e-6);
  EXPECT_NEAR(d.intrinsics.cx, camera.intrinsics.cx, 1e-6);
  EXPECT_NEAR(d.intrinsics.cy, camera.intrinsics.cy, 1e-6);
  EXPECT_NEAR(d.skew, 0.0, 1e-9);
  EXPECT_THAT(d.world_from_cam.matrix(), IsNear(camera.world_from_cam.matrix(), 1e-8));
  EXPECT_THROW(DecomposeProjectionMatrix(ProjectionMatrix::Zero()), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::recog
