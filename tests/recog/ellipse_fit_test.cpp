#include "recog/ellipse_fit.h"

#include <gtest/gtest.h>

#include <iostream>
#include <random>
#include <stdexcept>

#include "recog/primitives.h"
#include "tests/recog/drawn_images.h"

namespace palletlab::recog {
namespace {

using testing::DrawnImage;

std::vector<Ellipse2d> EllipsesOf(const cv::Mat& image, const EllipseOptions& options = {}) {
  const EdgeMap edges = DetectEdges(EdgeOptions{}, image);
  return DetectEllipses(options, ExtractChains(ChainOptions{}, edges), edges);
}

const Ellipse2d* Nearest(const std::vector<Ellipse2d>& ellipses, const Eigen::Vector2d& centre) {
  const Ellipse2d* best = nullptr;
  for (const Ellipse2d& e : ellipses) {
    if (!best || (e.centre_px - centre).norm() < (best->centre_px - centre).norm()) best = &e;
  }
  return best;
}

void ExpectEllipse(const std::vector<Ellipse2d>& ellipses,
                   const Eigen::Vector2d& centre,
                   const Eigen::Vector2d& semi_axes) {
  const Ellipse2d* found = Nearest(ellipses, centre);
  ASSERT_NE(found, nullptr);
  EXPECT_LE((found->centre_px - centre).norm(), 0.5) << *found;
  EXPECT_NEAR(found->semi_axes_px.x(), semi_axes.x(), 1.0) << *found;
  EXPECT_NEAR(found->semi_axes_px.y(), semi_axes.y(), 1.0) << *found;
}

std::vector<Eigen::Vector2d> ArcPoints(const Eigen::Vector2d& centre,
                                       const Eigen::Vector2d& axes,
                                       double angle,
                                       double from,
                                       double to,
                                       double noise,
                                       unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, noise);
  const Eigen::Vector2d u(std::cos(angle), std::sin(angle)), v(-u.y(), u.x());
  std::vector<Eigen::Vector2d> points;
  for (double t = from; t <= to; t += 0.02) {
    points.push_back(centre + axes.x() * std::cos(t) * u + axes.y() * std::sin(t) * v +
                     Eigen::Vector2d(gauss(rng), gauss(rng)));
  }
  return points;
}

TEST(FitEllipse, AlgebraicAndDirectRecoverExactConic) {
  const Eigen::Vector2d centre(40.3, 52.7), axes(30.0, 12.5);
  const auto points = ArcPoints(centre, axes, 0.6, 0.0, 2 * M_PI, 0.0, 1);
  for (const auto& fit : {FitEllipseAlgebraic(points), FitEllipseDirect(points)}) {
    ASSERT_TRUE(fit.has_value());
    EXPECT_NEAR((fit->centre_px - centre).norm(), 0.0, 1e-4) << *fit;
    EXPECT_NEAR(fit->semi_axes_px.x(), axes.x(), 1e-4);
    EXPECT_NEAR(fit->semi_axes_px.y(), axes.y(), 1e-4);
    EXPECT_NEAR(fit->angle_rad, 0.6, 1e-5);
    EXPECT_LT(fit->rms_residual_px, 1e-5);  // fitEllipseDirect works in float
    EXPECT_NEAR(fit->arc_coverage, 1.0, 1e-9);
  }
}

TEST(FitEllipse, AlgebraicVersusDirectOnNoisyHalfArcs) {
  // Both fits on the same points; the figures are printed for the report.
  const Eigen::Vector2d centre(100.0, 100.0), axes(40.0, 25.0);
  double algebraic_sum = 0.0, direct_sum = 0.0;
  constexpr int kTrials = 50;
  for (int trial = 0; trial < kTrials; ++trial) {
    const auto points = ArcPoints(centre, axes, 0.3, 0.0, M_PI, 0.3, 100 + trial);
    const auto algebraic = FitEllipseAlgebraic(points);
    const auto direct = FitEllipseDirect(points);
    ASSERT_TRUE(algebraic && direct);
    algebraic_sum += (algebraic->centre_px - centre).norm();
    direct_sum += (direct->centre_px - centre).norm();
  }
  std::cout << "half arcs, 0.3 px noise: mean centre error algebraic " << algebraic_sum / kTrials
            << " px, fitEllipseDirect " << direct_sum / kTrials << " px\n";
  EXPECT_LT(algebraic_sum / kTrials, 1.0);
  EXPECT_LT(direct_sum / kTrials, 1.0);
}

TEST(FitEllipse, RejectsHyperbolaAndTooFewPoints) {
  std::vector<Eigen::Vector2d> hyperbola;
  for (double t = -2; t <= 2; t += 0.1) hyperbola.emplace_back(std::cosh(t), std::sinh(t));
  EXPECT_FALSE(FitEllipseAlgebraic(hyperbola).has_value());
  EXPECT_FALSE(FitEllipseAlgebraic({{0, 0}, {1, 0}, {0, 1}}).has_value());
}

TEST(SplitByDirectionGrammar, KeepsACircleAndSplitsAnS) {
  // The chain of a drawn disc obeys one grammar end to end.
  DrawnImage drawn(80, 80, 60);
  drawn.FillEllipse({40.3, 39.6}, {25.0, 25.0}, 0.0, 190);
  const EdgeMap edges = DetectEdges(EdgeOptions{}, drawn.Finish(1.0, 0.0, 1));
  const std::vector<Chain> chains = ExtractChains(ChainOptions{}, edges);
  ASSERT_EQ(chains.size(), 1u);
  const std::string& codes = chains[0].freeman;
  EXPECT_EQ(SplitByDirectionGrammar(codes).size(), 1u) << codes;
  // Half of it followed by the mirrored half turns the other way: two pieces.
  std::string s_curve = codes.substr(0, codes.size() / 2);
  for (size_t i = 0; i < codes.size() / 2; ++i) {
    s_curve.push_back(static_cast<char>('0' + (8 - (codes[i] - '0') + 4) % 8));
  }
  EXPECT_GE(SplitByDirectionGrammar(s_curve).size(), 2u);
}

TEST(DetectEllipses, FindsFullCircleAndEllipseInNoise) {
  DrawnImage drawn(128, 128, 60);
  drawn.FillEllipse({40.3, 45.6}, {22.0, 22.0}, 0.0, 190);
  drawn.FillEllipse({90.2, 80.7}, {28.0, 14.0}, 0.7, 150);
  const auto ellipses = EllipsesOf(drawn.Finish(1.0, 3.0, 2));
  EXPECT_EQ(ellipses.size(), 2u);
  ExpectEllipse(ellipses, {40.3, 45.6}, {22.0, 22.0});
  ExpectEllipse(ellipses, {90.2, 80.7}, {28.0, 14.0});
}

TEST(DetectEllipses, FindsPartiallyOccludedCircle) {
  // 55 % of the circle visible: a block of background grey hides the rest.
  DrawnImage drawn(128, 128, 60);
  drawn.FillEllipse({60.4, 64.3}, {30.0, 30.0}, 0.0, 190);
  drawn.FillPolygon({{69.4, 0}, {128, 0}, {128, 128}, {69.4, 128}}, 110);
  const auto ellipses = EllipsesOf(drawn.Finish(1.0, 2.0, 3));
  ExpectEllipse(ellipses, {60.4, 64.3}, {30.0, 30.0});
}

TEST(DetectEllipses, SeparatesTwoTouchingCircles) {
  DrawnImage drawn(160, 100, 60);
  drawn.FillEllipse({50.2, 50.4}, {25.0, 25.0}, 0.0, 190);
  drawn.FillEllipse({95.2, 50.4}, {20.0, 20.0}, 0.0, 140);
  const auto ellipses = EllipsesOf(drawn.Finish(1.0, 2.0, 4));
  EXPECT_EQ(ellipses.size(), 2u);
  ExpectEllipse(ellipses, {50.2, 50.4}, {25.0, 25.0});
  ExpectEllipse(ellipses, {95.2, 50.4}, {20.0, 20.0});
}

TEST(DetectEllipses, FindsNoEllipseOnAPolygon) {
  DrawnImage drawn(100, 100, 60);
  drawn.FillPolygon({{20.3, 15.2}, {80.7, 22.9}, {70.1, 75.4}, {25.6, 60.2}}, 180);
  EXPECT_TRUE(EllipsesOf(drawn.Finish(1.0, 2.0, 5)).empty());
}

TEST(FindEllipticRun, CutsAnArcOffTheContourItRunsInto) {
  // 0.8 of an ellipse (noise σ 0.1 px), then, without a corner, the tangent continuation on a
  // circle of twice its radius of curvature there (a rim running into a shadow's edge): no ellipse
  // fits the whole; the run is the elliptic part.
  const Eigen::Vector2d centre(60.2, 55.1), axes(30.0, 22.0);
  std::vector<Eigen::Vector2d> points = ArcPoints(centre, axes, 0.0, 0.0, 0.8 * 2 * M_PI, 0.1, 21);
  const int elliptic = static_cast<int>(points.size());
  // At t = 1.6π the tangent of the ellipse; continue on a circle of radius 60 tangent there.
  const double t = 0.8 * 2 * M_PI;
  const Eigen::Vector2d p(centre.x() + axes.x() * std::cos(t), centre.y() + axes.y() * std::sin(t));
  const Eigen::Vector2d tangent =
      Eigen::Vector2d(-axes.x() * std::sin(t), axes.y() * std::cos(t)).normalized();
  const Eigen::Vector2d inward(-tangent.y(), tangent.x());  // towards the ellipse's inside
  const Eigen::Vector2d far_centre = p + 60.0 * inward;
  for (double s = 0.4; s <= 40.0; s += 0.6) {
    const double phi = s / 60.0;
    points.push_back(far_centre - 60.0 * std::cos(phi) * inward + 60.0 * std::sin(phi) * tangent);
  }
  EllipseOptions options;
  ASSERT_TRUE(FitEllipseAlgebraic(points).has_value());
  EXPECT_GT(FitEllipseAlgebraic(points)->rms_residual_px, options.max_rms_px);
  const auto run = FindEllipticRun(options, points);
  ASSERT_TRUE(run.has_value());
  EXPECT_LE(run->first, 3);
  // The continuation leaves the ellipse slowly (tangent, and curved alike): the run takes in the
  // part of it within run_inlier_px (about 17 px here) and stops there.
  EXPECT_GE(run->second, elliptic - 6);
  EXPECT_LE(run->second, elliptic + 35);
  const std::vector<Eigen::Vector2d> part(points.begin() + run->first,
                                          points.begin() + run->second + 1);
  const auto fit = FitEllipseAlgebraic(part);
  ASSERT_TRUE(fit.has_value());
  EXPECT_LE((fit->centre_px - centre).norm(), 0.3) << *fit;
  EXPECT_NEAR(fit->semi_axes_px.x(), axes.x(), 0.3) << *fit;
  EXPECT_NEAR(fit->semi_axes_px.y(), axes.y(), 0.3) << *fit;
  // A straight run and too few points give nothing.
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i < 40; ++i) line.emplace_back(i, 0.5 * i);
  EXPECT_FALSE(FindEllipticRun(options, line).has_value());
  EXPECT_FALSE(
      FindEllipticRun(options, std::vector<Eigen::Vector2d>(points.begin(), points.begin() + 8))
          .has_value());
}

