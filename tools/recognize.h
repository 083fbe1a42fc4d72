// `palletlab recognize` as a function, for `palletlab run` and experiments: the whole recogniser
// (or the matcher alone on ground-truth observations) over a dataset, writing BOP results.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "recog/matcher_options.h"
#include "recog/observed_wireframe.h"

namespace palletlab::tools {

struct RecognizeCommandOptions {
  std::string dataset_dir;
  std::string models_dir;  // empty: the dataset's models/
  std::string out_csv;
  std::string details_json;  // empty: next to --out with .json
  std::string observations = "stereo";
  std::string calibration;  // empty: the dataset's calibration.yml
  double noise_mm = 0.0;
  std::uint64_t seed = 1;
  double min_visible_fraction = 0.5;
  bool truth_silhouettes = true;  // truth: recog::TruthSilhouettes (the cylinders' limb lines)
  std::string frames;             // "a:b", empty = all
  bool s4 = true;
  bool s5 = false;
  bool single_limb = true;      // MatcherOptions::single_limb_hypotheses
  bool guided_ellipses = true;  // stereo: recog::GuidedEllipseOptions::enabled
  bool second_best = false;
  bool no_table = false;
  bool thesis_only = false;
  int threads = 1;
  bool debug = false;
  // Matcher settings swept by `palletlab experiment` (thesis §6.4–6.6). scale_mm is r (Table
  // 5-1); like the thesis's r it scales the other distances too: the symmetry translation
  // threshold is r and the vertex pair distance r / 2 (0 with thesis_only).
  double scale_mm = 4.0;
  double reject_threshold = 0.01;  // δ1 (MatcherOptions::min_support_fraction)
  // MatcherOptions::min_visible_coverage (0 switches the check off; 0 with thesis_only).
  double min_visible_coverage = recog::MatcherOptions{}.min_visible_coverage;
  // MatcherOptions::final_table_below_factor (0 with thesis_only).
  double final_table_below_r = recog::MatcherOptions{}.final_table_below_factor;
  // MatcherOptions::max_float_r (0 with thesis_only).
  double max_float_r = recog::MatcherOptions{}.max_float_r;
  // MatcherOptions::max_passes (1 with thesis_only).
  int max_passes = recog::MatcherOptions{}.max_passes;
  // MatcherOptions::rest_checks_in_refinement (false with thesis_only).
  bool rest_checks_in_refinement = recog::MatcherOptions{}.rest_checks_in_refinement;
  bool no_symmetries = false;  // MatcherOptions::use_symmetries = false (§6.4)
  bool quiet = false;          // no progress bar and no summary on stdout
};

// The observation of one frame, made once so that several matcher settings can share it.
struct FrameObservation {
  int im_id = 0;
  recog::ObservedWireframe wireframe;
  double primitives_s = 0.0;  // stereo: the 2-D stage on both images
  double stereo_s = 0.0;      // stereo: the reconstruction of the wireframe
};

struct RecognizeSummary {
  int images = 0;
  int detections = 0;
  // Thesis §6.1 counts over the images with ground truth: images where a right part was
  // accepted, accepted hypotheses of a wrong part (any number per image), images where nothing
  // was accepted.
  int correct = 0;
  int incorrect = 0;
  int no_detection = 0;
  double median_rotation_deg = 0.0;
  double median_translation_mm = 0.0;
  double mean_time_s = 0.0;  // per pair, everything the source and the matcher did
  double max_time_s = 0.0;
  // Per pair, in frame order: the 2-D stage (both images), stereo and matching seconds.
  std::vector<double> primitives_s;
  std::vector<double> stereo_s;
  std::vector<double> matching_s;
};

// The observations of the selected frames (options.observations, .frames and the truth options),
// in frame order.
std::vector<FrameObservation> ObserveDataset(const RecognizeCommandOptions& options);

// Recognises every selected frame, writes options.out_csv (BOP results) and the details JSON,
// prints a summary to stdout. With `observations` (from ObserveDataset with the same options)
// the frames are not observed again. Throws std::runtime_error / std::invalid_argument on bad
// input, or when `observations` do not match the selected frames.
RecognizeSummary RecognizeDataset(const RecognizeCommandOptions& options,
                                  const std::vector<FrameObservation>* observations = nullptr);

}  // namespace palletlab::tools
