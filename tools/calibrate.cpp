// `palletlab calibrate`: the thesis's calibration experiments (thesis §4.6, Tables 4-4 and 4-5)
// in the simulator. The LED is rendered at the points of an n × n × n cube (n = 2..5) in both
// cameras of the default rig, its blob centroids give the DLT camera matrices (plain, and refined
// on the reprojection error); the table reports the mean reprojection distance on the calibration
// points and the 3-D error of 50 random points triangulated with the calibrated pair, with and
// without the robot's positioning error. A rendered chessboard sequence calibrated with
// cv::calibrateCamera + cv::stereoCalibrate is the modern peer. --out writes calibration.yml
// (scenes/calibration_file.h) of one LED calibration and summary.json.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cad/file_io.h"
#include "recog/blob_centroid.h"
#include "recog/dlt_calibration.h"
#include "recog/rigid_fit.h"
#include "scenes/calibration_file.h"
#include "scenes/default_rig.h"
#include "sim/calibration_targets.h"
#include "sim/renderer.h"
#include "sim/sampling.h"
#include "tools/command.h"
#include "tools/number_checks.h"

namespace palletlab::tools {
namespace {

struct CalibrateCommandOptions {
  std::vector<int> cube_sizes = {2, 3, 4, 5};
  double cube_side_mm = 140.0;
  std::vector<double> cube_centre_mm = {0.0, -20.0, 70.0};
  int evaluation_points = 50;
  double robot_error_mm = 0.1;
  std::uint64_t seed = 1;
  int led_spp = 16;
  double led_radius_mm = 1.5;
  int chessboard_views = 15;
  int chessboard_spp = 4;
  int write_n = 3;
  std::string out_dir;
};

// The thesis's figures (Table 4-4: mean reprojection distance left/right, px; Table 4-5: mean
// 3-D error at 50 random points, mm), per cube size n.
struct ThesisRow {
  double left_px, right_px, error_mm;
};
const std::map<int, ThesisRow> kThesis = {{2, {0.61, 0.61, 0.56}},
                                          {3, {0.42, 0.49, 0.47}},
                                          {4, {0.43, 0.43, 0.38}},
                                          {5, {0.44, 0.43, 0.44}}};

// Purpose tags for the seeds of this experiment.
enum Purpose : std::uint64_t {
  kCalibrationRender = 1,
  kCalibrationError = 2,
  kEvaluationPoints = 3,
  kEvaluationRender = 4,
  kEvaluationError = 5,
  kChessboard = 6
};

std::uint64_t Seed(std::uint64_t seed, std::uint64_t purpose, std::uint64_t a, std::uint64_t b) {
  return sim::HashKeys(sim::HashKeys(sim::HashKeys(seed, purpose), a), b);
}

// Blob centroids of the LED at each position in both cameras (full-image pixels).
struct Observations {
  std::vector<Eigen::Vector2d> left, right;
};

Observations ObserveLed(const scenes::StereoRig& rig,
                        const std::vector<Eigen::Vector3d>& led_in_world,
                        const sim::LedOptions& led,
                        const scenes::Sensor& sensor,
                        std::uint64_t seed) {
  Observations obs;
  for (size_t i = 0; i < led_in_world.size(); ++i) {
    for (int c = 0; c < 2; ++c) {
      const scenes::PinholeCamera& camera = c == 0 ? rig.left : rig.right;
      const auto window =
          sim::RenderLedWindow(camera, led_in_world[i], led, sensor, sim::HashKeys(seed, i), c);
      if (!window) {
        throw std::runtime_error(fmt::format(
            "the LED at ({:.1f}, {:.1f}, {:.1f}) mm is outside the {} image; choose a smaller "
            "--cube-side or another --cube-centre",
            led_in_world[i].x(),
            led_in_world[i].y(),
            led_in_world[i].z(),
            c == 0 ? "left" : "right"));
      }
      const cv::Mat grey(
          window->height, window->width, CV_8UC1, const_cast<std::uint8_t*>(window->pixels.data()));
      const auto blob = recog::FindBlobCentroid(grey);
      if (!blob) throw std::runtime_error("no LED blob found in a rendered window");
      const Eigen::Vector2d pixel = blob->pixel + Eigen::Vector2d(window->x0, window->y0);
      (c == 0 ? obs.left : obs.right).push_back(pixel);
    }
  }
  return obs;
}

double Mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
}

// Mean distance between triangulations of `left`/`right` with (Pl, Pr) and `truth`; with
// `align`, after the least-squares rigid transform of the triangulated points onto the truth.
double MeanTriangulationError(const recog::ProjectionMatrix& Pl,
                              const recog::ProjectionMatrix& Pr,
                              const std::vector<Eigen::Vector2d>& left,
                              const std::vector<Eigen::Vector2d>& right,
                              const std::vector<Eigen::Vector3d>& truth,
                              bool align = false) {
  std::vector<Eigen::Vector3d> measured;
  for (size_t i = 0; i < truth.size(); ++i)
    measured.push_back(recog::TriangulateLinear(Pl, Pr, left[i], right[i]));
  Eigen::Isometry3d truth_from_measured = Eigen::Isometry3d::Identity();
  if (align) {
    const auto fit = recog::FitRigidTransform(measured, truth);
    if (!fit) return std::numeric_limits<double>::quiet_NaN();
    truth_from_measured = fit->target_from_source;
  }
  std::vector<double> errors;
  for (size_t i = 0; i < truth.size(); ++i)
    errors.push_back((truth_from_measured * measured[i] - truth[i]).norm());
  return Mean(errors);
}

struct Row {
  std::string method;  // "DLT", "DLT+LM", "chessboard"
  int points = 0;      // calibration points per camera
  double robot_error_mm = 0.0;
  double reprojection_left_px = 0.0;
  double reprojection_right_px = 0.0;
  double error_vs_commanded_mm = 0.0;  // thesis Table 4-5: measured vs the robot's position
  double error_vs_true_mm = 0.0;       // measured vs where the LED really was
  double calibration_only_mm = 0.0;    // exact true projections, triangulated with the result
  recog::ProjectionMatrix P_left = recog::ProjectionMatrix::Zero();
  recog::ProjectionMatrix P_right = recog::ProjectionMatrix::Zero();
  double seconds = 0.0;
};

nlohmann::json MatrixJson(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

// The modern peer: a rendered chessboard sequence, each camera by cv::calibrateCamera, the pair by
// cv::stereoCalibrate with those intrinsics fixed. Its frame is the left camera, so its 3-D
// errors compare with the truth mapped into the true left camera frame.
// Two rows: the errors as they come, and after the best rigid alignment to the truth. The
// chessboard's frame is its estimated left camera, so its points carry the error of that frame (a
// principal point off by 1 px moves them by 0.6 mm); a robot would need a hand-eye calibration
// first. The aligned errors separate the reconstruction's shape error from that frame error.
std::vector<Row> ChessboardStereo(const CalibrateCommandOptions& options,
                                  const scenes::StereoRig& rig,
                                  const scenes::Sensor& sensor,
                                  const std::vector<Eigen::Vector3d>& eval_true,
                                  const Observations& eval_obs) {
  const auto start = std::chrono::steady_clock::now();
  const sim::ChessboardOptions board;
  const std::vector<Eigen::Isometry3d> poses =
      sim::RandomChessboardPoses({rig.left, rig.right},
                                 board,
                                 sim::ChessboardPoseOptions{},
                                 options.chessboard_views,
                                 Seed(options.seed, kChessboard, 0, 0));
  std::vector<cv::Point3f> object;
  for (const Eigen::Vector3d& p : sim::ChessboardCornersInBoard(board))
    object.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points[2];
  scenes::RenderSettings render;
  render.samples_per_pixel = options.chessboard_spp;
  render.max_depth = 1;
  for (size_t v = 0; v < poses.size(); ++v) {
    spdlog::info("chessboard view {}/{}", v + 1, poses.size());
    render.seed = Seed(options.seed, kChessboard, 1, v);
    // A slightly soft lens (0.8 px defocus) steadies cornerSubPix against the anti-aliasing noise
    // of few samples per pixel (tests/sim/chessboard_calibration_test.cpp).
    scenes::Sensor board_sensor = sensor;
    board_sensor.defocus_blur_px = 0.8;
    const sim::Renderer renderer(
        sim::ChessboardRenderInput(board, poses[v], 1.0, board_sensor, render));
    std::vector<cv::Point2f> corners[2];
    bool found = true;
    for (int c = 0; c < 2 && found; ++c) {
      const sim::RenderedImage image = renderer.Render(c == 0 ? rig.left : rig.right, c);
      const cv::Mat grey(
          image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
      found =
          cv::findChessboardCorners(grey,
                                    cv::Size(board.inner_corners_x, board.inner_corners_y),
                                    corners[c],
                                    cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
      if (found) {
        cv::cornerSubPix(
            grey,
            corners[c],
            cv::Size(5, 5),
            cv::Size(-1, -1),
            cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
      }
    }
    if (!found) {
      spdlog::warn("chessboard view {}: corners not found in both images; skipped", v);
      continue;
    }
    // Both images must list the corners in the same order; the grid may be reported from either
    // end, so turn the right list round when its first-to-last direction opposes the left's.
    const cv::Point2f dl = corners[0].back() - corners[0].front();
    const cv::Point2f dr = corners[1].back() - corners[1].front();
    if (dl.dot(dr) < 0) std::reverse(corners[1].begin(), corners[1].end());
    object_points.push_back(object);
    image_points[0].push_back(corners[0]);
    image_points[1].push_back(corners[1]);
  }
  if (object_points.size() < 3)
    throw std::runtime_error("chessboard: fewer than 3 views with corners in both images");
  const cv::Size size(rig.left.width_px, rig.left.height_px);
  cv::Mat K[2], D[2];
  Row row;
  row.method = "chessboard";
  row.points = static_cast<int>(object_points.size() * object.size());
  for (int c = 0; c < 2; ++c) {
    std::vector<cv::Mat> rvecs, tvecs;
    cv::calibrateCamera(object_points,
                        image_points[c],
                        size,
                        K[c],
                        D[c],
                        rvecs,
                        tvecs,
                        // No tangential term in the lens; estimating it moves cx by ~2 px.
                        cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST);
    std::vector<double> distances;
    for (size_t v = 0; v < object_points.size(); ++v) {
      std::vector<cv::Point2f> projected;
      cv::projectPoints(object_points[v], rvecs[v], tvecs[v], K[c], D[c], projected);
      for (size_t i = 0; i < projected.size(); ++i)
        distances.push_back(cv::norm(projected[i] - image_points[c][v][i]));
    }
    (c == 0 ? row.reprojection_left_px : row.reprojection_right_px) = Mean(distances);
  }
  cv::Mat R, T, E, F;
  cv::stereoCalibrate(object_points,
                      image_points[0],
                      image_points[1],
                      K[0],
                      D[0],
                      K[1],
                      D[1],
                      size,
                      R,
                      T,
                      E,
                      F,
                      cv::CALIB_FIX_INTRINSIC);
  for (int c = 0; c < 2; ++c) {
    Eigen::Matrix<double, 3, 4> Rt = Eigen::Matrix<double, 3, 4>::Zero();
    if (c == 0) {
      Rt.leftCols<3>().setIdentity();
    } else {
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) Rt(i, j) = R.at<double>(i, j);
        Rt(i, 3) = T.at<double>(i);
      }
    }
    Eigen::Matrix3d k;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) k(i, j) = K[c].at<double>(i, j);
    (c == 0 ? row.P_left : row.P_right) = k * Rt;
  }
  // Undistort with the estimated lens, then triangulate in the left camera frame.
  const auto undistort = [&](int c, const std::vector<Eigen::Vector2d>& pixels) {
    std::vector<cv::Point2d> in, out;
    for (const Eigen::Vector2d& p : pixels) in.emplace_back(p.x(), p.y());
    cv::undistortPoints(in, out, K[c], D[c], cv::noArray(), K[c]);
    std::vector<Eigen::Vector2d> result;
    for (const cv::Point2d& p : out) result.emplace_back(p.x, p.y);
    return result;
  };
  const Eigen::Isometry3d left_from_world = scenes::CamFromWorld(rig.left);
  std::vector<Eigen::Vector3d> truth_in_left;
  std::vector<Eigen::Vector2d> exact_left, exact_right;
  for (const Eigen::Vector3d& p : eval_true) {
    truth_in_left.push_back(left_from_world * p);
    exact_left.push_back(*scenes::Project(rig.left, p));
    exact_right.push_back(*scenes::Project(rig.right, p));
  }
  row.error_vs_true_mm = MeanTriangulationError(row.P_left,
                                                row.P_right,
                                                undistort(0, eval_obs.left),
                                                undistort(1, eval_obs.right),
                                                truth_in_left);
  row.error_vs_commanded_mm = row.error_vs_true_mm;  // no robot: the board defines the points
  row.calibration_only_mm = MeanTriangulationError(
      row.P_left, row.P_right, undistort(0, exact_left), undistort(1, exact_right), truth_in_left);
  row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  Row aligned = row;
  aligned.method = "chess+align";
  aligned.error_vs_true_mm = MeanTriangulationError(row.P_left,
                                                    row.P_right,
                                                    undistort(0, eval_obs.left),
                                                    undistort(1, eval_obs.right),
                                                    truth_in_left,
                                                    true);
  aligned.error_vs_commanded_mm = aligned.error_vs_true_mm;
  aligned.calibration_only_mm = MeanTriangulationError(row.P_left,
                                                       row.P_right,
                                                       undistort(0, exact_left),
                                                       undistort(1, exact_right),
                                                       truth_in_left,
                                                       true);
  return {row, aligned};
}

std::string Cell(double value, const char* format = "{:.3f}") {
  return fmt::format(fmt::runtime(format), value);
}

void Run(const CalibrateCommandOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (options.cube_centre_mm.size() != 3)
    throw std::invalid_argument("--cube-centre needs three numbers (x y z, mm)");
  for (int n : options.cube_sizes)
    if (n < 2 || n > 10) throw std::invalid_argument("--cube-sizes: each n must be in [2, 10]");
  // calibration.yml comes from one of the cubes calibrated: a --write-n outside them wrote none.
  if (!options.out_dir.empty() &&
      std::find(options.cube_sizes.begin(), options.cube_sizes.end(), options.write_n) ==
          options.cube_sizes.end()) {
    throw std::invalid_argument("--write-n " + std::to_string(options.write_n) +
                                ": not one of --cube-sizes " +
                                fmt::format("{}", fmt::join(options.cube_sizes, " ")) +
                                ", so --out would get no calibration.yml");
  }
  const scenes::StereoRig rig = scenes::DefaultRig();
  const scenes::Sensor sensor;  // the default sensor: shot and read noise
  sim::LedOptions led;
  led.radius_mm = options.led_radius_mm;
  led.samples_per_pixel = options.led_spp;
  led.Check();
  const Eigen::Vector3d centre(
      options.cube_centre_mm[0], options.cube_centre_mm[1], options.cube_centre_mm[2]);
  const recog::ProjectionMatrix true_left = scenes::ProjectionMatrix(rig.left);
  const recog::ProjectionMatrix true_right = scenes::ProjectionMatrix(rig.right);

  std::vector<double> robot_errors = {0.0};
  if (options.robot_error_mm > 0) robot_errors.push_back(options.robot_error_mm);
  const std::vector<Eigen::Vector3d> eval_commanded =
      sim::RandomPointsInCube(options.evaluation_points,
                              centre,
                              options.cube_side_mm,
                              Seed(options.seed, kEvaluationPoints, 0, 0));
  std::vector<Eigen::Vector2d> exact_left, exact_right;
  for (const Eigen::Vector3d& p : eval_commanded) {
    exact_left.push_back(recog::ProjectWithMatrix(true_left, p));
    exact_right.push_back(recog::ProjectWithMatrix(true_right, p));
  }

  std::vector<Row> rows;
  std::optional<Row> to_write;
  std::vector<Eigen::Vector3d> eval_true_no_error;
  Observations eval_obs_no_error;
  for (double sigma : robot_errors) {
    const std::uint64_t error_key = sigma > 0 ? 1 : 0;
    const std::vector<Eigen::Vector3d> eval_true = sim::WithPositioningError(
        eval_commanded, sigma, Seed(options.seed, kEvaluationError, error_key, 0));
    spdlog::info(
        "robot error {} mm: rendering the LED at {} evaluation points", sigma, eval_true.size());
    const Observations eval_obs = ObserveLed(
        rig, eval_true, led, sensor, Seed(options.seed, kEvaluationRender, error_key, 0));
    if (sigma == 0) {
      eval_true_no_error = eval_true;
      eval_obs_no_error = eval_obs;
    }
    for (int n : options.cube_sizes) {
      const auto case_start = std::chrono::steady_clock::now();
      const std::vector<Eigen::Vector3d> commanded = sim::CubeGrid(n, centre, options.cube_side_mm);
      const std::vector<Eigen::Vector3d> actual = sim::WithPositioningError(
          commanded, sigma, Seed(options.seed, kCalibrationError, error_key, n));
      spdlog::info("robot error {} mm: calibrating with the {}x{}x{} cube ({} LED positions)",
                   sigma,
                   n,
                   n,
                   n,
                   commanded.size());
      const Observations obs = ObserveLed(
          rig, actual, led, sensor, Seed(options.seed, kCalibrationRender, error_key, n));
      // The robot knows only where it was told to go: calibrate against the commanded points.
      const recog::CameraCalibrationResult dlt_left = recog::CalibrateDlt(commanded, obs.left);
      const recog::CameraCalibrationResult dlt_right = recog::CalibrateDlt(commanded, obs.right);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - case_start).count();
      for (const bool refine : {false, true}) {
        Row row;
        row.method = refine ? "DLT+LM" : "DLT";
        row.points = static_cast<int>(commanded.size());
        row.robot_error_mm = sigma;
        const recog::CameraCalibrationResult left =
            refine ? recog::RefineCalibration(dlt_left.P, commanded, obs.left) : dlt_left;
        const recog::CameraCalibrationResult right =
            refine ? recog::RefineCalibration(dlt_right.P, commanded, obs.right) : dlt_right;
        row.P_left = left.P;
        row.P_right = right.P;
        row.reprojection_left_px = left.mean_reprojection_px;
        row.reprojection_right_px = right.mean_reprojection_px;
        row.error_vs_commanded_mm =
            MeanTriangulationError(left.P, right.P, eval_obs.left, eval_obs.right, eval_commanded);
        row.error_vs_true_mm =
            MeanTriangulationError(left.P, right.P, eval_obs.left, eval_obs.right, eval_true);
        row.calibration_only_mm =
            MeanTriangulationError(left.P, right.P, exact_left, exact_right, eval_commanded);
        row.seconds = seconds;
        rows.push_back(row);
        if (refine && n == options.write_n) to_write = row;  // the last robot-error case wins
      }
    }
  }
  if (options.chessboard_views > 0) {
    spdlog::info("chessboard: rendering {} stereo views", options.chessboard_views);
    for (const Row& row :
         ChessboardStereo(options, rig, sensor, eval_true_no_error, eval_obs_no_error))
      rows.push_back(row);
  }

  // The table.
  std::ostringstream out;
  out << fmt::format(
      "palletlab calibrate: default rig, LED radius {} mm at {} spp, cube {} mm centred at ({}, "
      "{}, {}) mm, {} evaluation points, seed {}\n",
      options.led_radius_mm,
      options.led_spp,
      options.cube_side_mm,
      centre.x(),
      centre.y(),
      centre.z(),
      options.evaluation_points,
      options.seed);
  out << "Table 4-4 (mean reprojection distance on the calibration points, px) and Table 4-5 "
         "(mean 3-D error at the evaluation points, mm)\n";
  out << fmt::format("{:<11} {:>5} {:>6} | {:>7} {:>7} {:>11} | {:>9} {:>9} {:>9} {:>9}\n",
                     "method",
                     "robot",
                     "points",
                     "left px",
                     "right px",
                     "thesis L/R",
                     "3-D cmd",
                     "3-D true",
                     "calib",
                     "thesis");
  out << fmt::format("{:<11} {:>5} {:>6} | {:>7} {:>7} {:>11} | {:>9} {:>9} {:>9} {:>9}\n",
                     "",
                     "mm",
                     "",
                     "",
                     "",
                     "px",
                     "mm",
                     "mm",
                     "only mm",
                     "mm");
  for (const Row& row : rows) {
    int n = 0;
    while (n * n * n < row.points && n < 11) ++n;
    const bool cube = row.method.rfind("DLT", 0) == 0 && n * n * n == row.points;
    const auto thesis = cube ? kThesis.find(n) : kThesis.end();
    const bool has_thesis = thesis != kThesis.end();
    out << fmt::format(
        "{:<11} {:>5} {:>6} | {:>7} {:>7} {:>11} | {:>9} {:>9} {:>9} {:>9}\n",
        row.method,
        cube ? Cell(row.robot_error_mm, "{:.1f}") : std::string("-"),
        cube ? fmt::format("{}^3", n) : fmt::format("{}", row.points),
        Cell(row.reprojection_left_px),
        Cell(row.reprojection_right_px),
        has_thesis ? fmt::format("{:.2f}/{:.2f}", thesis->second.left_px, thesis->second.right_px)
                   : std::string("-"),
        Cell(row.error_vs_commanded_mm),
        Cell(row.error_vs_true_mm),
        Cell(row.calibration_only_mm),
        has_thesis ? Cell(thesis->second.error_mm, "{:.2f}") : std::string("-"));
  }
  out << "3-D cmd: triangulated LED vs the commanded robot position (the thesis's measure); 3-D "
         "true: vs the LED's true position; calib only: exact projections of the evaluation "
         "points by the simulator's true matrices, triangulated with the calibrated pair. "
         "Chessboard: 3-D errors in its left camera frame, its points are the board corners of all "
         "views; chess+align: after the best rigid alignment to the truth.\n";
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out << fmt::format("{:.1f} s\n", seconds);
  std::cout << out.str();

  if (!options.out_dir.empty()) {
    const std::filesystem::path folder(options.out_dir);
    std::filesystem::create_directories(folder);
    nlohmann::json summary;
    summary["command"] = "palletlab calibrate";
    summary["seed"] = options.seed;
    summary["cube_side_mm"] = options.cube_side_mm;
    summary["cube_centre_mm"] = options.cube_centre_mm;
    summary["evaluation_points"] = options.evaluation_points;
    summary["led_radius_mm"] = options.led_radius_mm;
    summary["led_samples_per_pixel"] = options.led_spp;
    summary["true_P_left"] = MatrixJson(true_left / true_left.norm());
    summary["true_P_right"] = MatrixJson(true_right / true_right.norm());
    summary["seconds"] = seconds;
    nlohmann::json json_rows = nlohmann::json::array();
    for (const Row& row : rows) {
      nlohmann::json r;
      r["method"] = row.method;
      r["points"] = row.points;
      r["robot_error_mm"] = row.robot_error_mm;
      r["mean_reprojection_left_px"] = row.reprojection_left_px;
      r["mean_reprojection_right_px"] = row.reprojection_right_px;
      r["mean_error_vs_commanded_mm"] = row.error_vs_commanded_mm;
      r["mean_error_vs_true_mm"] = row.error_vs_true_mm;
      r["mean_error_calibration_only_mm"] = row.calibration_only_mm;
      r["frame"] = row.method.rfind("DLT", 0) == 0 ? "world" : "left_camera";
      r["P_left"] = MatrixJson(row.P_left);
      r["P_right"] = MatrixJson(row.P_right);
      json_rows.push_back(r);
    }
    summary["rows"] = json_rows;
    if (to_write) {
      // calibration.yml holds pinhole cameras: P is decomposed into K (its skew, dropped, is in
      // the summary) and the pose; no lens distortion (the DLT models none).
      scenes::StereoRig calibrated = rig;
      nlohmann::json skew;
      for (int c = 0; c < 2; ++c) {
        const recog::DecomposedCamera d =
            recog::DecomposeProjectionMatrix(c == 0 ? to_write->P_left : to_write->P_right);
        scenes::PinholeCamera& camera = c == 0 ? calibrated.left : calibrated.right;
        camera.intrinsics = d.intrinsics;
        camera.distortion = {};
        camera.world_from_cam = d.world_from_cam;
        skew[c == 0 ? "left" : "right"] = d.skew;
      }
      scenes::WriteCalibrationFile(calibrated, folder / "calibration.yml");
      summary["calibration_yml"] = {{"method", to_write->method},
                                    {"points", to_write->points},
                                    {"robot_error_mm", to_write->robot_error_mm},
                                    {"dropped_skew", skew}};
    }
    cad::WriteFileAtomically(folder / "summary.json", summary.dump(2) + "\n");
    std::cout << "wrote " << (to_write ? "calibration.yml and " : "") << "summary.json to "
              << std::filesystem::absolute(folder).string() << "\n";
  }
}

}  // namespace

