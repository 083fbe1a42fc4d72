// The scorer of the 2-D stage on hand-made ground truth and detections whose scores are known.
#include "recog/primitive_scoring.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace palletlab::recog {
namespace {

LineSegment2d Line(double x0, double y0, double x1, double y1) {
  LineSegment2d line;
  line.start_px = {x0, y0};
  line.end_px = {x1, y1};
  return line;
}

scenes::ProjectedEdge Edge(int model_edge, std::vector<Eigen::Vector4d> pieces) {
  return {model_edge, std::move(pieces)};
}

// The conic of the ellipse with centre (cx, cy), semi-axes a ≥ b, major axis at `angle` rad.
Eigen::Matrix<double, 6, 1> ConicOf(double cx, double cy, double a, double b, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  // (x' / a)² + (y' / b)² = 1 with x' = c dx + s dy, y' = −s dx + c dy.
  const double A = c * c / (a * a) + s * s / (b * b);
  const double B = 2 * c * s * (1 / (a * a) - 1 / (b * b));
  const double C = s * s / (a * a) + c * c / (b * b);
  Eigen::Matrix<double, 6, 1> conic;
  conic << A, B, C, -2 * A * cx - B * cy, -2 * C * cy - B * cx,
      A * cx * cx + B * cx * cy + C * cy * cy - 1;
  return conic.normalized();
}

Ellipse2d EllipseAt(double cx, double cy, double a, double b, double angle) {
  Ellipse2d e;
  e.centre_px = {cx, cy};
  e.semi_axes_px = {a, b};
  e.angle_rad = angle;
  return e;
}

TEST(ScorePrimitives, LinesMatchWithinDistanceAngleAndOverlap) {
  scenes::ViewFeatures truth(2);
  // Part 7: a horizontal edge of 100 px split into two visible pieces (60 and 30 px), a short
  // 15 px edge (not counted for recall), and a vertical edge of 50 px.
  truth[0].lines = {Edge(0, {{0, 0, 60, 0}, {70, 0, 100, 0}}),
                    Edge(1, {{0, 50, 15, 50}}),
                    Edge(2, {{200, 0, 200, 50}})};
  // Part 9: a diagonal edge of 100 px.
  truth[1].lines = {Edge(0, {{300, 300, 300 + 100 / std::sqrt(2.0), 300 + 100 / std::sqrt(2.0)}})};

  DetectedPrimitives detected;
  detected.lines = {
      Line(0.3, 1.0, 59.5, 1.0),    // piece 0/0: 1 px off, end errors 1.044 and 1.118 px
      Line(100, -0.5, 70.5, -0.5),  // piece 0/1 (reversed): end errors 0.5, 0.707 px
      Line(0, 50, 15, 50),          // the short edge: true detection, not counted for recall
      Line(202, 0, 202, 50),        // 2 px off the vertical edge: false
      Line(200, 0, 200 + 50 * std::tan(0.1), 50),  // 5.7° off: false
      Line(400, 400, 405, 400),                    // 5 px: too short to count for precision
      Line(300, 300, 320, 320),                    // on the diagonal, but covers only 28 % of it
  };
  detected.seconds = 0.004;
  const PrimitiveScore score = ScorePrimitives(PrimitiveScoringOptions{}, truth, {7, 9}, detected);

  const PrimitiveCounts& all = score.overall;
  EXPECT_EQ(all.images, 1);
  EXPECT_EQ(all.truth_lines, 4);  // 60, 30, 50 and 100 px pieces
  EXPECT_EQ(all.truth_lines_found, 2);
  EXPECT_EQ(all.truth_lines_found_one_to_one, 2);
  EXPECT_DOUBLE_EQ(all.LineRecall(), 0.5);
  EXPECT_EQ(all.detected_lines, 6);
  EXPECT_EQ(all.true_detected_lines, 4);  // the two pieces, the short edge, the diagonal piece
  EXPECT_NEAR(all.LinePrecision(), 4.0 / 6.0, 1e-12);
  // Coverage: 59.2 + 29.5 of the 60 + 30 px pieces, 0 of 50, 20√2 of 100.
  EXPECT_NEAR(all.LineCoverage(), (59.2 + 29.5 + 20 * std::sqrt(2.0)) / 240.0, 1e-9);
  ASSERT_EQ(all.end_point_errors_px.size(), 4u);
  EXPECT_NEAR(
      Median(all.end_point_errors_px), 0.5 * (std::hypot(0.3, 1.0) + std::hypot(0.5, 0.5)), 1e-9);
  EXPECT_NEAR(all.MillisecondsPerImage(), 4.0, 1e-12);
  EXPECT_EQ(score.line_is_true, (std::vector<bool>{true, true, true, false, false, false, true}));

  ASSERT_EQ(score.by_obj_id.size(), 2u);
  EXPECT_EQ(score.by_obj_id.at(7).truth_lines, 3);
  EXPECT_EQ(score.by_obj_id.at(7).truth_lines_found, 2);
  EXPECT_EQ(score.by_obj_id.at(9).truth_lines, 1);
  EXPECT_EQ(score.by_obj_id.at(9).truth_lines_found, 0);

  ASSERT_EQ(score.line_matches.size(), 2u);
  EXPECT_EQ(score.line_matches[0].detection, 0);  // the longer overlap is matched first
  EXPECT_NEAR(score.line_matches[0].overlap_px, 59.2, 1e-9);
  EXPECT_NEAR(score.line_matches[1].end_errors_px[0], std::hypot(0.5, 0.5), 1e-9);
  EXPECT_NEAR(score.line_matches[1].end_errors_px[1], 0.5, 1e-9);
}

TEST(ScorePrimitives, CoincidentPiecesShareADetectionAndBrokenLinesNeedHalfTheLength) {
  scenes::ViewFeatures truth(1);
  truth[0].lines = {Edge(0, {{0, 0, 100, 0}}), Edge(1, {{0, 0.5, 100, 0.5}})};
  DetectedPrimitives detected;
  // One detection over two coincident pieces, and a broken line: 45 + 45 px.
  detected.lines = {Line(0, 0.2, 100, 0.2)};
  PrimitiveScore score = ScorePrimitives(PrimitiveScoringOptions{}, truth, {1}, detected);
  EXPECT_EQ(score.overall.truth_lines_found, 2);  // shared: the pieces are 0.5 px apart
  EXPECT_EQ(score.overall.truth_lines_found_one_to_one, 1);
  EXPECT_EQ(score.overall.true_detected_lines, 1);
  PrimitiveScoringOptions strict;
  strict.share_line_detections = false;
  EXPECT_EQ(ScorePrimitives(strict, truth, {1}, detected).overall.truth_lines_found, 1);

  truth[0].lines.pop_back();
  detected.lines = {Line(0, 0, 45, 0), Line(55, 0, 100, 0)};
  score = ScorePrimitives(PrimitiveScoringOptions{}, truth, {1}, detected);
  EXPECT_EQ(score.overall.truth_lines_found, 0);        // neither covers half of the piece
  EXPECT_EQ(score.overall.truth_lines_found_joint, 1);  // together they cover 90 %
  EXPECT_DOUBLE_EQ(score.overall.LineRecallJoint(), 1.0);
  ASSERT_EQ(score.truth_line_scores.size(), 1u);
  EXPECT_FALSE(score.truth_line_scores[0].found);
  EXPECT_TRUE(score.truth_line_scores[0].found_joint);
  EXPECT_NEAR(score.overall.LineCoverage(), 0.9, 1e-12);
  EXPECT_EQ(score.overall.true_detected_lines, 2);
  PrimitiveScoringOptions lenient;
  lenient.min_line_overlap = 0.4;
  score = ScorePrimitives(lenient, truth, {1}, detected);
  EXPECT_EQ(score.overall.truth_lines_found, 1);
  EXPECT_NEAR(Median(score.overall.end_point_errors_px), 27.5, 1e-9);  // 0 and 55 px
}

TEST(ScorePrimitives, EllipsesCountWhenHalfVisibleAndLargeEnough) {
  scenes::ViewFeatures truth(2);
  using Arcs = std::vector<Eigen::Vector2d>;
  const double pi = std::numbers::pi;
  // Part 3: a fully visible circle, one 40 % visible (two arcs, one through θ = 0), one too
  // small (major axis 16 px).
  truth[0].circles = {
      {0, ConicOf(100, 100, 30, 20, 0.3), Arcs{{0, 2 * pi}}},
      {1, ConicOf(200, 100, 25, 25, 0), Arcs{{0.5 * pi, 0.7 * pi}, {1.8 * pi, 2.4 * pi}}},
      {2, ConicOf(300, 100, 8, 6, 0), Arcs{{0, 2 * pi}}}};
  // Part 5: a circle 60 % visible.
  truth[1].circles = {{0, ConicOf(100, 300, 40, 10, 1.2), Arcs{{pi, 2.2 * pi}}}};
  EXPECT_NEAR(VisibleFraction(truth[0].circles[1]), 0.4, 1e-12);
  EXPECT_NEAR(VisibleFraction(truth[1].circles[0]), 0.6, 1e-12);

  DetectedPrimitives detected;
  detected.ellipses = {
      EllipseAt(100.3, 100.4, 31, 19.5, 0.3),  // matches circle 3/0: centre error 0.5 px
      EllipseAt(200, 100, 25, 25, 0),          // the 40 % circle: true, not counted for recall
      EllipseAt(104, 300, 40, 10, 1.2),        // 4 px off: false
      EllipseAt(100, 300, 40, 14, 1.2),        // minor axis 4 px off (> 2 px and 10 %): false
      EllipseAt(100.1, 100, 30, 20, 0.3),      // a second one on circle 3/0: true, unmatched
  };
  const PrimitiveScore score = ScorePrimitives(PrimitiveScoringOptions{}, truth, {3, 5}, detected);
  EXPECT_EQ(score.overall.truth_ellipses, 2);
  EXPECT_EQ(score.overall.truth_ellipses_found, 1);
  EXPECT_DOUBLE_EQ(score.overall.EllipseRecall(), 0.5);
  EXPECT_EQ(score.overall.detected_ellipses, 5);
  EXPECT_EQ(score.overall.true_detected_ellipses, 3);
  EXPECT_EQ(score.ellipse_is_true, (std::vector<bool>{true, true, false, false, true}));
  ASSERT_EQ(score.ellipse_matches.size(), 1u);
  EXPECT_EQ(score.ellipse_matches[0].detection, 4);  // the nearer centre wins
  EXPECT_NEAR(score.ellipse_matches[0].centre_error_px, 0.1, 1e-6);
  EXPECT_EQ(score.by_obj_id.at(3).truth_ellipses_found, 1);
  EXPECT_EQ(score.by_obj_id.at(5).truth_ellipses, 1);
  EXPECT_EQ(score.by_obj_id.at(5).truth_ellipses_found, 0);

  PrimitiveCounts sum = score.overall;
  sum.Add(score.overall);
  EXPECT_EQ(sum.images, 2);
  EXPECT_EQ(sum.truth_ellipses, 4);
  EXPECT_EQ(sum.centre_errors_px.size(), 2u);
}

TEST(ScorePrimitives, ThinEllipsesAreLinesAndCountedApart) {
  scenes::ViewFeatures truth(1);
  using Arcs = std::vector<Eigen::Vector2d>;
  const double pi = std::numbers::pi;
  // A wide circle, two near edge-on ones (full minor axis 2 px < 3 px), one 30 % visible and
  // one small: each excluded for its first failing test.
  truth[0].circles = {{0, ConicOf(100, 100, 30, 20, 0.0), Arcs{{0, 2 * pi}}},
                      {1, ConicOf(200, 100, 25, 1.0, 0.0), Arcs{{0, 2 * pi}}},
                      {2, ConicOf(300, 100, 25, 1.0, pi / 2), Arcs{{0, 2 * pi}}},
                      {3, ConicOf(100, 300, 30, 1.0, 0.0), Arcs{{0, 0.6 * pi}}},
                      {4, ConicOf(300, 300, 8, 1.0, 0.0), Arcs{{0, 2 * pi}}}};
  DetectedPrimitives detected;
  detected.ellipses = {EllipseAt(100.2, 100, 30, 20, 0.0), EllipseAt(300, 100.3, 25, 1.2, pi / 2)};
  // The flank of thin circle 1 found as a line over 80 % of its major axis, 1 px off it.
  detected.lines = {Line(180, 101, 220, 101)};
  const PrimitiveCounts counts =
      ScorePrimitives(PrimitiveScoringOptions{}, truth, {7}, detected).overall;
  EXPECT_EQ(counts.truth_ellipses, 1);
  EXPECT_EQ(counts.truth_ellipses_found, 1);
  EXPECT_EQ(counts.truth_ellipses_excluded_thin, 2);
  EXPECT_EQ(counts.truth_ellipses_excluded_hidden, 1);
  EXPECT_EQ(counts.truth_ellipses_excluded_small, 1);
  EXPECT_EQ(counts.truth_ellipses_thin_found_as_line, 1);
  EXPECT_EQ(counts.truth_ellipses_with_thin_found, 2);
  EXPECT_DOUBLE_EQ(counts.EllipseRecall(), 1.0);
  EXPECT_DOUBLE_EQ(counts.EllipseRecallWithThin(), 2.0 / 3.0);
  EXPECT_EQ(counts.true_detected_ellipses, 2);

  // With the minor-axis test off, the thin circles are eligible.
  const PrimitiveCounts all =
      ScorePrimitives(PrimitiveScoringOptions{.min_minor_axis_px = 0.0}, truth, {7}, detected)
          .overall;
  EXPECT_EQ(all.truth_ellipses, 3);
  EXPECT_EQ(all.truth_ellipses_found, 2);
  EXPECT_EQ(all.truth_ellipses_excluded_thin, 0);
}

// `grey` (8-bit) plus Gaussian noise of σ `sigma_grey` from seed `seed`, saturated to 0–255.
cv::Mat WithNoise(const cv::Mat& grey, double sigma_grey, uint64_t seed) {
  cv::Mat noise(grey.size(), CV_16S);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0, sigma_grey);
  cv::Mat noisy;
  grey.convertTo(noisy, CV_16S);
  noisy += noise;
  noisy.convertTo(noisy, CV_8U);
  return noisy;
}

