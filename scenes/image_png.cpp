#include "scenes/image_png.h"

#include <array>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "cad/file_io.h"

namespace palletlab::scenes {
namespace {

constexpr std::array<unsigned char, 8> kPngSignature = {
    0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
// The IEND chunk every complete PNG ends with: length 0, type, CRC.
constexpr std::array<unsigned char, 12> kIendChunk = {
    0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
constexpr size_t kIhdrEnd = 8 + 4 + 4 + 13 + 4;  // signature, length, type, data, CRC

[[noreturn]] void Fail(const std::string& source, const std::string& reason) {
  throw std::runtime_error(source + ": " + reason);
}

std::uint32_t BigEndian32(std::string_view bytes, size_t offset) {
  std::uint32_t value = 0;
  for (size_t i = 0; i < 4; ++i) {
    value = (value << 8) | static_cast<unsigned char>(bytes[offset + i]);
  }
  return value;
}

// Checks what OpenCV would otherwise trust: signature, IHDR fields, size limits and the IEND
// trailer; returns nothing, throws naming the problem.
void CheckPngHeader(std::string_view bytes,
                    const std::string& source,
                    int expected_bit_depth,
                    const PngLimits& limits,
                    int expected_colour_type = 0) {
  limits.Check();
  if (bytes.size() < kPngSignature.size() ||
      std::memcmp(bytes.data(), kPngSignature.data(), kPngSignature.size()) != 0) {
    Fail(source, "not a PNG file (bad signature)");
  }
  if (bytes.size() > limits.max_file_bytes) {
    Fail(source, "PNG of " + std::to_string(bytes.size()) + " bytes is over the limit");
  }
  if (bytes.size() < kIhdrEnd + kIendChunk.size())
    Fail(source, "truncated PNG (no complete header)");
  if (BigEndian32(bytes, 8) != 13 || bytes.substr(12, 4) != "IHDR") {
    Fail(source, "malformed PNG: the first chunk is not a 13-byte IHDR");
  }
  const std::uint32_t width = BigEndian32(bytes, 16);
  const std::uint32_t height = BigEndian32(bytes, 20);
  const int bit_depth = static_cast<unsigned char>(bytes[24]);
  const int colour_type = static_cast<unsigned char>(bytes[25]);
  if (width == 0 || height == 0 || width > 0x7fffffffu || height > 0x7fffffffu) {
    Fail(source, "PNG header gives an invalid size");
  }
  if (static_cast<std::int64_t>(width) * height > limits.max_pixels) {
    Fail(source,
         "PNG of " + std::to_string(width) + "x" + std::to_string(height) +
             " pixels is over the limit of " + std::to_string(limits.max_pixels));
  }
  if (colour_type != expected_colour_type || bit_depth != expected_bit_depth) {
    Fail(source,
         "expected a " + std::to_string(expected_bit_depth) + "-bit " +
             (expected_colour_type == 2 ? "RGB" : "single-channel grey") +
             " PNG, got colour type " + std::to_string(colour_type) + " with bit depth " +
             std::to_string(bit_depth));
  }
  if (std::memcmp(bytes.data() + bytes.size() - kIendChunk.size(),
                  kIendChunk.data(),
                  kIendChunk.size()) != 0) {
    Fail(source, "truncated PNG (no IEND trailer)");
  }
}

template <typename Pixel>
std::string Encode(const Image<Pixel>& image, int cv_type) {
  if (image.width_px <= 0 || image.height_px <= 0) {
    throw std::invalid_argument("EncodePng: empty image");
  }
  if (image.pixels.size() != static_cast<size_t>(image.width_px) * image.height_px) {
    throw std::invalid_argument("EncodePng: pixel count does not match width x height");
  }
  // cv::Mat only wraps the pixels; imencode does not modify them.
  const cv::Mat mat(
      image.height_px, image.width_px, cv_type, const_cast<Pixel*>(image.pixels.data()));
  std::vector<unsigned char> buffer;
  if (!cv::imencode(".png", mat, buffer, {cv::IMWRITE_PNG_COMPRESSION, 3})) {
    throw std::runtime_error("EncodePng: OpenCV could not encode the image");
  }
  return std::string(buffer.begin(), buffer.end());
}

template <typename Pixel>
Image<Pixel> Decode(std::string_view bytes,
                    const std::string& source,
                    const PngLimits& limits,
                    int cv_type) {
  CheckPngHeader(bytes, source, static_cast<int>(sizeof(Pixel) * 8), limits);
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  cv::Mat mat;
  try {
    mat = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    Fail(source, std::string("PNG decoding failed: ") + e.what());
  }
  if (mat.empty()) Fail(source, "PNG decoding failed (corrupt image data)");
  if (mat.type() != cv_type) Fail(source, "PNG decoded to an unexpected pixel type");
  if (mat.cols != static_cast<int>(BigEndian32(bytes, 16)) ||
      mat.rows != static_cast<int>(BigEndian32(bytes, 20))) {
    Fail(source, "PNG decoded to a size other than its header's");
  }
  Image<Pixel> image = MakeImage<Pixel>(mat.cols, mat.rows);
  for (int y = 0; y < mat.rows; ++y) {
    std::memcpy(&image.At(0, y), mat.ptr<Pixel>(y), sizeof(Pixel) * mat.cols);
  }
  return image;
}

}  // namespace

void PngLimits::Check() const {
  if (max_pixels <= 0) throw std::invalid_argument("PngLimits::max_pixels must be positive");
  if (max_file_bytes == 0)
    throw std::invalid_argument("PngLimits::max_file_bytes must be positive");
}

std::string EncodePng(const GrayImage& image) { return Encode(image, CV_8UC1); }
std::string EncodePng(const DepthImage& image) { return Encode(image, CV_16UC1); }

std::string EncodePng(const RgbImage& image) {
  if (image.width_px <= 0 || image.height_px <= 0) {
    throw std::invalid_argument("EncodePng: empty image");
  }
  if (image.pixels.size() != static_cast<size_t>(image.width_px) * image.height_px * 3) {
    throw std::invalid_argument("EncodePng: pixel count does not match width x height x 3");
  }
  const cv::Mat rgb(
      image.height_px, image.width_px, CV_8UC3, const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Mat bgr;  // OpenCV's channel order
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<unsigned char> buffer;
  if (!cv::imencode(".png", bgr, buffer, {cv::IMWRITE_PNG_COMPRESSION, 3})) {
    throw std::runtime_error("EncodePng: OpenCV could not encode the image");
  }
  return std::string(buffer.begin(), buffer.end());
}

RgbImage DecodeRgbPng(std::string_view bytes, const std::string& source, const PngLimits& limits) {
  CheckPngHeader(bytes, source, 8, limits, /*expected_colour_type=*/2);
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(buffer, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    Fail(source, std::string("PNG decoding failed: ") + e.what());
  }
  if (bgr.empty()) Fail(source, "PNG decoding failed (corrupt image data)");
  if (bgr.type() != CV_8UC3) Fail(source, "PNG decoded to an unexpected pixel type");
  if (bgr.cols != static_cast<int>(BigEndian32(bytes, 16)) ||
      bgr.rows != static_cast<int>(BigEndian32(bytes, 20))) {
    Fail(source, "PNG decoded to a size other than its header's");
  }
  RgbImage image{bgr.cols, bgr.rows, std::vector<std::uint8_t>(bgr.total() * 3)};
  cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, image.pixels.data());
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return image;
}

GrayImage DecodeGrayPng(std::string_view bytes,
                        const std::string& source,
                        const PngLimits& limits) {
  return Decode<std::uint8_t>(bytes, source, limits, CV_8UC1);
}

DepthImage DecodeDepthPng(std::string_view bytes,
                          const std::string& source,
                          const PngLimits& limits) {
  return Decode<std::uint16_t>(bytes, source, limits, CV_16UC1);
}

void WritePngFile(const GrayImage& image, const std::filesystem::path& file) {
  cad::WriteFileAtomically(file, EncodePng(image));
}

void WritePngFile(const DepthImage& image, const std::filesystem::path& file) {
  cad::WriteFileAtomically(file, EncodePng(image));
}

GrayImage ReadGrayPngFile(const std::filesystem::path& file, const PngLimits& limits) {
  limits.Check();
  return DecodeGrayPng(cad::ReadFileCapped(file, limits.max_file_bytes), file.string(), limits);
}

RgbImage ReadRgbPngFile(const std::filesystem::path& file, const PngLimits& limits) {
  limits.Check();
  return DecodeRgbPng(cad::ReadFileCapped(file, limits.max_file_bytes), file.string(), limits);
}

DepthImage ReadDepthPngFile(const std::filesystem::path& file, const PngLimits& limits) {
  limits.Check();
  return DecodeDepthPng(cad::ReadFileCapped(file, limits.max_file_bytes), file.string(), limits);
}

}  // namespace palletlab::scenes
