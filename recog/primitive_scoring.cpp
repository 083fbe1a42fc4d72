#include "recog/primitive_scoring.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>

namespace palletlab::recog {
namespace {

// sums[k] += other[k] for every contrast class.
void AddEach(std::array<int, kContrastClasses>& sums,
             const std::array<int, kContrastClasses>& other) {
  std::transform(sums.begin(), sums.end(), other.begin(), sums.begin(), std::plus<>());
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Ratio(double numerator, double denominator) {
  return denominator > 0 ? numerator / denominator : kNaN;
}

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

struct TruthPiece {
  int instance = 0;
  int edge = 0;
  int piece = 0;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  Eigen::Vector2d end = Eigen::Vector2d::Zero();
  double length = 0.0;
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  // unit, start → end
};

// The overlap of detection d with piece g when compatible (see the header): the interval
// [t0, t1] of g's arc length that d covers, and the same stretch as fractions [f0, f1] of d's
// length. Nothing when incompatible or not overlapping.
struct OverlapInterval {
  double t0 = 0.0, t1 = 0.0;
  double f0 = 0.0, f1 = 0.0;
};

std::optional<OverlapInterval> Overlap(const PrimitiveScoringOptions& options,
                                       const TruthPiece& g,
                                       const LineSegment2d& d) {
  const Eigen::Vector2d delta = d.end_px - d.start_px;
  const double length = delta.norm();
  if (!(length > 1e-9) || !(g.length > 1e-9)) return std::nullopt;
  const Eigen::Vector2d u = delta / length;
  // Angle between undirected lines.
  if (std::abs(u.dot(g.direction)) < std::cos(options.max_line_angle_rad)) return std::nullopt;
  const double s0 = g.direction.dot(d.start_px - g.start);
  const double s1 = g.direction.dot(d.end_px - g.start);
  OverlapInterval overlap;
  overlap.t0 = std::max(std::min(s0, s1), 0.0);
  overlap.t1 = std::min(std::max(s0, s1), g.length);
  if (!(overlap.t1 > overlap.t0)) return std::nullopt;
  // The points of d whose projections are t0 and t1 (d is straight: checking them bounds the
  // distance over the whole overlap). |s1 − s0| ≥ length · cos 5° > 0.
  overlap.f0 = (overlap.t0 - s0) / (s1 - s0);
  overlap.f1 = (overlap.t1 - s0) / (s1 - s0);
  for (const double fraction : {overlap.f0, overlap.f1}) {
    const Eigen::Vector2d point = d.start_px + fraction * delta;
    if (std::abs(Cross(g.direction, point - g.start)) > options.max_line_distance_px) {
      return std::nullopt;
    }
  }
  if (overlap.f0 > overlap.f1) std::swap(overlap.f0, overlap.f1);
  return overlap;
}

// Total length of the union of intervals.
double UnionLength(std::vector<std::pair<double, double>> intervals) {
  std::sort(intervals.begin(), intervals.end());
  double total = 0.0, reach = -std::numeric_limits<double>::infinity();
  for (const auto& [a, b] : intervals) {
    const double from = std::max(a, reach);
    if (b > from) total += b - from;
    reach = std::max(reach, b);
  }
  return total;
}

bool AxesAgree(const PrimitiveScoringOptions& options,
               const Eigen::Vector2d& truth,
               const Eigen::Vector2d& detected) {
  for (int k = 0; k < 2; ++k) {
    const double tolerance =
        std::max(options.max_axis_error_px, options.max_axis_error_fraction * truth[k]);
    if (!(std::abs(truth[k] - detected[k]) <= tolerance)) return false;
  }
  return true;
}

// Bilinear grey level at (x, y); nothing outside the pixel centres' hull. Hand-written: the few
// hundred samples per image do not warrant cv::remap's maps.
std::optional<double> Bilinear(const cv::Mat& grey, const Eigen::Vector2d& p) {
  const int x0 = static_cast<int>(std::floor(p.x())), y0 = static_cast<int>(std::floor(p.y()));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= grey.cols || y0 + 1 >= grey.rows) return std::nullopt;
  const double fx = p.x() - x0, fy = p.y() - y0;
  const auto at = [&](int x, int y) { return static_cast<double>(grey.at<std::uint8_t>(y, x)); };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

}  // namespace

LineContrast MeasureLineContrast(const PrimitiveScoringOptions& options,
                                 const cv::Mat& grey,
                                 const Eigen::Vector2d& start_px,
                                 const Eigen::Vector2d& end_px) {
  if (grey.type() != CV_8UC1) {
    throw std::invalid_argument("MeasureLineContrast: the image must be CV_8UC1");
  }
  LineContrast result;
  result.noise_grey = options.min_noise_grey;
  const double length = (end_px - start_px).norm();
  if (!(length > 1e-9)) return result;
  const Eigen::Vector2d u = (end_px - start_px) / length;
  const Eigen::Vector2d normal(-u.y(), u.x());
  constexpr double kEndClearance = 3.0;
  const double first = std::min(kEndClearance, length / 2), last = length - first;
  std::vector<double> differences;
  // Profiles across the piece at offsets k · kProfileStep along the normal, k in [−kSteps, kSteps].
  constexpr int kSteps = 8;
  constexpr double kProfileStep = 0.5;
  std::array<std::vector<double>, 2 * kSteps + 1> profile;
  for (double t = first; t <= last + 1e-9; t += 1.0) {
    const Eigen::Vector2d p = start_px + t * u;
    const auto left = Bilinear(grey, p + options.contrast_offset_px * normal);
    const auto right = Bilinear(grey, p - options.contrast_offset_px * normal);
    if (left && right) differences.push_back(*left - *right);
    for (int k = -kSteps; k <= kSteps; ++k) {
      if (const auto value = Bilinear(grey, p + k * kProfileStep * normal)) {
        profile[k + kSteps].push_back(*value);
      }
    }
  }
  result.samples = static_cast<int>(differences.size());
  if (differences.empty()) return result;
  // The strongest step of the median profile, between two neighbouring offsets.
  double strongest = -1.0;
  for (int k = 0; k < 2 * kSteps; ++k) {
    if (profile[k].empty() || profile[k + 1].empty()) continue;
    const double step = std::abs(Median(profile[k + 1]) - Median(profile[k]));
    if (step > strongest) {
      strongest = step;
      result.edge_offset_px = (k + 0.5 - kSteps) * kProfileStep;
    }
  }
  const double median = Median(differences);
  std::vector<double> deviations;
  for (const double d : differences) deviations.push_back(std::abs(d - median));
  result.contrast_grey = std::abs(median);
  result.noise_grey =
      std::max(options.min_noise_grey, 1.4826 * Median(deviations) / std::numbers::sqrt2);
  return result;
}

ContrastClass ClassifyContrast(const PrimitiveScoringOptions& options,
                               const LineContrast& contrast) {
  const double ratio = contrast.Ratio();
  if (!(ratio >= options.min_contrast_sigma)) return ContrastClass::kNone;
  return ratio >= options.strong_contrast_sigma ? ContrastClass::kStrong : ContrastClass::kWeak;
}

LineContrast MeasureEllipseContrast(const PrimitiveScoringOptions& options,
                                    const cv::Mat& grey,
                                    const Ellipse2d& ellipse) {
  if (grey.type() != CV_8UC1) {
    throw std::invalid_argument("MeasureEllipseContrast: the image must be CV_8UC1");
  }
  LineContrast result;
  result.noise_grey = options.min_noise_grey;
  const double a = ellipse.semi_axes_px.x(), b = ellipse.semi_axes_px.y();
  if (!(a > 0) || !(b > 0)) return result;
  const Eigen::Vector2d u(std::cos(ellipse.angle_rad), std::sin(ellipse.angle_rad));
  const Eigen::Vector2d v(-u.y(), u.x());
  // About one sample per pixel of perimeter (Ramanujan's approximation).
  const double perimeter = std::numbers::pi * (3 * (a + b) - std::sqrt((3 * a + b) * (a + 3 * b)));
  const int count = std::max(16, static_cast<int>(std::ceil(perimeter)));
  std::vector<double> magnitudes;
  std::vector<double> offsets;               // of the strongest step of each sample's profile
  std::array<std::vector<double>, 2> rings;  // inside and outside grey levels, in order
  constexpr int kSteps = 8;
  constexpr double kProfileStep = 0.5;
  for (int k = 0; k < count; ++k) {
    const double t = 2 * std::numbers::pi * k / count;
    const Eigen::Vector2d p = ellipse.centre_px + a * std::cos(t) * u + b * std::sin(t) * v;
    const Eigen::Vector2d normal = (std::cos(t) / a * u + std::sin(t) / b * v).normalized();
    const auto inside = Bilinear(grey, p - options.contrast_offset_px * normal);
    const auto outside = Bilinear(grey, p + options.contrast_offset_px * normal);
    if (!inside || !outside) continue;
    magnitudes.push_back(std::abs(*outside - *inside));
    rings[0].push_back(*inside);
    rings[1].push_back(*outside);
    double strongest = -1.0, offset = 0.0;
    std::optional<double> previous = Bilinear(grey, p - kSteps * kProfileStep * normal);
    for (int j = -kSteps + 1; j <= kSteps; ++j) {
      const std::optional<double> value = Bilinear(grey, p + j * kProfileStep * normal);
      if (value && previous && std::abs(*value - *previous) > strongest) {
        strongest = std::abs(*value - *previous);
        offset = (j - 0.5) * kProfileStep;
      }
      previous = value;
    }
    offsets.push_back(offset);
  }
  result.samples = static_cast<int>(magnitudes.size());
  if (magnitudes.size() < 4) return result;
  std::sort(magnitudes.begin(), magnitudes.end());
  result.contrast_grey = magnitudes[(3 * magnitudes.size()) / 4];
  // Differences of samples two apart (about 2 px: bilinear samples 1 px apart share pixels and
  // would understate the noise) along each ring: mostly noise.
  std::vector<double> steps;
  for (const std::vector<double>& ring : rings) {
    for (size_t k = 2; k < ring.size(); ++k) steps.push_back(ring[k] - ring[k - 2]);
  }
  const double median = Median(steps);
  std::vector<double> deviations;
  for (const double d : steps) deviations.push_back(std::abs(d - median));
  result.noise_grey =
      std::max(options.min_noise_grey, 1.4826 * Median(deviations) / std::numbers::sqrt2);
  // `magnitudes` is sorted now; the contrast of sample k is |rings[1][k] − rings[0][k]|.
  std::vector<double> contrasted_offsets;
  int on_edge = 0;
  for (size_t k = 0; k < offsets.size(); ++k) {
    if (!(std::abs(rings[1][k] - rings[0][k]) >= options.min_contrast_sigma * result.noise_grey)) {
      continue;
    }
    contrasted_offsets.push_back(offsets[k]);
    on_edge += std::abs(offsets[k]) <= options.max_edge_offset_px ? 1 : 0;
  }
  if (!contrasted_offsets.empty()) result.edge_offset_px = Median(contrasted_offsets);
  result.edge_fraction = static_cast<double>(on_edge) / static_cast<double>(offsets.size());
  return result;
}

void PrimitiveScoringOptions::Check() const {
  const auto positive = [](double value, const char* field) {
    if (!(value > 0.0)) {
      throw std::invalid_argument(std::string("PrimitiveScoringOptions.") + field +
                                  " must be > 0, got " + std::to_string(value));
    }
  };
  const auto non_negative = [](double value, const char* field) {
    if (!(value >= 0.0)) {
      throw std::invalid_argument(std::string("PrimitiveScoringOptions.") + field +
                                  " must be >= 0, got " + std::to_string(value));
    }
  };
  positive(max_line_distance_px, "max_line_distance_px");
  positive(max_line_angle_rad, "max_line_angle_rad");
  if (!(max_line_angle_rad < std::numbers::pi / 2)) {
    throw std::invalid_argument("PrimitiveScoringOptions.max_line_angle_rad must be < pi/2");
  }
  non_negative(min_truth_line_length_px, "min_truth_line_length_px");
  positive(min_line_overlap, "min_line_overlap");
  if (!(min_line_overlap <= 1.0)) {
    throw std::invalid_argument("PrimitiveScoringOptions.min_line_overlap must be <= 1");
  }
  non_negative(min_detected_line_length_px, "min_detected_line_length_px");
  non_negative(min_circle_visible_fraction, "min_circle_visible_fraction");
  if (!(min_circle_visible_fraction <= 1.0)) {
    throw std::invalid_argument("PrimitiveScoringOptions.min_circle_visible_fraction must be <= 1");
  }
  non_negative(min_major_axis_px, "min_major_axis_px");
  non_negative(min_minor_axis_px, "min_minor_axis_px");
  positive(max_centre_error_px, "max_centre_error_px");
  non_negative(max_axis_error_px, "max_axis_error_px");
  non_negative(max_axis_error_fraction, "max_axis_error_fraction");
  positive(contrast_offset_px, "contrast_offset_px");
  non_negative(min_contrast_sigma, "min_contrast_sigma");
  positive(min_noise_grey, "min_noise_grey");
  non_negative(max_edge_offset_px, "max_edge_offset_px");
  non_negative(min_ellipse_edge_fraction, "min_ellipse_edge_fraction");
  if (!(min_ellipse_edge_fraction <= 1.0)) {
    throw std::invalid_argument("PrimitiveScoringOptions.min_ellipse_edge_fraction must be <= 1");
  }
  if (!(strong_contrast_sigma >= min_contrast_sigma)) {
    throw std::invalid_argument(
        "PrimitiveScoringOptions.strong_contrast_sigma must be >= min_contrast_sigma");
  }
}

void PrimitiveCounts::Add(const PrimitiveCounts& other) {
  images += other.images;
  seconds += other.seconds;
  truth_lines += other.truth_lines;
  truth_lines_found += other.truth_lines_found;
  truth_lines_found_one_to_one += other.truth_lines_found_one_to_one;
  truth_lines_in_image += other.truth_lines_in_image;
  truth_lines_in_image_found += other.truth_lines_in_image_found;
  truth_lines_found_joint += other.truth_lines_found_joint;
  AddEach(truth_lines_by_contrast, other.truth_lines_by_contrast);
  AddEach(truth_lines_found_by_contrast, other.truth_lines_found_by_contrast);
  truth_line_length_px += other.truth_line_length_px;
  covered_line_length_px += other.covered_line_length_px;
  detected_lines += other.detected_lines;
  true_detected_lines += other.true_detected_lines;
  true_detected_lines_on_edges += other.true_detected_lines_on_edges;
  truth_limbs += other.truth_limbs;
  truth_limbs_found += other.truth_limbs_found;
  AddEach(truth_limbs_by_contrast, other.truth_limbs_by_contrast);
  AddEach(truth_limbs_found_by_contrast, other.truth_limbs_found_by_contrast);
  truth_ellipses += other.truth_ellipses;
  truth_ellipses_found += other.truth_ellipses_found;
  AddEach(truth_ellipses_by_contrast, other.truth_ellipses_by_contrast);
  AddEach(truth_ellipses_found_by_contrast, other.truth_ellipses_found_by_contrast);
  truth_ellipses_edge_supported += other.truth_ellipses_edge_supported;
  truth_ellipses_edge_supported_found += other.truth_ellipses_edge_supported_found;
  truth_ellipses_excluded_hidden += other.truth_ellipses_excluded_hidden;
  truth_ellipses_excluded_small += other.truth_ellipses_excluded_small;
  truth_ellipses_excluded_thin += other.truth_ellipses_excluded_thin;
  truth_ellipses_thin_found_as_line += other.truth_ellipses_thin_found_as_line;
  truth_ellipses_with_thin_found += other.truth_ellipses_with_thin_found;
  detected_ellipses += other.detected_ellipses;
  true_detected_ellipses += other.true_detected_ellipses;
  const auto append = [](std::vector<double>& to, const std::vector<double>& from) {
    to.insert(to.end(), from.begin(), from.end());
  };
  append(end_point_errors_px, other.end_point_errors_px);
  append(centre_errors_px, other.centre_errors_px);
  append(axis_errors_px, other.axis_errors_px);
}

double PrimitiveCounts::LineRecall() const { return Ratio(truth_lines_found, truth_lines); }
double PrimitiveCounts::LineRecallOneToOne() const {
  return Ratio(truth_lines_found_one_to_one, truth_lines);
}
double PrimitiveCounts::LineRecallInImage() const {
  return Ratio(truth_lines_in_image_found, truth_lines_in_image);
}
double PrimitiveCounts::LineRecallJoint() const {
  return Ratio(truth_lines_found_joint, truth_lines);
}
double PrimitiveCounts::LineRecallByContrast(ContrastClass contrast) const {
  const int k = static_cast<int>(contrast);
  return Ratio(truth_lines_found_by_contrast[k], truth_lines_by_contrast[k]);
}
double PrimitiveCounts::LineCoverage() const {
  return Ratio(covered_line_length_px, truth_line_length_px);
}
double PrimitiveCounts::LinePrecision() const { return Ratio(true_detected_lines, detected_lines); }
double PrimitiveCounts::LinePrecisionOnEdges() const {
  return Ratio(true_detected_lines_on_edges, detected_lines);
}
double PrimitiveCounts::LimbRecall() const { return Ratio(truth_limbs_found, truth_limbs); }
double PrimitiveCounts::EllipseRecall() const {
  return Ratio(truth_ellipses_found, truth_ellipses);
}
double PrimitiveCounts::EllipseRecallEdgeSupported() const {
  return Ratio(truth_ellipses_edge_supported_found, truth_ellipses_edge_supported);
}

double PrimitiveCounts::EllipseRecallByContrast(ContrastClass contrast) const {
  const int k = static_cast<int>(contrast);
  return Ratio(truth_ellipses_found_by_contrast[k], truth_ellipses_by_contrast[k]);
}
double PrimitiveCounts::EllipseRecallWithThin() const {
  return Ratio(truth_ellipses_with_thin_found, truth_ellipses + truth_ellipses_excluded_thin);
}
double PrimitiveCounts::EllipsePrecision() const {
  return Ratio(true_detected_ellipses, detected_ellipses);
}
double PrimitiveCounts::MillisecondsPerImage() const { return Ratio(1000.0 * seconds, images); }

double Median(std::vector<double> values) {
  if (values.empty()) return kNaN;
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  const double upper = values[middle];
  if (values.size() % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + middle);
  return 0.5 * (lower + upper);
}

double VisibleFraction(const scenes::ProjectedCircle& circle) {
  std::vector<std::pair<double, double>> arcs;
  for (const Eigen::Vector2d& arc : circle.visible_arcs_rad) {
    // Arcs through θ = 0 end beyond 2π: unwrap into [0, 2π).
    if (arc[1] > 2 * std::numbers::pi) {
      arcs.emplace_back(arc[0], 2 * std::numbers::pi);
      arcs.emplace_back(0.0, arc[1] - 2 * std::numbers::pi);
    } else {
      arcs.emplace_back(arc[0], arc[1]);
    }
  }
  return std::clamp(UnionLength(arcs) / (2 * std::numbers::pi), 0.0, 1.0);
}

namespace {

// Limb recall, and the stretches of each detection that lie over a limb piece added to
// `covered_by_detection` (fractions of the detection's length, as for model edges), for
// precision; see the header.
void ScoreLimbs(const PrimitiveScoringOptions& options,
                const cv::Mat& grey,
                const ViewLimbs& limbs,
                const std::vector<int>& obj_ids,
                const DetectedPrimitives& detected,
                PrimitiveScore& score,
                std::vector<std::vector<std::pair<double, double>>>& covered_by_detection) {
  for (int i = 0; i < static_cast<int>(limbs.size()); ++i) {
    for (int l = 0; l < static_cast<int>(limbs[i].size()); ++l) {
      const auto& segments = limbs[i][l].segments_px;
      for (int k = 0; k < static_cast<int>(segments.size()); ++k) {
        TruthPiece piece{i, l, k, segments[k].head<2>(), segments[k].tail<2>()};
        piece.length = (piece.end - piece.start).norm();
        if (!(piece.length > 1e-9)) continue;
        piece.direction = (piece.end - piece.start) / piece.length;
        TruthLimbScore limb_score;
        limb_score.instance = i;
        limb_score.limb = l;
        limb_score.piece = k;
        limb_score.length_px = piece.length;
        limb_score.eligible = piece.length > options.min_truth_line_length_px;
        for (size_t d = 0; d < detected.lines.size(); ++d) {
          const auto overlap = Overlap(options, piece, detected.lines[d]);
          if (!overlap) continue;
          const double length = detected.lines[d].LengthPx();
          covered_by_detection[d].emplace_back(overlap->f0 * length, overlap->f1 * length);
          limb_score.found = limb_score.found ||
                             (limb_score.eligible &&
                              overlap->t1 - overlap->t0 >= options.min_line_overlap * piece.length);
        }
        if (limb_score.eligible && !grey.empty()) {
          limb_score.contrast = MeasureLineContrast(options, grey, piece.start, piece.end);
        }
        score.truth_limb_scores.push_back(limb_score);
        if (!limb_score.eligible) continue;
        for (PrimitiveCounts* counts : {&score.overall, &score.by_obj_id[obj_ids[i]]}) {
          counts->truth_limbs += 1;
          counts->truth_limbs_found += limb_score.found ? 1 : 0;
          if (limb_score.contrast) {
            const int contrast_class =
                static_cast<int>(ClassifyContrast(options, *limb_score.contrast));
            counts->truth_limbs_by_contrast[contrast_class] += 1;
            counts->truth_limbs_found_by_contrast[contrast_class] += limb_score.found ? 1 : 0;
          }
        }
      }
    }
  }
}

}  // namespace

PrimitiveScore ScorePrimitives(const PrimitiveScoringOptions& options,
                               const scenes::ViewFeatures& truth,
                               const std::vector<int>& obj_ids,
                               const DetectedPrimitives& detected,
                               const cv::Mat& grey,
                               const ViewLimbs& limbs) {
  options.Check();
  if (!grey.empty() && grey.type() != CV_8UC1) {
    throw std::invalid_argument("ScorePrimitives: the image must be CV_8UC1");
  }
  if (truth.size() != obj_ids.size()) {
    throw std::invalid_argument("ScorePrimitives: " + std::to_string(truth.size()) +
                                " instances of features but " + std::to_string(obj_ids.size()) +
                                " obj_ids");
  }
  if (!limbs.empty() && limbs.size() != truth.size()) {
    throw std::invalid_argument("ScorePrimitives: " + std::to_string(truth.size()) +
                                " instances of features but " + std::to_string(limbs.size()) +
                                " of limbs");
  }
  PrimitiveScore score;
  score.overall.images = 1;
  score.overall.seconds = detected.seconds;
  for (const int obj_id : obj_ids) score.by_obj_id[obj_id];  // every part gets an entry

  // --- Lines.
  std::vector<TruthPiece> pieces;
  for (int i = 0; i < static_cast<int>(truth.size()); ++i) {
    for (int e = 0; e < static_cast<int>(truth[i].lines.size()); ++e) {
      const auto& segments = truth[i].lines[e].segments_px;
      for (int k = 0; k < static_cast<int>(segments.size()); ++k) {
        TruthPiece piece{i, e, k, segments[k].head<2>(), segments[k].tail<2>()};
        piece.length = (piece.end - piece.start).norm();
        if (!(piece.length > 1e-9)) continue;
        piece.direction = (piece.end - piece.start) / piece.length;
        pieces.push_back(piece);
      }
    }
  }
  const int detection_count = static_cast<int>(detected.lines.size());
  // Overlaps of every compatible pair, by piece and by detection.
  struct Candidate {
    int piece;
    int detection;
    double t0, t1;
  };
  std::vector<Candidate> candidates;
  std::vector<std::vector<std::pair<double, double>>> covered_by_detection(detection_count);
  std::vector<std::vector<std::pair<double, double>>> covered_piece(pieces.size());
  for (int p = 0; p < static_cast<int>(pieces.size()); ++p) {
    for (int d = 0; d < detection_count; ++d) {
      const auto overlap = Overlap(options, pieces[p], detected.lines[d]);
      if (!overlap) continue;
      candidates.push_back({p, d, overlap->t0, overlap->t1});
      covered_piece[p].emplace_back(overlap->t0, overlap->t1);
      const double length = detected.lines[d].LengthPx();
      covered_by_detection[d].emplace_back(overlap->f0 * length, overlap->f1 * length);
    }
  }
  std::vector<bool> piece_eligible(pieces.size());
  std::map<std::tuple<int, int, int>, int> score_of_piece;  // index into truth_line_scores
  for (int p = 0; p < static_cast<int>(pieces.size()); ++p) {
    const TruthPiece& piece = pieces[p];
    piece_eligible[p] = piece.length > options.min_truth_line_length_px;
    if (!piece_eligible[p]) continue;
    const double covered = UnionLength(covered_piece[p]);
    TruthLineScore line_score;
    line_score.instance = piece.instance;
    line_score.edge = piece.edge;
    line_score.piece = piece.piece;
    line_score.length_px = piece.length;
    if (!grey.empty()) {
      line_score.contrast = MeasureLineContrast(options, grey, piece.start, piece.end);
    }
    line_score.coverage = covered / piece.length;
    line_score.found_joint = covered >= options.min_line_overlap * piece.length;
    line_score.compatible_detections = static_cast<int>(covered_piece[p].size());
    for (const auto& [t0, t1] : covered_piece[p]) {
      line_score.best_overlap = std::max(line_score.best_overlap, (t1 - t0) / piece.length);
    }
    score_of_piece[{piece.instance, piece.edge, piece.piece}] =
        static_cast<int>(score.truth_line_scores.size());
    score.truth_line_scores.push_back(line_score);
    const bool in_image =
        line_score.contrast && line_score.contrast->Ratio() >= options.min_contrast_sigma;
    for (PrimitiveCounts* counts : {&score.overall, &score.by_obj_id[obj_ids[piece.instance]]}) {
      counts->truth_lines += 1;
      counts->truth_lines_found_joint += line_score.found_joint ? 1 : 0;
      counts->truth_lines_in_image += in_image ? 1 : 0;
      if (line_score.contrast) {
        counts->truth_lines_by_contrast[static_cast<int>(
            ClassifyContrast(options, *line_score.contrast))] += 1;
      }
      counts->truth_line_length_px += piece.length;
      counts->covered_line_length_px += covered;
    }
  }
  // Matching of eligible pieces, greedily by overlap length; with `share`, a detection may serve
  // several pieces (near-coincident ground-truth lines), else one-to-one.
  std::stable_sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
    return a.t1 - a.t0 > b.t1 - b.t0;
  });
  const auto match_pieces = [&](bool share) {
    std::vector<LineMatch> matches;
    std::vector<bool> piece_taken(pieces.size()), detection_taken(detection_count);
    for (const Candidate& c : candidates) {
      const TruthPiece& piece = pieces[c.piece];
      if (!piece_eligible[c.piece] || piece_taken[c.piece]) continue;
      if (!share && detection_taken[c.detection]) continue;
      if (c.t1 - c.t0 < options.min_line_overlap * piece.length) continue;
      piece_taken[c.piece] = detection_taken[c.detection] = true;
      const LineSegment2d& line = detected.lines[c.detection];
      LineMatch match{piece.instance, piece.edge, piece.piece, c.detection, c.t1 - c.t0};
      for (int end = 0; end < 2; ++end) {
        const Eigen::Vector2d& truth_end = end == 0 ? piece.start : piece.end;
        match.end_errors_px[end] =
            std::min((line.start_px - truth_end).norm(), (line.end_px - truth_end).norm());
      }
      matches.push_back(match);
    }
    return matches;
  };
  for (const LineMatch& match : match_pieces(false)) {
    score.overall.truth_lines_found_one_to_one += 1;
    score.by_obj_id[obj_ids[match.instance]].truth_lines_found_one_to_one += 1;
  }
  score.line_matches = match_pieces(options.share_line_detections);
  for (const LineMatch& match : score.line_matches) {
    TruthLineScore& line_score =
        score.truth_line_scores[score_of_piece.at({match.instance, match.edge, match.piece})];
    line_score.found = true;
    const bool in_image =
        line_score.contrast && line_score.contrast->Ratio() >= options.min_contrast_sigma;
    for (PrimitiveCounts* counts : {&score.overall, &score.by_obj_id[obj_ids[match.instance]]}) {
      counts->truth_lines_found += 1;
      counts->truth_lines_in_image_found += in_image ? 1 : 0;
      if (line_score.contrast) {
        counts->truth_lines_found_by_contrast[static_cast<int>(
            ClassifyContrast(options, *line_score.contrast))] += 1;
      }
      counts->end_point_errors_px.push_back(match.end_errors_px[0]);
      counts->end_point_errors_px.push_back(match.end_errors_px[1]);
    }
  }
  std::vector<std::vector<std::pair<double, double>>> covered_with_limbs = covered_by_detection;
  ScoreLimbs(options, grey, limbs, obj_ids, detected, score, covered_with_limbs);
  score.line_is_true.assign(detection_count, false);
  for (int d = 0; d < detection_count; ++d) {
    const double length = detected.lines[d].LengthPx();
    if (length < options.min_detected_line_length_px) continue;
    score.overall.detected_lines += 1;
    if (UnionLength(covered_by_detection[d]) >= options.min_line_overlap * length) {
      score.overall.true_detected_lines_on_edges += 1;
    }
    if (UnionLength(covered_with_limbs[d]) >= options.min_line_overlap * length) {
      score.line_is_true[d] = true;
      score.overall.true_detected_lines += 1;
    }
  }