TEST(DetectEllipses, NormalAgreementRejectsAConicAcrossTheGradients) {
  // A drawn disc is found with or without the test; with its gradients turned by 90° (as on a
  // conic fitted through pieces of contours that cross it) only without.
  DrawnImage drawn(96, 96, 60);
  const Eigen::Vector2d centre(47.4, 48.3);
  drawn.FillEllipse(centre, {26.0, 18.0}, 0.4, 190);
  EdgeMap edges = DetectEdges(EdgeOptions{}, drawn.Finish(1.0, 2.0, 5));
  const std::vector<Chain> chains = ExtractChains(ChainOptions{}, edges);
  EllipseOptions off;
  EllipseOptions on;
  on.min_normal_agreement = 0.9;
  ExpectEllipse(DetectEllipses(off, chains, edges), centre, {26.0, 18.0});
  ExpectEllipse(DetectEllipses(on, chains, edges), centre, {26.0, 18.0});
  for (int y = 0; y < edges.gradient.rows; ++y) {
    for (int x = 0; x < edges.gradient.cols; ++x) {
      cv::Vec2f& g = edges.gradient.at<cv::Vec2f>(y, x);
      g = cv::Vec2f(-g[1], g[0]);
    }
  }
  ExpectEllipse(DetectEllipses(off, chains, edges), centre, {26.0, 18.0});
  EXPECT_TRUE(DetectEllipses(on, chains, edges).empty());
  on.min_normal_agreement = 1.5;
  EXPECT_THROW(on.Check(), std::invalid_argument);
}

