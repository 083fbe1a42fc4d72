// An observation made from a dataset's ground truth instead of stereo (for measuring the matcher
// of thesis chapter 5 on its own): every instance's model edges and circles, in the left camera
// frame, keeping those whose visible fraction is at least a threshold in BOTH views
// (features_left.json / features_right.json), with optional seeded Gaussian noise.
#pragma once

#include <cstdint>
#include <map>
#include <ostream>

#include "cad/part.h"
#include "recog/observed_wireframe.h"
#include "scenes/dataset_layout.h"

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

// Throws std::runtime_error when an instance's obj_id has no model or a feature index is out of
// range for it.
ObservedWireframe TruthObservation(const TruthObservationOptions& options,
                                   const scenes::FrameTruth& frame,
                                   const std::map<int, const cad::Part*>& part_by_obj_id);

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
