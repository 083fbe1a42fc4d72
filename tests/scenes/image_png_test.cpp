#include "scenes/image_png.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/scenes/dataset_fixtures.h"

namespace palletlab::scenes {
namespace {

using ::testing::HasSubstr;

std::string Message(const std::function<void()>& decode) {
  try {
    decode();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ImagePng, GrayAndDepthRoundTripExactly) {
  const GrayImage gray = testing::Pattern<std::uint8_t>(3, 1);
  const DepthImage depth = testing::Pattern<std::uint16_t>(5, 1013);  // uses the high byte
  EXPECT_EQ(DecodeGrayPng(EncodePng(gray), "gray"), gray);
  EXPECT_EQ(DecodeDepthPng(EncodePng(depth), "depth"), depth);
}

TEST(ImagePng, RgbRoundTripsExactlyInRgbOrderAndIsNotGrey) {
  RgbImage rgb{7, 5, {}};
  for (int i = 0; i < 7 * 5 * 3; ++i) rgb.pixels.push_back(static_cast<std::uint8_t>(37 * i + 11));
  const std::string bytes = EncodePng(rgb);
  EXPECT_EQ(DecodeRgbPng(bytes, "rgb"), rgb);
  // OpenCV reads the file as BGR: the red value of pixel (x, y) is channel 2.
  const cv::Mat mat = cv::imdecode(
      cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())),
      cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mat.type(), CV_8UC3);
  EXPECT_EQ(mat.at<cv::Vec3b>(2, 3)[2], rgb.pixels[std::size_t{3} * (2 * 7 + 3)]);
  EXPECT_THAT(Message([&] { DecodeGrayPng(bytes, "rgb.png"); }), HasSubstr("colour type 2"));
  EXPECT_THAT(Message([&] { DecodeRgbPng(EncodePng(testing::Pattern<std::uint8_t>(3, 1)), "g"); }),
              HasSubstr("expected a 8-bit RGB PNG"));
  EXPECT_THROW(EncodePng(RgbImage{2, 2, std::vector<std::uint8_t>(4)}), std::invalid_argument);
}

TEST(ImagePng, FilesRoundTripAndOpenCvReadsThem) {
  const testing::TempFolder folder("image_png_files");
  const DepthImage depth = testing::Pattern<std::uint16_t>(1, 65535 / 300);
  WritePngFile(depth, folder.Path() / "depth.png");
  EXPECT_EQ(ReadDepthPngFile(folder.Path() / "depth.png"), depth);
  const cv::Mat mat = cv::imread((folder.Path() / "depth.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mat.type(), CV_16UC1);
  EXPECT_EQ(mat.at<std::uint16_t>(7, 11), depth.At(11, 7));
}

TEST(ImagePng, TiffBytesAreRefusedBeforeDecoding) {
  cv::Mat mat(8, 8, CV_8UC1, cv::Scalar(9));
  std::vector<unsigned char> tiff;
  ASSERT_TRUE(cv::imencode(".tiff", mat, tiff));
  const std::string bytes(tiff.begin(), tiff.end());
  EXPECT_THAT(Message([&] { DecodeGrayPng(bytes, "x.png"); }), HasSubstr("x.png: not a PNG"));
}

TEST(ImagePng, TruncatedPngIsRefused) {
  const std::string bytes = EncodePng(testing::Pattern<std::uint8_t>(0, 1));
  EXPECT_THAT(Message([&] { DecodeGrayPng(bytes.substr(0, bytes.size() - 1), "t.png"); }),
              HasSubstr("truncated"));
  EXPECT_THAT(Message([&] { DecodeGrayPng(bytes.substr(0, 20), "t.png"); }),
              HasSubstr("truncated"));
}

TEST(ImagePng, WrongBitDepthAndOversizeAreRefused) {
  const std::string gray = EncodePng(testing::Pattern<std::uint8_t>(0, 1));
  EXPECT_THAT(Message([&] { DecodeDepthPng(gray, "g.png"); }), HasSubstr("16-bit"));
  EXPECT_THAT(Message([&] { DecodeGrayPng(gray, "g.png", PngLimits{.max_pixels = 100}); }),
              HasSubstr("over the limit"));
}

TEST(ImagePng, CorruptImageDataIsAnErrorNotACrash) {
  std::string bytes = EncodePng(testing::Pattern<std::uint8_t>(0, 1));
  for (size_t i = 45; i < bytes.size() - 16; ++i) bytes[i] = static_cast<char>(bytes[i] ^ 0x5a);
  EXPECT_THAT(Message([&] { DecodeGrayPng(bytes, "c.png"); }), HasSubstr("c.png"));
}

}  // namespace
}  // namespace palletlab::scenes
