#include "sim/calibration_targets.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "scenes/default_rig.h"
#include "tests/testing/eigen_matchers.h"

namespace palletlab::sim {
namespace {

using testing::IsNear;

TEST(WindowCamera, SeesTheSamePixelsAsTheFullCameraShifted) {
  scenes::PinholeCamera camera = scenes::DefaultRig().left;
  camera.distortion.k1 = -0.1;
  camera.distortion.k2 = 0.05;
  const scenes::PinholeCamera window = WindowCamera(camera, 300, 40, 64, 48);
  EXPECT_EQ(window.width_px, 64);
  EXPECT_EQ(window.height_px, 48);
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(10, 20, 30), Eigen::Vector3d(-100, 90, 0), Eigen::Vector3d(80, -60, 50)}) {
    EXPECT_THAT(
        *scenes::Project(window, p),
        IsNear(Eigen::Vector2d(*scenes::Project(camera, p) - Eigen::Vector2d(300, 40)), 1e-9));
  }
  EXPECT_THROW(WindowCamera(camera, 0, 0, 0, 10), std::invalid_argument);
}

TEST(RenderLedWindow, TheLedIsABrightSpotAtItsProjection) {
  const scenes::StereoRig rig = scenes::DefaultRig();
  const Eigen::Vector3d led(12.3, -45.6, 78.9);
  const LedOptions options;
  for (int c = 0; c < 2; ++c) {
    const scenes::PinholeCamera& camera = c == 0 ? rig.left : rig.right;
    const auto window = RenderLedWindow(camera, led, options, scenes::Sensor{}, 5, c);
    ASSERT_TRUE(window);
    EXPECT_EQ(window->width, options.window_px);
    EXPECT_EQ(window->pixels.size(), static_cast<size_t>(window->width * window->height));
    // Intensity-weighted centroid of the window against the projection of the LED's centre.
    double sum = 0, su = 0, sv = 0;
    int peak = 0;
    for (int v = 0; v < window->height; ++v)
      for (int u = 0; u < window->width; ++u) {
        const int g = window->pixels[v * window->width + u];
        peak = std::max(peak, g);
        sum += g;
        su += g * (u + window->x0);
        sv += g * (v + window->y0);
      }
    EXPECT_GT(peak, 150);  // radiance 0.8 → about 204 at the default exposure
    EXPECT_LT(peak, 255);  // not saturated
    const Eigen::Vector2d projection = *scenes::Project(camera, led);
    EXPECT_THAT(Eigen::Vector2d(su / sum, sv / sum), IsNear(projection, 0.05));
  }
  // Behind the camera or off the image: nothing.
  EXPECT_FALSE(RenderLedWindow(rig.left, Eigen::Vector3d(0, -2000, 2000), options, {}, 1, 0));
}

TEST(CubeGrid, PointsOnTheCube) {
  const std::vector<Eigen::Vector3d> grid = CubeGrid(3, Eigen::Vector3d(0, -20, 70), 140);
  ASSERT_EQ(grid.size(), 27u);
  EXPECT_THAT(grid.front(), IsNear(Eigen::Vector3d(-70, -90, 0), 1e-12));
  EXPECT_THAT(grid.back(), IsNear(Eigen::Vector3d(70, 50, 140), 1e-12));
  EXPECT_THAT(grid[13], IsNear(Eigen::Vector3d(0, -20, 70), 1e-12));
  EXPECT_EQ(CubeGrid(5, Eigen::Vector3d::Zero(), 1).size(), 125u);
  EXPECT_THROW(CubeGrid(1, Eigen::Vector3d::Zero(), 1), std::invalid_argument);
}

