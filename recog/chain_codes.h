// From the edge image to chain codes (thesis §4.3.1): the edge strength is thresholded at a low
// pixel threshold T1, the one-pixel-thick edges are traced into Freeman strings that start and end
// at end points and junctions, and a string survives only when the sum of the strengths along it
// exceeds T2 (eq. 11, an effect like hysteresis thresholding). Each chain keeps its edge polarity.
#pragma once

#include <opencv2/core.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "recog/edges.h"

namespace palletlab::recog {

struct ChainOptions {
  // Pixel threshold T1 on the edge strength, grey levels (thesis Fig. 4-6: 2).
  double t1 = 2.0;
  // Threshold T2 on the sum of strengths along a chain, grey levels (thesis Fig. 4-6: 100).
  double t2 = 100.0;
  // Chains with fewer pixels are dropped whatever their strength.
  int min_pixels = 3;
  // Hysteresis (not in the thesis; off while weak_t1 < 0): the skeleton pixels above weak_t1
  // that no strong chain holds are traced too, and those chains whose sum exceeds weak_t2 are
  // returned after the strong ones, flagged weak. FitLines keeps a line of weak chains only where
  // it continues a strong line (LineFitOptions::merge_collinear), so a low-contrast stretch of an
  // edge is kept and weak noise is not.
  double weak_t1 = -1.0;  // < 0 (off) or in [0, t1]
  double weak_t2 = 0.0;   // in [0, t2]

  void Check() const;  // throws std::invalid_argument naming the field
};

struct Chain {
  // Pixel centres in order, 8-connected; a chain between junctions includes the junction pixels.
  std::vector<cv::Point> pixels;
  // Freeman codes '0'..'7' (0 = +x, counter-clockwise on screen, see kFreemanSteps), one per step
  // pixels[i] → pixels[i + 1]; for a closed chain the step back to pixels[0] is not included.
  std::string freeman;
  double strength_sum = 0.0;  // Σ edge strength over the pixels, grey levels
  // +1 when the bright side lies to the right of the direction of travel on screen (the
  // gradient points along the travel direction turned by +90° in x-right/y-down coordinates),
  // −1 when on the left, 0 when mixed.
  int polarity = 0;
  bool closed = false;  // a loop without end points or junctions
  bool weak = false;    // a hysteresis chain (ChainOptions::weak_t1, weak_t2)
};

// Traces the skeleton of `edges` into chains (see the file comment). Order: the strong chains by
// first pixel in raster order of discovery, then the weak ones likewise; deterministic.
std::vector<Chain> ExtractChains(const ChainOptions& options, const EdgeMap& edges);

// The Freeman string of an 8-connected pixel path (throws std::invalid_argument on a gap).
std::string FreemanString(const std::vector<cv::Point>& pixels);

std::ostream& operator<<(std::ostream& os, const Chain& chain);

}  // namespace palletlab::recog