  // --- Ellipses.
  struct TruthEllipse {
    int instance, circle;
    Ellipse2d ellipse;
    bool visible, eligible, thin;
    int contrast_class = -1;  // ContrastClass of an eligible circle when the image is given
    bool edge_supported = false;
    int score = -1;  // index into score.truth_ellipse_scores of an eligible circle
  };
  std::vector<TruthEllipse> circles;
  for (int i = 0; i < static_cast<int>(truth.size()); ++i) {
    for (int c = 0; c < static_cast<int>(truth[i].circles.size()); ++c) {
      const scenes::ProjectedCircle& circle = truth[i].circles[c];
      const double visible = VisibleFraction(circle);
      const bool shown = visible >= options.min_circle_visible_fraction;
      std::array<PrimitiveCounts*, 2> counts = {&score.overall, &score.by_obj_id[obj_ids[i]]};
      const auto ellipse = EllipseFromConic(circle.conic);
      if (!ellipse) {
        // Seen exactly edge-on or through the camera centre: no ellipse (counted as hidden).
        for (PrimitiveCounts* count : counts) count->truth_ellipses_excluded_hidden += 1;
        continue;
      }
      const bool large = 2 * ellipse->semi_axes_px.x() >= options.min_major_axis_px;
      const bool wide = 2 * ellipse->semi_axes_px.y() >= options.min_minor_axis_px;
      const bool eligible = shown && large && wide;
      const bool thin = shown && large && !wide;
      circles.push_back({i, c, *ellipse, visible > 0.0, eligible, thin});
      if (eligible) {
        TruthEllipseScore ellipse_score{i, c, *ellipse, visible, std::nullopt, false};
        if (!grey.empty()) {
          ellipse_score.contrast = MeasureEllipseContrast(options, grey, *ellipse);
          circles.back().contrast_class =
              static_cast<int>(ClassifyContrast(options, *ellipse_score.contrast));
          circles.back().edge_supported =
              ellipse_score.contrast->edge_fraction >= options.min_ellipse_edge_fraction;
          for (PrimitiveCounts* count : counts) {
            count->truth_ellipses_by_contrast[circles.back().contrast_class] += 1;
            count->truth_ellipses_edge_supported += circles.back().edge_supported ? 1 : 0;
          }
        }
        circles.back().score = static_cast<int>(score.truth_ellipse_scores.size());
        score.truth_ellipse_scores.push_back(ellipse_score);
      }
      for (PrimitiveCounts* count : counts) {
        count->truth_ellipses += eligible ? 1 : 0;
        count->truth_ellipses_excluded_hidden += shown ? 0 : 1;
        count->truth_ellipses_excluded_small += shown && !large ? 1 : 0;
        count->truth_ellipses_excluded_thin += thin ? 1 : 0;
      }
      if (!thin) continue;
      // Found as a line: a detected segment matches the major axis as a line piece.
      const Eigen::Vector2d u(std::cos(ellipse->angle_rad), std::sin(ellipse->angle_rad));
      TruthPiece axis{i,
                      -1,
                      c,
                      ellipse->centre_px - ellipse->semi_axes_px.x() * u,
                      ellipse->centre_px + ellipse->semi_axes_px.x() * u};
      axis.length = 2 * ellipse->semi_axes_px.x();
      axis.direction = u;
      const bool as_line =
          std::any_of(detected.lines.begin(), detected.lines.end(), [&](const LineSegment2d& d) {
            const auto overlap = Overlap(options, axis, d);
            return overlap && overlap->t1 - overlap->t0 >= options.min_line_overlap * axis.length;
          });
      for (PrimitiveCounts* count : counts) {
        count->truth_ellipses_thin_found_as_line += as_line ? 1 : 0;
      }
    }
  }
  const int ellipse_count = static_cast<int>(detected.ellipses.size());
  struct EllipseCandidate {
    int circle, detection;
    double centre_error;
  };
  std::vector<EllipseCandidate> ellipse_candidates;  // with eligible or thin circles
  score.ellipse_is_true.assign(ellipse_count, false);
  for (int d = 0; d < ellipse_count; ++d) {
    const Ellipse2d& e = detected.ellipses[d];
    for (int c = 0; c < static_cast<int>(circles.size()); ++c) {
      const Ellipse2d& t = circles[c].ellipse;
      const double centre_error = (e.centre_px - t.centre_px).norm();
      if (!(centre_error <= options.max_centre_error_px) ||
          !AxesAgree(options, t.semi_axes_px, e.semi_axes_px)) {
        continue;
      }
      if (circles[c].visible) score.ellipse_is_true[d] = true;
      if (circles[c].eligible || circles[c].thin) {
        ellipse_candidates.push_back({c, d, centre_error});
      }
    }
    score.overall.detected_ellipses += 1;
    score.overall.true_detected_ellipses += score.ellipse_is_true[d] ? 1 : 0;
  }
  std::stable_sort(ellipse_candidates.begin(),
                   ellipse_candidates.end(),
                   [](const auto& a, const auto& b) { return a.centre_error < b.centre_error; });
  // One-to-one greedy matching by centre error, over the eligible circles or (with_thin) over
  // the thin ones as well.
  const auto match_circles = [&](bool with_thin) {
    std::vector<EllipseMatch> matches;
    std::vector<bool> circle_taken(circles.size()), ellipse_taken(ellipse_count);
    for (const EllipseCandidate& c : ellipse_candidates) {
      const TruthEllipse& t = circles[c.circle];
      if (!(t.eligible || (with_thin && t.thin))) continue;
      if (circle_taken[c.circle] || ellipse_taken[c.detection]) continue;
      circle_taken[c.circle] = ellipse_taken[c.detection] = true;
      EllipseMatch match{t.instance, t.circle, c.detection, c.centre_error};
      match.axis_errors_px =
          (detected.ellipses[c.detection].semi_axes_px - t.ellipse.semi_axes_px).cwiseAbs();
      matches.push_back(match);
    }
    return matches;
  };
  for (const EllipseMatch& match : match_circles(true)) {
    score.overall.truth_ellipses_with_thin_found += 1;
    score.by_obj_id[obj_ids[match.instance]].truth_ellipses_with_thin_found += 1;
  }
  score.ellipse_matches = match_circles(false);
  for (const EllipseMatch& match : score.ellipse_matches) {
    const auto circle = std::find_if(circles.begin(), circles.end(), [&](const TruthEllipse& t) {
      return t.instance == match.instance && t.circle == match.circle;
    });
    score.truth_ellipse_scores[circle->score].found = true;
    for (PrimitiveCounts* counts : {&score.overall, &score.by_obj_id[obj_ids[match.instance]]}) {
      counts->truth_ellipses_found += 1;
      if (circle->contrast_class >= 0) {
        counts->truth_ellipses_found_by_contrast[circle->contrast_class] += 1;
      }
      counts->truth_ellipses_edge_supported_found += circle->edge_supported ? 1 : 0;
      counts->centre_errors_px.push_back(match.centre_error_px);
      counts->axis_errors_px.push_back(match.axis_errors_px[0]);
      counts->axis_errors_px.push_back(match.axis_errors_px[1]);
    }
  }
  return score;
}