TEST(RandomPoints, UniformInTheCubeAndGaussianErrorsOfTheGivenSigma) {
  const std::vector<Eigen::Vector3d> points =
      RandomPointsInCube(2000, Eigen::Vector3d(0, 0, 50), 100, 9);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) {
    EXPECT_LE((p - Eigen::Vector3d(0, 0, 50)).cwiseAbs().maxCoeff(), 50.0);
    mean += p / points.size();
  }
  // σ of a coordinate 100/√12 = 28.9 mm, of the mean 0.65 mm: 3 mm is 4.6 σ.
  EXPECT_THAT(mean, IsNear(Eigen::Vector3d(0, 0, 50), 3.0));
  EXPECT_EQ(points, RandomPointsInCube(2000, Eigen::Vector3d(0, 0, 50), 100, 9));  // seeded
  const std::vector<Eigen::Vector3d> moved = WithPositioningError(points, 0.1, 4);
  double sum2 = 0;
  for (size_t i = 0; i < points.size(); ++i) sum2 += (moved[i] - points[i]).squaredNorm();
  // s.d. per axis within 5 % of 0.1 mm (6000 samples: the estimate's s.d. is 0.9 %).
  EXPECT_NEAR(std::sqrt(sum2 / (3.0 * points.size())), 0.1, 0.005);
  EXPECT_EQ(WithPositioningError(points, 0.0, 4), points);
}

TEST(Chessboard, CornersPosesAndRenderedSquares) {
  const ChessboardOptions board;
  const std::vector<Eigen::Vector3d> corners = ChessboardCornersInBoard(board);
  ASSERT_EQ(corners.size(), 54u);
  EXPECT_THAT(corners[1], IsNear(Eigen::Vector3d(20, 0, 0), 1e-12));
  EXPECT_THAT(corners[9], IsNear(Eigen::Vector3d(0, 20, 0), 1e-12));
  const scenes::StereoRig rig = scenes::DefaultRig();
  const ChessboardPoseOptions pose_options;
  const auto poses = RandomChessboardPoses({rig.left, rig.right}, board, pose_options, 3, 2);
  ASSERT_EQ(poses.size(), 3u);
  for (const Eigen::Isometry3d& pose : poses) {
    for (const Eigen::Vector3d& c : corners) {
      for (const scenes::PinholeCamera* camera : {&rig.left, &rig.right}) {
        const Eigen::Vector2d pixel = *scenes::Project(*camera, pose * c);
        EXPECT_GE(pixel.minCoeff(), pose_options.margin_px - 0.5);
        EXPECT_LE(pixel.maxCoeff(), 511.5 - pose_options.margin_px);
      }
    }
  }
  // Render a 64 × 64 window around the board's first square (black) and its neighbour (white).
  scenes::RenderSettings render;
  render.samples_per_pixel = 1;
  render.max_depth = 1;
  const Renderer renderer(ChessboardRenderInput(board, poses[0], 1.0, scenes::Sensor{}, render));
  const auto pixel_of = [&](const Eigen::Vector3d& in_board) {
    return *scenes::Project(rig.left, poses[0] * in_board);
  };
  const Eigen::Vector2d black = pixel_of(Eigen::Vector3d(-10, -10, 0));  // centre of square (0, 0)
  const Eigen::Vector2d white = pixel_of(Eigen::Vector3d(10, -10, 0));   // square (1, 0)
  const int x0 = static_cast<int>(std::floor(std::min(black.x(), white.x()))) - 8;
  const int y0 = static_cast<int>(std::floor(std::min(black.y(), white.y()))) - 8;
  const RenderedImage image = renderer.Render(WindowCamera(rig.left, x0, y0, 64, 64), 0);
  const auto grey = [&](const Eigen::Vector2d& p) {
    return image.pixels[std::lround(p.y() - y0) * 64 + std::lround(p.x() - x0)];
  };
  EXPECT_LT(grey(black), 30);   // albedo 0.04 under radiance 1: about 10
  EXPECT_GT(grey(white), 170);  // albedo 0.8: about 204
  EXPECT_THROW(RandomChessboardPoses({rig.left}, board, {.max_attempts = 1}, 5, 1),
               std::runtime_error);
}

}  // namespace
}  // namespace palletlab::sim
