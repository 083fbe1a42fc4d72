#include "recog/primitives.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "tests/recog/drawn_images.h"

namespace palletlab::recog {
namespace {

using ::testing::HasSubstr;

constexpr double kWeakContrast = 14.0;  // grey levels

TEST(DetectPrimitives, FindsTheSquareAndTheDiscOfADrawnImage) {
  testing::DrawnImage drawn(256, 256, 40);
  drawn.FillPolygon({{30.3, 40.2}, {120.6, 40.2}, {120.6, 130.7}, {30.3, 130.7}}, 200);
  drawn.FillEllipse({180.4, 180.2}, {40.0, 25.0}, 0.3, 170);
  const cv::Mat image = drawn.Finish(0.7, 1.5, 7);

  const ImagePrimitives found = DetectPrimitives({}, image);

  int long_lines = 0;
  for (const LineSegment2d& line : found.lines.segments) long_lines += line.LengthPx() > 60.0;
  EXPECT_EQ(long_lines, 4) << found;
  // The four corners of the square are junctions of the line graph.
  EXPECT_GE(found.lines.junctions.size(), 4u) << found;
  ASSERT_EQ(found.ellipses.size(), 1u) << found;
  EXPECT_NEAR(found.ellipses[0].centre_px.x(), 180.4, 0.3);
  EXPECT_NEAR(found.ellipses[0].centre_px.y(), 180.2, 0.3);
  EXPECT_GT(found.times.TotalSeconds(), 0.0);

  const cv::Mat overlay = DrawPrimitives(image, found);
  EXPECT_EQ(overlay.type(), CV_8UC3);
  EXPECT_EQ(overlay.size(), image.size());
}

// An edge of a drawn image whose right half has a contrast below the chain threshold T1 of the
// render preset: hysteresis keeps that half as the continuation of the strong left half, while a
// rectangle of the same weak contrast on its own gives no line unless long straight weak lines
// are kept alone (LineFitOptions::weak_min_length_px).
cv::Mat HalfWeakEdgeImage(double weak_contrast) {
  testing::DrawnImage drawn(240, 220, 100);
  // Below y = 60.3: grey 160 left of x = 110.4 (contrast 60), 100 + weak_contrast right of it.
  drawn.FillPolygon({{20.2, 60.3}, {110.4, 60.3}, {110.4, 130.6}, {20.2, 130.6}}, 160);
  drawn.FillPolygon({{110.4, 60.3}, {210.7, 60.3}, {210.7, 130.6}, {110.4, 130.6}},
                    100 + weak_contrast);
  drawn.FillPolygon({{40.5, 160.2}, {180.3, 160.2}, {180.3, 200.4}, {40.5, 200.4}},
                    100 + weak_contrast);
  return drawn.Finish(0.7, 2.0, 11);
}

// The x range of the longest fitted line within 0.7 px of y = 60.3 and 3° of horizontal.
Eigen::Vector2d TopEdgeExtent(const std::vector<LineSegment2d>& lines) {
  Eigen::Vector2d best(0, 0);
  for (const LineSegment2d& s : lines) {
    const Eigen::Vector2d d = s.end_px - s.start_px;
    if (std::abs(s.start_px.y() - 60.3) > 0.7 || std::abs(s.end_px.y() - 60.3) > 0.7 ||
        std::abs(d.y()) > 0.05 * std::abs(d.x())) {
      continue;
    }
    const Eigen::Vector2d x(std::min(s.start_px.x(), s.end_px.x()),
                            std::max(s.start_px.x(), s.end_px.x()));
    if (x[1] - x[0] > best[1] - best[0]) best = x;
  }
  return best;
}

TEST(FitLines, HysteresisExtendsAStrongLineIntoItsWeakHalfOnly) {
  const cv::Mat image = HalfWeakEdgeImage(kWeakContrast);
  PrimitiveOptions options = RenderedImagePrimitiveOptions(EdgeMethod::kThesis);
  const EdgeMap edges = DetectEdges(options.edges, image);
  std::vector<float> weak_strengths;
  for (int x = 130; x < 190; ++x) {
    for (int y = 58; y <= 62; ++y) {
      if (edges.skeleton.at<uchar>(y, x) != 0)
        weak_strengths.push_back(edges.strength.at<float>(y, x));
    }
  }
  std::sort(weak_strengths.begin(), weak_strengths.end());
  ASSERT_FALSE(weak_strengths.empty());
  // The weak half lies between the hysteresis T1 and T1 (else the test tests nothing).
  EXPECT_GT(weak_strengths[weak_strengths.size() / 2], options.chains.weak_t1);
  EXPECT_LT(weak_strengths[weak_strengths.size() / 2], options.chains.t1);

  // The T junction at (110.4, 60.3) leaves a 6 px gap between the strong line and the weak
  // chain's straight part: bridge up to 10 px.
  options.lines.merge_gap_px = 10.0;
  const auto fit = [&] {
    return FitLines(options.lines, ExtractChains(options.chains, edges), edges);
  };
  // The preset keeps long straight weak lines alone too (weak_min_length_px): the weak
  // rectangle's four edges, 40 and 140 px long.
  ASSERT_GT(options.lines.weak_min_length_px, 0.0);
  int rectangle_lines = 0;
  for (const LineSegment2d& s : fit()) {
    rectangle_lines += std::min(s.start_px.y(), s.end_px.y()) > 150.0 && s.LengthPx() > 30.0;
  }
  EXPECT_EQ(rectangle_lines, 4);
  // Hysteresis alone keeps weak chains only where they extend a strong line.
  options.lines.weak_min_length_px = -1.0;
  const std::vector<LineSegment2d> lines = fit();
  const Eigen::Vector2d with = TopEdgeExtent(lines);
  EXPECT_LT(with[0], 24.0);
  EXPECT_GT(with[1], 206.0);
  for (const LineSegment2d& s : lines) {
    EXPECT_LT(std::max(s.start_px.y(), s.end_px.y()), 140.0) << "line on the weak rectangle " << s;
  }
  // Without hysteresis the weak half is lost.
  options.chains.weak_t1 = -1.0;
  const Eigen::Vector2d without = TopEdgeExtent(fit());
  EXPECT_LT(without[1], 120.0);
}

TEST(DetectPrimitives, RejectsBadOptionsNamingTheField) {
  PrimitiveOptions options;
  options.lines.max_distance_px = -1.0;
  try {
    DetectPrimitives(options, cv::Mat(16, 16, CV_8U, cv::Scalar(0)));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("max_distance_px"));
  }
}

TEST(DetectPrimitives, RejectsAColourImage) {
  EXPECT_THROW(DetectPrimitives({}, cv::Mat(16, 16, CV_8UC3, cv::Scalar(0))),
               std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::recog
