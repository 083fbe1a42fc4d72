// The whole 2-D stage of the recogniser on one image (thesis §4.2.2–4.3.3, DESIGN §4.3 steps
// 1–4): edges → chain codes → straight lines with their junction graph → ellipses. One options
// struct gathers the options of every step so that commands and experiments set them in one place.
#pragma once

#include <opencv2/core.hpp>
#include <ostream>
#include <vector>

#include "recog/chain_codes.h"
#include "recog/edges.h"
#include "recog/ellipse_fit.h"
#include "recog/line_fit.h"

namespace palletlab::recog {

struct PrimitiveOptions {
  EdgeOptions edges;
  ChainOptions chains;
  LineFitOptions lines;
  LineGraphOptions line_graph;
  EllipseOptions ellipses;

  void Check() const;  // throws std::invalid_argument naming the options struct and field
};

struct StageTimes {
  double edges_s = 0.0;
  double chains_s = 0.0;
  double lines_s = 0.0;
  double ellipses_s = 0.0;
  double TotalSeconds() const { return edges_s + chains_s + lines_s + ellipses_s; }
};

struct ImagePrimitives {
  LineGraph2d lines;  // fitted segments and their junctions
  std::vector<Ellipse2d> ellipses;
  // The edge map they were found in (distorted pixels, as the image): the guided completion of
  // ellipses from the other view searches it (recog/guided_ellipses.h).
  EdgeMap edges;
  StageTimes times;  // wall-clock seconds of each step (single thread)
};

// Options for noisy rendered images, measured with `palletlab primitives` on frames 0–19 of the
// thesis-protocol dataset (16 spp: grey-level noise s.d. about 16 on the pallet and up to 50 on
// metal faces, where the thesis defaults — tuned for its camera — break edges into pieces):
// stronger smoothing, higher chain thresholds, a 2 px split tolerance and lenient collinear
// merging. `method` picks the edge detector. Line recall on those frames: thesis 59 % (defaults
// 20 %), Canny 63 %; on all 56 frames thesis 54.5 % (defaults 25.6 %) at 7.9 ms per image.
// Retuned on /work/data/run56 (issue 6, lines6): σ 1.5 px instead of 2, corner trim 0.5 px and
// chain hysteresis (weak T1 5, T2 100, kept only where they extend a strong line): line recall
// 57.8 → 60.2 %, precision 28.4 → 28.4 %, median end error 0.40 → 0.31 px.
// Guided ellipse completion (EllipseOptions::grow, issue 6 ellipse6), on by default: on run56b
// ellipse recall 28.8 → 30.6 % (counted circles, thin ones excluded), precision 70.8 → 70.4 %.
// Long straight weak lines kept alone (LineFitOptions::weak_min_length_px 20, issue 6 prim7): on
// run_final line recall 61.1 → 62.8 % (weak-contrast pieces 35 → 44 %), precision 28.3 → 28.0 %,
// but recognition 44/3/9 → 43/3/10 correct/incorrect/none, so it was off. On the cleaner renders
// of adaptive sampling it is on, with noise-adaptive smoothing (σ 0.8 on them, 1.5 on renders as
// noisy as before; the sweep below was run with σ fixed).
// Re-tuned on the adaptive-sampling renders (issue 6, session 13), with chain windows on; lines
// recall (in the image), ellipses recall / precision, recognition correct/incorrect/none:
//   main job (56)     σ 1.5, weak off: 61.9 (76.8) %, 40.5 / 72.7 %, 51/0/5
//                     σ 1.5, weak on:  63.9 (79.4) %, 40.5 / 72.7 %, 51/0/5
//                     σ 0.8, weak on:  66.3 (81.3) %, 41.4 / 74.0 %, 51/1/4
//   thesis224         σ 1.5, weak off: 66.0 (81.8) %, 38.7 / 73.9 %, 204/3/17
//                     σ 1.5, weak on:  67.9 (84.0) %, 38.7 / 73.9 %, 205/3/16
//                     σ 0.8, weak on:  70.2 (86.5) %, 41.2 / 71.5 %, 208/5/12
//   random_pallet (20 frames, 148 parts)
//                     σ 1.5, weak off: 62.5 (78.6) %, 34.8 / 78.0 %, 93/7/50
//                     σ 1.5, weak on:  65.5 (82.0) %, 34.8 / 78.0 %, 95/8/48
//                     σ 0.8, weak on:  68.2 (85.0) %, 36.0 / 72.9 %, 98/3/47
// σ 1.2 and 1.0 lie between for the lines; over the three sets their recognition gave 356 and
// 352 correct with 12 and 8 incorrect, against 357 and 9 for σ 0.8 and 351 and 11 for σ 1.5.
// With the noise-adaptive σ as set here, the first two sets are as with σ 0.8 (noise estimate
// 1.98 on every image); random_pallet's estimates of 2.2–2.7 give σ 0.80–0.82 and 68.1 (84.9) %,
// 35.6 / 72.9 %, 95/5/49: recognition moves by a few parts on such small changes.
// Reproducing: the 2-D columns with `palletlab primitives --dataset D` (σ 1.5:
// --sigma-per-noise-grey 0; weak off: --weak-min-length-px -1). The recognition columns and
// σ 1.2 / 1.0 were measured with a temporary build, since `palletlab recognize` takes no 2-D
// options.
// Weak chain thresholds lowered from T1 5, T2 100 (tuned on the 16-spp renders) to T1 4.5 (the
// skeleton's min_strength) and T2 25 (issue 6, session 19): on thesis224 line recall 70.2 →
// 70.9 % (in the image 86.5 → 87.2 %, weak-contrast pieces 40.0 → 43.4 %), precision 32.4 →
// 32.1 %, ellipses unchanged (42.8 / 70.6 %); recognition correct/incorrect/none thesis224
// 213/1/10 → 213/0/11, its smooth-shaded render 205/2/17 → 205/1/18, the main job's smooth
// render 50/1/5 → 51/0/5, random_pallet 106/6/36 → 110/4/34, its smooth render 113/2/33 →
// 112/3/33. T2 40 gave the same lines and 212/0/12 on thesis224; T1 4 with min_strength 3.5
// 71.1 (87.5) % but ellipse recall 42.3 %.
// Elliptic runs (EllipseOptions::split_elliptic_runs, issue 6 ellipse9), on by default: a piece
// whose fit fails is cut to its longest run that fits (a spool's flange rim running into the
// shadow below it). run_final ellipse recall 30.6 → 33.3 %, precision 70.4 → 69.8 %; thesis56
// 28.8 → 31.5 %, 65.3 → 65.8 %; recognition unchanged on run_final (47/3/6), thesis56 31/6/19 →
// 32/5/19. Most remaining misses are thin ellipses (semi-minor axis < 12 px: 2 of 32 strong-
// contrast ones found) at the ends of lying cylinders, where half the rim has no contrast and a
// shadow edge lies beside the rest (PrimitiveScoringOptions::min_ellipse_edge_fraction).
PrimitiveOptions RenderedImagePrimitiveOptions(EdgeMethod method);

// Runs the 2-D stage on an 8-bit single-channel image. Throws std::invalid_argument on an empty
// or non-CV_8UC1 image or bad options.
ImagePrimitives DetectPrimitives(const PrimitiveOptions& options, const cv::Mat& grey);

// Draws the primitives over the image (BGR): lines green with their end points, ellipses red.
cv::Mat DrawPrimitives(const cv::Mat& grey, const ImagePrimitives& primitives);

std::ostream& operator<<(std::ostream& os, const ImagePrimitives& primitives);

}  // namespace palletlab::recog
