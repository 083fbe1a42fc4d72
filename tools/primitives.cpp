// `palletlab primitives --dataset DIR`: runs the 2-D stage (recog/primitives.h, thesis
// §4.2.2–4.3.3) on every image of a dataset, scores it against the feature ground truth
// (recog/primitive_scoring.h), runs OpenCV's peers on the same images — the LSD line segment
// detector and, where the installed contrib has it, ximgproc's EdgeDrawing (EDLines + EDCircles)
// — and prints the side-by-side table; --out adds a JSON summary and one overlay PNG per image.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#if PALLETLAB_HAVE_XIMGPROC
#include <opencv2/ximgproc/edge_drawing.hpp>
#endif

#include "cad/file_io.h"
#include "recog/guided_ellipses.h"
#include "recog/limb_truth.h"
#include "recog/primitive_scoring.h"
#include "recog/primitives.h"
#include "recog/stereo.h"
#include "recog/wireframe_matcher.h"
#include "scenes/calibration_file.h"
#include "scenes/dataset_reader.h"
#include "tools/command.h"
#include "tools/frame_range.h"
#include "tools/number_checks.h"
#include "tools/progress_bar.h"

namespace palletlab::tools {
namespace {

struct PrimitivesCommandOptions {
  std::string dataset;
  std::string frames;
  std::string out_dir;
  std::string method = "thesis";
  std::string preset = "render";
  bool peers = true;
  double max_line_distance_px = recog::PrimitiveScoringOptions{}.max_line_distance_px;
  double max_line_angle_deg =
      recog::PrimitiveScoringOptions{}.max_line_angle_rad * 180.0 / std::numbers::pi;
  double min_minor_axis_px = recog::PrimitiveScoringOptions{}.min_minor_axis_px;
  std::optional<double> weak_min_length_px;    // overrides the preset's LineFitOptions field
  std::optional<double> sigma_per_noise_grey;  // overrides the preset's EdgeOptions field
  bool guided_ellipses = true;                 // recog::GuidedEllipseOptions::enabled
  bool limbs = true;  // score silhouette lines of the parts' cylinders (recog/limb_truth.h)
};

// The two grey images of a stereo pair, left first.
using ImagePair = std::array<cv::Mat, 2>;
using PairPrimitives = std::array<recog::DetectedPrimitives, 2>;

// One detector run on the two images of a pair: ours completes each image's ellipses from the
// other's (recog/guided_ellipses.h); the peers see each image alone.
struct Detector {
  std::string name;   // key in the JSON summary
  std::string label;  // in the table
  std::function<PairPrimitives(const ImagePair&)> detect;
};

// CPU seconds of the calling thread: on a shared machine wall-clock time says more about the
// other processes than about the detector (every detector runs on this one thread).
double ThreadCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

recog::LineSegment2d Segment(double x0, double y0, double x1, double y1) {
  recog::LineSegment2d line;
  line.start_px = {x0, y0};
  line.end_px = {x1, y1};
  return line;
}

// A detector of single images run on both images of a pair, each timed on its own.
std::function<PairPrimitives(const ImagePair&)> EachImage(
    std::function<recog::DetectedPrimitives(const cv::Mat&)> detect) {
  return [detect = std::move(detect)](const ImagePair& pair) {
    PairPrimitives found;
    for (size_t side = 0; side < 2; ++side) {
      const double start_s = ThreadCpuSeconds();
      found[side] = detect(pair[side]);
      found[side].seconds = ThreadCpuSeconds() - start_s;
    }
    return found;
  };
}

// Our 2-D stage on both images, then, with `guided` enabled, the guided completion of each
// image's ellipses from the other's. Each image's time is its own DetectPrimitives plus half
// the completion's. `our_stage_sums` receives the sum over images of the stage times
// (wall-clock, as DetectPrimitives measures them; the completion's under guided_ellipses_s),
// so that the summary can say where the time goes.
struct OurStageSums {
  recog::StageTimes detector;
  double guided_ellipses_s = 0.0;
};

Detector Ours(const recog::PrimitiveOptions& ours,
              const std::string& label,
              const recog::GuidedEllipseOptions& guided,
              const std::optional<recog::StereoCameras>& cameras,
              const recog::StereoOptions& stereo,
              const std::shared_ptr<OurStageSums>& sums) {
  return {"ours", label, [=](const ImagePair& pair) {
            std::array<recog::ImagePrimitives, 2> found;
            std::array<double, 2> seconds{};
            for (size_t side = 0; side < 2; ++side) {
              const double start_s = ThreadCpuSeconds();
              found[side] = recog::DetectPrimitives(ours, pair[side]);
              seconds[side] = ThreadCpuSeconds() - start_s;
              sums->detector.edges_s += found[side].times.edges_s;
              sums->detector.chains_s += found[side].times.chains_s;
              sums->detector.lines_s += found[side].times.lines_s;
              sums->detector.ellipses_s += found[side].times.ellipses_s;
            }
            if (guided.enabled && cameras) {
              const double start_s = ThreadCpuSeconds();
              recog::CompleteEllipsesAcrossViews(
                  guided, ours.ellipses, stereo, *cameras, found[0], found[1]);
              const double guided_s = ThreadCpuSeconds() - start_s;
              sums->guided_ellipses_s += guided_s;
              for (double& s : seconds) s += 0.5 * guided_s;
            }
            PairPrimitives detected;
            for (size_t side = 0; side < 2; ++side) {
              detected[side] = recog::DetectedPrimitives{
                  found[side].lines.segments, found[side].ellipses, seconds[side]};
            }
            return detected;
          }};
}

std::vector<Detector> Detectors(Detector ours, bool peers) {
  std::vector<Detector> detectors;
  detectors.push_back(std::move(ours));
  if (!peers) return detectors;
  detectors.push_back({"lsd", "OpenCV LSD", EachImage([](const cv::Mat& grey) {
                         const cv::Ptr<cv::LineSegmentDetector> lsd =
                             cv::createLineSegmentDetector(cv::LSD_REFINE_STD);
                         std::vector<cv::Vec4f> lines;
                         lsd->detect(grey, lines);
                         recog::DetectedPrimitives found;
                         // LSD's coordinates have their origin at the centre of pixel
                         // (0, 0), as ours (a step between columns 100 and 101 comes out at
                         // x = 100.45 in OpenCV 4.6).
                         for (const cv::Vec4f& l : lines) {
                           found.lines.push_back(Segment(l[0], l[1], l[2], l[3]));
                         }
                         return found;
                       })});
#if PALLETLAB_HAVE_XIMGPROC
  detectors.push_back({"edge_drawing", "OpenCV EdgeDrawing", EachImage([](const cv::Mat& grey) {
                         const cv::Ptr<cv::ximgproc::EdgeDrawing> ed =
                             cv::ximgproc::createEdgeDrawing();
                         ed->detectEdges(grey);
                         std::vector<cv::Vec4f> lines;
                         ed->detectLines(lines);
                         std::vector<cv::Vec6d> ellipses;
                         ed->detectEllipses(ellipses);
                         recog::DetectedPrimitives found;
                         for (const cv::Vec4f& l : lines)
                           found.lines.push_back(Segment(l[0], l[1], l[2], l[3]));
                         // (xc, yc, r, 0, 0, 0) for a circle; (xc, yc, 0, a, b, θ in degrees) for
                         // an ellipse whose semi-axis a lies at θ.
                         for (const cv::Vec6d& e : ellipses) {
                           recog::Ellipse2d ellipse;
                           ellipse.centre_px = {e[0], e[1]};
                           if (e[2] > 0) {
                             ellipse.semi_axes_px = {e[2], e[2]};
                           } else {
                             ellipse.semi_axes_px = {std::max(e[3], e[4]), std::min(e[3], e[4])};
                             ellipse.angle_rad = e[5] * std::numbers::pi / 180.0 +
                                                 (e[3] >= e[4] ? 0.0 : std::numbers::pi / 2);
                             ellipse.angle_rad = std::fmod(ellipse.angle_rad + 2 * std::numbers::pi,
                                                           std::numbers::pi);
                           }
                           found.ellipses.push_back(ellipse);
                         }
                         return found;
                       })});
#endif
  return detectors;
}

// Lines drawn with 4 fractional bits, so that sub-pixel positions show in the overlays.
constexpr int kShift = 4;
cv::Point Fixed(double x, double y) {
  return {static_cast<int>(std::lround(x * (1 << kShift))),
          static_cast<int>(std::lround(y * (1 << kShift)))};
}

void DrawLine(cv::Mat& image,
              const Eigen::Vector2d& a,
              const Eigen::Vector2d& b,
              const cv::Scalar& colour) {
  cv::line(image, Fixed(a.x(), a.y()), Fixed(b.x(), b.y()), colour, 1, cv::LINE_AA, kShift);
}

void DrawEllipse(cv::Mat& image, const recog::Ellipse2d& e, const cv::Scalar& colour) {
  if (!(e.semi_axes_px.minCoeff() > 0) || !(e.semi_axes_px.maxCoeff() < 1e5)) return;
  const cv::RotatedRect box(
      cv::Point2f(static_cast<float>(e.centre_px.x()), static_cast<float>(e.centre_px.y())),
      cv::Size2f(static_cast<float>(2 * e.semi_axes_px.x()),
                 static_cast<float>(2 * e.semi_axes_px.y())),
      static_cast<float>(e.angle_rad * 180.0 / std::numbers::pi));
  cv::ellipse(image, box, colour, 1, cv::LINE_AA);
}

const cv::Scalar kGreen(0, 200, 0), kRed(0, 0, 255), kBlue(255, 120, 0), kYellow(0, 220, 255),
    kMagenta(255, 0, 255), kCyan(255, 255, 0);

// Ground truth: pieces found green, missed red, too short to count blue; limb pieces and circles
// likewise.
cv::Mat TruthPanel(const cv::Mat& grey,
                   const recog::PrimitiveScoringOptions& scoring,
                   const scenes::ViewFeatures& truth,
                   const recog::ViewLimbs& limbs,
                   const recog::PrimitiveScore& score) {
  cv::Mat panel;
  cv::cvtColor(grey, panel, cv::COLOR_GRAY2BGR);
  for (const recog::TruthLimbScore& t : score.truth_limb_scores) {
    const Eigen::Vector4d& s = limbs[t.instance][t.limb].segments_px[t.piece];
    DrawLine(panel, s.head<2>(), s.tail<2>(), !t.eligible ? kBlue : t.found ? kGreen : kRed);
  }
  std::map<std::tuple<int, int, int>, bool> found;
  for (const recog::LineMatch& m : score.line_matches) found[{m.instance, m.edge, m.piece}] = true;
  std::map<std::pair<int, int>, bool> circle_found;
  for (const recog::EllipseMatch& m : score.ellipse_matches)
    circle_found[{m.instance, m.circle}] = true;
  for (int i = 0; i < static_cast<int>(truth.size()); ++i) {
    for (int e = 0; e < static_cast<int>(truth[i].lines.size()); ++e) {
      const auto& pieces = truth[i].lines[e].segments_px;
      for (int k = 0; k < static_cast<int>(pieces.size()); ++k) {
        const Eigen::Vector4d& s = pieces[k];
        const bool counted = (s.tail<2>() - s.head<2>()).norm() > scoring.min_truth_line_length_px;
        const cv::Scalar colour = !counted ? kBlue : found.contains({i, e, k}) ? kGreen : kRed;
        DrawLine(panel, s.head<2>(), s.tail<2>(), colour);
      }
    }
    for (int c = 0; c < static_cast<int>(truth[i].circles.size()); ++c) {
      const auto ellipse = recog::EllipseFromConic(truth[i].circles[c].conic);
      if (!ellipse) continue;
      const bool counted =
          recog::VisibleFraction(truth[i].circles[c]) >= scoring.min_circle_visible_fraction &&
          2 * ellipse->semi_axes_px.x() >= scoring.min_major_axis_px &&
          2 * ellipse->semi_axes_px.y() >= scoring.min_minor_axis_px;
      DrawEllipse(panel,
                  *ellipse,
                  !counted                        ? kBlue
                  : circle_found.contains({i, c}) ? kGreen
                                                  : kRed);
    }
  }
  return panel;
}

// Detections: true lines green, false red, too short to count yellow; ellipses true cyan, false
// magenta.
cv::Mat DetectionPanel(const cv::Mat& grey,
                       const recog::PrimitiveScoringOptions& scoring,
                       const recog::DetectedPrimitives& detected,
                       const recog::PrimitiveScore& score,
                       const std::string& label) {
  cv::Mat panel;
  cv::cvtColor(grey, panel, cv::COLOR_GRAY2BGR);
  for (size_t d = 0; d < detected.lines.size(); ++d) {
    const recog::LineSegment2d& l = detected.lines[d];
    const cv::Scalar colour = l.LengthPx() < scoring.min_detected_line_length_px ? kYellow
                              : score.line_is_true[d]                            ? kGreen
                                                                                 : kRed;
    DrawLine(panel, l.start_px, l.end_px, colour);
  }
  for (size_t d = 0; d < detected.ellipses.size(); ++d) {
    DrawEllipse(panel, detected.ellipses[d], score.ellipse_is_true[d] ? kCyan : kMagenta);
  }
  cv::putText(panel, label, {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kYellow, 1, cv::LINE_AA);
  return panel;
}

// "none", "weak" or "strong", as recog spells the class.
std::string ContrastName(recog::ContrastClass contrast) {
  std::ostringstream os;
  os << contrast;
  return os.str();
}

nlohmann::json CountsJson(const recog::PrimitiveCounts& c) {
  const auto number = [](double value) {
    return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
  };
  // {"none": …, "weak": …, "strong": …}.
  const auto by_contrast = [](const std::array<int, recog::kContrastClasses>& counts) {
    nlohmann::json classes = nlohmann::json::object();
    for (int k = 0; k < recog::kContrastClasses; ++k) {
      classes[ContrastName(static_cast<recog::ContrastClass>(k))] = counts[k];
    }
    return classes;
  };
  return {{"images", c.images},
          {"ms_per_image", number(c.MillisecondsPerImage())},
          {"truth_lines", c.truth_lines},
          {"truth_lines_found", c.truth_lines_found},
          {"line_recall", number(c.LineRecall())},
          {"truth_lines_found_one_to_one", c.truth_lines_found_one_to_one},
          {"line_recall_one_to_one", number(c.LineRecallOneToOne())},
          {"truth_lines_in_image", c.truth_lines_in_image},
          {"truth_lines_in_image_found", c.truth_lines_in_image_found},
          {"line_recall_in_image", number(c.LineRecallInImage())},
          {"truth_lines_found_joint", c.truth_lines_found_joint},
          {"line_recall_joint", number(c.LineRecallJoint())},
          {"truth_lines_by_contrast", by_contrast(c.truth_lines_by_contrast)},
          {"truth_lines_found_by_contrast", by_contrast(c.truth_lines_found_by_contrast)},
          {"line_coverage", number(c.LineCoverage())},
          {"detected_lines", c.detected_lines},
          {"true_detected_lines", c.true_detected_lines},
          {"line_precision", number(c.LinePrecision())},
          {"true_detected_lines_on_edges", c.true_detected_lines_on_edges},
          {"line_precision_on_edges", number(c.LinePrecisionOnEdges())},
          {"truth_limbs", c.truth_limbs},
          {"truth_limbs_found", c.truth_limbs_found},
          {"limb_recall", number(c.LimbRecall())},
          {"truth_limbs_by_contrast", by_contrast(c.truth_limbs_by_contrast)},
          {"truth_limbs_found_by_contrast", by_contrast(c.truth_limbs_found_by_contrast)},
          {"median_end_point_error_px", number(recog::Median(c.end_point_errors_px))},
          {"truth_ellipses", c.truth_ellipses},
          {"truth_ellipses_found", c.truth_ellipses_found},
          {"ellipse_recall", number(c.EllipseRecall())},
          {"truth_ellipses_by_contrast", by_contrast(c.truth_ellipses_by_contrast)},
          {"truth_ellipses_found_by_contrast", by_contrast(c.truth_ellipses_found_by_contrast)},
          {"truth_ellipses_edge_supported", c.truth_ellipses_edge_supported},
          {"truth_ellipses_edge_supported_found", c.truth_ellipses_edge_supported_found},
          {"ellipse_recall_edge_supported", number(c.EllipseRecallEdgeSupported())},
          {"truth_ellipses_excluded_hidden", c.truth_ellipses_excluded_hidden},
          {"truth_ellipses_excluded_small", c.truth_ellipses_excluded_small},
          {"truth_ellipses_excluded_thin", c.truth_ellipses_excluded_thin},
          {"truth_ellipses_thin_found_as_line", c.truth_ellipses_thin_found_as_line},
          {"truth_ellipses_with_thin_found", c.truth_ellipses_with_thin_found},
          {"ellipse_recall_with_thin", number(c.EllipseRecallWithThin())},
          {"detected_ellipses", c.detected_ellipses},
          {"true_detected_ellipses", c.true_detected_ellipses},
          {"ellipse_precision", number(c.EllipsePrecision())},
          {"median_centre_error_px", number(recog::Median(c.centre_errors_px))},
          {"median_axis_error_px", number(recog::Median(c.axis_errors_px))}};
}

// Every eligible ground-truth circle with its contrast and whether it was found (for diagnosis).
nlohmann::json TruthEllipsesJson(const std::vector<recog::TruthEllipseScore>& scores) {
  nlohmann::json circles = nlohmann::json::array();
  for (const recog::TruthEllipseScore& t : scores) {
    circles.push_back({{"instance", t.instance},
                       {"circle", t.circle},
                       {"centre_px", {t.ellipse.centre_px.x(), t.ellipse.centre_px.y()}},
                       {"semi_axes_px", {t.ellipse.semi_axes_px.x(), t.ellipse.semi_axes_px.y()}},
                       {"visible_fraction", t.visible_fraction},
                       {"contrast_grey", t.contrast ? t.contrast->contrast_grey : 0.0},
                       {"noise_grey", t.contrast ? t.contrast->noise_grey : 0.0},
                       {"edge_offset_px", t.contrast ? t.contrast->edge_offset_px : 0.0},
                       {"edge_fraction", t.contrast ? t.contrast->edge_fraction : 0.0},
                       {"found", t.found}});
  }
  return circles;
}

// Every visible limb piece with its contrast and whether it was found (for diagnosis).
nlohmann::json TruthLimbsJson(const recog::ViewLimbs& limbs,
                              const std::vector<recog::TruthLimbScore>& scores) {
  nlohmann::json pieces = nlohmann::json::array();
  for (const recog::TruthLimbScore& t : scores) {
    const recog::ProjectedLimb& limb = limbs[t.instance][t.limb];
    const Eigen::Vector4d& s = limb.segments_px[t.piece];
    pieces.push_back({{"instance", t.instance},
                      {"cylinder", limb.cylinder},
                      {"side", limb.side},
                      {"piece", t.piece},
                      {"segment_px", {s[0], s[1], s[2], s[3]}},
                      {"length_px", t.length_px},
                      {"counted", t.eligible},
                      {"contrast_grey", t.contrast ? t.contrast->contrast_grey : 0.0},
                      {"noise_grey", t.contrast ? t.contrast->noise_grey : 0.0},
                      {"found", t.found}});
  }
  return pieces;
}

// Every eligible ground-truth piece with its contrast and how it was found (for diagnosis).
nlohmann::json TruthLinesJson(const std::vector<recog::TruthLineScore>& scores) {
  nlohmann::json lines = nlohmann::json::array();
  for (const recog::TruthLineScore& t : scores) {
    lines.push_back({{"instance", t.instance},
                     {"edge", t.edge},
                     {"piece", t.piece},
                     {"length_px", t.length_px},
                     {"contrast_grey", t.contrast ? t.contrast->contrast_grey : 0.0},
                     {"noise_grey", t.contrast ? t.contrast->noise_grey : 0.0},
                     {"edge_offset_px", t.contrast ? t.contrast->edge_offset_px : 0.0},
                     {"found", t.found},
                     {"found_joint", t.found_joint},
                     {"best_overlap", t.best_overlap},
                     {"coverage", t.coverage},
                     {"compatible_detections", t.compatible_detections}});
  }
  return lines;
}

std::string Percent(double ratio) {
  return std::isfinite(ratio) ? fmt::format("{:.1f} %", 100.0 * ratio) : std::string("-");
}

// "  none   found/counted (recall)  weak …  strong …", counts right-aligned in `width` columns.
std::string ContrastColumns(const std::array<int, recog::kContrastClasses>& found,
                            const std::array<int, recog::kContrastClasses>& counted,
                            int width) {
  std::string columns;
  for (const recog::ContrastClass contrast :
       {recog::ContrastClass::kNone, recog::ContrastClass::kWeak, recog::ContrastClass::kStrong}) {
    const int k = static_cast<int>(contrast);
    const double recall = counted[k] > 0 ? static_cast<double>(found[k]) / counted[k]
                                         : std::numeric_limits<double>::quiet_NaN();
    columns += fmt::format("  {:<6} {:>{}}/{:<{}} ({:>7})",
                           ContrastName(contrast),
                           found[k],
                           width,
                           counted[k],
                           width,
                           Percent(recall));
  }
  return columns;
}

std::string Pixels(const std::vector<double>& errors) {
  const double median = recog::Median(errors);
  return std::isfinite(median) ? fmt::format("{:.2f}", median) : std::string("-");
}

// The limb truth of one view, a refusal naming the dataset, frame and side.
recog::ViewLimbs ViewLimbsOf(const recog::LimbTruthOptions& options,
                             const std::vector<recog::MatcherModel>& models,
                             const scenes::StereoRig& rig,
                             scenes::Side side,
                             const scenes::ViewTruth& view,
                             const std::string& dataset,
                             int im_id) {
  try {
    return recog::ComputeViewLimbs(
        options, models, side == scenes::Side::kLeft ? rig.left : rig.right, view);
  } catch (const std::invalid_argument& error) {
    throw std::runtime_error(
        fmt::format("{}: frame {}, {} view: {} (--no-limbs scores without "
                    "the silhouette lines)",
                    dataset,
                    im_id,
                    scenes::SideSuffix(side),
                    error.what()));
  }
}

void Run(const PrimitivesCommandOptions& options) {
  const scenes::DatasetReader reader(options.dataset);
  std::vector<int> frames = SelectFrames(reader.FrameIds(), options.frames, options.dataset);
  if (options.method != "canny" && options.method != "thesis") {
    throw std::invalid_argument("--method '" + options.method + "': expected thesis or canny");
  }
  const recog::EdgeMethod method =
      options.method == "canny" ? recog::EdgeMethod::kCanny : recog::EdgeMethod::kThesis;
  recog::PrimitiveOptions ours;
  ours.edges.method = method;
  if (options.preset == "render") {
    ours = recog::RenderedImagePrimitiveOptions(method);
  } else if (options.preset != "thesis") {
    throw std::invalid_argument("--preset '" + options.preset + "': expected render or thesis");
  }
  if (options.weak_min_length_px) ours.lines.weak_min_length_px = *options.weak_min_length_px;
  if (options.sigma_per_noise_grey) ours.edges.sigma_per_noise_grey = *options.sigma_per_noise_grey;
  ours.Check();
  recog::PrimitiveScoringOptions scoring;
  scoring.max_line_distance_px = options.max_line_distance_px;
  scoring.max_line_angle_rad = options.max_line_angle_deg * std::numbers::pi / 180.0;
  scoring.min_minor_axis_px = options.min_minor_axis_px;
  scoring.Check();
  const std::filesystem::path out(options.out_dir);
  if (!options.out_dir.empty()) std::filesystem::create_directories(out / "overlays");

  cv::setNumThreads(1);  // every detector on one core (the timing target)
  recog::GuidedEllipseOptions guided;
  guided.enabled = options.guided_ellipses;
  guided.Check();
  // The completion needs the rig; a dataset without calibration is scored without it.
  std::optional<recog::StereoCameras> cameras;
  std::optional<scenes::StereoRig> rig;
  recog::StereoOptions stereo;
  if (guided.enabled || options.limbs) rig = reader.ReadCalibration().rig;
  if (guided.enabled) {
    cameras = recog::StereoCamerasFromRig(*rig);
    stereo = recog::RecognitionStereoOptions(*rig);
  }
  // The limb truth (recog/limb_truth.h) needs the models' cylinders, the depth and the visible
  // masks.
  const recog::LimbTruthOptions limb_options;
  const std::vector<recog::MatcherModel> models = options.limbs
                                                      ? recog::PrepareModels(reader.ReadModels())
                                                      : std::vector<recog::MatcherModel>{};
  const auto our_stage_sums = std::make_shared<OurStageSums>();
  const std::vector<Detector> detectors = Detectors(
      Ours(ours, "ours (" + options.method + ")", guided, cameras, stereo, our_stage_sums),
      options.peers);
  std::map<int, std::string> part_names;
  for (const scenes::DatasetModelEntry& model : reader.Info().models)
    part_names[model.obj_id] = model.name;

  std::vector<recog::PrimitiveCounts> overall(detectors.size());
  std::vector<std::map<int, recog::PrimitiveCounts>> by_part(detectors.size());
  nlohmann::json images = nlohmann::json::array();
  ProgressBar bar("primitives", static_cast<long>(frames.size()), "frames");
  long done = 0;
  for (const int im_id : frames) {
    const scenes::FrameTruth frame =
        options.limbs ? reader.ReadFrame(im_id) : reader.ReadFrameGray(im_id);
    if (rig) {
      scenes::CheckGrayImagesMatchRig(frame, *rig, reader.CalibrationFile().string());
    }
    const auto as_mat = [](const scenes::GrayImage& image) {
      return cv::Mat(
          image.height_px, image.width_px, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
    };
    const ImagePair pair = {as_mat(frame.left.gray), as_mat(frame.right.gray)};
    std::vector<PairPrimitives> found;
    for (const Detector& detector : detectors) found.push_back(detector.detect(pair));
    for (const scenes::Side side : {scenes::Side::kLeft, scenes::Side::kRight}) {
      const size_t side_index = side == scenes::Side::kLeft ? 0 : 1;
      const scenes::ViewTruth& view = side == scenes::Side::kLeft ? frame.left : frame.right;
      const cv::Mat& grey = pair[side_index];
      std::vector<int> obj_ids;
      for (const scenes::GtPose& gt : view.gt) obj_ids.push_back(gt.obj_id);
      const recog::ViewLimbs limbs =
          options.limbs
              ? ViewLimbsOf(limb_options, models, *rig, side, view, options.dataset, im_id)
              : recog::ViewLimbs{};
      nlohmann::json image = {{"im_id", im_id}, {"side", std::string(scenes::SideSuffix(side))}};
      std::vector<cv::Mat> panels;
      for (size_t d = 0; d < detectors.size(); ++d) {
        const recog::DetectedPrimitives& detected = found[d][side_index];
        const recog::PrimitiveScore score =
            recog::ScorePrimitives(scoring, view.features, obj_ids, detected, grey, limbs);
        overall[d].Add(score.overall);
        for (const auto& [obj_id, counts] : score.by_obj_id) by_part[d][obj_id].Add(counts);
        image[detectors[d].name] = CountsJson(score.overall);
        image[detectors[d].name]["truth_line_pieces"] = TruthLinesJson(score.truth_line_scores);
        image[detectors[d].name]["truth_circles"] = TruthEllipsesJson(score.truth_ellipse_scores);
        image[detectors[d].name]["truth_limb_pieces"] =
            TruthLimbsJson(limbs, score.truth_limb_scores);
        if (options.out_dir.empty()) continue;
        if (d == 0) panels.push_back(TruthPanel(grey, scoring, view.features, limbs, score));
        panels.push_back(DetectionPanel(grey, scoring, detected, score, detectors[d].label));
      }
      images.push_back(image);
      if (!options.out_dir.empty()) {
        cv::Mat overlay;
        cv::hconcat(panels, overlay);
        const std::filesystem::path file =
            out / "overlays" /
            fmt::format("{}_{}.png", scenes::SixDigits(im_id), scenes::SideSuffix(side));
        if (!cv::imwrite(file.string(), overlay))
          throw std::runtime_error(file.string() + ": cannot write");
      }
    }
    bar.Update(++done);
  }
  bar.Finish();

  std::cout << fmt::format(
      "palletlab primitives: {} frames ({} images) of {}; lines: visible ground-truth pieces "
      "> {:.0f} px, match within {:.1f} px and {:.0f} deg over >= {:.0f} % of the piece; "
      "ellipses: circles >= {:.0f} % visible with major axis >= {:.0f} px and minor axis >= "
      "{:.1f} px (thinner ones are lines)\n"
      "'line rec' counts every such piece; 'rec in img' only those with grey contrast >= {:.0f} "
      "sigma (|median(left - right)| at +-{:.0f} px against the local noise sigma), the others are "
      "not in the image\n{}",
      frames.size(),
      2 * frames.size(),
      options.dataset,
      scoring.min_truth_line_length_px,
      scoring.max_line_distance_px,
      scoring.max_line_angle_rad * 180.0 / std::numbers::pi,
      100.0 * scoring.min_line_overlap,
      100.0 * scoring.min_circle_visible_fraction,
      scoring.min_major_axis_px,
      scoring.min_minor_axis_px,
      scoring.min_contrast_sigma,
      scoring.contrast_offset_px,
      options.limbs
          ? fmt::format(
                "'limb rec': the silhouette lines of the parts' cylinders, visible pieces > "
                "{:.0f} px, found as lines are; 'line prec' counts detections on them as "
                "true\n",
                scoring.min_truth_line_length_px)
          : std::string("limbs not scored (--no-limbs): 'line prec' counts detections over model "
                        "edges only\n"));
  const std::string row =
      "{:<20} {:>9} {:>10} {:>9} {:>9} {:>9} {:>9} {:>10} {:>9} {:>9} {:>10} {:>9}\n";
  std::cout << fmt::format(fmt::runtime(row),
                           "method",
                           "line rec",
                           "rec in img",
                           "1:1 rec",
                           "limb rec",
                           "line prec",
                           "coverage",
                           "end err px",
                           "ell rec",
                           "ell prec",
                           "centre px",
                           "ms/image");
  for (size_t d = 0; d < detectors.size(); ++d) {
    const recog::PrimitiveCounts& c = overall[d];
    const bool has_ellipses = d == 0 || detectors[d].name != "lsd";
    std::cout << fmt::format(fmt::runtime(row),
                             detectors[d].label,
                             Percent(c.LineRecall()),
                             Percent(c.LineRecallInImage()),
                             Percent(c.LineRecallOneToOne()),
                             options.limbs ? Percent(c.LimbRecall()) : "n/a",
                             Percent(c.LinePrecision()),
                             Percent(c.LineCoverage()),
                             Pixels(c.end_point_errors_px),
                             has_ellipses ? Percent(c.EllipseRecall()) : "n/a",
                             has_ellipses ? Percent(c.EllipsePrecision()) : "n/a",
                             has_ellipses ? Pixels(c.centre_errors_px) : "n/a",
                             fmt::format("{:.1f}", c.MillisecondsPerImage()));
  }
  const int our_images = std::max(1, overall[0].images);
  const auto stage_ms = [&](double sum_s) { return 1e3 * sum_s / our_images; };
  std::cout << fmt::format(
      "{} stages, ms per image (wall-clock): edges {:.2f}, chains {:.2f}, lines {:.2f}, "
      "ellipses {:.2f}; guided ellipses from the other image {:.2f} (CPU){}\n",
      detectors[0].label,
      stage_ms(our_stage_sums->detector.edges_s),
      stage_ms(our_stage_sums->detector.chains_s),
      stage_ms(our_stage_sums->detector.lines_s),
      stage_ms(our_stage_sums->detector.ellipses_s),
      stage_ms(our_stage_sums->guided_ellipses_s),
      guided.enabled ? "" : " (off)");
  std::cout << fmt::format(
      "{} per part: obj_id name, lines found/counted (recall, median end "
      "error px), limbs found/counted, ellipses found/counted (recall, median centre error "
      "px)\n",
      detectors[0].label);
  for (const auto& [obj_id, c] : by_part[0]) {
    std::cout << fmt::format(
        "  {:>3} {:<16} lines {:>4}/{:<4} ({:>7}, {:>5})  limbs {:>3}/{:<3}  ellipses "
        "{:>3}/{:<3} ({:>7}, {:>5})\n",
        obj_id,
        part_names.contains(obj_id) ? part_names[obj_id] : "?",
        c.truth_lines_found,
        c.truth_lines,
        Percent(c.LineRecall()),
        Pixels(c.end_point_errors_px),
        c.truth_limbs_found,
        c.truth_limbs,
        c.truth_ellipses_found,
        c.truth_ellipses,
        Percent(c.EllipseRecall()),
        Pixels(c.centre_errors_px));
  }
  const recog::PrimitiveCounts& c = overall[0];
  std::cout << fmt::format(
      "{}: {} of {} counted pieces in the image (contrast >= {:.0f} sigma), {} of them found\n",
      detectors[0].label,
      c.truth_lines_in_image,
      c.truth_lines,
      scoring.min_contrast_sigma,
      c.truth_lines_in_image_found);
  std::cout << fmt::format(
      "line recall by contrast class: none (< {:.0f} sigma, not in the image), weak (< {:.0f} "
      "sigma), strong; 'joint' counts a piece covered >= {:.0f} % by several collinear "
      "detections together\n",
      scoring.min_contrast_sigma,
      scoring.strong_contrast_sigma,
      100.0 * scoring.min_line_overlap);
  for (size_t d = 0; d < detectors.size(); ++d) {
    const recog::PrimitiveCounts& k = overall[d];
    const std::string classes =
        ContrastColumns(k.truth_lines_found_by_contrast, k.truth_lines_by_contrast, 4);
    std::cout << fmt::format(
        "  {:<20}{}  joint {:>7}\n", detectors[d].label, classes, Percent(k.LineRecallJoint()));
    if (!options.limbs) continue;
    std::cout << fmt::format(
        "  {:<20}{}  (limbs)\n",
        "",
        ContrastColumns(k.truth_limbs_found_by_contrast, k.truth_limbs_by_contrast, 4));
  }
  for (size_t d = 0; d < detectors.size(); ++d) {
    if (d != 0 && detectors[d].name == "lsd") continue;
    const recog::PrimitiveCounts& e = overall[d];
    std::cout << fmt::format(
        "{}: ellipses {} of {} counted circles found ({}); excluded: {} hidden (< {:.0f} % "
        "visible), {} small (major axis < {:.0f} px), {} thin (minor axis < {:.1f} px, {} of them "
        "found as a line); counting the thin ones: {} of {} found ({})\n",
        detectors[d].label,
        e.truth_ellipses_found,
        e.truth_ellipses,
        Percent(e.EllipseRecall()),
        e.truth_ellipses_excluded_hidden,
        100.0 * scoring.min_circle_visible_fraction,
        e.truth_ellipses_excluded_small,
        scoring.min_major_axis_px,
        e.truth_ellipses_excluded_thin,
        scoring.min_minor_axis_px,
        e.truth_ellipses_thin_found_as_line,
        e.truth_ellipses_with_thin_found,
        e.truth_ellipses + e.truth_ellipses_excluded_thin,
        Percent(e.EllipseRecallWithThin()));
    const std::string classes =
        ContrastColumns(e.truth_ellipses_found_by_contrast, e.truth_ellipses_by_contrast, 3);
    std::cout << "  ellipse recall by contrast class (75th percentile of |outside - inside| over "
                 "the ellipse against the noise sigma):"
              << classes << "\n";
    std::cout << fmt::format(
        "  edge-supported circles (an image edge within {:.1f} px of the ellipse over >= {:.0f} % "
        "of its perimeter): {} of {} counted, {} found ({})\n",
        scoring.max_edge_offset_px,
        100 * scoring.min_ellipse_edge_fraction,
        e.truth_ellipses_edge_supported,
        e.truth_ellipses,
        e.truth_ellipses_edge_supported_found,
        Percent(e.EllipseRecallEdgeSupported()));
  }
  if (options.out_dir.empty()) return;

  nlohmann::json summary = {
      {"dataset", std::filesystem::absolute(options.dataset).string()},
      {"frames", frames},
      {"scoring",
       {{"max_line_distance_px", scoring.max_line_distance_px},
        {"max_line_angle_deg", scoring.max_line_angle_rad * 180.0 / std::numbers::pi},
        {"min_truth_line_length_px", scoring.min_truth_line_length_px},
        {"min_line_overlap", scoring.min_line_overlap},
        {"share_line_detections", scoring.share_line_detections},
        {"min_detected_line_length_px", scoring.min_detected_line_length_px},
        {"min_circle_visible_fraction", scoring.min_circle_visible_fraction},
        {"min_major_axis_px", scoring.min_major_axis_px},
        {"min_minor_axis_px", scoring.min_minor_axis_px},
        {"max_centre_error_px", scoring.max_centre_error_px},
        {"max_axis_error_px", scoring.max_axis_error_px},
        {"max_axis_error_fraction", scoring.max_axis_error_fraction},
        {"contrast_offset_px", scoring.contrast_offset_px},
        {"min_contrast_sigma", scoring.min_contrast_sigma},
        {"min_noise_grey", scoring.min_noise_grey},
        {"strong_contrast_sigma", scoring.strong_contrast_sigma},
        {"max_edge_offset_px", scoring.max_edge_offset_px},
        {"min_ellipse_edge_fraction", scoring.min_ellipse_edge_fraction}}},
      {"images", images}};
  for (size_t d = 0; d < detectors.size(); ++d) {
    nlohmann::json parts = nlohmann::json::object();
    for (const auto& [obj_id, counts] : by_part[d]) {
      nlohmann::json entry = CountsJson(counts);
      entry["name"] = part_names.contains(obj_id) ? part_names[obj_id] : "";
      parts[std::to_string(obj_id)] = entry;
    }
    summary["methods"][detectors[d].name] = {
        {"label", detectors[d].label}, {"overall", CountsJson(overall[d])}, {"by_obj_id", parts}};
  }
  summary["methods"]["ours"]["stage_ms_per_image"] = {
      {"edges", stage_ms(our_stage_sums->detector.edges_s)},
      {"chains", stage_ms(our_stage_sums->detector.chains_s)},
      {"lines", stage_ms(our_stage_sums->detector.lines_s)},
      {"ellipses", stage_ms(our_stage_sums->detector.ellipses_s)},
      {"guided_ellipses", stage_ms(our_stage_sums->guided_ellipses_s)}};
  summary["guided_ellipses"] = guided.enabled;
  cad::WriteFileAtomically(out / "primitives.json", summary.dump(2) + "\n");
  std::cout << "summary in " << (out / "primitives.json").string() << ", overlays in "
            << (out / "overlays").string() << "\n";
}

}  // namespace

Command AddPrimitivesCommand(CLI::App& parent) {
  auto options = std::make_shared<PrimitivesCommandOptions>();
  CLI::App* app = parent.add_subcommand(
      "primitives",
      "Run the 2-D stage (edges, lines, ellipses) and OpenCV's peers on every image of a "
      "dataset and score them against the feature ground truth");
  app->add_option("--dataset", options->dataset, "Dataset folder")->required();
  app->add_option("--frames", options->frames, "Only frames (im_id) a to b − 1, as a:b");
  app->add_option("--out",
                  options->out_dir,
                  "Folder for primitives.json and overlays/ (created); nothing written without");
  app->add_option("--method", options->method, "Our edge detector: thesis or canny")
      ->check(CLI::IsMember({"thesis", "canny"}))
      ->capture_default_str();
  app->add_option("--preset",
                  options->preset,
                  "Our options: render (tuned for noisy rendered images, "
                  "recog::RenderedImagePrimitiveOptions) or thesis (the thesis defaults)")
      ->check(CLI::IsMember({"render", "thesis"}))
      ->capture_default_str();
  app->add_flag("!--no-peers", options->peers, "Skip OpenCV's LSD and EdgeDrawing");
  app->add_flag("--limbs,!--no-limbs",
                options->limbs,
                "Score the silhouette lines of the parts' cylinders too, from the poses, depth and "
                "visible masks (recog/limb_truth.h; default on; needs the calibration and the "
                "models)");
  app->add_flag("--guided-ellipses,!--no-guided-ellipses",
                options->guided_ellipses,
                "Complete each image's ellipses from the other image's with the dataset's "
                "calibration, as recognize does (recog/guided_ellipses.h; default on)");
  app->add_option("--max-line-distance-px",
                  options->max_line_distance_px,
                  "Line matching: largest distance of a detection from a ground-truth piece")
      ->check(Positive())
      ->capture_default_str();
  app->add_option("--max-line-angle-deg",
                  options->max_line_angle_deg,
                  "Line matching: largest angle between a detection and a ground-truth piece")
      ->check(CLI::Range(0.01, 89.0))
      ->capture_default_str();
  app->add_option("--min-minor-axis-px",
                  options->min_minor_axis_px,
                  "Ellipse recall: circles whose full minor axis is shorter are lines, not counted "
                  "(0: count them)")
      ->check(NonNegative())
      ->capture_default_str();
  app->add_option("--weak-min-length-px",
                  options->weak_min_length_px,
                  "Ours: keep a line of weak (hysteresis) chains alone when at least this long and "
                  "straight (recog::LineFitOptions::weak_min_length_px; < 0 off); default: the "
                  "preset's");
  app->add_option("--sigma-per-noise-grey",
                  options->sigma_per_noise_grey,
                  "Ours: noise-adaptive smoothing, sigma = clamp(K x the image's noise, "
                  "min_sigma_px, sigma_px) (recog::EdgeOptions::sigma_per_noise_grey; 0 off: "
                  "sigma = sigma_px); default: the preset's (render: 0.3, sigma from 0.8 to 1.5; "
                  "thesis: off, and its min_sigma_px equals its sigma_px, 1.0)")
      ->check(NonNegative());
  return {app, [options] { Run(*options); }};
}

}  // namespace palletlab::tools
