// `palletlab recognize` as a function, for `palletlab run` and experiments: the whole recogniser
// (or the matcher alone on ground-truth observations) over a dataset, writing BOP results.
#pragma once

#include <cstdint>
#include <string>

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
  std::string frames;  // "a:b", empty = all
  bool s5 = false;
  bool second_best = false;
  bool no_table = false;
  bool thesis_only = false;
  int threads = 1;
  bool debug = false;
};

struct RecognizeSummary {
  int images = 0;
  int detections = 0;
  // Thesis §6.1 counts over the images with ground truth.
  int correct = 0;
  int incorrect = 0;
  int no_detection = 0;
  double median_rotation_deg = 0.0;
  double median_translation_mm = 0.0;
  double mean_time_s = 0.0;  // per pair, everything the source and the matcher did
  double max_time_s = 0.0;
};

// Recognises every selected frame, writes options.out_csv (BOP results) and the details JSON,
// prints a summary to stdout. Throws std::runtime_error / std::invalid_argument on bad input.
RecognizeSummary RecognizeDataset(const RecognizeCommandOptions& options);

}  // namespace palletlab::tools
