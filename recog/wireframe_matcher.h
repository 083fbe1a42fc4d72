// The wireframe matcher (thesis chapter 5, Fig. 5-3): hypothesis generation (start features,
// feature pairs, symmetry removal), testing of every hypothesis in parallel (TBB, results
// independent of the thread count), removal of bad and conflicting hypotheses with the table
// information, three rounds of refinement from all matched point pairs each followed by removal,
// the rigidity check, and optionally the second-best reject of §7.6.4. Not in the thesis: the
// visible-feature coverage check (negative evidence, recog/visible_coverage.h) with every
// removal, and hypotheses of solids of revolution from their silhouette lines.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "cad/part.h"
#include "cad/stable_poses.h"
#include "recog/hypothesis_generation.h"
#include "recog/hypothesis_testing.h"
#include "recog/matcher_model.h"
#include "recog/matcher_options.h"
#include "recog/observed_wireframe.h"

namespace palletlab::recog {

// An accepted hypothesis.
struct MatchedPart {
  int model = 0;  // index into the matcher's models
  int obj_id = 0;
  std::string name;
  Eigen::Isometry3d cam_from_part = Eigen::Isometry3d::Identity();  // left camera frame, mm
  double score = 0.0;                // support / model length, in [0, 1]
  double support_mm = 0.0;           // matched feature length
  bool rotation_unresolved = false;  // from a single circle; the rotation about its axis is free
  // Put on the table in stable pose `stable_pose` (MatcherOptions::table_snap); -1 when not.
  int stable_pose = -1;
};

struct MatcherStats {
  GenerationStats generation;  // summed over the passes
  int passes = 0;
  int hypotheses = 0;            // after symmetry removal
  int tests = 0;                 // TestHypothesis calls, all rounds (not the re-tests skipped
                                 // for poses a refinement round left unchanged)
  int rejected_support = 0;      // below δ1 (eq. 82)
  int rejected_table = 0;        // outside the table limits (eq. 85–86)
  int rejected_conflict = 0;     // shared evidence (eq. 83–84)
  int rejected_refinement = 0;   // too few point pairs to refine (§5.8)
  int rejected_rigidity = 0;     // two parts in one space (§5.7.2)
  int rejected_second_best = 0;  // §7.6.4
  int rejected_coverage = 0;     // too little of the predicted visible model observed
  int rejected_silhouette = 0;   // seen by silhouette lines alone, too little of them observed
  int rejected_ambiguous = 0;    // MatcherOptions::reject_ambiguous
  int rejected_sunk = 0;         // MatcherOptions::final_table_below_factor
  int rejected_floating = 0;     // MatcherOptions::max_silhouette_only_float_r
  // Single-limb hypotheses slid together with another on the same axis line (one kept).
  int merged_single_limb = 0;
  int accepted = 0;
  int rested_on_table = 0;  // of the accepted, put on the table (MatcherOptions::table_snap)
  double generation_s = 0.0;
  double testing_s = 0.0;     // first test of every hypothesis
  double refinement_s = 0.0;  // refinement rounds with their re-tests
  double removal_s = 0.0;     // removal steps, rigidity and second-best check
  double total_s = 0.0;
};

struct MatcherResult {
  std::vector<MatchedPart> parts;  // highest support first
  MatcherStats stats;
};

// The recognition models of `parts` (obj_id and name from the part).
std::vector<MatcherModel> PrepareModels(const std::vector<cad::Part>& parts);

class WireframeMatcher {
 public:
  // Throws std::invalid_argument for bad options (naming the field).
  WireframeMatcher(const MatcherOptions& options, std::vector<MatcherModel> models);

  // Matches the observation (left camera frame, mm) against every model. `table_in_cam`, when
  // given, enables the table limits and score (§5.7.2). `viewpoint_in_cam` is where silhouette
  // lines of the models' cylinders are predicted from (PreparedObservation::viewpoint_mm): for
  // stereo the middle of the baseline, by default the left camera.
  MatcherResult Match(const ObservedWireframe& observed,
                      const std::optional<TablePlane>& table_in_cam = std::nullopt,
                      const Eigen::Vector3d& viewpoint_in_cam = Eigen::Vector3d::Zero()) const;

  const MatcherOptions& Options() const { return options_; }
  const std::vector<MatcherModel>& Models() const { return models_; }

 private:
  MatcherOptions options_;
  std::vector<MatcherModel> models_;
  // Of each model's mesh (cad::ComputeStablePoses), part frame; empty without a usable mesh.
  std::vector<std::vector<cad::StablePose>> stable_poses_;
};

// The table plane in the left camera frame from BOP's world → camera transform, the table being
// the world plane z = 0 with z up (DESIGN §2).
TablePlane TableInCamera(const Eigen::Isometry3d& cam_from_world);

std::ostream& operator<<(std::ostream& os, const MatchedPart& part);
std::ostream& operator<<(std::ostream& os, const MatcherStats& stats);

}  // namespace palletlab::recog