// Left of x = 49.5 grey 100, right of it 100 + step, Gaussian noise σ = 4 (fixed seed).
cv::Mat NoisyStep(int step) {
  cv::Mat grey(100, 100, CV_8UC1, cv::Scalar(100));
  grey.colRange(50, 100).setTo(100 + step);
  return WithNoise(grey, 4.0, 7);
}

TEST(ScorePrimitives, ContrastSplitsTheTruthIntoPiecesInAndNotInTheImage) {
  const cv::Mat grey = NoisyStep(40);
  scenes::ViewFeatures truth(1);
  // The step, and a piece over the flat right half: no contrast, not in the image.
  truth[0].lines = {Edge(0, {{49.5, 10, 49.5, 90}}), Edge(1, {{75, 10, 75, 90}})};
  const PrimitiveScoringOptions options;
  const LineContrast step = MeasureLineContrast(options, grey, {49.5, 10}, {49.5, 90});
  EXPECT_NEAR(step.contrast_grey, 40.0, 2.0);
  EXPECT_NEAR(step.noise_grey, 4.0, 1.0);
  EXPECT_EQ(step.samples, 75);  // every pixel from 3 px after the start to 3 px before the end
  EXPECT_NEAR(step.edge_offset_px, 0.0, 0.5 + 1e-9);  // the step lies on the piece
  // A piece 2.5 px right of the step: the step lies 2.5 px along the normal (−u.y, u.x) = (−1, 0)
  // of start → end = +y.
  const LineContrast off = MeasureLineContrast(options, grey, {52, 10}, {52, 90});
  EXPECT_NEAR(off.edge_offset_px, 2.5, 0.5 + 1e-9);
  const LineContrast flat = MeasureLineContrast(options, grey, {75, 10}, {75, 90});
  EXPECT_LT(flat.Ratio(), 1.0);

  DetectedPrimitives detected;
  detected.lines = {Line(49.6, 11, 49.6, 89)};
  const PrimitiveScore score = ScorePrimitives(options, truth, {3}, detected, grey);
  EXPECT_EQ(score.overall.truth_lines, 2);  // the overall recall still counts both
  EXPECT_EQ(score.overall.truth_lines_found, 1);
  EXPECT_EQ(score.overall.truth_lines_in_image, 1);
  EXPECT_EQ(score.overall.truth_lines_in_image_found, 1);
  EXPECT_DOUBLE_EQ(score.overall.LineRecall(), 0.5);
  EXPECT_DOUBLE_EQ(score.overall.LineRecallInImage(), 1.0);
  // By contrast class: the 40-grey step (10 σ) is strong, the flat piece has none.
  EXPECT_EQ(ClassifyContrast(options, step), ContrastClass::kStrong);
  EXPECT_EQ(ClassifyContrast(options, flat), ContrastClass::kNone);
  EXPECT_EQ(score.overall.truth_lines_by_contrast, (std::array<int, 3>{1, 0, 1}));
  EXPECT_EQ(score.overall.truth_lines_found_by_contrast, (std::array<int, 3>{0, 0, 1}));
  EXPECT_DOUBLE_EQ(score.overall.LineRecallByContrast(ContrastClass::kStrong), 1.0);
  EXPECT_DOUBLE_EQ(score.overall.LineRecallByContrast(ContrastClass::kNone), 0.0);
  EXPECT_TRUE(std::isnan(score.overall.LineRecallByContrast(ContrastClass::kWeak)));
  ASSERT_EQ(score.truth_line_scores.size(), 2u);
  EXPECT_TRUE(score.truth_line_scores[0].found);
  ASSERT_TRUE(score.truth_line_scores[0].contrast.has_value());
  EXPECT_NEAR(score.truth_line_scores[0].best_overlap, 78.0 / 80.0, 1e-9);
  EXPECT_FALSE(score.truth_line_scores[1].found);
  EXPECT_EQ(score.truth_line_scores[1].compatible_detections, 0);
  // Without the image no piece has a contrast and none counts as in the image.
  const PrimitiveScore blind = ScorePrimitives(options, truth, {3}, detected);
  EXPECT_EQ(blind.overall.truth_lines_in_image, 0);
  EXPECT_FALSE(blind.truth_line_scores[0].contrast.has_value());
  EXPECT_THROW(ScorePrimitives(options, truth, {3}, detected, cv::Mat(10, 10, CV_32F)),
               std::invalid_argument);
}