TEST(SplitStraightEnds, CutsATangentLineOffAnArc) {
  // A line of 30 points running into a tangent half circle (r = 15), as a cylinder's silhouette
  // meets its end ellipse: the grammar keeps them in one piece, the split separates them.
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 30; ++i) points.emplace_back(30.0 - i, 0.0);
  for (double t = 1.0 / 15; t < M_PI; t += 1.0 / 15) {
    points.emplace_back(-15 * std::sin(t), 15 - 15 * std::cos(t));
  }
  const auto parts = SplitStraightEnds(points, 0.5, 10);
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0].first, 0);
  EXPECT_NEAR(parts[0].second, 29, 4);  // the line, perhaps with the flattest few arc points
  EXPECT_EQ(parts[1].first, parts[0].second + 1);
  EXPECT_EQ(parts[1].second, static_cast<int>(points.size()) - 1);
  // A straight piece and an arc alone are left whole.
  const std::vector<Eigen::Vector2d> line(points.begin(), points.begin() + 30);
  EXPECT_EQ(SplitStraightEnds(line, 0.5, 10).size(), 1u);
  const std::vector<Eigen::Vector2d> arc(points.begin() + 30, points.end());
  EXPECT_EQ(SplitStraightEnds(arc, 0.5, 10).size(), 1u);
}

