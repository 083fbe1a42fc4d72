#include "cad/line_drawing.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <opencv2/imgcodecs.hpp>

#include "cad/part_catalogue.h"
#include "tests/testing/temp_folder.h"

namespace palletlab::cad {
namespace {

int CountPixels(const RgbImage& image, const std::function<bool(int, int, int)>& predicate) {
  int count = 0;
  for (size_t i = 0; i < image.rgb.size(); i += 3) {
    count += predicate(image.rgb[i], image.rgb[i + 1], image.rgb[i + 2]) ? 1 : 0;
  }
  return count;
}

TEST(DrawLineDrawing, DrawsTheFeaturesOverTheShadedMeshInsideTheMargin) {
  const std::optional<Part> block = FindCataloguePart({}, "small_block");
  ASSERT_TRUE(block.has_value());
  LineDrawingOptions options;
  options.width_px = 200;
  options.height_px = 150;
  options.margin_px = 10;
  const RgbImage image = DrawLineDrawing(options, block->mesh, block->wireframe);
  ASSERT_EQ(image.rgb.size(), 200u * 150u * 3u);
  // Dark edge pixels (visible lines), grey shaded faces, white background.
  EXPECT_GT(CountPixels(image, [](int r, int g, int b) { return r < 80 && g < 80 && b < 80; }),
            300);
  EXPECT_GT(
      CountPixels(image, [](int r, int g, int b) { return r == g && g == b && r > 90 && r < 240; }),
      5000);
  // Nothing drawn in the margin.
  for (int y = 0; y < 150; ++y) {
    for (int x = 0; x < 200; ++x) {
      if (x >= 7 && x < 193 && y >= 7 && y < 143) continue;
      const size_t i = 3 * (static_cast<size_t>(y) * 200 + x);
      ASSERT_EQ(image.rgb[i], 255) << "pixel " << x << "," << y;
    }
  }
}

TEST(DrawLineDrawing, HiddenEdgesAreOmittedOnRequest) {
  const std::optional<Part> block = FindCataloguePart({}, "small_block");
  ASSERT_TRUE(block.has_value());
  LineDrawingOptions options;
  const RgbImage with_hidden = DrawLineDrawing(options, block->mesh, block->wireframe);
  options.show_hidden = false;
  const RgbImage without_hidden = DrawLineDrawing(options, block->mesh, block->wireframe);
  // Hidden edges are drawn in a light tint of the edge colour; without them fewer pixels differ
  // from the shaded faces and the background.
  const auto not_face_or_background = [](int r, int g, int b) {
    return r < 80 && g < 80 && b < 80;
  };
  EXPECT_NE(with_hidden.rgb, without_hidden.rgb);
  EXPECT_EQ(CountPixels(with_hidden, not_face_or_background),
            CountPixels(without_hidden, not_face_or_background));
}

TEST(DrawLineDrawing, BadOptionsAndEmptyMeshAreRejected) {
  LineDrawingOptions options;
  options.width_px = 4;
  EXPECT_THROW(DrawLineDrawing(options, {}, {}), std::invalid_argument);
  EXPECT_THROW(DrawLineDrawing({}, {}, {}), std::invalid_argument);
  options = {};
  options.view_direction.setZero();
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

TEST(WritePng, WritesAFileOpenCvReadsBack) {
  const palletlab::testing::TempFolder temp("line_drawing");
  const std::filesystem::path file = temp.Path() / "drawing.png";
  RgbImage image{32, 16, std::vector<std::uint8_t>(std::size_t{32} * 16 * 3, 0)};
  image.rgb[0] = 255;  // top-left pixel red
  WritePng(image, file);
  const cv::Mat back = cv::imread(file.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.cols, 32);
  EXPECT_EQ(back.rows, 16);
  EXPECT_EQ(back.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));
  EXPECT_THROW(WritePng(RgbImage{2, 2, {}}, file), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::cad
