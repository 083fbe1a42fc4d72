#include "sim/calibration_targets.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cad/extrusion.h"
#include "sim/sampling.h"

namespace palletlab::sim {
namespace {

void Require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

// Uniform in [0, 1) from the hash of (seed, index): counter-based, so every draw is a pure
// function of its key (DESIGN §2 "Randomness"), unlike std::uniform_real_distribution, whose
// output is implementation-defined.
double Uniform(std::uint64_t seed, std::uint64_t index) {
  return static_cast<double>(HashKeys(seed, index) >> 11) * 0x1.0p-53;
}

// Standard normal by Box–Muller from two keyed uniforms.
double Gaussian(std::uint64_t seed, std::uint64_t index) {
  const double u1 = 1.0 - Uniform(seed, 2 * index);  // (0, 1]
  const double u2 = Uniform(seed, 2 * index + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// A box [x0, x1] × [y0, y1] × [z0, z1] as a closed mesh.
cad::TriangleMesh Box(double x0, double y0, double x1, double y1, double z0, double z1) {
  cad::ExtrusionOptions options;
  options.outer.polygon_mm = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  options.height_mm = z1 - z0;
  Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
  shift.translation().z() = z0;
  return cad::Transformed(cad::Extrude(options).mesh, shift);
}

scenes::Material Diffuse(double albedo) {
  scenes::Material material;
  material.model = scenes::MaterialModel::kDiffuse;
  material.albedo = Eigen::Vector3d::Constant(albedo);
  return material;
}

Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& axis, double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, axis).toRotationMatrix();
}

}  // namespace

void ChessboardOptions::Check() const {
  Require(inner_corners_x >= 2, "ChessboardOptions.inner_corners_x must be >= 2");
  Require(inner_corners_y >= 2, "ChessboardOptions.inner_corners_y must be >= 2");
  Require(square_mm > 0, "ChessboardOptions.square_mm must be > 0");
  Require(border_mm > 0, "ChessboardOptions.border_mm must be > 0");
  Require(thickness_mm > 0, "ChessboardOptions.thickness_mm must be > 0");
  Require(relief_mm > 0 && relief_mm < thickness_mm,
          "ChessboardOptions.relief_mm must be in (0, thickness_mm)");
  Require(white_albedo >= 0 && white_albedo <= 1,
          "ChessboardOptions.white_albedo must be in [0, 1]");
  Require(black_albedo >= 0 && black_albedo <= 1,
          "ChessboardOptions.black_albedo must be in [0, 1]");
}

std::vector<Eigen::Vector3d> ChessboardCornersInBoard(const ChessboardOptions& options) {
  options.Check();
  std::vector<Eigen::Vector3d> corners;
  for (int j = 0; j < options.inner_corners_y; ++j) {
    for (int i = 0; i < options.inner_corners_x; ++i) {
      corners.emplace_back(i * options.square_mm, j * options.square_mm, 0.0);
    }
  }
  return corners;
}

RenderInput ChessboardRenderInput(const ChessboardOptions& options,
                                  const Eigen::Isometry3d& world_from_board,
                                  double ambient_radiance,
                                  const scenes::Sensor& sensor,
                                  const scenes::RenderSettings& render) {
  options.Check();
  Require(ambient_radiance > 0, "ChessboardRenderInput: ambient_radiance must be > 0");
  const double s = options.square_mm;
  const int squares_x = options.inner_corners_x + 1;
  const int squares_y = options.inner_corners_y + 1;
  // Squares span [-s, squares_x · s - s] along x (the first inner corner is the origin).
  const double x_min = -s - options.border_mm;
  const double x_max = (squares_x - 1) * s + options.border_mm;
  const double y_min = -s - options.border_mm;
  const double y_max = (squares_y - 1) * s + options.border_mm;
  // The white face lies relief_mm behind the black squares' face (z = 0), so the two never
  // coincide (no z-fighting) and the corners lie exactly on z = 0.
  cad::TriangleMesh white =
      Box(x_min, y_min, x_max, y_max, options.relief_mm, options.relief_mm + options.thickness_mm);
  cad::TriangleMesh black;
  for (int j = 0; j < squares_y; ++j) {
    for (int i = 0; i < squares_x; ++i) {
      if ((i + j) % 2 != 0) continue;  // square (0, 0), at the first corner, is black
      cad::Append(Box((i - 1) * s, (j - 1) * s, i * s, j * s, 0.0, options.relief_mm), black);
    }
  }
  RenderInput input;
  input.meshes = {std::move(white), std::move(black)};
  input.objects = {{0, world_from_board, Diffuse(options.white_albedo), 1},
                   {1, world_from_board, Diffuse(options.black_albedo), 2}};
  scenes::Light ambient;
  ambient.type = scenes::LightType::kAmbient;
  ambient.radiance = Eigen::Vector3d::Constant(ambient_radiance);
  input.lights = {ambient};
  input.sensor = sensor;
  input.render = render;
  return input;
}

void ChessboardPoseOptions::Check() const {
  Require(min_distance_mm > 0 && max_distance_mm >= min_distance_mm,
          "ChessboardPoseOptions: need 0 < min_distance_mm <= max_distance_mm");
  Require(max_tilt_deg >= 0 && max_tilt_deg < 80, "ChessboardPoseOptions.max_tilt_deg in [0, 80)");
  Require(max_roll_deg >= 0 && max_roll_deg <= 180,
          "ChessboardPoseOptions.max_roll_deg in [0, 180]");
  Require(margin_px >= 0, "ChessboardPoseOptions.margin_px must be >= 0");
  Require(max_attempts >= 1, "ChessboardPoseOptions.max_attempts must be >= 1");
}

std::vector<Eigen::Isometry3d> RandomChessboardPoses(
    const std::vector<scenes::PinholeCamera>& cameras,
    const ChessboardOptions& board,
    const ChessboardPoseOptions& options,
    int count,
    std::uint64_t seed) {
  options.Check();
  Require(!cameras.empty(), "RandomChessboardPoses: no camera");
  Require(count >= 0, "RandomChessboardPoses: count must be >= 0");
  const std::vector<Eigen::Vector3d> corners = ChessboardCornersInBoard(board);
  const Eigen::Vector3d board_centre((board.inner_corners_x - 1) * board.square_mm / 2,
                                     (board.inner_corners_y - 1) * board.square_mm / 2,
                                     0.0);
  const scenes::PinholeCamera& first = cameras.front();
  const double deg = std::numbers::pi / 180.0;
  std::vector<Eigen::Isometry3d> poses;
  std::uint64_t draw = 0;
  for (int attempt = 0; attempt < options.max_attempts && static_cast<int>(poses.size()) < count;
       ++attempt) {
    const auto next = [&] { return Uniform(seed, draw++); };
    const double z =
        options.min_distance_mm + (options.max_distance_mm - options.min_distance_mm) * next();
    // Centre anywhere in the first camera's view cone at that distance.
    const double u = first.width_px * next() - 0.5;
    const double v = first.height_px * next() - 0.5;
    const Eigen::Vector3d centre_in_cam((u - first.intrinsics.cx) / first.intrinsics.fx * z,
                                        (v - first.intrinsics.cy) / first.intrinsics.fy * z,
                                        z);
    const double tilt_x = options.max_tilt_deg * deg * (2 * next() - 1);
    const double tilt_y = options.max_tilt_deg * deg * (2 * next() - 1);
    const double roll = options.max_roll_deg * deg * (2 * next() - 1);
    // Board z (into the board) along the camera's z when untilted: the face looks at the camera.
    const Eigen::Matrix3d cam_from_board_rotation = AxisRotation(Eigen::Vector3d::UnitX(), tilt_x) *
                                                    AxisRotation(Eigen::Vector3d::UnitY(), tilt_y) *
                                                    AxisRotation(Eigen::Vector3d::UnitZ(), roll);
    Eigen::Isometry3d cam_from_board = Eigen::Isometry3d::Identity();
    cam_from_board.linear() = cam_from_board_rotation;
    cam_from_board.translation() = centre_in_cam - cam_from_board_rotation * board_centre;
    const Eigen::Isometry3d world_from_board = first.world_from_cam * cam_from_board;
    bool ok = true;
    for (const scenes::PinholeCamera& camera : cameras) {
      // The face must look at this camera: its normal (−z of the board) towards the centre.
      const Eigen::Vector3d to_camera =
          scenes::CentreInWorld(camera) - world_from_board * board_centre;
      if (to_camera.dot(world_from_board.linear() * -Eigen::Vector3d::UnitZ()) <= 0) ok = false;
      for (size_t c = 0; ok && c < corners.size(); ++c) {
        const auto pixel = scenes::Project(camera, world_from_board * corners[c]);
        ok = pixel && pixel->x() >= options.margin_px - 0.5 &&
             pixel->y() >= options.margin_px - 0.5 &&
             pixel->x() <= camera.width_px - 0.5 - options.margin_px &&
             pixel->y() <= camera.height_px - 0.5 - options.margin_px;
      }
      if (!ok) break;
    }
    if (ok) poses.push_back(world_from_board);
  }
  if (static_cast<int>(poses.size()) < count) {
    throw std::runtime_error("RandomChessboardPoses: only " + std::to_string(poses.size()) +
                             " of " + std::to_string(count) + " poses fit the cameras after " +
                             std::to_string(options.max_attempts) + " attempts");
  }
  return poses;
}

void LedOptions::Check() const {
  Require(radius_mm > 0, "LedOptions.radius_mm must be > 0");
  Require(radiance > 0, "LedOptions.radiance must be > 0");
  Require(window_px >= 4, "LedOptions.window_px must be >= 4");
  Require(samples_per_pixel >= 1, "LedOptions.samples_per_pixel must be >= 1");
}

scenes::PinholeCamera WindowCamera(
    const scenes::PinholeCamera& camera, int x0, int y0, int width, int height) {
  Require(width >= 1 && height >= 1, "WindowCamera: width and height must be >= 1");
  scenes::PinholeCamera window = camera;
  window.width_px = width;
  window.height_px = height;
  window.intrinsics.cx -= x0;
  window.intrinsics.cy -= y0;
  return window;
}

std::optional<LedWindow> RenderLedWindow(const scenes::PinholeCamera& camera,
                                         const Eigen::Vector3d& led_in_world,
                                         const LedOptions& options,
                                         const scenes::Sensor& sensor,
                                         std::uint64_t seed,
                                         int camera_index) {
  options.Check();
  const auto centre = scenes::Project(camera, led_in_world);
  if (!centre || !scenes::IsInImage(camera, *centre)) return std::nullopt;
  LedWindow window;
  window.x0 = std::clamp(static_cast<int>(std::lround(centre->x())) - options.window_px / 2,
                         0,
                         std::max(0, camera.width_px - options.window_px));
  window.y0 = std::clamp(static_cast<int>(std::lround(centre->y())) - options.window_px / 2,
                         0,
                         std::max(0, camera.height_px - options.window_px));
  window.width = std::min(options.window_px, camera.width_px);
  window.height = std::min(options.window_px, camera.height_px);
  RenderInput input;  // no geometry: the LED alone, all other lights off (thesis Fig. 4-24)
  scenes::Light led;
  led.type = scenes::LightType::kPoint;
  led.position_mm = led_in_world;
  led.radius_mm = options.radius_mm;
  led.radiance = Eigen::Vector3d::Constant(options.radiance);
  input.lights = {led};
  input.sensor = sensor;
  input.sensor.vignetting = 0.0;  // depends on the full image's corner, not the window's
  input.render.samples_per_pixel = options.samples_per_pixel;
  input.render.max_depth = 1;
  input.render.seed = seed;
  const RenderedImage image = Renderer(input).Render(
      WindowCamera(camera, window.x0, window.y0, window.width, window.height), camera_index);
  window.pixels = image.pixels;
  return window;
}

std::vector<Eigen::Vector3d> CubeGrid(int n,
                                      const Eigen::Vector3d& centre_in_world,
                                      double side_mm) {
  Require(n >= 2, "CubeGrid: n must be >= 2");
  Require(side_mm > 0, "CubeGrid: side_mm must be > 0");
  std::vector<Eigen::Vector3d> points;
  const double step = side_mm / (n - 1);
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        points.push_back(centre_in_world + Eigen::Vector3d(i * step, j * step, k * step) -
                         Eigen::Vector3d::Constant(side_mm / 2));
      }
    }
  }
  return points;
}

