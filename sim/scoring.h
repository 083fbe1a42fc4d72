// Scoring a recognition against the truth of a dataset (DESIGN §4.4, §5): reads the BOP results
// of any method, matches them to the ground-truth instances of each frame as BOP does, and
// measures identity with the thesis's definitions (§6.1, the confusion matrix of Table 6-2) and
// pose with rotation / translation error over the symmetries, ADD, ADD-S and BOP 2019's VSD,
// MSSD, MSPD recalls and average recall, stratified by part, stable pose, visible fraction and
// the dataset's sweep axis. Poses of results and truth are in the left camera frame, mm.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "scenes/bop_results.h"
#include "scenes/dataset_reader.h"
#include "sim/pose_errors.h"
#include "sim/vsd.h"

namespace palletlab::sim {

struct ScoringOptions {
  // Instances with visib_fract (left view) below this are not targets (BOP: 0.1). In [0, 1].
  double min_visib_fract = 0.1;
  // Score only the frames that have at least one result; false: every frame of the dataset
  // (a frame without results is "no detection" for each of its targets, thesis §6.1).
  bool only_frames_with_results = false;
  // When not empty, only these frames are scored (the results of other frames are ignored).
  std::vector<int> im_ids;
  PoseErrorOptions pose_errors;
  VsdOptions vsd;
  // Render VSD (two ray-cast distance maps per estimate–instance pair); false leaves VSD out of
  // the average recall.
  bool compute_vsd = true;
  // BOP 2019 thresholds: VSD error thresholds (fractions), MSSD as fractions of the diameter,
  // MSPD in pixels at 640 px image width (scaled by width / 640).
  std::vector<double> vsd_thresholds = {0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50};
  std::vector<double> mssd_thresholds = {
      0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50};
  std::vector<double> mspd_thresholds_px = {5, 10, 15, 20, 25, 30, 35, 40, 45, 50};
  // MSSD recall at absolute thresholds, mm (pick-and-place tolerances).
  std::vector<double> mssd_thresholds_mm = {2, 4, 6, 8, 10, 12, 14, 16, 18, 20};
  // Lower edges of the visible-fraction strata; the last bin ends at 1 inclusive.
  std::vector<double> visib_bin_edges = {0.0, 0.1, 0.3, 0.5, 0.7, 0.9};

  void Check() const;  // throws std::invalid_argument naming the field
};

// Errors of the estimate matched to a target by identity (thesis §6.1 matching).
struct PoseScore {
  int estimate = -1;            // index into the results
  double rotation_deg = 0.0;    // minimised over the symmetries
  double translation_mm = 0.0;  // for the same symmetry
  double add_mm = 0.0;
  double adds_mm = 0.0;
  double mssd_mm = 0.0;
  double mspd_px = 0.0;
  std::vector<double> vsd;  // per VsdOptions::taus; empty without VSD
};

// One ground-truth instance that is a target (visib_fract >= min_visib_fract).
struct TargetScore {
  int im_id = 0;
  int scene_id = 0;
  int gt_index = 0;
  int obj_id = 0;
  double visib_fract = 0.0;  // left view
  int stable_pose = -1;      // scene_gt_world.json
  double yaw_deg = 0.0;
  bool correct = false;           // thesis §6.1
  bool no_detection = false;      // thesis §6.1
  int incorrect_charged = 0;      // wrong-part estimates charged to this target
  std::optional<PoseScore> pose;  // when correct
  // BOP recall hits, one per threshold (VSD: taus × thresholds, tau-major).
  std::vector<bool> vsd_hits;
  std::vector<bool> mssd_hits;
  std::vector<bool> mspd_hits;
  std::vector<bool> mssd_mm_hits;
};

// How an estimate fared.
// ignored: matched a non-target; duplicate: another estimate of a part already matched.
enum class EstimateStatus { kCorrect, kIncorrect, kIgnored, kDuplicate };

struct FrameScore {
  int im_id = 0;
  int scene_id = 0;
  double time_s = -1.0;                         // the results' time of the image; −1 when unknown
  std::vector<int> estimates;                   // indices into the results
  std::vector<EstimateStatus> estimate_status;  // parallel to `estimates`
  int targets = 0;
  int correct = 0;
  int incorrect = 0;
  int no_detection = 0;
  double average_recall = 0.0;        // mean AR of its targets (1 without targets)
  std::optional<double> sweep_value;  // the frame's value on the sweep axis
};

// Recalls and identity counts over a set of targets.
struct RecallSummary {
  int targets = 0;
  int correct = 0;
  int incorrect = 0;  // wrong-part estimates charged to these targets
  int no_detection = 0;
  std::vector<double> vsd_recall;   // per threshold, averaged over taus
  std::vector<double> mssd_recall;  // per threshold
  std::vector<double> mspd_recall;  // per threshold
  std::vector<double> mssd_mm_recall;
  double ar_vsd = 0.0;  // NaN without VSD
  double ar_mssd = 0.0;
  double ar_mspd = 0.0;
  double ar = 0.0;  // mean of the three (two without VSD)
  // Medians over the correct targets (NaN when none).
  double median_rotation_deg = 0.0;
  double median_translation_mm = 0.0;
};

// Thesis Table 6-2: in an image of part i (row), how often part j (column) was detected.
// Row 0 collects wrong estimates in images without any target.
struct ConfusionMatrix {
  std::vector<int> obj_ids;                  // rows and columns, increasing
  std::map<std::pair<int, int>, int> count;  // (true obj_id, detected obj_id)
  std::map<int, int> no_detection;           // per true obj_id
  std::map<int, int> entries;                // correct + incorrect + no detection per row
};

struct Stratum {
  std::string axis;   // "part", "stable_pose", "visib_fract" or the sweep axis
  std::string label;  // e.g. "l_bracket", "l_bracket #1", "[0.3, 0.5)", "0.25"
  RecallSummary summary;
};

struct ScoreReport {
  ScoringOptions options;
  std::map<int, std::string> part_names;  // obj_id → name
  std::string sweep_axis;                 // empty unless the dataset is a sweep
  int results_total = 0;
  std::vector<TargetScore> targets;
  std::vector<FrameScore> frames;  // increasing im_id
  ConfusionMatrix confusion;
  RecallSummary overall;
  std::vector<Stratum> strata;
  double seconds = 0.0;  // time the scoring took
};

// Scores `results` against the dataset in `dataset_folder`. Throws std::runtime_error for a
// result naming a frame, scene or object the dataset lacks (with the result's line number,
// counting the CSV header as line 1) and for unreadable dataset files.
ScoreReport ScoreResults(const ScoringOptions& options,
                         const std::filesystem::path& dataset_folder,
                         const std::vector<scenes::BopResult>& results);

// The ground truth as results: one estimate per instance of the left view (score 1, time −1),
// for tests and demos of the scorer without a recogniser.
std::vector<scenes::BopResult> ResultsFromTruth(const scenes::DatasetReader& dataset);

// Recalls and counts over `targets` (a subset of a report's targets).
RecallSummary Summarise(const ScoringOptions& options,
                        const std::vector<const TargetScore*>& targets);

std::ostream& operator<<(std::ostream& os, EstimateStatus status);
std::ostream& operator<<(std::ostream& os, const PoseScore& score);
std::ostream& operator<<(std::ostream& os, const TargetScore& score);
std::ostream& operator<<(std::ostream& os, const FrameScore& score);
std::ostream& operator<<(std::ostream& os, const RecallSummary& summary);
std::ostream& operator<<(std::ostream& os, const ScoringOptions& options);

}  // namespace palletlab::sim
