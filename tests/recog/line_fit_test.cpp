#include "recog/line_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

#include "recog/primitives.h"
#include "tests/recog/drawn_images.h"

namespace palletlab::recog {
namespace {

using testing::DrawnImage;

LineGraph2d GraphOf(const cv::Mat& image) {
  const EdgeMap edges = DetectEdges(EdgeOptions{}, image);
  const std::vector<Chain> chains = ExtractChains(ChainOptions{}, edges);
  return BuildLineGraph(LineGraphOptions{}, FitLines(LineFitOptions{}, chains, edges));
}

// End-point error of the segment that best matches the true side a → b (either direction), or
// infinity when none lies within 3 px at both ends.
double EndPointError(const std::vector<LineSegment2d>& segments,
                     const Eigen::Vector2d& a,
                     const Eigen::Vector2d& b) {
  double best = std::numeric_limits<double>::infinity();
  for (const LineSegment2d& s : segments) {
    const double forward = std::max((s.start_px - a).norm(), (s.end_px - b).norm());
    const double backward = std::max((s.start_px - b).norm(), (s.end_px - a).norm());
    best = std::min({best, forward, backward});
  }
  return best <= 3.0 ? best : std::numeric_limits<double>::infinity();
}

TEST(FitLines, SplitsAnLShapedChainAtItsCorner) {
  DrawnImage drawn(80, 80, 50);
  drawn.FillPolygon({{20.3, 15.2}, {60.7, 15.2}, {60.7, 58.6}, {20.3, 58.6}}, 190);
  const EdgeMap edges = DetectEdges(EdgeOptions{}, drawn.Finish(1.0, 2.0, 1));
  const std::vector<LineSegment2d> segments =
      FitLines(LineFitOptions{}, ExtractChains(ChainOptions{}, edges), edges);
  ASSERT_EQ(segments.size(), 4u);
  for (const LineSegment2d& s : segments) {
    EXPECT_LT(s.rms_px, 0.1) << s;
    EXPECT_NE(s.polarity, 0) << s;
  }
}

// An edge map of `size` with no edges, every gradient pointing down (bright below: one
// polarity); tests fill in the chains and sub-pixel offsets.
EdgeMap BrightBelowEdgeMap(const cv::Size& size) {
  EdgeMap edges;
  edges.strength = cv::Mat(size, CV_32F, cv::Scalar(0));
  edges.skeleton = cv::Mat(size, CV_8U, cv::Scalar(0));
  edges.subpixel_offset = cv::Mat(size, CV_32FC2, cv::Scalar(0, 0));
  edges.gradient = cv::Mat(size, CV_32FC2, cv::Scalar(0, 10));
  return edges;
}

// Two chains of one edge, 100 px and 14 px with a 4 px gap between them; the short one's points
// (sub-pixel offsets in the edge map) lie within 0.5 px of the long one's line, but its own
// direction is off by 2.5°, so its line misses the long chain's far end by 4.8 px. The merge tests
// the short piece against the long one's line and bridges the gap into one line.
TEST(FitLines, BridgesTheGapToAShortCollinearPieceWithAPoorDirection) {
  EdgeMap edges = BrightBelowEdgeMap(cv::Size(160, 40));  // bright below: one polarity
  const double tilt = std::tan(2.5 * M_PI / 180.0);
  std::vector<Chain> chains(2);
  for (int x = 10; x <= 110; ++x) chains[0].pixels.emplace_back(x, 20);
  for (int x = 114; x <= 128; ++x) {
    // Zig-zag about y = 20.2 tilted by 2.5°: points at 20.2 + tilt · (x − 121), within 0.31 px.
    const double y = 20.2 + tilt * (x - 121);
    chains[1].pixels.emplace_back(x, static_cast<int>(std::lround(y)));
    edges.subpixel_offset.at<cv::Vec2f>(chains[1].pixels.back()) =
        cv::Vec2f(0.0F, static_cast<float>(y - std::lround(y)));
  }
  for (Chain& chain : chains) {
    chain.freeman = FreemanString(chain.pixels);
    chain.polarity = 1;
  }
  LineFitOptions options;
  options.merge_angle_rad = 0.05;  // 2.9° ≥ the short piece's 2.5°
  options.merge_offset_px = 1.0;
  const std::vector<LineSegment2d> merged = FitLines(options, chains, edges);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_NEAR(merged[0].start_px.x(), 10.0, 0.5) << merged[0];
  EXPECT_NEAR(merged[0].end_px.x(), 128.0, 0.5) << merged[0];
  EXPECT_NEAR(merged[0].start_px.y(), 20.0, 0.2) << merged[0];
  options.merge_collinear = false;
  EXPECT_EQ(FitLines(options, chains, edges).size(), 2u);
}

// Weak (hysteresis) chains alone: a straight one of 40 px, a zig-zag one of 40 px (±1 px every
// 2 px: RMS 0.5 px about its line), and a straight one of 12 px. Dropped by default; with
// weak_min_length_px 20 only the long straight one is kept.
TEST(FitLines, KeepsALongStraightWeakLineAloneWhenAsked) {
  EdgeMap edges = BrightBelowEdgeMap(cv::Size(80, 60));
  const auto weak_chain = [](int y, int x0, int x1, bool zigzag) {
    Chain chain;
    for (int x = x0; x <= x1; ++x)
      chain.pixels.emplace_back(x, y + (zigzag && (x / 2) % 2 ? 1 : 0));
    chain.weak = true;
    chain.polarity = 1;
    return chain;
  };
  // The zig-zag is 8-connected: y alternates between 30 and 31 every two pixels.
  const std::vector<Chain> chains = {
      weak_chain(10, 10, 50, false), weak_chain(30, 10, 50, true), weak_chain(50, 10, 22, false)};
  LineFitOptions options;
  options.max_distance_px = 2.0;   // so that the zig-zag is fitted as one line,
  options.trim_distance_px = 1.0;  // and its ends, 0.5 px off, are not trimmed
  EXPECT_TRUE(FitLines(options, chains, edges).empty());
  options.weak_min_length_px = 20.0;
  options.weak_max_rms_px = 0.4;
  const std::vector<LineSegment2d> kept = FitLines(options, chains, edges);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].chain_index, 0);
  EXPECT_NEAR(kept[0].LengthPx(), 40.0, 1e-6);
  options.weak_max_rms_px = 1.0;  // the zig-zag passes too
  EXPECT_EQ(FitLines(options, chains, edges).size(), 2u);
  options.weak_max_rms_px = 0.0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

TEST(BuildLineGraph, RecoversPolygonSidesAndRoundedCornersToHalfAPixel) {
  const std::vector<std::vector<Eigen::Vector2d>> polygons = {
      {{20.3, 15.2}, {80.7, 22.9}, {70.1, 75.4}, {25.6, 60.2}},
      {{30.5, 20.5}, {85.2, 50.3}, {20.8, 80.1}},
      {{50.2, 10.7}, {85.4, 35.3}, {72.6, 80.2}, {28.4, 80.9}, {15.1, 38.6}},
  };
  for (size_t k = 0; k < polygons.size(); ++k) {
    DrawnImage drawn(100, 100, 60);
    drawn.FillPolygon(polygons[k], 180);
    const LineGraph2d graph = GraphOf(drawn.Finish(1.0, 2.0, 20 + k));
    const auto& v = polygons[k];
    SCOPED_TRACE("polygon " + std::to_string(k));
    for (size_t i = 0; i < v.size(); ++i) {
      const double error = EndPointError(graph.segments, v[i], v[(i + 1) % v.size()]);
      EXPECT_LE(error, 0.5) << "side " << i;
    }
    EXPECT_EQ(graph.junctions.size(), v.size());
    for (const Junction2d& j : graph.junctions) EXPECT_EQ(j.ends.size(), 2u) << j;
  }
}

TEST(BuildLineGraph, LinksTheEndsOfAThinBar) {
  // A thin bar alone: its short end is lost to smoothing; a link joins the parallel sides.
  DrawnImage drawn(100, 60, 50);
  drawn.FillPolygon({{10.4, 27.3}, {80.6, 27.3}, {80.6, 31.3}, {10.4, 31.3}}, 200);
  const LineGraph2d graph = GraphOf(drawn.Finish(1.0, 2.0, 41));
  EXPECT_LE(EndPointError(graph.segments, {80.6, 27.3}, {80.6, 31.3}), 1.0);
  EXPECT_LE(EndPointError(graph.segments, {10.4, 27.3}, {10.4, 31.3}), 1.0);
  EXPECT_LE(EndPointError(graph.segments, {10.4, 27.3}, {80.6, 27.3}), 1.0);
}

TEST(BuildLineGraph, ThreeLinesTwoParallelGetTheShortLink) {
  // Fig. 4-8 bottom: a thin bar (4 px) of medium grey sticks out of a bright block. Its two
  // parallel sides end on the block's side; the correct graph has two T junctions and the short
  // piece of the block's side between them, not one crossing.
  DrawnImage drawn(130, 100, 50);
  drawn.FillPolygon({{10.4, 10.3}, {50.3, 10.3}, {50.3, 90.6}, {10.4, 90.6}}, 200);
  drawn.FillPolygon({{50.3, 48.2}, {110.7, 48.2}, {110.7, 52.2}, {50.3, 52.2}}, 125);
  const LineGraph2d graph = GraphOf(drawn.Finish(1.0, 2.0, 43));
  EXPECT_LE(EndPointError(graph.segments, {50.3, 48.2}, {50.3, 52.2}), 1.0);  // the link
  EXPECT_LE(EndPointError(graph.segments, {50.3, 10.3}, {50.3, 48.2}), 1.0);
  EXPECT_LE(EndPointError(graph.segments, {50.3, 52.2}, {50.3, 90.6}), 1.0);
  // The bar's sides start at the T junctions (their far ends, at the bar's short end, are the
  // case of LinksTheEndsOfAThinBar).
  for (const double y : {48.2, 52.2}) {
    EXPECT_TRUE(std::any_of(
        graph.segments.begin(),
        graph.segments.end(),
        [&](const auto& s) {
          const Eigen::Vector2d corner(50.3, y);
          return std::min((s.start_px - corner).norm(), (s.end_px - corner).norm()) <= 1.0 &&
                 std::abs(s.end_px.y() - s.start_px.y()) <= 1.0 && s.LengthPx() > 50.0;
        }))
        << "bar side at y = " << y;
  }
  // Both T junctions join three segment ends: the bar side and the block side's two pieces.
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(50.3, 48.2), Eigen::Vector2d(50.3, 52.2)}) {
    const auto junction =
        std::find_if(graph.junctions.begin(), graph.junctions.end(), [&](const Junction2d& j) {
          return (j.position_px - corner).norm() <= 1.0;
        });
    ASSERT_NE(junction, graph.junctions.end()) << corner.transpose();
    EXPECT_EQ(junction->ends.size(), 3u) << *junction;
  }
}