std::vector<Eigen::Vector3d> RandomPointsInCube(int count,
                                                const Eigen::Vector3d& centre_in_world,
                                                double side_mm,
                                                std::uint64_t seed) {
  Require(count >= 0, "RandomPointsInCube: count must be >= 0");
  Require(side_mm > 0, "RandomPointsInCube: side_mm must be > 0");
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    Eigen::Vector3d p;
    for (int a = 0; a < 3; ++a) p[a] = side_mm * (Uniform(seed, 3 * i + a) - 0.5);
    points.push_back(centre_in_world + p);
  }
  return points;
}

std::vector<Eigen::Vector3d> WithPositioningError(const std::vector<Eigen::Vector3d>& points,
                                                  double sigma_mm,
                                                  std::uint64_t seed) {
  Require(sigma_mm >= 0, "WithPositioningError: sigma_mm must be >= 0");
  std::vector<Eigen::Vector3d> moved = points;
  for (size_t i = 0; i < moved.size(); ++i) {
    for (int a = 0; a < 3; ++a) moved[i][a] += sigma_mm * Gaussian(seed, 3 * i + a);
  }
  return moved;
}

std::ostream& operator<<(std::ostream& os, const ChessboardOptions& options) {
  return os << "ChessboardOptions{" << options.inner_corners_x << "x" << options.inner_corners_y
            << " inner corners, " << options.square_mm << " mm squares, border "
            << options.border_mm << " mm}";
}

std::ostream& operator<<(std::ostream& os, const LedOptions& options) {
  return os << "LedOptions{radius " << options.radius_mm << " mm, radiance " << options.radiance
            << ", window " << options.window_px << " px, " << options.samples_per_pixel << " spp}";
}

}  // namespace palletlab::sim