std::ostream& operator<<(std::ostream& os, ContrastClass contrast) {
  switch (contrast) {
    case ContrastClass::kNone:
      return os << "none";
    case ContrastClass::kWeak:
      return os << "weak";
    case ContrastClass::kStrong:
      return os << "strong";
  }
  return os << "ContrastClass(" << static_cast<int>(contrast) << ")";
}

std::ostream& operator<<(std::ostream& os, const PrimitiveCounts& counts) {
  return os << "PrimitiveCounts{" << counts.images << " images, lines " << counts.truth_lines_found
            << "/" << counts.truth_lines << " found (" << counts.truth_lines_found_joint
            << " jointly), " << counts.true_detected_lines << "/" << counts.detected_lines
            << " detections true (" << counts.true_detected_lines_on_edges
            << " on model edges), median end error " << Median(counts.end_point_errors_px)
            << " px; limbs " << counts.truth_limbs_found << "/" << counts.truth_limbs
            << " found; ellipses " << counts.truth_ellipses_found << "/" << counts.truth_ellipses
            << " found (excluded: " << counts.truth_ellipses_excluded_hidden << " hidden, "
            << counts.truth_ellipses_excluded_small << " small, "
            << counts.truth_ellipses_excluded_thin << " thin), " << counts.true_detected_ellipses
            << "/" << counts.detected_ellipses << " detections true, median centre error "
            << Median(counts.centre_errors_px) << " px; " << counts.MillisecondsPerImage()
            << " ms per image}";
}

