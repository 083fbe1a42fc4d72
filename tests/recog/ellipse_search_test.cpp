#include "recog/ellipse_search.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace palletlab::recog {
namespace {

std::vector<Eigen::Vector2d> Arc(const Eigen::Vector2d& centre,
                                 const Eigen::Vector2d& axes,
                                 double angle,
                                 double from,
                                 double to,
                                 std::mt19937& rng) {
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  const Eigen::Vector2d u(std::cos(angle), std::sin(angle)), v(-u.y(), u.x());
  std::vector<Eigen::Vector2d> points;
  for (double t = from; t <= to; t += 1.0 / axes.x()) {
    points.push_back(centre + axes.x() * std::cos(t) * u + axes.y() * std::sin(t) * v +
                     Eigen::Vector2d(jitter(rng), jitter(rng)));
  }
  return points;
}

std::vector<Eigen::Vector2d> Segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  std::vector<Eigen::Vector2d> points;
  const int n = static_cast<int>((b - a).norm());
  for (int i = 0; i <= n; ++i) points.push_back(a + (b - a) * i / n);
  return points;
}

TEST(SearchEllipses, FindsTheEllipseAmongDistractorsWithinItsBudget) {
  std::mt19937 rng(3);
  const Eigen::Vector2d centre(200.3, 150.8), axes(60.0, 35.0);
  std::vector<std::vector<Eigen::Vector2d>> segments;
  // The ellipse in three arcs with gaps (as after occlusion), mixed with lines and a second,
  // unrelated arc.
  segments.push_back(Arc(centre, axes, 0.4, 0.1, 1.6, rng));
  segments.push_back(Segment({10, 10}, {300, 40}));
  segments.push_back(Arc(centre, axes, 0.4, 2.0, 3.5, rng));
  segments.push_back(Segment({50, 300}, {60, 100}));
  segments.push_back(Arc({400, 300}, {30, 30}, 0.0, 0.0, 1.2, rng));
  segments.push_back(Arc(centre, axes, 0.4, 4.0, 5.6, rng));
  segments.push_back(Segment({320, 200}, {330, 290}));
  const EllipseSearchOptions options{.top_level_budget_tests = 200, .budget_ratio = 0.5};
  const EllipseSearchResult result = SearchEllipses(options, segments);
  EXPECT_LE(static_cast<double>(result.tests_used), 200.0 / (1.0 - 0.5) + 1.0);
  ASSERT_FALSE(result.ellipses.empty());
  const EllipseCandidate& best = result.ellipses.front();
  EXPECT_EQ(best.segments, (std::vector<int>{5, 0, 2})) << best;  // by length: arcs first
  EXPECT_LE((best.ellipse.centre_px - centre).norm(), 0.5) << best;
  EXPECT_NEAR(best.ellipse.semi_axes_px.x(), axes.x(), 0.5);
  EXPECT_NEAR(best.ellipse.semi_axes_px.y(), axes.y(), 0.5);
}

TEST(SearchEllipses, BudgetBoundsTheSearch) {
  // Many short arcs of many circles: the search must stop within U / (1 − k) tests.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> position(50, 450), start(0, 6);
  std::vector<std::vector<Eigen::Vector2d>> segments;
  for (int i = 0; i < 200; ++i) {
    const double t = start(rng);
    segments.push_back(Arc({position(rng), position(rng)}, {40, 40}, 0.0, t, t + 0.6, rng));
  }
  for (const double k : {0.3, 0.5, 0.8}) {
    const EllipseSearchOptions options{.top_level_budget_tests = 100, .budget_ratio = k};
    const EllipseSearchResult result = SearchEllipses(options, segments);
    EXPECT_TRUE(result.budget_exhausted);
    EXPECT_LE(static_cast<double>(result.tests_used), 100.0 / (1.0 - k) + 1.0) << "k " << k;
  }
}

TEST(ValidEllipse, UsesTheLargerAndSmallerEllipseBand) {
  std::mt19937 rng(9);
  auto points = Arc({100, 100}, {50, 30}, 0.2, 0.0, 6.2, rng);
  EXPECT_TRUE(ValidEllipse(EllipseSearchOptions{.quantisation_px = 1.0}, points).has_value());
  points.push_back({100 + 50 * std::cos(0.2) + 3.0, 100 + 50 * std::sin(0.2)});  // 3 px out
  EXPECT_FALSE(ValidEllipse(EllipseSearchOptions{.quantisation_px = 1.0}, points).has_value());
  // A straight line is no ellipse.
  EXPECT_FALSE(ValidEllipse(EllipseSearchOptions{}, Segment({0, 0}, {100, 50})).has_value());
}

TEST(SearchEllipses, SeedAnySegmentFindsACircleOfShortPieces) {
  // A small circle (r = 12) in eight 0.45 rad pieces with gaps, each only about six points with
  // 0.3 px jitter: a lone piece is rarely an ellipse by itself, so the paper's search (valid sets
  // only) cannot start; seed_any_segment lets every piece seed its neighbours.
  std::mt19937 rng(21);
  const Eigen::Vector2d centre(60.4, 50.2);
  std::vector<std::vector<Eigen::Vector2d>> segments;
  for (int k = 0; k < 8; ++k) {
    segments.push_back(Arc(centre, {12.0, 12.0}, 0.0, k * 0.785, k * 0.785 + 0.45, rng));
  }
  EllipseSearchOptions options{.top_level_budget_tests = 2000, .min_segment_points = 5};
  options.max_gap_px = 20.0;
  options.seed_any_segment = true;
  const EllipseSearchResult with = SearchEllipses(options, segments);
  ASSERT_FALSE(with.ellipses.empty());
  const EllipseCandidate& best = with.ellipses.front();
  EXPECT_GE(best.segments.size(), 6u) << best;
  EXPECT_LE((best.ellipse.centre_px - centre).norm(), 0.5) << best;
  options.seed_any_segment = false;
  const EllipseSearchResult without = SearchEllipses(options, segments);
  const bool found_without =
      std::any_of(without.ellipses.begin(), without.ellipses.end(), [&](const EllipseCandidate& c) {
        return c.segments.size() >= 6 && (c.ellipse.centre_px - centre).norm() <= 0.5;
      });
  EXPECT_FALSE(found_without);
}

TEST(SearchEllipses, NeighbourhoodRestrictionSkipsDistantSegments) {
  std::mt19937 rng(22);
  std::vector<std::vector<Eigen::Vector2d>> segments;
  segments.push_back(Arc({100, 100}, {30, 30}, 0.0, 0.0, 1.5, rng));
  segments.push_back(Arc({100, 100}, {30, 30}, 0.0, 3.0, 4.5, rng));  // same circle, 20 px away
  segments.push_back(Arc({400, 400}, {30, 30}, 0.0, 0.0, 1.5, rng));  // far away
  EllipseSearchOptions options;
  options.max_gap_px = 30.0;
  const EllipseSearchResult near = SearchEllipses(options, segments);
  ASSERT_FALSE(near.ellipses.empty());
  std::vector<int> set = near.ellipses.front().segments;
  std::sort(set.begin(), set.end());
  EXPECT_EQ(set, (std::vector<int>{0, 1}));
  // Tests: 3 singletons, pair (0, 1) and nothing with segment 2 from 0 or 1.
  EXPECT_LE(near.tests_used, 4);
  options.max_gap_px = 0.0;
  EXPECT_GT(SearchEllipses(options, segments).tests_used, near.tests_used);
}

}  // namespace
}  // namespace palletlab::recog