TEST(ScorePrimitives, AStepOfAFewSigmaIsWeakContrast) {
  // A step of 12 grey under noise σ = 4: a few σ, between min_contrast_sigma (2) and
  // strong_contrast_sigma (5).
  const cv::Mat grey = NoisyStep(12);
  const PrimitiveScoringOptions options;
  const LineContrast contrast = MeasureLineContrast(options, grey, {49.5, 10}, {49.5, 90});
  EXPECT_NEAR(contrast.Ratio(), 3.5, 1.5);
  EXPECT_EQ(ClassifyContrast(options, contrast), ContrastClass::kWeak);
  scenes::ViewFeatures truth(1);
  truth[0].lines = {Edge(0, {{49.5, 10, 49.5, 90}})};
  const PrimitiveScore score = ScorePrimitives(options, truth, {3}, DetectedPrimitives{}, grey);
  EXPECT_EQ(score.overall.truth_lines_by_contrast, (std::array<int, 3>{0, 1, 0}));
  EXPECT_EQ(score.overall.truth_lines_in_image, 1);
  PrimitiveScoringOptions bad;
  bad.strong_contrast_sigma = 1.0;  // below min_contrast_sigma
  EXPECT_THROW(bad.Check(), std::invalid_argument);
}

TEST(ScorePrimitives, EllipseRecallIsSplitByContrast) {
  // A bright disc (grey 160 on 100, noise σ = 4) of radius 20 at (50, 50), and a circle of the
  // same size at (50, 50) drawn over nothing at (150, 50): strong and no contrast.
  cv::Mat grey(100, 200, CV_8UC1, cv::Scalar(100));
  cv::circle(grey, {50, 50}, 20, cv::Scalar(160), cv::FILLED);
  grey = WithNoise(grey, 4.0, 11);
  const PrimitiveScoringOptions options;
  const LineContrast disc = MeasureEllipseContrast(options, grey, EllipseAt(50, 50, 20, 20, 0));
  EXPECT_NEAR(disc.contrast_grey, 60.0, 8.0);
  EXPECT_NEAR(disc.noise_grey, 4.0, 1.5);
  const LineContrast flat = MeasureEllipseContrast(options, grey, EllipseAt(150, 50, 20, 20, 0));
  EXPECT_LT(flat.Ratio(), options.min_contrast_sigma);
  scenes::ViewFeatures truth(1);
  truth[0].circles = {{0, ConicOf(50, 50, 20, 20, 0), {{0, 2 * std::numbers::pi}}},
                      {1, ConicOf(150, 50, 20, 20, 0), {{0, 2 * std::numbers::pi}}}};
  DetectedPrimitives detected;
  detected.ellipses = {EllipseAt(50.2, 50, 20, 19.8, 0)};
  const PrimitiveScore score = ScorePrimitives(options, truth, {5}, detected, grey);
  EXPECT_EQ(score.overall.truth_ellipses, 2);
  EXPECT_EQ(score.overall.truth_ellipses_by_contrast, (std::array<int, 3>{1, 0, 1}));
  EXPECT_EQ(score.overall.truth_ellipses_found_by_contrast, (std::array<int, 3>{0, 0, 1}));
  EXPECT_DOUBLE_EQ(score.overall.EllipseRecallByContrast(ContrastClass::kStrong), 1.0);
  EXPECT_DOUBLE_EQ(score.overall.EllipseRecall(), 0.5);
}

