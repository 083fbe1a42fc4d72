// Ground truth of the silhouette (limb) lines of the parts' cylinders in one view: where the
// viewing rays touch a cylindrical surface, a straight image edge appears that no model edge
// stands for. The wireframe matcher builds hypotheses of solids of revolution from them
// (recog/wireframe_matcher.h), so the 2-D score counts them (recog/primitive_scoring.h): a
// detection along a limb is true, and limb recall is reported beside line recall.
//
// The feature truth the renderer writes (scenes/feature_truth.h) holds model edges and circles
// only; limbs depend on the camera, so they are derived here, at scoring time, from what a
// dataset holds: the instance's pose, the model's cylinders (recog/matcher_model.h,
// CylinderLimbs), the rig's camera, and the view's depth and visible masks.
//
// Visibility (the choice, written down). The limb is sampled every sample_spacing_px of its
// image. A sample is visible when, at the pixel centre nearest the point inset_px inside the
// silhouette (towards the cylinder's axis), the instance is visible (mask_visib) and the depth
// image shows the cylinder itself: the viewing ray through that pixel centre meets the analytic
// cylinder within its length, at a depth within max_depth_error_mm of the depth image. The inset
// is needed because the limb itself grazes the surface (the faceted mesh lies inside it); the
// depth test tells the cylinder from another surface of the same part in front of it (a spool's
// flange over its axle). Runs of visible samples make the visible pieces. An occluder that covers
// the limb but ends within inset_px of it is not seen; its edge lies along the limb then.
#pragma once

#include <Eigen/Core>
#include <ostream>
#include <vector>

#include "recog/matcher_model.h"
#include "scenes/dataset_layout.h"
#include "scenes/pinhole_camera.h"

namespace palletlab::recog {

struct LimbTruthOptions {
  double sample_spacing_px = 1.0;
  // 1.5 px: the nearest pixel centre then lies 1–2 px inside, clear of the anti-aliased boundary
  // pixel; a cylinder whose image is narrower than about 4 px shows no visible limb.
  double inset_px = 1.5;
  // Depth PNGs hold 0.1 mm steps; the faceted mesh lies within 0.1 mm of the analytic surface at
  // the inset. 1 mm keeps both and refuses another surface of the part in front.
  double max_depth_error_mm = 1.0;

  void Check() const;  // throws std::invalid_argument naming the field
};

// The visible image of one silhouette line.
struct ProjectedLimb {
  int cylinder = 0;  // index into MatcherModel::cylinders
  int side = 0;      // 0 or 1: which of CylinderLimbs' two lines
  // Visible pieces, each (x0, y0, x1, y1) in distorted pixels, as scenes::ProjectedEdge.
  std::vector<Eigen::Vector4d> segments_px;
  double length_px = 0.0;  // of the whole limb's image, end to end

  // Length of the visible pieces over length_px, in [0, 1] (0 for a limb of no length).
  double VisibleFraction() const;
};

// Per gt index, the limbs of that instance with at least one visible piece.
using ViewLimbs = std::vector<std::vector<ProjectedLimb>>;

// The visible limbs of every instance of `view` seen by `camera` (the rig's camera of that view:
// its intrinsics, distortion and image size; its pose is not used, view.gt holds the poses).
// `models` must hold every obj_id of view.gt. A view without instances has no limbs. Throws
// std::invalid_argument naming what is wrong: an obj_id without a model, a view without depth or
// visible masks, images of another size than the camera's, or bad options.
ViewLimbs ComputeViewLimbs(const LimbTruthOptions& options,
                           const std::vector<MatcherModel>& models,
                           const scenes::PinholeCamera& camera,
                           const scenes::ViewTruth& view);

std::ostream& operator<<(std::ostream& os, const ProjectedLimb& limb);

}  // namespace palletlab::recog
