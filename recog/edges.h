// Edge detection for the 2-D primitives (thesis §4.2.2): Gaussian smoothing, edge strength by the
// blur-minimum morphological operator of Lee, Haralick & Shapiro, edge location by the zero
// crossings of the nonlinear Laplacian of van Vliet, Young & Beckers, a skeleton of those, and the
// product of strength and skeleton. The sub-pixel location of every skeleton pixel is kept for the
// line fit (§4.3.2). Canny (OpenCV) is offered as an alternative detector. The smoothing can
// follow the image's measured noise (EdgeOptions::sigma_per_noise_grey; not in the thesis).
#pragma once

#include <opencv2/core.hpp>
#include <ostream>

namespace palletlab::recog {

enum class EdgeMethod {
  kThesis,  // Lee strength × skeleton of nonlinear-Laplacian zero crossings (§4.2.2)
  kCanny,   // cv::Canny on the smoothed image, strength = gradient magnitude
};

struct EdgeOptions {
  EdgeMethod method = EdgeMethod::kThesis;
  // Standard deviation of the initial Gaussian smoothing, pixels (the thesis gives no value).
  double sigma_px = 1.0;
  // Noise-adaptive smoothing (not in the thesis; off while sigma_per_noise_grey is 0): the
  // smoothing is σ = clamp(sigma_per_noise_grey × EstimateNoiseGrey(image), min_sigma_px,
  // sigma_px), so that a clean image keeps the edges a wide smoothing would blur (short and
  // faint ones) and a noisy one gets the smoothing that keeps noise below the fixed thresholds
  // T1, T2 of the chains.
  double sigma_per_noise_grey = 0.0;  // pixels per grey level, >= 0
  double min_sigma_px = 1.0;          // in (0, sigma_px] when sigma_per_noise_grey > 0
  // Side of the square structuring element of the min/max filters, pixels (odd, ≥ 3).
  int structuring_element_px = 3;
  // Thesis method: zero crossings whose Lee strength is at or below this are not kept, grey
  // levels. Noise makes zero crossings on about every other pixel of a flat area; keeping this
  // below the chain threshold T1 (2) leaves the chains unchanged and the thinning fast.
  double min_strength = 1.0;
  // Canny only: hysteresis thresholds on the L2 Sobel gradient magnitude of the smoothed image,
  // grey levels per pixel (cv::Canny's Sobel 3×3 is scaled ×8; these are the unscaled values).
  double canny_low_threshold = 4.0;
  double canny_high_threshold = 10.0;

  void Check() const;  // throws std::invalid_argument naming the field
};

struct EdgeMap {
  // CV_32F, grey levels: edge strength on skeleton pixels, 0 elsewhere (step (5) of §4.2.2).
  cv::Mat strength;
  // CV_8U, 255 on the one-pixel-thick (8-connected) skeleton of edge locations, 0 elsewhere.
  cv::Mat skeleton;
  // CV_32FC2, pixels: offset (dx, dy) from a skeleton pixel's centre to the sub-pixel edge
  // location along the gradient; (0, 0) off the skeleton.
  cv::Mat subpixel_offset;
  // CV_32FC2, grey levels per pixel: gradient (d/dx, d/dy) of the smoothed image, pointing from
  // dark to bright; chains and lines take their polarity from it.
  cv::Mat gradient;
  // The smoothing σ used, pixels, and the image noise s.d. it was chosen by, grey levels (0 when
  // EdgeOptions::sigma_per_noise_grey is 0 and the noise was not estimated).
  double sigma_px = 0.0;
  double noise_grey = 0.0;
};

// Standard deviation of the image's noise, grey levels, for an 8-bit single-channel image of at
// least 3 × 3 pixels: Immerkær's operator (the difference of two Laplacians, which cancels any
// locally planar intensity) with the median of its absolute response instead of the mean, so
// that edges, which cover a small part of the image, do not count. For white Gaussian noise of
// s.d. σ the response has s.d. 6σ and its absolute median is 0.6745 × 6σ.
// J. Immerkær, "Fast noise variance estimation", CVIU 64(2), 1996. Throws
// std::invalid_argument on another type or a smaller image (DetectEdges does not adapt σ on an
// image smaller than 3 × 3 and reports noise_grey 0 there).
double EstimateNoiseGrey(const cv::Mat& image);

// Detects edges in an 8-bit single-channel image (pixel centres at integer coordinates).
// Throws std::invalid_argument on an empty or non-CV_8UC1 image or bad options.
//
// Memory is kept per thread between calls, to spare the page faults of fresh memory (see
// edges.cpp). For callers (EdgeMethod::kThesis; kCanny returns new outputs every call):
// - The images of the EdgeMap stay valid and unchanged as long as the caller holds them (any
//   cv::Mat sharing their data, a ROI included): the next call on the thread writes an output
//   into the memory of the last call's only when the caller has dropped every reference to it,
//   and into new memory otherwise. Keep a cv::Mat, not a raw pointer into one.
// - Each thread that has called keeps, until it ends, the working images and the last outputs
//   for the size of its last image: 41 bytes per pixel, 10 747 904 bytes (10.25 MiB) for a
//   512 × 512 image (five CV_32F working images 5 MiB; outputs 5.25 MiB: strength 1 MiB,
//   skeleton 0.25 MiB, subpixel_offset and gradient 2 MiB each), plus the thinning's buffers
//   (ThinToSkeleton, recog/skeleton.cpp), which grow with the number of zero crossings. Each
//   result the caller still holds at a later call adds its outputs, 21 bytes per pixel.
// - Calls on different threads are independent, and a result may be passed to, used and dropped
//   on another thread, also after the thread that computed it has ended.
EdgeMap DetectEdges(const EdgeOptions& options, const cv::Mat& image);

std::ostream& operator<<(std::ostream& os, EdgeMethod method);

}  // namespace palletlab::recog
