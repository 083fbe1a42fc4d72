// Hypothesis testing (thesis §5.5, §5.7.2): the section O ∩ F(M) of the observation and the
// mapped model — observed straight edges inside the cylinder of radius r around a model edge with
// their end points within the end-point limits (§5.5.2, eq. 64–71), observed circles whose
// approximating segments lie inside the torus of thickness r around a model circle with radii
// within ζ (§5.5.3, eq. 72–78) — its support in mm, the evidence each observed feature gives,
// the point pairs for refinement (§5.8), and the table heights and score (eq. 85–87).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <ostream>
#include <vector>

#include "recog/matcher_model.h"
#include "recog/matcher_options.h"
#include "recog/observed_wireframe.h"

namespace palletlab::recog {

// The observation prepared once for all hypotheses, left camera frame, mm.
struct PreparedObservation {
  std::vector<Eigen::Vector3d> edge_starts_mm;
  std::vector<Eigen::Vector3d> edge_ends_mm;
  // options.circle_segments + 1 points per circle (the first repeated at the end).
  std::vector<std::vector<Eigen::Vector3d>> circle_points_mm;
  std::vector<double> circle_radii_mm;
  std::vector<Eigen::Vector3d> circle_centres_mm;
  std::vector<Eigen::Vector3d> circle_normals;  // unit
  // Length of each feature, edges first, then circles (circumference): ‖O‖ is their sum.
  std::vector<double> feature_lengths_mm;
  double total_length_mm = 0.0;
  // Where silhouette (limb) lines of curved surfaces are predicted from: stereo reconstructs a
  // silhouette as the intersection of the two cameras' tangent planes, which lies on the limb
  // seen from between the cameras. Left camera frame, mm.
  Eigen::Vector3d viewpoint_mm = Eigen::Vector3d::Zero();
};

PreparedObservation PrepareObservation(
    const MatcherOptions& options,
    const ObservedWireframe& observed,
    const Eigen::Vector3d& viewpoint_mm = Eigen::Vector3d::Zero());

// The table (pallet top) in the left camera frame: unit normal pointing up, away from the
// supporting side (thesis §5.7.2).
using TablePlane = Eigen::Hyperplane<double, 3>;

// Height of the lowest point of `model` at `cam_from_part` above the table, mm (negative below;
// LowestHeight of recog/matcher_model.h), and whether it lies within the table limits of eq.
// 85–86: −table_below_factor · r < height < table_above_factor · r.
double LowestHeightAboveTable(const MatcherModel& model,
                              const Eigen::Isometry3d& cam_from_part,
                              const TablePlane& table_in_cam);
bool WithinTableLimits(const MatcherOptions& options, double lowest_height_mm);

struct HypothesisMatch {
  double support_mm = 0.0;  // Σ matched lengths (eq. 71 and 78)
  // Of that, matched by silhouette lines of the model's cylinders (LimbLines), mm.
  double limb_support_mm = 0.0;
  // Support given by each observed feature (edges first, then circles), mm.
  std::vector<double> evidence_mm;
  // Mean distance of the matched observed features from their model features (end points from
  // the model edge, circle points from the model circle), weighted by matched length, mm.
  double mean_distance_mm = 0.0;
  int matched_edges = 0;
  int matched_circles = 0;
  // Point pairs for refinement: model points (part frame) ↔ observed points (camera frame),
  // weighted by the matched length they stand for.
  std::vector<Eigen::Vector3d> model_points_mm;
  std::vector<Eigen::Vector3d> observed_points_mm;
  std::vector<double> weights;
  // With a table: height of the lowest model point above it (mm), whether it lies within the
  // limits of eq. 85–86, and the score of eq. 87 (a penalty: lower is better).
  std::optional<double> lowest_height_mm;
  bool within_table_limits = true;
  double table_score = 0.0;
};

// Tests `cam_from_part` of `model` against the observation.
HypothesisMatch TestHypothesis(const MatcherOptions& options,
                               const PreparedObservation& observation,
                               const MatcherModel& model,
                               const Eigen::Isometry3d& cam_from_part,
                               const std::optional<TablePlane>& table_in_cam);

std::ostream& operator<<(std::ostream& os, const HypothesisMatch& match);

}  // namespace palletlab::recog
