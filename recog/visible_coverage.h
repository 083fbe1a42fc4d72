// Negative evidence for the verification of a hypothesis (thesis §5.7 counts only positive
// support; this is an addition): the model features a pose predicts visible from the left camera
// — samples of the straight edges and circles not hidden by the part's own surface — and how
// much of them observed features support. A hypothesis that explains a few observed lines but
// predicts many visible edges nobody observed (a block laid on a cylinder's two silhouette
// lines) has a low coverage, the right model a high one.
#pragma once

#include <Eigen/Geometry>
#include <ostream>
#include <vector>

#include "recog/hypothesis_testing.h"
#include "recog/matcher_model.h"
#include "recog/matcher_options.h"

namespace palletlab::recog {

struct VisibleCoverage {
  double predicted_visible_mm = 0.0;  // length of the model features the pose shows
  double observed_mm = 0.0;           // of that, within r of an observed edge or circle
  // observed / predicted visible; 1 when nothing is predicted visible.
  double Fraction() const;
};

// The coverage of `model` at `cam_from_part` (left camera frame, camera at the origin). Without a
// mesh in the model every feature counts as visible.
VisibleCoverage ComputeVisibleCoverage(const MatcherOptions& options,
                                       const PreparedObservation& observation,
                                       const MatcherModel& model,
                                       const Eigen::Isometry3d& cam_from_part);

// The two halves of ComputeVisibleCoverage, for callers that try many nearby poses: the model's
// feature samples the part itself does not hide from `camera_in_part` (the costly half: a ray
// against every triangle of the mesh per sample; all samples when the model has no mesh), and
// the coverage of those samples at `cam_from_part`.
std::vector<const FeatureSample*> VisibleFeatureSamples(const MatcherModel& model,
                                                        const Eigen::Vector3d& camera_in_part);
VisibleCoverage CoverageOfSamples(const MatcherOptions& options,
                                  const PreparedObservation& observation,
                                  const std::vector<const FeatureSample*>& samples,
                                  const Eigen::Isometry3d& cam_from_part);

// The coverage of the features of `model` at `cam_from_part` that tell it apart from `rival` at
// `rival_cam_from_part`: the samples the pose shows (as ComputeVisibleCoverage) that lie farther
// than r from every sample the rival's pose shows. Two models explaining the same observed edges
// (a dovetail block and a stepped block on their common outline) differ there only; which of
// them has its own features observed is the evidence between them.
VisibleCoverage ComputeDistinctiveCoverage(const MatcherOptions& options,
                                           const PreparedObservation& observation,
                                           const MatcherModel& model,
                                           const Eigen::Isometry3d& cam_from_part,
                                           const MatcherModel& rival,
                                           const Eigen::Isometry3d& rival_cam_from_part);

// The same for the silhouette (limb) lines of the model's cylinders seen from
// observation.viewpoint_mm (LimbLines), those hidden by the part's own mesh left out: how much
// of the outline a solid of revolution predicts is observed. Zero predicted for a model without
// cylinders.
VisibleCoverage ComputeLimbCoverage(const MatcherOptions& options,
                                    const PreparedObservation& observation,
                                    const MatcherModel& model,
                                    const Eigen::Isometry3d& cam_from_part);

std::ostream& operator<<(std::ostream& os, const VisibleCoverage& coverage);

}  // namespace palletlab::recog
