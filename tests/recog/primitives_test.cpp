#include "recog/primitives.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include "tests/recog/drawn_images.h"

namespace palletlab::recog {
namespace {

using ::testing::HasSubstr;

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