TEST(ScorePrimitives, EllipseEdgeFractionTellsAnEdgeOnTheEllipseFromOneBesideIt) {
  // A disc of radius 20 and one of radius 22 (a bright band 2 px wide beside the rim, like a
  // shadow): both have a 75th-percentile contrast at ±2 px around the radius-20 circle,
  // but only the first has its step on the circle.
  cv::Mat grey(100, 200, CV_8UC1, cv::Scalar(100));
  cv::circle(grey, {50, 50}, 20, cv::Scalar(160), cv::FILLED);
  cv::circle(grey, {150, 50}, 22, cv::Scalar(160), cv::FILLED);
  grey = WithNoise(grey, 4.0, 12);
  const PrimitiveScoringOptions options;
  const LineContrast on = MeasureEllipseContrast(options, grey, EllipseAt(50, 50, 20, 20, 0));
  const LineContrast beside = MeasureEllipseContrast(options, grey, EllipseAt(150, 50, 20, 20, 0));
  EXPECT_GT(on.edge_fraction, 0.9);
  EXPECT_NEAR(on.edge_offset_px, 0.0, 0.5);
  EXPECT_GE(beside.Ratio(), options.min_contrast_sigma);
  EXPECT_LT(beside.edge_fraction, 0.1);
  EXPECT_NEAR(beside.edge_offset_px, 2.0, 0.75);
  scenes::ViewFeatures truth(1);
  truth[0].circles = {{0, ConicOf(50, 50, 20, 20, 0), {{0, 2 * std::numbers::pi}}},
                      {1, ConicOf(150, 50, 20, 20, 0), {{0, std::numbers::pi}}}};
  DetectedPrimitives detected;
  detected.ellipses = {EllipseAt(50.2, 50, 20, 19.8, 0)};
  const PrimitiveScore score = ScorePrimitives(options, truth, {5}, detected, grey);
  EXPECT_EQ(score.overall.truth_ellipses, 2);
  EXPECT_EQ(score.overall.truth_ellipses_edge_supported, 1);
  EXPECT_EQ(score.overall.truth_ellipses_edge_supported_found, 1);
  EXPECT_DOUBLE_EQ(score.overall.EllipseRecallEdgeSupported(), 1.0);
  ASSERT_EQ(score.truth_ellipse_scores.size(), 2u);
  EXPECT_TRUE(score.truth_ellipse_scores[0].found);
  EXPECT_FALSE(score.truth_ellipse_scores[1].found);
  EXPECT_EQ(score.truth_ellipse_scores[1].circle, 1);
  EXPECT_NEAR(score.truth_ellipse_scores[1].visible_fraction, 0.5, 1e-9);
  ASSERT_TRUE(score.truth_ellipse_scores[1].contrast.has_value());
  EXPECT_LT(score.truth_ellipse_scores[1].contrast->edge_fraction, 0.1);
}