Command AddCalibrateCommand(CLI::App& parent) {
  auto options = std::make_shared<CalibrateCommandOptions>();
  CLI::App* app = parent.add_subcommand(
      "calibrate",
      "Reproduce the thesis's LED calibration (Tables 4-4, 4-5) and a chessboard stereo "
      "calibration in the simulator at the default rig");
  app->add_option("--cube-sizes", options->cube_sizes, "LED cube sizes n (n^3 points each)")
      ->capture_default_str();
  app->add_option("--cube-side", options->cube_side_mm, "Side of the LED cube, mm")
      ->check(Positive())
      ->capture_default_str();
  app->add_option("--cube-centre", options->cube_centre_mm, "Centre of the cube x y z, mm")
      ->expected(3)
      ->capture_default_str();
  app->add_option("--eval-points",
                  options->evaluation_points,
                  "Random evaluation points in the cube (thesis: 50)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app->add_option("--robot-error",
                  options->robot_error_mm,
                  "Robot positioning error, s.d. per axis, mm (thesis: 0.1); 0 runs only the "
                  "error-free case")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  app->add_option("--seed", options->seed, "Seed of every random choice")->capture_default_str();
  app->add_option("--led-spp", options->led_spp, "Samples per pixel of the LED windows")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app->add_option("--led-radius", options->led_radius_mm, "Radius of the LED sphere, mm")
      ->check(Positive())
      ->capture_default_str();
  app->add_option("--chessboard-views",
                  options->chessboard_views,
                  "Stereo views of the chessboard (9x6 inner corners, 20 mm); 0 skips it")
      ->check(CLI::Range(0, 200))
      ->capture_default_str();
  app->add_option("--chessboard-spp", options->chessboard_spp, "Samples per pixel of the views")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app->add_option("--write-n",
                  options->write_n,
                  "Cube size n whose DLT+LM result --out writes to calibration.yml")
      ->capture_default_str();
  app->add_option("--out",
                  options->out_dir,
                  "Folder for calibration.yml (scenes/calibration_file.h) and summary.json");
  return {app, [options] { Run(*options); }};
}

}  // namespace palletlab::tools
