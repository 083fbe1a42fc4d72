#include "recog/chain_codes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "tests/recog/drawn_images.h"

namespace palletlab::recog {
namespace {

using testing::DrawnImage;

std::vector<Chain> ChainsOf(const cv::Mat& image) {
  return ExtractChains(ChainOptions{}, DetectEdges(EdgeOptions{}, image));
}

// Chains with an end within `radius` of `point`.
int EndsNear(const std::vector<Chain>& chains, const cv::Point& point, double radius) {
  int count = 0;
  for (const Chain& chain : chains) {
    for (const cv::Point& end : {chain.pixels.front(), chain.pixels.back()}) {
      if (cv::norm(end - point) <= radius) ++count;
    }
  }
  return count;
}

TEST(FreemanString, CodesFollowOpenCvOrder) {
  EXPECT_EQ(FreemanString(
                {{0, 0}, {1, 0}, {2, -1}, {2, -2}, {1, -3}, {0, -3}, {-1, -2}, {-1, -1}, {0, 0}}),
            "01234567");
  EXPECT_THROW(FreemanString({{0, 0}, {2, 0}}), std::invalid_argument);
}

TEST(ExtractChains, TracesSkeletonsAlongTheImageBorder) {
  // Hand-made edge map: a line along the top row and one down the right column, apart.
  EdgeMap edges;
  edges.skeleton = cv::Mat::zeros(16, 32, CV_8U);
  edges.skeleton(cv::Rect(0, 0, 20, 1)).setTo(255);
  edges.skeleton(cv::Rect(31, 0, 1, 16)).setTo(255);
  edges.strength = cv::Mat::zeros(edges.skeleton.size(), CV_32F);
  edges.strength.setTo(10.0, edges.skeleton);
  edges.subpixel_offset = cv::Mat::zeros(edges.skeleton.size(), CV_32FC2);
  edges.gradient = cv::Mat(edges.skeleton.size(), CV_32FC2, cv::Scalar(0.0, 1.0));
  ChainOptions options;
  options.t2 = 50.0;
  const std::vector<Chain> chains = ExtractChains(options, edges);
  ASSERT_EQ(chains.size(), 2u);
  std::vector<size_t> sizes = {chains[0].pixels.size(), chains[1].pixels.size()};
  std::sort(sizes.begin(), sizes.end());
  EXPECT_EQ(sizes, (std::vector<size_t>{16, 20}));
  for (const Chain& chain : chains) {
    EXPECT_FALSE(chain.closed) << chain;
    EXPECT_EQ(chain.freeman.size(), chain.pixels.size() - 1);
  }
  EXPECT_EQ(EndsNear(chains, {0, 0}, 0.5), 1);
  EXPECT_EQ(EndsNear(chains, {31, 15}, 0.5), 1);
}

TEST(ExtractChains, ClosedContourOfASquareIsOneLoop) {
  DrawnImage drawn(64, 64, 50);
  drawn.FillPolygon({{15.3, 14.6}, {48.2, 14.6}, {48.2, 47.7}, {15.3, 47.7}}, 200);
  const std::vector<Chain> chains = ChainsOf(drawn.Finish(1.0, 2.0, 3));
  ASSERT_EQ(chains.size(), 1u);
  EXPECT_TRUE(chains[0].closed) << chains[0];
  EXPECT_GT(chains[0].pixels.size(), 110u);
  EXPECT_EQ(chains[0].freeman.size(), chains[0].pixels.size() - 1);
  EXPECT_NE(chains[0].polarity, 0);
  EXPECT_GT(chains[0].strength_sum, 100.0);
}

TEST(ExtractChains, SplitsAtTheJunctionOfAT) {
  // Left half dark; right half split into a light top and a mid-grey bottom: a T at (40, 32).
  DrawnImage drawn(80, 64, 40);
  drawn.FillPolygon({{40.3, -5}, {90, -5}, {90, 32.4}, {40.3, 32.4}}, 200);
  drawn.FillPolygon({{40.3, 32.4}, {90, 32.4}, {90, 70}, {40.3, 70}}, 120);
  const std::vector<Chain> chains = ChainsOf(drawn.Finish(1.0, 2.0, 5));
  ASSERT_EQ(chains.size(), 3u);
  for (const Chain& chain : chains) {
    EXPECT_FALSE(chain.closed) << chain;
    EXPECT_NE(chain.polarity, 0) << chain;
  }
  EXPECT_EQ(EndsNear(chains, {40, 32}, 4.0), 3);
}

// A hand-made skeleton: ExtractChains on its own, without the detector. (On a drawn checkerboard
// corner the zero crossings of the detector form two corners rather than an X, thesis Fig. 4-5.)
EdgeMap SkeletonMap(const std::vector<std::pair<cv::Point, cv::Point>>& lines, cv::Size size) {
  EdgeMap edges;
  edges.skeleton = cv::Mat::zeros(size, CV_8U);
  for (const auto& [a, b] : lines) cv::line(edges.skeleton, a, b, cv::Scalar(255), 1, cv::LINE_8);
  edges.skeleton.convertTo(edges.strength, CV_32F, 10.0 / 255.0);
  edges.subpixel_offset = cv::Mat::zeros(size, CV_32FC2);
  edges.gradient = cv::Mat(size, CV_32FC2, cv::Scalar(0.0f, 1.0f));
  return edges;
}

TEST(ExtractChains, SplitsAnXSkeletonIntoFourChains) {
  const EdgeMap edges = SkeletonMap({{{10, 10}, {50, 50}}, {{50, 10}, {10, 50}}}, {64, 64});
  const std::vector<Chain> chains = ExtractChains(ChainOptions{}, edges);
  ASSERT_EQ(chains.size(), 4u);
  EXPECT_EQ(EndsNear(chains, {30, 30}, 2.0), 4);
  for (const Chain& chain : chains) EXPECT_GE(chain.pixels.size(), 19u) << chain;
}

TEST(ExtractChains, SplitsATSkeletonIntoThreeChains) {
  const EdgeMap edges = SkeletonMap({{{5, 20}, {55, 20}}, {{30, 21}, {30, 55}}}, {64, 64});
  const std::vector<Chain> chains = ExtractChains(ChainOptions{}, edges);
  ASSERT_EQ(chains.size(), 3u);
  EXPECT_EQ(EndsNear(chains, {30, 20}, 2.0), 3);
}

TEST(ExtractChains, JoinsTheChainsOfAJunctionWhoseSpurIsTooWeak) {
  EdgeMap edges = SkeletonMap({{{5, 20}, {55, 20}}, {{30, 21}, {30, 24}}}, {64, 64});
  const std::vector<Chain> chains = ExtractChains(ChainOptions{}, edges);
  ASSERT_EQ(chains.size(), 1u);  // the 4-pixel spur sums to 40 < T2
  EXPECT_EQ(chains[0].pixels.size(), 51u) << chains[0];
}

TEST(ExtractChains, ChainSumThresholdT2DropsWeakShortEdges) {
  DrawnImage drawn(64, 64, 50);
  drawn.FillPolygon({{10.5, 10.5}, {50.5, 10.5}, {50.5, 50.5}, {10.5, 50.5}}, 200);  // strong
  drawn.FillPolygon({{30.2, 30.2}, {33.4, 30.2}, {33.4, 33.1}, {30.2, 33.1}}, 216);  // faint dot
  const EdgeMap edges = DetectEdges(EdgeOptions{}, drawn.Finish(1.0, 0.5, 9));
  EXPECT_EQ(ExtractChains(ChainOptions{.t2 = 100}, edges).size(), 1u);
  EXPECT_EQ(ExtractChains(ChainOptions{.t2 = 0}, edges).size(), 2u);
}

TEST(ExtractChains, HysteresisReturnsWeakChainsAfterTheStrongOnesUnchanged) {
  // A line at strength 10 (x 5..30) continued at strength 4 (x 31..55), and a lone weak line.
  EdgeMap edges = SkeletonMap({{{5, 20}, {55, 20}}, {{5, 40}, {55, 40}}}, {64, 64});
  edges.strength(cv::Rect(31, 20, 25, 1)).setTo(4.0F);
  edges.strength(cv::Rect(5, 40, 51, 1)).setTo(4.0F);
  ChainOptions options{.t1 = 5.0, .t2 = 100.0};
  std::vector<Chain> chains = ExtractChains(options, edges);
  ASSERT_EQ(chains.size(), 1u);  // the strong half: 26 pixels of 10
  EXPECT_EQ(chains[0].pixels.size(), 26u) << chains[0];
  EXPECT_FALSE(chains[0].weak);
  options.weak_t1 = 3.0;
  options.weak_t2 = 50.0;
  chains = ExtractChains(options, edges);
  ASSERT_EQ(chains.size(), 3u);
  EXPECT_EQ(chains[0].pixels.size(), 26u) << chains[0];  // strong chain as without hysteresis
  EXPECT_FALSE(chains[0].weak);
  EXPECT_TRUE(chains[1].weak) << chains[1];
  EXPECT_TRUE(chains[2].weak) << chains[2];
  EXPECT_EQ(chains[1].pixels.size() + chains[2].pixels.size(), 25u + 51u);
  options.weak_t1 = 6.0;  // above t1
  EXPECT_THROW(ExtractChains(options, edges), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::recog
