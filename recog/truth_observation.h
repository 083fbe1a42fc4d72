// An observation made from a dataset's ground truth instead of stereo (for measuring the matcher
// of thesis chapter 5 on its own): every instance's model edges and circles, in the left camera
// frame, keeping those whose visible fraction is at least a threshold in BOTH views
// (features_left.json / features_right.json), with optional seeded Gaussian noise.
//
// With the silhouettes given (TruthSilhouettes), also the silhouette (limb) lines of the parts'
// cylinders, which stereo reconstructs from the images as well and the matcher uses for turned
// parts (recog/wireframe_matcher.h): without them a spool's truth observation is its circles
// alone, which a sleeve fits as well. A limb is kept when its visible fraction (recog/limb_truth.h)
// is at least the threshold in both views, as a whole line over the cylinder's length. Its 3-D
// line is what exact stereo makes of the two image limbs: the intersection of the two cameras'
// tangent planes, parallel to the axis and just outside the surface.
#pragma once

#include <cstdint>
#include <map>
#include <ostream>
#include <vector>

#include "cad/part.h"
#include "recog/matcher_model.h"
#include "recog/observed_wireframe.h"
#include "scenes/dataset_layout.h"
#include "scenes/stereo_rig.h"

namespace palletlab::recog {

struct TruthObservationOptions {
  // Smallest visible fraction of a feature in each view to be kept. Default 0.5. In [0, 1].
  double min_visible_fraction = 0.5;
  // σ of the Gaussian noise on every vertex coordinate, mm. A circle becomes the least-squares
  // circle through 12 points of it, each perturbed the same way (as circle stereo fits a circle
  // to many noisy points, thesis §4.5.4). Default 0. Must be >= 0.
  double noise_mm = 0.0;
  // Seed of the noise; the frame's im_id is mixed in, so frames are independent.
  std::uint64_t seed = 0;
  void Check() const;  // throws std::invalid_argument naming the field
};

// What the silhouette lines of a truth observation are made from: the parts' cylinders
// (MatcherModel::cylinders, by obj_id) and the rig that took the frame.
struct TruthSilhouettes {
  std::vector<MatcherModel> models;
  scenes::StereoRig rig;
};

// Throws std::runtime_error when an instance's obj_id has no model or a feature index is out of
// range for it. With `silhouettes`, the frame must hold both views' depth and visible masks
// (DatasetReader::ReadFrame); std::runtime_error naming the frame otherwise.
ObservedWireframe TruthObservation(const TruthObservationOptions& options,
                                   const scenes::FrameTruth& frame,
                                   const std::map<int, const cad::Part*>& part_by_obj_id,
                                   const TruthSilhouettes* silhouettes = nullptr);

// Fraction of the projected length of `model_edge` (pinhole projection of the model edge under
// `cam_from_part` with `cam_K`) covered by its visible segments; 0 when the edge is not listed.
double VisibleEdgeFraction(const scenes::InstanceFeatures& features,
                           int model_edge,
                           const cad::WireframeModel& model,
                           const Eigen::Isometry3d& cam_from_part,
                           const Eigen::Matrix3d& cam_K);

// Fraction of the circle's parameter range covered by its visible arcs; 0 when not listed.
double VisibleCircleFraction(const scenes::InstanceFeatures& features, int model_circle);

std::ostream& operator<<(std::ostream& os, const TruthObservationOptions& options);

}  // namespace palletlab::recog
