// Calibration targets the simulator renders (thesis §4.6; DESIGN §4.2 "point/LED lights
// (calibration, §4.6)"): the thesis's LED held by the robot at known positions, rendered as an
// emitting sphere with all other lights off, and a chessboard (the modern peer, cv::calibrateCamera
// and cv::stereoCalibrate). Per LED position only a small window of the image around the LED is
// rendered: the window is itself a pinhole camera (the principal point shifted by the window's
// origin; the lens model acts on normalised coordinates, so the window sees exactly the rays of
// those pixels of the full camera), so the renderer needs no region-of-interest option.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <ostream>
#include <vector>

#include "cad/triangle_mesh.h"
#include "scenes/pinhole_camera.h"
#include "scenes/scene.h"
#include "sim/renderer.h"

namespace palletlab::sim {

// A flat chessboard: (inner_corners_x + 1) × (inner_corners_y + 1) squares, the square at the
// board's first corner black, on a white slab with a white border. Board frame: origin at the
// first inner corner, x along the rows of corners, y along the columns, z into the board (away
// from a viewer who sees the printed face), so inner corner (i, j) is (i·s, j·s, 0) as the object
// points of cv::calibrateCamera.
struct ChessboardOptions {
  int inner_corners_x = 9;     // corners per row (cv::Size width of findChessboardCorners)
  int inner_corners_y = 6;     // corners per column (cv::Size height)
  double square_mm = 20.0;     // side of a square
  double border_mm = 20.0;     // white margin around the squares
  double thickness_mm = 3.0;   // of the white slab behind the face
  double relief_mm = 0.02;     // the black squares stand this far in front of the white face
  double white_albedo = 0.8;   // diffuse reflectance of the white slab
  double black_albedo = 0.04;  // diffuse reflectance of the black squares
  void Check() const;          // throws std::invalid_argument naming the field
};

// The board's inner corners in the board frame (z = 0, the face of the black squares), row by row
// (x fastest), the order cv::findChessboardCorners reports for an unflipped board.
std::vector<Eigen::Vector3d> ChessboardCornersInBoard(const ChessboardOptions& options);

// Render input of the board at `world_from_board`, lit by a uniform environment of radiance
// `ambient_radiance` and nothing else (so the face is evenly lit and the background is bright).
RenderInput ChessboardRenderInput(const ChessboardOptions& options,
                                  const Eigen::Isometry3d& world_from_board,
                                  double ambient_radiance,
                                  const scenes::Sensor& sensor,
                                  const scenes::RenderSettings& render);

struct ChessboardPoseOptions {
  double min_distance_mm = 450.0;  // board centre along the optical axis of the first camera
  double max_distance_mm = 750.0;
  double max_tilt_deg = 40.0;  // rotation of the board about its x and y axes, each
  double max_roll_deg = 30.0;  // rotation about the board normal
  double margin_px = 12.0;     // every inner corner at least this far inside every camera
  int max_attempts = 100000;   // random draws before giving up
  void Check() const;          // throws std::invalid_argument naming the field
};

// `count` random board poses (world_from_board), facing the first camera and with every inner
// corner at least margin_px inside each of `cameras`. Deterministic in `seed`. Throws
// std::runtime_error when max_attempts draws do not give `count` poses.
std::vector<Eigen::Isometry3d> RandomChessboardPoses(
    const std::vector<scenes::PinholeCamera>& cameras,
    const ChessboardOptions& board,
    const ChessboardPoseOptions& options,
    int count,
    std::uint64_t seed);

// The calibration LED (thesis §4.6, Fig. 4-24): an emitting sphere, all other lights off.
struct LedOptions {
  double radius_mm = 1.5;  // of the emitting sphere
  double radiance = 0.8;   // emitted radiance (1 saturates at the default exposure)
  int window_px = 32;      // side of the square window rendered around the LED's projection
  int samples_per_pixel = 16;
  void Check() const;  // throws std::invalid_argument naming the field
};

// The window camera: the pixels [x0, x0 + width) × [y0, y0 + height) of `camera` as a camera of
// their own (principal point shifted by (x0, y0), same lens and pose). Pixel (u, v) of the window
// is pixel (u + x0, v + y0) of `camera`.
scenes::PinholeCamera WindowCamera(
    const scenes::PinholeCamera& camera, int x0, int y0, int width, int height);

struct LedWindow {
  int x0 = 0;  // origin of the window in the full image, pixels
  int y0 = 0;
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // 8-bit grey after the sensor, width × height, row-major
};

// Renders the window of `camera` (window_px square, clipped to the image) centred on the LED's
// projection at `led_in_world` with the real renderer and sensor. `seed` and `camera_index` key
// the random streams (give every LED position its own seed). Nothing when the LED projects
// outside the image or lies behind the camera.
std::optional<LedWindow> RenderLedWindow(const scenes::PinholeCamera& camera,
                                         const Eigen::Vector3d& led_in_world,
                                         const LedOptions& options,
                                         const scenes::Sensor& sensor,
                                         std::uint64_t seed,
                                         int camera_index);

// The n × n × n grid of LED positions on a cube of side `side_mm` centred at `centre_in_world`
// (thesis §4.6: "points on a cube, typically a 3x3x3 cube"), x fastest. n ≥ 2.
std::vector<Eigen::Vector3d> CubeGrid(int n,
                                      const Eigen::Vector3d& centre_in_world,
                                      double side_mm);

// `count` points uniform in that cube (the thesis's 50 evaluation points); deterministic in seed.
std::vector<Eigen::Vector3d> RandomPointsInCube(int count,
                                                const Eigen::Vector3d& centre_in_world,
                                                double side_mm,
                                                std::uint64_t seed);

// Each point moved by an isotropic Gaussian error of σ = sigma_mm per axis (the robot's
// repeatability, thesis §4.6.1: 0.1 mm); deterministic in seed.
std::vector<Eigen::Vector3d> WithPositioningError(const std::vector<Eigen::Vector3d>& points,
                                                  double sigma_mm,
                                                  std::uint64_t seed);

std::ostream& operator<<(std::ostream& os, const ChessboardOptions& options);
std::ostream& operator<<(std::ostream& os, const LedOptions& options);

}  // namespace palletlab::sim