TEST(BuildLineGraph, RejectsBadOptions) {
  EXPECT_THROW(BuildLineGraph(LineGraphOptions{.max_gap_px = 0}, {}), std::invalid_argument);
  EXPECT_THROW(FitLines(LineFitOptions{.min_pixels = 1}, {}, EdgeMap{}), std::invalid_argument);
}

// Total length of the segments whose both ends lie within `tolerance_px` of the line through `a`
// along `direction`.
double LengthAlong(const std::vector<LineSegment2d>& segments,
                   const Eigen::Vector2d& a,
                   const Eigen::Vector2d& direction,
                   double tolerance_px) {
  const Eigen::Vector2d normal(-direction.y(), direction.x());
  double length = 0.0;
  for (const LineSegment2d& s : segments) {
    if (std::abs(normal.dot(s.start_px - a)) <= tolerance_px &&
        std::abs(normal.dot(s.end_px - a)) <= tolerance_px) {
      length += s.LengthPx();
    }
  }
  return length;
}

TEST(FitLines, NoiseAdaptiveSmoothingKeepsBothEdgesOfANarrowGapOnACleanImage) {
  // A dark gap 3 px wide and 40 grey levels deep (or 4 px and 30) across a face, 64 px long,
  // under noise of s.d. 2: with the rendered-image preset's σ fixed at its sigma_px (1.5) the
  // two edges blur into each other and no line lies within 0.5 px of either; the preset's
  // noise-adaptive σ (min_sigma_px, 0.8, at this noise) finds both (the 4 px gap: its upper
  // edge at least, which the fixed σ misses).
  for (const auto& [width_px, depth_grey, both] :
       std::vector<std::tuple<double, double, bool>>{{3.0, 40.0, true}, {4.0, 30.0, false}}) {
    DrawnImage drawn(96, 96, 110);
    const Eigen::Vector2d a(16, 46.3), b(80, 49.1), down(0, width_px);
    drawn.FillPolygon({a, b, b + down, a + down}, 110 - depth_grey);
    const cv::Mat image = drawn.Finish(0.7, 2.0, 7);
    const Eigen::Vector2d u = (b - a).normalized();
    PrimitiveOptions options = RenderedImagePrimitiveOptions(EdgeMethod::kThesis);
    const double per_noise_grey = options.edges.sigma_per_noise_grey;
    ASSERT_GT(per_noise_grey, 0.0);
    for (const bool adaptive : {false, true}) {
      options.edges.sigma_per_noise_grey = adaptive ? per_noise_grey : 0.0;
      const EdgeMap edges = DetectEdges(options.edges, image);
      EXPECT_NEAR(edges.sigma_px, adaptive ? 0.8 : 1.5, 1e-12);
      const std::vector<LineSegment2d> segments =
          FitLines(options.lines, ExtractChains(options.chains, edges), edges);
      const double upper = LengthAlong(segments, a, u, 0.5);
      const double lower = LengthAlong(segments, a + down, u, 0.5);
      SCOPED_TRACE(::testing::Message() << "gap " << width_px << " px, adaptive " << adaptive);
      // With fixed σ 1.5 neither edge is found today; that is not asserted, so that a better
      // line fit elsewhere cannot break this test.
      if (!adaptive) continue;
      EXPECT_GT(upper, 50.0);
      if (both) {
        EXPECT_GT(lower, 50.0);
      }
    }
  }
}

}  // namespace
}  // namespace palletlab::recog
