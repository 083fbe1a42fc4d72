// Issue 5's chessboard calibration test: the renderer draws a chessboard in 15 poses in front of a
// default-rig camera with lens distortion; OpenCV finds the corners and calibrates, and must
// recover the simulator's K and distortion. This checks the renderer's camera model (pixel
// convention, distortion applied per ray) against OpenCV's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "scenes/default_rig.h"
#include "sim/calibration_targets.h"
#include "sim/renderer.h"

namespace palletlab::sim {
namespace {

TEST(ChessboardCalibration, RecoversIntrinsicsAndDistortionOfTheRenderedCamera) {
  scenes::PinholeCamera camera = scenes::DefaultRig().left;
  camera.distortion.k1 = -0.1;
  camera.distortion.k2 = 0.05;
  const ChessboardOptions board;
  const std::vector<Eigen::Isometry3d> poses =
      RandomChessboardPoses({camera}, board, ChessboardPoseOptions{}, 15, 7);
  scenes::RenderSettings render;
  render.samples_per_pixel = 4;
  render.max_depth = 1;
  scenes::Sensor sensor;  // shot and read noise on
  // A slightly soft lens: at 4 spp the sharp edges carry enough anti-aliasing noise to move
  // cornerSubPix by up to 0.4 px (rms 0.15 px; 0.07 px at 16 spp); a 0.8 px defocus helps a little.
  sensor.defocus_blur_px = 0.8;

  const std::vector<Eigen::Vector3d> corners_in_board = ChessboardCornersInBoard(board);
  std::vector<cv::Point3f> object;
  for (const Eigen::Vector3d& p : corners_in_board) object.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  double max_corner_error_px = 0.0;
  for (size_t v = 0; v < poses.size(); ++v) {
    render.seed = 100 + v;
    const RenderedImage image =
        Renderer(ChessboardRenderInput(board, poses[v], 1.0, sensor, render)).Render(camera, 0);
    const cv::Mat grey(
        image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
    std::vector<cv::Point2f> corners;
    ASSERT_TRUE(
        cv::findChessboardCorners(grey,
                                  cv::Size(board.inner_corners_x, board.inner_corners_y),
                                  corners,
                                  cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
        << "view " << v;
    cv::cornerSubPix(grey,
                     corners,
                     cv::Size(5, 5),
                     cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
    // The corner order may start at either end of the (centrally symmetric) grid; a 180° turn
    // of the board is as good an object-point assignment, so keep OpenCV's order, but measure the
    // detection error against the nearer of the two orders.
    double forward = 0.0, backward = 0.0;
    for (size_t c = 0; c < corners.size(); ++c) {
      const Eigen::Vector2d d(corners[c].x, corners[c].y);
      forward =
          std::max(forward, (*scenes::Project(camera, poses[v] * corners_in_board[c]) - d).norm());
      backward = std::max(
          backward,
          (*scenes::Project(camera, poses[v] * corners_in_board[corners.size() - 1 - c]) - d)
              .norm());
    }
    max_corner_error_px = std::max(max_corner_error_px, std::min(forward, backward));
    object_points.push_back(object);
    image_points.push_back(corners);
  }
  // Detected corners against the projections of the true corners.
  EXPECT_LT(max_corner_error_px, 0.45);  // measured 0.33 px; rms about 0.13 px

  cv::Mat K, D;
  std::vector<cv::Mat> rvecs, tvecs;
  const double rms = cv::calibrateCamera(
      object_points,
      image_points,
      cv::Size(camera.width_px, camera.height_px),
      K,
      D,
      rvecs,
      tvecs,
      // The lens has no tangential term; estimating it (truth 0) moves cx by ~2 px.
      cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST);
  EXPECT_LT(rms, 0.2);  // measured 0.13 px
  const scenes::Intrinsics& truth = camera.intrinsics;
  EXPECT_NEAR(K.at<double>(0, 0), truth.fx, 0.005 * truth.fx);
  EXPECT_NEAR(K.at<double>(1, 1), truth.fy, 0.005 * truth.fy);
  EXPECT_NEAR(K.at<double>(0, 2), truth.cx, 0.005 * truth.cx);
  EXPECT_NEAR(K.at<double>(1, 2), truth.cy, 0.005 * truth.cy);
  EXPECT_NEAR(D.at<double>(0), camera.distortion.k1, 0.015);  // k1; measured −0.109
  // k1 and k2 trade off against each other at the radii the image covers (normalised r <= 0.32:
  // k2 r⁴ is tiny), so k2 alone is weakly determined (0.12–0.16 measured for 0.05); what must be
  // recovered is the distortion itself: the radial displacement at every radius up to the image
  // corner within 0.2 px.
  const double corner_radius =
      std::hypot(std::max(truth.cx, camera.width_px - 1 - truth.cx) / truth.fx,
                 std::max(truth.cy, camera.height_px - 1 - truth.cy) / truth.fy);
  for (double r = 0.05; r <= corner_radius + 1e-9; r += 0.05 * corner_radius) {
    const auto displacement_px = [&](double k1, double k2) {
      return truth.fx * r * (k1 * r * r + k2 * r * r * r * r);
    };
    EXPECT_NEAR(displacement_px(D.at<double>(0), D.at<double>(1)),
                displacement_px(camera.distortion.k1, camera.distortion.k2),
                0.2)
        << "normalised radius " << r;
  }
  std::cerr << "chessboard calibration: rms " << rms << " px, K\n"
            << K << "\nD " << D << "\nmax corner error " << max_corner_error_px << " px\n";
}

}  // namespace
}  // namespace palletlab::sim