TEST(ScorePrimitives, DetectionsOnLimbsAreTrueAndLimbsHaveTheirOwnRecall) {
  scenes::ViewFeatures truth(1);
  truth[0].lines = {Edge(0, {{0, 0, 100, 0}})};
  // A cylinder's two silhouette lines: one of 80 px, one seen as pieces of 50 and 15 px.
  ViewLimbs limbs(1);
  limbs[0] = {{0, 0, {{0, 50, 80, 50}}}, {0, 1, {{0, 90, 50, 90}, {60, 90, 75, 90}}}};
  DetectedPrimitives detected;
  detected.lines = {Line(0, 0.5, 100, 0.5),   // the model edge
                    Line(2, 50.8, 78, 50.8),  // the first limb
                    Line(0, 90, 20, 90),      // 20 of the second limb's 50 px: true, not found
                    Line(0, 200, 40, 200)};   // nothing
  const PrimitiveScore score = ScorePrimitives({}, truth, {7}, detected, cv::Mat(), limbs);
  EXPECT_EQ(score.overall.truth_limbs, 2);  // the 15 px piece is too short
  EXPECT_EQ(score.overall.truth_limbs_found, 1);
  EXPECT_EQ(score.by_obj_id.at(7).truth_limbs_found, 1);
  EXPECT_EQ(score.overall.detected_lines, 4);
  EXPECT_EQ(score.overall.true_detected_lines, 3);
  EXPECT_EQ(score.overall.true_detected_lines_on_edges, 1);
  EXPECT_EQ(score.line_is_true, (std::vector<bool>{true, true, true, false}));
  // Limbs are not lines: line recall is the model edge's alone.
  EXPECT_EQ(score.overall.truth_lines, 1);
  EXPECT_EQ(score.overall.truth_lines_found, 1);
  ASSERT_EQ(score.truth_limb_scores.size(), 3u);
  EXPECT_TRUE(score.truth_limb_scores[0].found);
  EXPECT_FALSE(score.truth_limb_scores[1].found);
  EXPECT_FALSE(score.truth_limb_scores[2].eligible);

  // With the image, limbs are split by contrast: a step of 100 grey levels along the first limb.
  cv::Mat grey(120, 120, CV_8UC1, cv::Scalar(50));
  grey.rowRange(51, 120).setTo(150);
  const PrimitiveScore with_image = ScorePrimitives({}, truth, {7}, detected, grey, limbs);
  EXPECT_EQ(with_image.overall.truth_limbs_by_contrast[static_cast<int>(ContrastClass::kStrong)],
            1);
  EXPECT_EQ(
      with_image.overall.truth_limbs_found_by_contrast[static_cast<int>(ContrastClass::kStrong)],
      1);
  EXPECT_EQ(with_image.overall.truth_limbs_by_contrast[static_cast<int>(ContrastClass::kNone)],
            1);  // the second limb, in flat grey
  ASSERT_TRUE(with_image.truth_limb_scores[0].contrast.has_value());
  EXPECT_FALSE(with_image.truth_limb_scores[2].contrast.has_value());  // not counted

  // Without the limb truth, the same detections on limbs are false.
  const PrimitiveScore without = ScorePrimitives({}, truth, {7}, detected);
  EXPECT_EQ(without.overall.true_detected_lines, 1);
  EXPECT_EQ(without.overall.truth_limbs, 0);
  EXPECT_THROW(ScorePrimitives({}, truth, {7}, detected, cv::Mat(), ViewLimbs(2)),
               std::invalid_argument);
}

TEST(ScorePrimitives, MedianAndBadInput) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_TRUE(std::isnan(PrimitiveCounts{}.LineRecall()));
  EXPECT_THROW(ScorePrimitives(PrimitiveScoringOptions{}, scenes::ViewFeatures(2), {1}, {}),
               std::invalid_argument);
  PrimitiveScoringOptions bad;
  bad.min_line_overlap = 1.5;
  EXPECT_THROW(ScorePrimitives(bad, {}, {}, {}), std::invalid_argument);
  PrimitiveScoringOptions bad_edge;
  bad_edge.max_edge_offset_px = -1.0;
  EXPECT_THROW(bad_edge.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::recog
