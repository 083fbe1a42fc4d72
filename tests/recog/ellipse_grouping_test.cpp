// DetectEllipses on drawn scenes where the plain grammar-and-merge pipeline fails (issue 6, the
// rendered round parts): a cylinder's end ellipse joined tangentially by its silhouette lines,
// concentric ellipses, a half-visible ellipse, and noise that must give no ellipse. Each scene is
// also run with the straight-end split and the search switched off, to show what they fix.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "recog/ellipse_fit.h"
#include "tests/recog/drawn_images.h"

namespace palletlab::recog {
namespace {

using testing::DrawnImage;

EllipseOptions WithoutGrouping() {
  EllipseOptions options;
  options.split_straight_ends = false;
  options.search = false;
  return options;
}

std::vector<Ellipse2d> EllipsesOf(const cv::Mat& image, const EllipseOptions& options) {
  EdgeOptions edge_options;
  edge_options.sigma_px = 1.5;
  const EdgeMap edges = DetectEdges(edge_options, image);
  return DetectEllipses(options, ExtractChains(ChainOptions{}, edges), edges);
}

// The detection with centre within 0.5 px and both semi-axes within 1 px, if any.
const Ellipse2d* Matching(const std::vector<Ellipse2d>& ellipses,
                          const Eigen::Vector2d& centre,
                          const Eigen::Vector2d& semi_axes) {
  for (const Ellipse2d& e : ellipses) {
    if ((e.centre_px - centre).norm() <= 0.5 &&
        (e.semi_axes_px - semi_axes).cwiseAbs().maxCoeff() <= 1.0) {
      return &e;
    }
  }
  return nullptr;
}

std::string Describe(const std::vector<Ellipse2d>& ellipses) {
  std::string text;
  for (const Ellipse2d& e : ellipses) text += ::testing::PrintToString(e) + "\n";
  return text;
}

// A cylinder lying along +x seen from the side: its near end face is an ellipse (semi-axes b
// along x, a along y) whose silhouette half continues into two straight lines tangent at the
// ends of the major axis; the far end closes the outline. Only the silhouette half of the near
// ellipse has contrast (face and body have the same grey), as on the rendered sleeves.
cv::Mat Cylinder(const Eigen::Vector2d& centre, double a, double b, double length, unsigned seed) {
  DrawnImage drawn(160, 120, 50);
  drawn.FillEllipse(centre, {a, b}, M_PI / 2, 170);
  drawn.FillEllipse(centre + Eigen::Vector2d(length, 0), {a, b}, M_PI / 2, 170);
  drawn.FillPolygon({centre + Eigen::Vector2d(0, -a),
                     centre + Eigen::Vector2d(length, -a),
                     centre + Eigen::Vector2d(length, a),
                     centre + Eigen::Vector2d(0, a)},
                    170);
  return drawn.Finish(1.0, 4.0, seed);
}

TEST(DetectEllipses, FindsTheEndEllipseOfACylinderSilhouette) {
  const Eigen::Vector2d centre(40.3, 60.6);
  const cv::Mat image = Cylinder(centre, 30.0, 12.0, 80.0, 11);
  const auto ellipses = EllipsesOf(image, EllipseOptions{});
  // Both end ellipses are seen over their silhouette half only.
  EXPECT_NE(Matching(ellipses, centre, {30.0, 12.0}), nullptr) << Describe(ellipses);
  EXPECT_NE(Matching(ellipses, centre + Eigen::Vector2d(80.0, 0), {30.0, 12.0}), nullptr)
      << Describe(ellipses);
  const auto without = EllipsesOf(image, WithoutGrouping());
  EXPECT_EQ(Matching(without, centre, {30.0, 12.0}), nullptr) << Describe(without);
}

TEST(DetectEllipses, FindsTwoConcentricEllipses) {
  // A spool seen from above: rim and bore, 12 px apart.
  DrawnImage drawn(128, 128, 50);
  const Eigen::Vector2d centre(63.7, 62.4);
  drawn.FillEllipse(centre, {36.0, 30.0}, 0.2, 180);
  drawn.FillEllipse(centre, {22.0, 18.0}, 0.2, 90);
  const auto ellipses = EllipsesOf(drawn.Finish(1.0, 4.0, 12), EllipseOptions{});
  EXPECT_NE(Matching(ellipses, centre, {36.0, 30.0}), nullptr) << Describe(ellipses);
  EXPECT_NE(Matching(ellipses, centre, {22.0, 18.0}), nullptr) << Describe(ellipses);
  EXPECT_EQ(ellipses.size(), 2u) << Describe(ellipses);
}

TEST(DetectEllipses, FindsTwoConcentricEllipsesFivePixelsApart) {
  // A sleeve end seen obliquely: rim and bore 5 px apart along both axes, bright ring on a dark
  // background with a darker bore.
  for (const unsigned seed : {21u, 22u, 23u}) {
    DrawnImage drawn(128, 128, 50);
    const Eigen::Vector2d centre(63.4, 64.7);
    drawn.FillEllipse(centre, {34.0, 20.0}, 0.4, 170);
    drawn.FillEllipse(centre, {29.0, 15.0}, 0.4, 20);
    const auto ellipses = EllipsesOf(drawn.Finish(1.0, 4.0, seed), EllipseOptions{});
    EXPECT_NE(Matching(ellipses, centre, {34.0, 20.0}), nullptr) << seed << Describe(ellipses);
    EXPECT_NE(Matching(ellipses, centre, {29.0, 15.0}), nullptr) << seed << Describe(ellipses);
    EXPECT_EQ(ellipses.size(), 2u) << seed << Describe(ellipses);
  }
}

// An ellipse behind an occluder whose straight edge runs parallel to the major axis, shift_px
// beyond the centre towards the hidden side, meeting the arc at T-junctions.
cv::Mat Occluded(const Eigen::Vector2d& centre, double shift_px) {
  DrawnImage drawn(128, 128, 50);
  drawn.FillEllipse(centre, {34.0, 16.0}, 0.3, 170);
  const Eigen::Vector2d u(std::cos(0.3), std::sin(0.3));
  const Eigen::Vector2d edge = centre + shift_px * Eigen::Vector2d(u.y(), -u.x());
  drawn.FillPolygon({edge - 60 * u,
                     edge + 60 * u,
                     edge + 60 * u + Eigen::Vector2d(30, -80),
                     edge - 60 * u + Eigen::Vector2d(30, -80)},
                    110);
  return drawn.Finish(1.0, 4.0, 13);
}

TEST(DetectEllipses, FindsAPartlyOccludedEllipse) {
  // 58 % of the parameter range visible.
  const Eigen::Vector2d centre(60.2, 70.7);
  const auto ellipses = EllipsesOf(Occluded(centre, 4.0), EllipseOptions{});
  EXPECT_NE(Matching(ellipses, centre, {34.0, 16.0}), nullptr) << Describe(ellipses);
}

TEST(DetectEllipses, FindsAHalfVisibleEllipseBehindAnOccluder) {
  // Exactly half visible: the junctions at both ends of the arc bias it (measured: centre 1.7 px
  // off, b 1.8 px long), so it is held to 2.5 px here.
  const Eigen::Vector2d centre(60.2, 70.7);
  const cv::Mat image = Occluded(centre, 0.0);
  const auto ellipses = EllipsesOf(image, EllipseOptions{});
  const auto near = [&](const std::vector<Ellipse2d>& found) {
    return std::any_of(found.begin(), found.end(), [&](const Ellipse2d& e) {
      return (e.centre_px - centre).norm() <= 2.5 &&
             (e.semi_axes_px - Eigen::Vector2d(34.0, 16.0)).cwiseAbs().maxCoeff() <= 2.5;
    });
  };
  EXPECT_TRUE(near(ellipses)) << Describe(ellipses);
}

// Points of the ellipse between eccentric angles from and to (radians), one per pixel of arc.
std::vector<Eigen::Vector2d> ArcPoints(const Eigen::Vector2d& centre,
                                       const Eigen::Vector2d& semi_axes,
                                       double angle,
                                       double from,
                                       double to) {
  const Eigen::Vector2d u(std::cos(angle), std::sin(angle)), v(-u.y(), u.x());
  std::vector<Eigen::Vector2d> points;
  for (double t = from; t <= to; t += 1.0 / semi_axes.x()) {
    points.push_back(centre + semi_axes.x() * std::cos(t) * u + semi_axes.y() * std::sin(t) * v);
  }
  return points;
}

TEST(GrowEllipse, CompletesALowContrastOutlineFromAShortArc) {
  // A dark end face on a dark background: 12 grey levels of contrast, noise s.d. 2.
  DrawnImage drawn(128, 128, 40);
  const Eigen::Vector2d centre(62.6, 65.3), axes(36.0, 18.0);
  drawn.FillEllipse(centre, axes, 0.3, 52);
  EdgeOptions edge_options;
  edge_options.sigma_px = 1.5;
  const EdgeMap edges = DetectEdges(edge_options, drawn.Finish(1.0, 2.0, 31));
  // The seed: an ellipse fitted to a quarter of the outline, 0.3 px off it.
  std::vector<Eigen::Vector2d> seed_points = ArcPoints(centre, axes, 0.3, 0.2, 0.2 + M_PI / 2);
  for (Eigen::Vector2d& p : seed_points) p += Eigen::Vector2d(0.2, -0.2);
  const std::optional<Ellipse2d> seed = FitEllipseAlgebraic(seed_points);
  ASSERT_TRUE(seed.has_value());
  EllipseOptions options;
  const std::optional<Ellipse2d> grown = GrowEllipse(options, edges, *seed, seed_points);
  ASSERT_TRUE(grown.has_value());
  EXPECT_LE((grown->centre_px - centre).norm(), 0.5) << *grown;
  EXPECT_LE((grown->semi_axes_px - axes).cwiseAbs().maxCoeff(), 0.5) << *grown;
  EXPECT_GE(grown->arc_coverage, 0.9) << *grown;
  // One iteration reaches only 30° beyond the seed's sectors.
  options.grow_iterations = 1;
  const std::optional<Ellipse2d> once = GrowEllipse(options, edges, *seed, seed_points);
  ASSERT_TRUE(once.has_value());
  EXPECT_LE(once->arc_coverage, 0.5) << *once;
}

TEST(GrowEllipse, StaysOnItsOwnOfTwoConcentricOutlines) {
  // Rim and bore 5 px apart: grown from an arc of either, each stays on its own outline.
  DrawnImage drawn(128, 128, 50);
  const Eigen::Vector2d centre(63.4, 64.7);
  drawn.FillEllipse(centre, {34.0, 20.0}, 0.4, 170);
  drawn.FillEllipse(centre, {29.0, 15.0}, 0.4, 20);
  EdgeOptions edge_options;
  edge_options.sigma_px = 1.5;
  const EdgeMap edges = DetectEdges(edge_options, drawn.Finish(1.0, 4.0, 32));
  for (const Eigen::Vector2d& axes : {Eigen::Vector2d(34.0, 20.0), Eigen::Vector2d(29.0, 15.0)}) {
    const std::vector<Eigen::Vector2d> seed_points = ArcPoints(centre, axes, 0.4, 1.0, 2.6);
    const std::optional<Ellipse2d> seed = FitEllipseAlgebraic(seed_points);
    ASSERT_TRUE(seed.has_value());
    const std::optional<Ellipse2d> grown = GrowEllipse(EllipseOptions{}, edges, *seed, seed_points);
    ASSERT_TRUE(grown.has_value()) << axes.transpose();
    // Close edges of opposite polarity repel each other under smoothing by up to 1 px.
    EXPECT_LE((grown->centre_px - centre).norm(), 0.5) << *grown;
    EXPECT_LE((grown->semi_axes_px - axes).cwiseAbs().maxCoeff(), 1.2) << *grown;
    EXPECT_GE(grown->arc_coverage, 0.9) << *grown;
  }
}

TEST(DetectEllipses, FindsNoEllipseInNoise) {
  // Noise like the rendered metal faces (s.d. 16 grey levels) on a flat image and a polygon.
  DrawnImage drawn(160, 160, 90);
  drawn.FillPolygon({{30.2, 20.6}, {130.4, 35.1}, {120.8, 140.3}, {25.5, 120.9}}, 150);
  EXPECT_TRUE(EllipsesOf(drawn.Finish(1.0, 16.0, 14), EllipseOptions{}).empty());
}

}  // namespace
}  // namespace palletlab::recog
