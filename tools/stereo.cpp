// `palletlab stereo --dataset DIR`: the stereo stage of the recogniser (thesis §4.4–4.5) on the
// frames of a dataset: 2-D primitives of both images, then line and circle stereo into the
// observed wireframe (left camera frame), one JSON per frame; scored against the ground truth —
// end points of every 3-D line against the nearest visible model edge, binned by the line's angle
// to the epipolar lines (the analysis of thesis Fig. 4-14), recall of the visible edges, and the
// centre, radius and normal errors of the circles — printed as a table and written as JSON.
#include "recog/stereo.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "cad/file_io.h"
#include "recog/guided_ellipses.h"
#include "recog/primitives.h"
#include "scenes/calibration_file.h"
#include "scenes/dataset_reader.h"
#include "scenes/scene_geometry.h"
#include "sim/noise_renders.h"
#include "tools/command.h"
#include "tools/frame_range.h"
#include "tools/number_checks.h"
#include "tools/stereo_precision.h"

namespace palletlab::tools {
namespace {

struct StereoCommandOptions {
  std::string dataset;
  std::string calibration;  // empty: the dataset's calibration.yml
  std::string frames;       // "a:b", empty: all
  std::string out_dir;      // empty: nothing written
  std::string circle_method = "thesis";
  double near_epipolar_deg = 8.0;
  double max_plane_e = recog::LineStereoOptions{}.max_plane_e;
  bool no_polarity = false;
  bool guided_ellipses = true;  // recog::GuidedEllipseOptions::enabled
  bool near_epipolar_anywhere = false;
  double min_line_px = recog::LineStereoOptions{}.min_length_px;
  std::string line_end_points = "average";
  std::string line_uniqueness = "mutual-best";
  double unique_tie_confidence = recog::LineStereoOptions{}.unique_tie_confidence;
  std::string input = "detected";  // or "truth": the ground-truth visible features as primitives
  double match_mm = 3.0;
  double min_visible_px = 20.0;
  // Precision (thesis §4.4.6): renders of each frame with independent sensor noise; 0 = off.
  int precision_renders = 0;
  int precision_min_renders = 0;  // a feature found in fewer renders has no spread; 0 = N / 2
};

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A visible piece of a ground-truth model edge in the left camera frame, mm.
struct TruthSegment {
  Eigen::Vector3d a, b;
  int instance = 0;
  int model_edge = 0;
  bool counts_for_recall = false;  // at least min_visible_px long in both views
  // Where a and b lie on the model edge (0 its start, 1 its end): a piece end strictly inside
  // (0, 1) is cut by an occlusion or the image border, not a model vertex.
  double t_a = 0.0, t_b = 1.0;
};

struct TruthCircle {
  cad::Circle3d circle;  // left camera frame
  bool visible = false;  // some arc visible in both views
};

double DistanceToSegment(const Eigen::Vector3d& p, const TruthSegment& s) {
  const Eigen::Vector3d d = s.b - s.a;
  const double t = std::clamp((p - s.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (s.a + t * d - p).norm();
}

double VisibleLengthPx(const scenes::ProjectedEdge* edge) {
  if (!edge) return 0.0;
  double length = 0.0;
  for (const Eigen::Vector4d& s : edge->segments_px) length += (s.tail<2>() - s.head<2>()).norm();
  return length;
}

// The visible pieces of every model edge of the frame: the 3-D model edge (true left camera
// frame) cut to the parameters where the viewing rays of its visible left-image pieces meet it.
std::vector<TruthSegment> TruthSegments(const scenes::FrameTruth& frame,
                                        const std::map<int, const cad::Part*>& parts,
                                        const scenes::PinholeCamera& true_left,
                                        double min_visible_px) {
  std::vector<TruthSegment> segments;
  for (size_t k = 0; k < frame.left.gt.size(); ++k) {
    const scenes::GtPose& pose = frame.left.gt[k];
    const auto part = parts.find(pose.obj_id);
    if (part == parts.end()) continue;
    Eigen::Isometry3d cam_from_model = Eigen::Isometry3d::Identity();
    cam_from_model.linear() = pose.cam_R_m2c;
    cam_from_model.translation() = pose.cam_t_m2c_mm;
    const cad::WireframeModel& model = part->second->wireframe;
    std::map<int, const scenes::ProjectedEdge*> right_edges;
    if (k < frame.right.features.size()) {
      for (const auto& e : frame.right.features[k].lines) right_edges[e.model_edge] = &e;
    }
    if (k >= frame.left.features.size()) continue;
    for (const scenes::ProjectedEdge& edge : frame.left.features[k].lines) {
      const cad::WireframeEdge& model_edge = model.edges.at(edge.model_edge);
      const Eigen::Vector3d a = cam_from_model * model.vertices_mm.at(model_edge.start);
      const Eigen::Vector3d b = cam_from_model * model.vertices_mm.at(model_edge.end);
      const auto it = right_edges.find(edge.model_edge);
      const bool recall =
          VisibleLengthPx(&edge) >= min_visible_px &&
          VisibleLengthPx(it == right_edges.end() ? nullptr : it->second) >= min_visible_px;
      for (const Eigen::Vector4d& piece : edge.segments_px) {
        std::array<double, 2> t{};
        bool ok = true;
        for (Eigen::Index end = 0; end < 2; ++end) {
          const auto ray = scenes::BackProjectRay(true_left, piece.segment<2>(2 * end));
          if (!ray) {
            ok = false;
            break;
          }
          const auto closest =
              recog::ClosestPointsOfLines(a, b - a, ray->origin_in_world, ray->direction_in_world);
          t[end] = closest ? std::clamp(closest->s, 0.0, 1.0) : (end == 0 ? 0.0 : 1.0);
        }
        if (!ok || std::abs(t[1] - t[0]) < 1e-9) continue;
        segments.push_back({a + t[0] * (b - a),
                            a + t[1] * (b - a),
                            static_cast<int>(k),
                            edge.model_edge,
                            recall,
                            t[0],
                            t[1]});
      }
    }
  }
  return segments;
}

std::vector<TruthCircle> TruthCircles(const scenes::FrameTruth& frame,
                                      const std::map<int, const cad::Part*>& parts) {
  std::vector<TruthCircle> circles;
  for (size_t k = 0; k < frame.left.gt.size(); ++k) {
    const scenes::GtPose& pose = frame.left.gt[k];
    const auto part = parts.find(pose.obj_id);
    if (part == parts.end()) continue;
    Eigen::Isometry3d cam_from_model = Eigen::Isometry3d::Identity();
    cam_from_model.linear() = pose.cam_R_m2c;
    cam_from_model.translation() = pose.cam_t_m2c_mm;
    const cad::WireframeModel& model = part->second->wireframe;
    const auto visible_in = [&](const scenes::ViewTruth& view, size_t c) {
      if (k >= view.features.size()) return false;
      for (const scenes::ProjectedCircle& p : view.features[k].circles) {
        if (p.model_circle == static_cast<int>(c) && !p.visible_arcs_rad.empty()) return true;
      }
      return false;
    };
    for (size_t c = 0; c < model.circles.size(); ++c) {
      TruthCircle truth;
      truth.circle.centre_mm = cam_from_model * model.circles[c].centre_mm;
      truth.circle.normal = cam_from_model.linear() * model.circles[c].normal;
      truth.circle.radius_mm = model.circles[c].radius_mm;
      truth.visible = visible_in(frame.left, c) && visible_in(frame.right, c);
      circles.push_back(truth);
    }
  }
  return circles;
}

// The ground-truth visible features of one view as 2-D primitives: every visible piece of a
// model edge a segment (polarity unknown, no junctions), every circle with a visible arc its
// ellipse. Separates the stereo stage's own error from the 2-D stage's.
recog::ImagePrimitives TruthPrimitives(const scenes::ViewTruth& view) {
  recog::ImagePrimitives primitives;
  for (const scenes::InstanceFeatures& instance : view.features) {
    for (const scenes::ProjectedEdge& edge : instance.lines) {
      for (const Eigen::Vector4d& piece : edge.segments_px) {
        recog::LineSegment2d segment;
        segment.start_px = piece.head<2>();
        segment.end_px = piece.tail<2>();
        if (segment.LengthPx() >= 5.0) primitives.lines.segments.push_back(segment);
      }
    }
    for (const scenes::ProjectedCircle& circle : instance.circles) {
      if (circle.visible_arcs_rad.empty()) continue;
      if (auto ellipse = recog::EllipseFromConic(circle.conic)) {
        primitives.ellipses.push_back(*ellipse);
      }
    }
  }
  return primitives;
}

// Statistics of a list of errors.
struct Summary {
  size_t count = 0;
  double median = 0.0, mean = 0.0, p95 = 0.0;
};

Summary Summarise(std::vector<double> values) {
  Summary s;
  s.count = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const auto quantile = [&](double q) {
    const double position = q * static_cast<double>(values.size() - 1);
    const size_t below = static_cast<size_t>(std::floor(position));
    const size_t above = std::min(below + 1, values.size() - 1);
    return values[below] +
           (position - static_cast<double>(below)) * (values[above] - values[below]);
  };
  s.median = quantile(0.5);
  s.p95 = quantile(0.95);
  double sum = 0.0;
  for (const double v : values) sum += v;
  s.mean = sum / static_cast<double>(values.size());
  return s;
}

nlohmann::json SummaryJson(const Summary& s) {
  return {{"count", s.count}, {"median", s.median}, {"mean", s.mean}, {"p95", s.p95}};
}

nlohmann::json Vector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Epipolar-angle bins of the Fig. 4-14 analysis, degrees.
constexpr std::array<double, 6> kAngleBinsDeg = {0, 5, 10, 20, 45, 90.0001};

struct Accumulator {
  std::array<std::vector<double>, kAngleBinsDeg.size() - 1> end_point_errors_by_bin;
  std::vector<double> end_point_errors;
  std::vector<double> matched_end_point_errors;  // of lines within match_mm of a model edge
  int lines = 0, near_epipolar_lines = 0, lines_matched = 0;
  int lines_unscored = 0;  // in frames without any visible model edge (e.g. only cylinders)
  int recall_edges = 0, recalled_edges = 0;
  std::vector<double> centre_error_pct, radius_error_pct, normal_error_deg;
  int circles = 0, circles_matched = 0, visible_circles = 0, recalled_circles = 0;
  double primitives_s = 0.0, stereo_s = 0.0, lines_s = 0.0, circles_s = 0.0;
  int pairs = 0;
};

struct PrecisionAccumulator {
  std::vector<LineSpread> lines;
  std::vector<CircleSpread> circles;
  int frames = 0, renders = 0;
  int renders_equal_to_dataset = 0;  // repeat 0 reproduces the dataset's images exactly
  double render_s = 0.0, noise_s = 0.0, recognise_s = 0.0;
};

// The spread of the frame's reconstructions over options.precision_renders renders that differ
// only in sensor noise: radiance path traced once, the sensor applied per render.
void PrecisionOfFrame(const StereoCommandOptions& options,
                      const scenes::FrameTruth& frame,
                      scenes::PartResolver& resolver,
                      const recog::PrimitiveOptions& primitive_options,
                      const recog::StereoOptions& stereo,
                      const recog::StereoCameras& cameras,
                      const std::vector<TruthSegment>& truth,
                      const std::vector<TruthCircle>& truth_circles,
                      PrecisionAccumulator& total) {
  recog::GuidedEllipseOptions guided;
  guided.enabled = options.guided_ellipses;
  auto start = std::chrono::steady_clock::now();
  const scenes::ResolvedScene resolved = scenes::ResolveScene(resolver, frame.scene);
  const sim::StereoRadiance radiance = sim::RenderStereoRadiance(frame.scene, resolved);
  total.render_s += SecondsSince(start);
  std::vector<PrecisionTruthSegment> segments;
  for (const TruthSegment& s : truth) segments.push_back({s.a, s.b});
  std::vector<cad::Circle3d> circles;
  for (const TruthCircle& c : truth_circles) circles.push_back(c.circle);
  std::vector<RenderedLine> lines;
  std::vector<RenderedCircle> found_circles;
  for (int repeat = 0; repeat < options.precision_renders; ++repeat) {
    start = std::chrono::steady_clock::now();
    const scenes::GrayImage left_gray = sim::NoisyGrayImage(radiance, radiance.left, 0, repeat);
    const scenes::GrayImage right_gray = sim::NoisyGrayImage(radiance, radiance.right, 1, repeat);
    total.noise_s += SecondsSince(start);
    if (repeat == 0 && left_gray.pixels == frame.left.gray.pixels &&
        right_gray.pixels == frame.right.gray.pixels) {
      ++total.renders_equal_to_dataset;
    }
    start = std::chrono::steady_clock::now();
    const auto as_mat = [](const scenes::GrayImage& image) {
      return cv::Mat(
          image.height_px, image.width_px, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
    };
    recog::ImagePrimitives left = recog::DetectPrimitives(primitive_options, as_mat(left_gray));
    recog::ImagePrimitives right = recog::DetectPrimitives(primitive_options, as_mat(right_gray));
    recog::CompleteEllipsesAcrossViews(
        guided, primitive_options.ellipses, stereo, cameras, left, right);
    const recog::StereoResult result = recog::ReconstructStereo(stereo, cameras, left, right);
    total.recognise_s += SecondsSince(start);
    const recog::ObservedWireframe& wireframe = result.wireframe;
    std::vector<std::array<Eigen::Vector3d, 2>> ends;
    std::vector<double> angles_deg;
    for (size_t k = 0; k < wireframe.edges.size(); ++k) {
      ends.push_back({wireframe.vertices_mm[wireframe.edges[k].start],
                      wireframe.vertices_mm[wireframe.edges[k].end]});
      angles_deg.push_back(result.lines.lines[k].epipolar_angle_rad * 180.0 / M_PI);
    }
    const std::vector<RenderedLine> render_lines =
        AssociateLines(repeat, segments, ends, angles_deg, options.match_mm);
    lines.insert(lines.end(), render_lines.begin(), render_lines.end());
    std::vector<cad::Circle3d> render_circles;
    for (const recog::ObservedCircle& c : wireframe.circles) render_circles.push_back(c.circle);
    const std::vector<RenderedCircle> associated =
        AssociateCircles(repeat, circles, render_circles);
    found_circles.insert(found_circles.end(), associated.begin(), associated.end());
    ++total.renders;
  }
  const int min_renders = options.precision_min_renders > 0
                              ? options.precision_min_renders
                              : std::max(2, options.precision_renders / 2);
  for (const LineSpread& s : LineSpreads(lines, segments, min_renders)) total.lines.push_back(s);
  for (const CircleSpread& s : CircleSpreads(found_circles, circles, min_renders)) {
    total.circles.push_back(s);
  }
  ++total.frames;
}

// The precision table and its JSON.
nlohmann::json ReportPrecision(const StereoCommandOptions& options,
                               const PrecisionAccumulator& total) {
  std::cout << fmt::format(
      "  precision over {} renders per frame with independent sensor noise ({} frames; radiance "
      "path traced once per frame, {}/{} first renders identical to the dataset's images):\n",
      options.precision_renders,
      total.frames,
      total.renders_equal_to_dataset,
      total.frames);
  std::cout << "    s.d. of a line's end points over the renders, mm, by its angle to the epipolar "
               "lines (total / perpendicular to the edge):\n";
  std::cout << fmt::format("    {:>12} {:>6} {:>9} {:>9} {:>9} {:>9}\n",
                           "angle (deg)",
                           "lines",
                           "median",
                           "mean",
                           "median ⊥",
                           "mean ⊥");
  constexpr size_t kBins = kPrecisionAngleBinsDeg.size() - 1;
  std::array<std::vector<double>, kBins> sd, across;
  std::vector<double> all_sd, all_across;
  for (const LineSpread& s : total.lines) {
    const int bin = PrecisionAngleBin(s.epipolar_angle_deg);
    sd[bin].push_back(s.end_point_sd_mm);
    across[bin].push_back(s.end_point_across_sd_mm);
    all_sd.push_back(s.end_point_sd_mm);
    all_across.push_back(s.end_point_across_sd_mm);
  }
  nlohmann::json bins = nlohmann::json::array();
  const auto row = [&](const std::string& label,
                       const std::vector<double>& total_sd,
                       const std::vector<double>& across_sd) {
    const Summary a = Summarise(total_sd), b = Summarise(across_sd);
    std::cout << fmt::format("    {:>12} {:>6} {:>9.3f} {:>9.3f} {:>9.3f} {:>9.3f}\n",
                             label,
                             a.count,
                             a.median,
                             a.mean,
                             b.median,
                             b.mean);
    return nlohmann::json{{"lines", a.count},
                          {"end_point_sd_mm", SummaryJson(a)},
                          {"end_point_across_sd_mm", SummaryJson(b)}};
  };
  for (size_t bin = 0; bin < kBins; ++bin) {
    const double lo = kPrecisionAngleBinsDeg[bin], hi = std::floor(kPrecisionAngleBinsDeg[bin + 1]);
    nlohmann::json b = row(fmt::format("{:.0f}–{:.0f}", lo, hi), sd[bin], across[bin]);
    b["angle_deg"] = {lo, hi};
    bins.push_back(b);
  }
  const nlohmann::json all = row("all", all_sd, all_across);
  std::vector<double> centre, radius, normal;
  for (const CircleSpread& s : total.circles) {
    centre.push_back(s.centre_sd_mm);
    radius.push_back(s.radius_sd_mm);
    normal.push_back(s.normal_sd_deg);
  }
  const Summary c = Summarise(centre), r = Summarise(radius), n = Summarise(normal);
  std::cout << fmt::format(
      "    circles: {} found in enough renders; s.d. over the renders, median / mean: centre "
      "{:.3f} / {:.3f} mm, radius {:.3f} / {:.3f} mm, normal {:.3f} / {:.3f} deg\n",
      c.count,
      c.median,
      c.mean,
      r.median,
      r.mean,
      n.median,
      n.mean);
  std::cout << fmt::format(
      "    time: path tracing {:.1f} s per frame, sensor {:.2f} s and 2-D + stereo {:.2f} s per "
      "render\n",
      total.render_s / std::max(1, total.frames),
      total.noise_s / std::max(1, total.renders),
      total.recognise_s / std::max(1, total.renders));
  return {{"renders_per_frame", options.precision_renders},
          {"frames", total.frames},
          {"first_render_equal_to_dataset", total.renders_equal_to_dataset},
          {"lines_by_epipolar_angle", bins},
          {"lines", all},
          {"circles",
           {{"count", c.count},
            {"centre_sd_mm", SummaryJson(c)},
            {"radius_sd_mm", SummaryJson(r)},
            {"normal_sd_deg", SummaryJson(n)}}}};
}

void Run(const StereoCommandOptions& options) {
  if (options.precision_renders > 0 && options.input == "truth") {
    throw std::invalid_argument(
        "--precision-renders needs --input detected: the truth primitives have no noise");
  }
  const scenes::DatasetReader reader(options.dataset);
  const scenes::StereoCalibration truth_calibration = reader.ReadCalibration();
  const scenes::StereoCalibration calibration =
      options.calibration.empty() ? truth_calibration
                                  : scenes::ReadCalibrationFile(options.calibration);
  const recog::StereoCameras cameras = recog::StereoCamerasFromRig(calibration.rig);
  // The true left camera, for back-projecting the ground-truth features, in its own frame.
  scenes::PinholeCamera true_left = truth_calibration.rig.left;
  true_left.world_from_cam = Eigen::Isometry3d::Identity();

  recog::StereoOptions stereo = recog::PalletStereoOptions(calibration.rig);
  // The 2-D stage tuned for rendered images (`palletlab primitives --preset render`).
  const recog::PrimitiveOptions primitive_options =
      recog::RenderedImagePrimitiveOptions(recog::EdgeMethod::kThesis);
  stereo.circles.method = options.circle_method == "closed-form"
                              ? recog::CircleStereoMethod::kClosedForm
                              : recog::CircleStereoMethod::kThesis;
  stereo.lines.near_epipolar_angle_rad = options.near_epipolar_deg * M_PI / 180.0;
  stereo.lines.max_plane_e = options.max_plane_e;
  stereo.lines.use_polarity = !options.no_polarity;
  stereo.lines.min_length_px = options.min_line_px;
  // The truth primitives have no junctions, so no corners to check near-epipolar lines at.
  stereo.lines.near_epipolar_needs_corners =
      !options.near_epipolar_anywhere && options.input != "truth";
  stereo.lines.end_points = options.line_end_points == "overlap"
                                ? recog::LineStereoOptions::EndPoints::kOverlap
                                : recog::LineStereoOptions::EndPoints::kAverage;
  stereo.lines.uniqueness = options.line_uniqueness == "assignment"
                                ? recog::LineStereoOptions::Uniqueness::kAssignment
                                : recog::LineStereoOptions::Uniqueness::kMutualBest;
  stereo.lines.unique_tie_confidence = options.unique_tie_confidence;
  stereo.Check();
  recog::GuidedEllipseOptions guided;
  guided.enabled = options.guided_ellipses;

  std::vector<int> frame_ids = SelectFrames(reader.FrameIds(), options.frames, options.dataset);
  std::map<int, const cad::Part*> parts;
  const std::vector<cad::Part> models = reader.ReadModels();
  for (const cad::Part& part : models) parts[part.obj_id] = &part;
  const std::filesystem::path out(options.out_dir);
  if (!options.out_dir.empty()) std::filesystem::create_directories(out);

  Accumulator total;
  PrecisionAccumulator precision;
  scenes::PartResolver resolver(scenes::ResolveOptions{});
  for (const int im_id : frame_ids) {
    const scenes::FrameTruth frame = reader.ReadFrame(im_id);
    scenes::CheckGrayImagesMatchRig(
        frame,
        calibration.rig,
        options.calibration.empty() ? reader.CalibrationFile().string() : options.calibration);
    const auto as_mat = [](const scenes::GrayImage& image) {
      return cv::Mat(
          image.height_px, image.width_px, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
    };
    auto start = std::chrono::steady_clock::now();
    const bool truth_input = options.input == "truth";
    recog::ImagePrimitives left =
        truth_input ? TruthPrimitives(frame.left)
                    : recog::DetectPrimitives(primitive_options, as_mat(frame.left.gray));
    recog::ImagePrimitives right =
        truth_input ? TruthPrimitives(frame.right)
                    : recog::DetectPrimitives(primitive_options, as_mat(frame.right.gray));
    total.primitives_s += SecondsSince(start);
    start = std::chrono::steady_clock::now();
    // As recognize does; the truth primitives have no edge map, so nothing is added to them.
    recog::CompleteEllipsesAcrossViews(
        guided, primitive_options.ellipses, stereo, cameras, left, right);
    const recog::StereoResult result = recog::ReconstructStereo(stereo, cameras, left, right);
    total.stereo_s += SecondsSince(start);
    total.lines_s += result.times.lines_s;
    total.circles_s += result.times.circles_s;
    ++total.pairs;
    const recog::ObservedWireframe& wireframe = result.wireframe;

    // Lines against the visible model edges.
    const std::vector<TruthSegment> truth =
        TruthSegments(frame, parts, true_left, options.min_visible_px);
    std::map<std::pair<int, int>, bool> recalled;  // (instance, model edge) → recalled
    for (const TruthSegment& s : truth) {
      if (s.counts_for_recall) recalled.emplace(std::pair{s.instance, s.model_edge}, false);
    }
    nlohmann::json edges_json = nlohmann::json::array();
    for (size_t k = 0; k < wireframe.edges.size(); ++k) {
      const recog::ObservedEdge& edge = wireframe.edges[k];
      const Eigen::Vector3d& a = wireframe.vertices_mm[edge.start];
      const Eigen::Vector3d& b = wireframe.vertices_mm[edge.end];
      const double angle_deg = result.lines.lines[k].epipolar_angle_rad * 180.0 / M_PI;
      ++total.lines;
      if (edge.near_epipolar) ++total.near_epipolar_lines;
      // The model edge nearest to the line as a whole (sum of its end points' distances).
      const TruthSegment* nearest = nullptr;
      double best = std::numeric_limits<double>::infinity();
      for (const TruthSegment& s : truth) {
        const double d = DistanceToSegment(a, s) + DistanceToSegment(b, s);
        if (d < best) {
          best = d;
          nearest = &s;
        }
      }
      nlohmann::json edge_json = {
          {"start", edge.start},
          {"end", edge.end},
          {"confidence", edge.confidence},
          {"near_epipolar", edge.near_epipolar},
          {"polarity", edge.polarity},
          {"left_segment", edge.left_segment},
          {"right_segment", edge.right_segment},
          {"epipolar_angle_deg", angle_deg},
          // The line's own end points, before continuity merged them.
          {"line_mm",
           {Vector(result.lines.lines[k].start_mm), Vector(result.lines.lines[k].end_mm)}}};
      if (!nearest) ++total.lines_unscored;
      if (nearest) {
        const double da = DistanceToSegment(a, *nearest), db = DistanceToSegment(b, *nearest);
        edge_json["end_point_errors_mm"] = {da, db};
        // The nearest truth piece and each end point's position along it (0 at a, 1 at b) and
        // distance across it, for analysing the errors (extension beyond the piece vs depth).
        const Eigen::Vector3d piece = nearest->b - nearest->a;
        const auto along = [&](const Eigen::Vector3d& p) {
          return (p - nearest->a).dot(piece) / piece.squaredNorm();
        };
        const auto across = [&](const Eigen::Vector3d& p) {
          return (p - nearest->a - along(p) * piece).norm();
        };
        edge_json["truth"] = {{"instance", nearest->instance},
                              {"model_edge", nearest->model_edge},
                              {"a_mm", Vector(nearest->a)},
                              {"b_mm", Vector(nearest->b)},
                              {"model_edge_t", {nearest->t_a, nearest->t_b}},
                              {"end_point_t", {along(a), along(b)}},
                              {"end_point_across_mm", {across(a), across(b)}}};
        size_t bin = 0;
        while (bin + 2 < kAngleBinsDeg.size() && angle_deg >= kAngleBinsDeg[bin + 1]) ++bin;
        for (const double d : {da, db}) {
          total.end_point_errors.push_back(d);
          total.end_point_errors_by_bin[bin].push_back(d);
        }
        if (std::max(da, db) <= options.match_mm) {
          ++total.lines_matched;
          total.matched_end_point_errors.push_back(da);
          total.matched_end_point_errors.push_back(db);
          const auto it = recalled.find({nearest->instance, nearest->model_edge});
          if (it != recalled.end()) it->second = true;
        }
      }
      edges_json.push_back(edge_json);
    }
    total.recall_edges += static_cast<int>(recalled.size());
    for (const auto& [key, found] : recalled) total.recalled_edges += found ? 1 : 0;

    // Circles against the model circles.
    const std::vector<TruthCircle> truth_circles = TruthCircles(frame, parts);
    std::vector<bool> circle_found(truth_circles.size(), false);
    for (const TruthCircle& t : truth_circles) total.visible_circles += t.visible ? 1 : 0;
    nlohmann::json circles_json = nlohmann::json::array();
    for (const recog::ObservedCircle& c : wireframe.circles) {
      ++total.circles;
      nlohmann::json circle_json = {{"centre_mm", Vector(c.circle.centre_mm)},
                                    {"normal", Vector(c.circle.normal)},
                                    {"radius_mm", c.circle.radius_mm},
                                    {"fit_residual", c.fit_residual},
                                    {"left_ellipse", c.left_ellipse},
                                    {"right_ellipse", c.right_ellipse}};
      int nearest = -1;
      double best = std::numeric_limits<double>::infinity();
      // The nearest model circle by centre and radius together (concentric circles differ only
      // in radius).
      for (size_t t = 0; t < truth_circles.size(); ++t) {
        const double d = (truth_circles[t].circle.centre_mm - c.circle.centre_mm).norm() +
                         std::abs(truth_circles[t].circle.radius_mm - c.circle.radius_mm);
        if (d < best) {
          best = d;
          nearest = static_cast<int>(t);
        }
      }
      if (nearest >= 0 && best <= truth_circles[nearest].circle.radius_mm) {
        const cad::Circle3d& t = truth_circles[nearest].circle;
        ++total.circles_matched;
        const double centre_pct = 100.0 * (t.centre_mm - c.circle.centre_mm).norm() / t.radius_mm;
        const double radius_pct = 100.0 * std::abs(c.circle.radius_mm - t.radius_mm) / t.radius_mm;
        const double normal_deg =
            std::acos(std::min(1.0, std::abs(c.circle.normal.normalized().dot(t.normal)))) * 180 /
            M_PI;
        total.centre_error_pct.push_back(centre_pct);
        total.radius_error_pct.push_back(radius_pct);
        total.normal_error_deg.push_back(normal_deg);
        if (truth_circles[nearest].visible) circle_found[nearest] = true;
        circle_json["errors"] = {
            {"centre_pct", centre_pct}, {"radius_pct", radius_pct}, {"normal_deg", normal_deg}};
      }
      circles_json.push_back(circle_json);
    }
    for (size_t t = 0; t < truth_circles.size(); ++t) total.recalled_circles += circle_found[t];
    if (options.precision_renders > 0) {
      PrecisionOfFrame(options,
                       frame,
                       resolver,
                       primitive_options,
                       stereo,
                       cameras,
                       truth,
                       truth_circles,
                       precision);
    }

    if (!options.out_dir.empty()) {
      nlohmann::json vertices_json = nlohmann::json::array();
      for (const Eigen::Vector3d& v : wireframe.vertices_mm) vertices_json.push_back(Vector(v));
      const auto segments_json = [](const recog::ImagePrimitives& primitives) {
        nlohmann::json list = nlohmann::json::array();
        for (const recog::LineSegment2d& s : primitives.lines.segments) {
          list.push_back({s.start_px.x(), s.start_px.y(), s.end_px.x(), s.end_px.y(), s.polarity});
        }
        return list;
      };
      const nlohmann::json frame_json = {{"im_id", im_id},
                                         {"left_segments_px", segments_json(left)},
                                         {"right_segments_px", segments_json(right)},
                                         {"frame", "left camera, mm"},
                                         {"vertices_mm", vertices_json},
                                         {"edges", edges_json},
                                         {"circles", circles_json},
                                         {"stereo_s", result.times.TotalSeconds()}};
      cad::WriteFileAtomically(out / fmt::format("stereo_{:06}.json", im_id),
                               frame_json.dump(1) + "\n");
    }
    spdlog::debug("frame {}: {} + {} segments, {} + {} ellipses → {} lines, {} circles",
                  im_id,
                  left.lines.segments.size(),
                  right.lines.segments.size(),
                  left.ellipses.size(),
                  right.ellipses.size(),
                  wireframe.edges.size(),
                  wireframe.circles.size());
  }

  // The table.
  const double pairs = std::max(1, total.pairs);
  std::cout << fmt::format(
      "palletlab stereo: {} pairs of {}, {} primitives, circles by the {} method, calibration "
      "{}\n",
      total.pairs,
      options.dataset,
      options.input,
      options.circle_method,
      options.calibration.empty() ? "of the dataset" : options.calibration);
  std::cout << fmt::format(
      "  lines: {} reconstructed ({} near-epipolar, {} in frames without a visible model edge), {} "
      "within {} mm of a model edge; recall {}/{} visible edges ≥ {} px in both views ({:.1f} %)\n",
      total.lines,
      total.near_epipolar_lines,
      total.lines_unscored,
      total.lines_matched,
      options.match_mm,
      total.recalled_edges,
      total.recall_edges,
      options.min_visible_px,
      total.recall_edges > 0 ? 100.0 * total.recalled_edges / total.recall_edges : 0.0);
  std::cout << "  end-point distance to the nearest visible model edge, mm, by the line's angle "
               "to the epipolar lines:\n";
  std::cout << fmt::format(
      "    {:>12} {:>7} {:>8} {:>8} {:>8}\n", "angle (deg)", "points", "median", "mean", "p95");
  nlohmann::json bins_json = nlohmann::json::array();
  for (size_t bin = 0; bin + 1 < kAngleBinsDeg.size(); ++bin) {
    const Summary s = Summarise(total.end_point_errors_by_bin[bin]);
    const std::string label =
        fmt::format("{:.0f}–{:.0f}", kAngleBinsDeg[bin], std::floor(kAngleBinsDeg[bin + 1]));
    std::cout << fmt::format(
        "    {:>12} {:>7} {:>8.3f} {:>8.3f} {:>8.3f}\n", label, s.count, s.median, s.mean, s.p95);
    nlohmann::json b = SummaryJson(s);
    b["angle_deg"] = {kAngleBinsDeg[bin], std::floor(kAngleBinsDeg[bin + 1])};
    bins_json.push_back(b);
  }
  const Summary all = Summarise(total.end_point_errors);
  std::cout << fmt::format("    {:>12} {:>7} {:>8.3f} {:>8.3f} {:>8.3f}\n",
                           "all",
                           all.count,
                           all.median,
                           all.mean,
                           all.p95);
  const Summary matched = Summarise(total.matched_end_point_errors);
  std::cout << fmt::format("    {:>12} {:>7} {:>8.3f} {:>8.3f} {:>8.3f}   (lines within {} mm)\n",
                           "matched",
                           matched.count,
                           matched.median,
                           matched.mean,
                           matched.p95,
                           options.match_mm);
  const Summary centre = Summarise(total.centre_error_pct);
  const Summary radius = Summarise(total.radius_error_pct);
  const Summary normal = Summarise(total.normal_error_deg);
  std::cout << fmt::format(
      "  circles: {} reconstructed, {} on a model circle; recall {}/{} circles visible in both "
      "views\n",
      total.circles,
      total.circles_matched,
      total.recalled_circles,
      total.visible_circles);
  std::cout << fmt::format("    {:>18} {:>8} {:>8} {:>8}\n", "", "median", "mean", "p95");
  std::cout << fmt::format("    {:>18} {:>8.2f} {:>8.2f} {:>8.2f}\n",
                           "centre (% radius)",
                           centre.median,
                           centre.mean,
                           centre.p95);
  std::cout << fmt::format("    {:>18} {:>8.2f} {:>8.2f} {:>8.2f}\n",
                           "radius (%)",
                           radius.median,
                           radius.mean,
                           radius.p95);
  std::cout << fmt::format("    {:>18} {:>8.2f} {:>8.2f} {:>8.2f}\n",
                           "normal (deg)",
                           normal.median,
                           normal.mean,
                           normal.p95);
  std::cout << fmt::format(
      "  time per pair (one core): primitives {:.1f} ms (both images), stereo {:.2f} ms (lines "
      "{:.2f}, circles {:.2f})\n",
      1000 * total.primitives_s / pairs,
      1000 * total.stereo_s / pairs,
      1000 * total.lines_s / pairs,
      1000 * total.circles_s / pairs);

  const nlohmann::json precision_json =
      options.precision_renders > 0 ? ReportPrecision(options, precision) : nlohmann::json();

  if (!options.out_dir.empty()) {
    nlohmann::json summary = {
        {"dataset", options.dataset},
        {"calibration", options.calibration.empty() ? "dataset" : options.calibration},
        {"circle_method", options.circle_method},
        {"pairs", total.pairs},
        {"lines",
         {{"reconstructed", total.lines},
          {"near_epipolar", total.near_epipolar_lines},
          {"unscored", total.lines_unscored},
          {"matched", total.lines_matched},
          {"match_mm", options.match_mm},
          {"recall_edges", total.recall_edges},
          {"recalled_edges", total.recalled_edges},
          {"end_point_error_mm", SummaryJson(all)},
          {"matched_end_point_error_mm", SummaryJson(matched)},
          {"end_point_error_mm_by_epipolar_angle", bins_json}}},
        {"circles",
         {{"reconstructed", total.circles},
          {"matched", total.circles_matched},
          {"visible", total.visible_circles},
          {"recalled", total.recalled_circles},
          {"centre_error_pct", SummaryJson(centre)},
          {"radius_error_pct", SummaryJson(radius)},
          {"normal_error_deg", SummaryJson(normal)}}},
        {"time_per_pair_ms",
         {{"primitives", 1000 * total.primitives_s / pairs},
          {"stereo", 1000 * total.stereo_s / pairs},
          {"lines", 1000 * total.lines_s / pairs},
          {"circles", 1000 * total.circles_s / pairs}}}};
    if (options.precision_renders > 0) summary["precision"] = precision_json;
    cad::WriteFileAtomically(out / "stereo_summary.json", summary.dump(2) + "\n");
    std::cout << "  wrote " << total.pairs << " frame files and stereo_summary.json to "
              << std::filesystem::absolute(out).string() << "\n";
  }
}

}  // namespace

Command AddStereoCommand(CLI::App& parent) {
  auto options = std::make_shared<StereoCommandOptions>();
  CLI::App* app = parent.add_subcommand(
      "stereo",
      "Line and circle stereo (thesis §4.4-4.5) on a dataset's frames: the observed 3-D wireframe "
      "per pair, scored against the ground truth");
  app->add_option("--dataset", options->dataset, "Dataset folder")->required();
  app->add_option("--calibration",
                  options->calibration,
                  "Stereo calibration file (calibration.yml format); default the dataset's own");
  app->add_option("--frames", options->frames, "Only frames a to b − 1, as a:b");
  app->add_option("--out", options->out_dir, "Folder for the per-frame JSON and the summary");
  app->add_option("--circle-method", options->circle_method, "Circle stereo: thesis or closed-form")
      ->check(CLI::IsMember({"thesis", "closed-form"}))
      ->capture_default_str();
  app->add_option("--near-epipolar-deg",
                  options->near_epipolar_deg,
                  "Lines closer than this to the epipolar direction use the end-point method")
      ->check(CLI::Range(0.0, 90.0))
      ->capture_default_str();
  app->add_option("--max-plane-e",
                  options->max_plane_e,
                  "Largest confidence value E (thesis eq. 19) of a plane-crossing line")
      ->check(Positive())
      ->capture_default_str();
  app->add_option("--input",
                  options->input,
                  "2-D primitives: detected in the images, or the ground-truth visible features "
                  "(truth; isolates the stereo stage's error)")
      ->check(CLI::IsMember({"detected", "truth"}))
      ->capture_default_str();
  app->add_option("--line-end-points",
                  options->line_end_points,
                  "Plane-crossing lines: average (thesis Fig. 4-10, E threshold, one partner) or "
                  "overlap (overlap threshold, end points where both views see the edge, several "
                  "partners along disjoint parts)")
      ->check(CLI::IsMember({"average", "overlap"}))
      ->capture_default_str();
  app->add_option("--line-uniqueness",
                  options->line_uniqueness,
                  "Plane-crossing lines with average end points: mutual-best (thesis: each "
                  "segment's best partner, kept when mutual) or assignment (the one-to-one pairing "
                  "of largest total confidence; the recogniser's setting)")
      ->check(CLI::IsMember({"mutual-best", "assignment"}))
      ->capture_default_str();
  app->add_option("--unique-tie-confidence",
                  options->unique_tie_confidence,
                  "Also keep partners rated within this confidence of the chosen one (the "
                  "recogniser uses 0.02)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app->add_option("--min-line-px",
                  options->min_line_px,
                  "Both image segments of a line pair must be at least this long, pixels")
      ->check(NonNegative())
      ->capture_default_str();
  app->add_flag("--no-polarity", options->no_polarity, "Do not use the polarity constraint");
  app->add_flag("--guided-ellipses,!--no-guided-ellipses",
                options->guided_ellipses,
                "Complete each image's ellipses from the other image's before circle stereo, as "
                "recognize does (recog/guided_ellipses.h; default on)");
  app->add_flag("--near-epipolar-anywhere",
                options->near_epipolar_anywhere,
                "Keep near-epipolar lines whose ends are not at corners seen alike in both views "
                "(always with --input truth, whose primitives have no junctions)");
  app->add_option("--match-mm",
                  options->match_mm,
                  "A line whose end points are this close to a model edge counts as found, mm")
      ->check(Positive())
      ->capture_default_str();
  app->add_option("--precision-renders",
                  options->precision_renders,
                  "Also measure the precision: re-render each frame this many times with "
                  "independent sensor noise (radiance traced once) and report the spread of every "
                  "line and circle; 0 = off (thesis: 10)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  app->add_option("--precision-min-renders",
                  options->precision_min_renders,
                  "A feature found in fewer renders gets no spread; 0 = half the renders (at "
                  "least 2)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  return {app, [options] { Run(*options); }};
}

}  // namespace palletlab::tools
