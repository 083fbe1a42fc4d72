// Grey and depth images as plain pixel buffers, and their PNG files (DESIGN §2: 8-bit grey images,
// 16-bit depth PNG with depth_mm = value × depth_scale; BOP masks are 8-bit 0/255). PNG bytes are
// made and decoded by OpenCV inside scenes/ only; public headers stay free of OpenCV. Decoding
// checks the PNG signature, the IHDR header and the IEND trailer before cv::imdecode sees the
// bytes, because OpenCV picks its decoder from the content (a ".png" may reach TIFF, DESIGN §6).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace palletlab::scenes {

// A single-channel image, row-major, `pixels[y * width_px + x]`.
template <typename Pixel>
struct Image {
  int width_px = 0;
  int height_px = 0;
  std::vector<Pixel> pixels;

  Pixel& At(int x, int y) { return pixels[static_cast<size_t>(y) * width_px + x]; }
  Pixel At(int x, int y) const { return pixels[static_cast<size_t>(y) * width_px + x]; }
  bool operator==(const Image&) const = default;
};

using GrayImage = Image<std::uint8_t>;    // grey levels, or a mask with 0 / 255
using DepthImage = Image<std::uint16_t>;  // depth_mm = value × depth_scale; 0 = no depth

// An 8-bit colour image, row-major, channels interleaved in R, G, B order:
// `pixels[3 * (y * width_px + x) + c]`. Empty (0 × 0) where a dataset has no colour image.
struct RgbImage {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> pixels;

  bool Empty() const { return pixels.empty(); }
  bool operator==(const RgbImage&) const = default;
};

// A zero-filled image of the given size; throws std::invalid_argument for a negative size.
template <typename Pixel>
Image<Pixel> MakeImage(int width_px, int height_px) {
  if (width_px < 0 || height_px < 0) throw std::invalid_argument("MakeImage: negative size");
  return {width_px, height_px, std::vector<Pixel>(static_cast<size_t>(width_px) * height_px, 0)};
}

struct PngLimits {
  std::int64_t max_pixels = std::int64_t{1} << 26;    // width × height above this is refused
  std::size_t max_file_bytes = std::size_t{1} << 28;  // files above this are refused unread

  void Check() const;  // both positive
};

// PNG bytes of the image (lossless; compression level 3). Throws std::invalid_argument when the
// pixel count does not match the size or the size is zero.
std::string EncodePng(const GrayImage& image);
std::string EncodePng(const DepthImage& image);
// An 8-bit RGB PNG (colour type 2). Throws std::invalid_argument as above (3 values per pixel).
std::string EncodePng(const RgbImage& image);

// Decodes PNG bytes; `source` names them in errors. Throws std::runtime_error "<source>: reason"
// when the bytes are not a PNG (signature), the header is malformed, the image is larger than
// `limits`, the trailer (IEND) is missing (a truncated file), or the PNG is not 8-bit (resp.
// 16-bit) single-channel grey.
GrayImage DecodeGrayPng(std::string_view bytes,
                        const std::string& source,
                        const PngLimits& limits = {});
DepthImage DecodeDepthPng(std::string_view bytes,
                          const std::string& source,
                          const PngLimits& limits = {});
// As DecodeGrayPng for an 8-bit RGB PNG (colour type 2, no alpha).
RgbImage DecodeRgbPng(std::string_view bytes,
                      const std::string& source,
                      const PngLimits& limits = {});

// File forms of the above; writing is atomic (cad::WriteFileAtomically), errors name the file.
void WritePngFile(const GrayImage& image, const std::filesystem::path& file);
void WritePngFile(const DepthImage& image, const std::filesystem::path& file);
GrayImage ReadGrayPngFile(const std::filesystem::path& file, const PngLimits& limits = {});
DepthImage ReadDepthPngFile(const std::filesystem::path& file, const PngLimits& limits = {});
RgbImage ReadRgbPngFile(const std::filesystem::path& file, const PngLimits& limits = {});

template <typename Pixel>
std::ostream& operator<<(std::ostream& os, const Image<Pixel>& image) {
  return os << "Image(" << image.width_px << "x" << image.height_px << ", " << sizeof(Pixel) * 8
            << "-bit, " << image.pixels.size() << " pixels)";
}

inline std::ostream& operator<<(std::ostream& os, const RgbImage& image) {
  return os << "RgbImage(" << image.width_px << "x" << image.height_px << ", "
            << image.pixels.size() << " values)";
}

}  // namespace palletlab::scenes