// The edge map of an ellipse traced exactly: skeleton pixels along the whole outline with their
// sub-pixel offsets and the outline's normal as gradient, and one chain of the pixels between
// the eccentric angles `from` and `to` (the rest of the outline is on the skeleton only, as a
// low-contrast rim that forms no chain of its own).
std::pair<EdgeMap, Chain> TracedEllipse(const cv::Size& size,
                                        const Eigen::Vector2d& centre,
                                        const Eigen::Vector2d& axes,
                                        double angle,
                                        double from,
                                        double to) {
  EdgeMap edges;
  edges.skeleton = cv::Mat::zeros(size, CV_8U);
  edges.strength = cv::Mat::zeros(size, CV_32F);
  edges.subpixel_offset = cv::Mat::zeros(size, CV_32FC2);
  edges.gradient = cv::Mat::zeros(size, CV_32FC2);
  const Eigen::Vector2d u(std::cos(angle), std::sin(angle)), v(-u.y(), u.x());
  Chain chain;
  for (double t = -M_PI; t < M_PI; t += 0.002) {
    const Eigen::Vector2d p = centre + axes.x() * std::cos(t) * u + axes.y() * std::sin(t) * v;
    const Eigen::Vector2d n =
        (std::cos(t) / axes.x() * u + std::sin(t) / axes.y() * v).normalized();
    const cv::Point pixel(static_cast<int>(std::lround(p.x())),
                          static_cast<int>(std::lround(p.y())));
    const Eigen::Vector2d offset = p - Eigen::Vector2d(pixel.x, pixel.y);
    cv::Vec2f& stored = edges.subpixel_offset.at<cv::Vec2f>(pixel);
    if (edges.skeleton.at<std::uint8_t>(pixel) == 0 ||
        offset.norm() < std::hypot(stored[0], stored[1])) {
      stored = cv::Vec2f(static_cast<float>(offset.x()), static_cast<float>(offset.y()));
    }
    edges.skeleton.at<std::uint8_t>(pixel) = 255;
    edges.strength.at<float>(pixel) = 20.0F;
    edges.gradient.at<cv::Vec2f>(pixel) =
        cv::Vec2f(static_cast<float>(20 * n.x()), static_cast<float>(20 * n.y()));
    if (t >= from && t <= to && (chain.pixels.empty() || chain.pixels.back() != pixel)) {
      chain.pixels.push_back(pixel);
    }
  }
  chain.freeman = FreemanString(chain.pixels);
  chain.strength_sum = 20.0 * static_cast<double>(chain.pixels.size());
  return {edges, chain};
}

TEST(DetectEllipses, ChainWindowsFindAThinEllipseTheGrammarBreaksUp) {
  // A chain over 150° of a thin ellipse (27 × 6 px) across its tip at t = 0, the rest of the
  // outline on the skeleton only. The direction grammar breaks this chain of 59 pixels into 34
  // pieces (its codes step back and forth where the outline turns fast), the longest of 6
  // points, so no piece seeds anything; a window across the tip does, and its guided completion
  // finds the whole outline. Measured with the options for rendered images; b = 4 and 8 and
  // other arcs behave alike (b = 8 over 2.8 rad is found either way).
  const Eigen::Vector2d centre(60.3, 40.6);
  const auto [edges, chain] = TracedEllipse({128, 96}, centre, {27.0, 6.0}, 0.4, -2.0, 0.6);
  EllipseOptions on = RenderedImagePrimitiveOptions(EdgeMethod::kThesis).ellipses;
  ASSERT_TRUE(on.grow_chain_windows);
  EllipseOptions off = on;
  off.grow_chain_windows = false;
  const std::vector<Ellipse2d> without = DetectEllipses(off, {chain}, edges);
  EXPECT_TRUE(without.empty()) << without.front();
  const std::vector<Ellipse2d> with = DetectEllipses(on, {chain}, edges);
  ASSERT_EQ(with.size(), 1u);
  EXPECT_LE((with[0].centre_px - centre).norm(), 0.1) << with[0];
  EXPECT_NEAR(with[0].semi_axes_px.x(), 27.0, 0.1) << with[0];
  EXPECT_NEAR(with[0].semi_axes_px.y(), 6.0, 0.1) << with[0];
  EXPECT_GE(with[0].arc_coverage, 0.9) << with[0];
  // Windows shorter than min_points could not be fitted.
  on.window_lengths = {8};
  EXPECT_THROW(on.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::recog
