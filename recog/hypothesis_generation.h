// Hypothesis generation (thesis §5.3–5.6): for each start feature, the similar features of every
// model (lengths within Δl, cosines within Δa), one rigid mapping per feature pair by least
// squares from point pairs (§5.4.3, recog/rigid_fit.h), and removal of hypotheses that equal an
// earlier one of the same model up to a rotation symmetry of the model (§5.6.1, eq. 80).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <ostream>
#include <vector>

#include "recog/hypothesis_testing.h"
#include "recog/matcher_model.h"
#include "recog/matcher_options.h"
#include "recog/observed_wireframe.h"
#include "recog/start_features.h"

namespace palletlab::recog {

// A possible identity and pose of a part in the scene (§5.1).
struct Hypothesis {
  int model = 0;  // index into the models
  Eigen::Isometry3d cam_from_part = Eigen::Isometry3d::Identity();
  int start_feature = 0;  // index into GenerationResult::start_features; −1 from silhouettes
  // From a single circle (s3), or two on one axis (s4): the rotation about the circle's axis is
  // arbitrary (§5.3.3).
  bool rotation_unresolved = false;
  int model_circle = -1;  // s3, s4: index into the model's circles whose axis is unresolved
};

struct GenerationStats {
  int start_features = 0;       // considered (at most options.max_start_features)
  int used_start_features = 0;  // of those, with at least one feature pair
  bool used_s2 = false;         // s1 found nothing, s2 was used instead
  int feature_pairs = 0;        // hypotheses computed, before symmetry removal
  int outside_table = 0;        // feature pairs dropped for the table limits (not counted above)
  int passed_over_start_features = 0;  // all their pairs outside the table limits (not counted)
  int symmetric_duplicates = 0;        // removed as equal to an earlier one up to a symmetry
};

struct GenerationResult {
  std::vector<StartFeature> start_features;
  std::vector<Hypothesis> hypotheses;
  GenerationStats stats;
};

// Observed features in the left camera frame (mm), models in their part frames. `table_in_cam`,
// when given and options.table_limits_in_generation, drops feature pairs outside the table
// limits (eq. 85–86) before they count. `viewpoint_in_cam` (PreparedObservation::viewpoint_mm)
// is where silhouette lines are seen from, for MatcherOptions::single_limb_hypotheses (which
// needs the table). Throws std::invalid_argument for bad options or indices.
GenerationResult GenerateHypotheses(
    const MatcherOptions& options,
    const ObservedWireframe& observed,
    const std::vector<MatcherModel>& models,
    const std::optional<TablePlane>& table_in_cam = std::nullopt,
    const Eigen::Vector3d& viewpoint_in_cam = Eigen::Vector3d::Zero());

std::ostream& operator<<(std::ostream& os, const Hypothesis& hypothesis);
std::ostream& operator<<(std::ostream& os, const GenerationStats& stats);

}  // namespace palletlab::recog