std::ostream& operator<<(std::ostream& os, const LineMatch& match) {
  return os << "LineMatch{instance " << match.instance << ", edge " << match.edge << ", piece "
            << match.piece << ", detection " << match.detection << ", overlap " << match.overlap_px
            << " px, end errors " << match.end_errors_px.transpose() << " px}";
}

std::ostream& operator<<(std::ostream& os, const LineContrast& contrast) {
  return os << "LineContrast{" << contrast.contrast_grey << " grey, noise " << contrast.noise_grey
            << " grey, strongest step at " << contrast.edge_offset_px << " px, edge fraction "
            << contrast.edge_fraction << ", " << contrast.samples << " samples}";
}

std::ostream& operator<<(std::ostream& os, const TruthLimbScore& score) {
  os << "TruthLimbScore{instance " << score.instance << ", limb " << score.limb << ", piece "
     << score.piece << ", " << score.length_px << " px, "
     << (score.eligible ? "" : "not counted, ");
  if (score.contrast) os << *score.contrast << ", ";
  return os << (score.found ? "found" : "missed") << "}";
}

std::ostream& operator<<(std::ostream& os, const TruthLineScore& score) {
  os << "TruthLineScore{instance " << score.instance << ", edge " << score.edge << ", piece "
     << score.piece << ", " << score.length_px << " px, ";
  if (score.contrast) os << *score.contrast << ", ";
  return os << (score.found ? "found" : "missed") << (score.found_joint ? ", covered" : "")
            << ", best overlap " << score.best_overlap << ", coverage " << score.coverage << ", "
            << score.compatible_detections << " compatible}";
}

std::ostream& operator<<(std::ostream& os, const EllipseMatch& match) {
  return os << "EllipseMatch{instance " << match.instance << ", circle " << match.circle
            << ", detection " << match.detection << ", centre error " << match.centre_error_px
            << " px, axis errors " << match.axis_errors_px.transpose() << " px}";
}

std::ostream& operator<<(std::ostream& os, const TruthEllipseScore& score) {
  os << "TruthEllipseScore{instance " << score.instance << ", circle " << score.circle << ", "
     << score.ellipse << ", visible " << score.visible_fraction << ", ";
  if (score.contrast) os << *score.contrast << ", ";
  return os << (score.found ? "found" : "missed") << "}";
}

}  // namespace palletlab::recog
