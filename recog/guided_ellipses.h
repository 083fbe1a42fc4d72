// Guided completion of ellipses across the two views (ours, issues 6 and 8; the thesis pairs only
// ellipses both views found on their own, §4.5). A circle whose ellipse one view finds is often
// broken in the other into pieces no ellipse fit accepts: a dark flange face against the pallet
// with half its rim in shadow, a face seen more obliquely from the other camera. Circle stereo
// then has nothing to pair, and a part seen mostly by its circles goes unrecognised.
//
// An ellipse of view A fixes the circle up to two orientations and one scale (CirclesOfCone: the
// two circular sections of its cone, at any distance). Each orientation, swept in distance over
// the region of interest, predicts an ellipse in view B; the distance whose prediction view B's
// edges support best (edge pixels next to the predicted outline with their gradient along its
// normal) seeds GrowEllipse there. A grown ellipse that passes the acceptance tests of
// DetectEllipses' own guided completion, lies near its prediction and is not already among view
// B's ellipses is added to them; circle stereo then pairs it as any other.
//
// Only an ellipse circle stereo cannot pair with any of view B's own (ReconstructCirclePair)
// is a source: the sweep finds the best-supported outline along the epipolar band, which for
// repeated structure (a flange's bolt holes in a row) may be another hole's. Where a partner
// exists, stereo already has what the completion would add, and its wrong guesses are avoided.
//
// Measured (session 14; `palletlab primitives --dataset D [--no-guided-ellipses]` and
// `palletlab recognize ... [--no-guided-ellipses]` then `palletlab score`), ellipse recall /
// precision and recognition correct / incorrect / none, off → on:
//   thesis224      41.2 / 71.5 % → 42.8 / 70.6 %, 208/4/13 → 210/4/11 (AR 0.907 → 0.917):
//                  two spools found through their flange faces, a third taken for a sleeve
//   main job (56)  41.4 / 74.0 % → 42.3 / 71.4 %, 51/1/4 unchanged (AR 0.889 → 0.884)
//   random_pallet  35.6 / 72.9 % → 36.4 / 70.8 %, 95/5/49 → 95/7/47: the added ellipses there
//                  are true ones (a flange's rim and bore, a glass tube's rings), but their
//                  circles start a sleeve on the glass tube and take start features a small
//                  block's lines had, so a stepped pin with 12 mm of support is kept in its place
// The precision lost is mostly small true circles the scoring does not count (major axis under
// 20 px: a flange's bolt holes). Cost per image: 0.5–0.6 ms on the thesis sets, 9 ms on the
// cluttered random_pallet (many sources, each swept over the whole region).
// Not found this way: a glass tube's rings seen nearly edge-on in one view. Its many parallel
// wall lines support a thin predicted ellipse at almost any distance, so the sweep cannot tell
// the right one, and GrowEllipse cannot fit one 2–4 px wide.
#pragma once

#include <ostream>

#include "recog/ellipse_fit.h"
#include "recog/primitives.h"
#include "recog/stereo.h"
#include "recog/stereo_geometry.h"

namespace palletlab::recog {

struct GuidedEllipseOptions {
  bool enabled = true;
  // Points of the predicted outline scored at each distance of the sweep.
  int sweep_points = 48;
  // The sweep's steps, as the largest shift of the predicted centre in view B, pixels: coarse
  // over the whole region of interest, then fine about the coarse best.
  double coarse_step_px = 2.0;
  double fine_step_px = 0.5;
  // A predicted point is supported by an edge-skeleton pixel among the 3 × 3 around it whose
  // gradient lies within this angle of the predicted normal (EllipseOptions::grow_max_angle_rad
  // is the same test in GrowEllipse).
  double max_normal_angle_rad = 0.35;  // 20°
  // The best prediction is grown only when at least this fraction of its points is supported
  // (EllipseOptions::min_support_fraction asks as much of an accepted ellipse).
  double min_supported_fraction = 0.4;
  // The grown ellipse must lie this close to its prediction (centres and both semi-axes,
  // SimilarEllipses), pixels: an ellipse the growth drifted to is not this circle's image.
  double max_prediction_error_px = 3.0;
  // The ellipses of a view used as sources at most, largest first (bounds the time).
  int max_sources_per_view = 40;

  void Check() const;  // throws std::invalid_argument naming the field
};

// How many ellipses the completion added to each view.
struct GuidedEllipseCounts {
  int added_left = 0;
  int added_right = 0;
};

// Adds to each view's ellipses those its edges support where the other view's ellipses (as the
// detector found them, not the added ones) predict them (see the file comment). `left` and
// `right` are the detector's primitives of the two images, with their edge maps; `ellipse`
// gives GrowEllipse's options and acceptance; `stereo` the region of interest, in which the
// predicted circles' centres lie, and the circle stereo that decides which ellipses have a
// partner already. Nothing changes when options.enabled is false.
GuidedEllipseCounts CompleteEllipsesAcrossViews(const GuidedEllipseOptions& options,
                                                const EllipseOptions& ellipse,
                                                const StereoOptions& stereo,
                                                const StereoCameras& cameras,
                                                ImagePrimitives& left,
                                                ImagePrimitives& right);

std::ostream& operator<<(std::ostream& os, const GuidedEllipseOptions& options);

}  // namespace palletlab::recog
