// `palletlab score` as a function, for `palletlab run` and experiments: BOP results scored
// against a dataset's truth, with summary.json and the HTML report written.
#pragma once

#include <cstdint>
#include <string>

#include "sim/scoring.h"

namespace palletlab::tools {

struct ScoreCommandOptions {
  std::string dataset;
  std::string results;
  std::string out_dir;
  int gallery_frames = 24;
  bool no_vsd = false;
  double min_visib_fract = 0.1;
  std::string frames;  // "a:b": only frames a to b − 1; empty = every frame
  double perturb_mm = 0.0;
  double perturb_deg = 0.0;
  double perturb_wrong = 0.0;
  double perturb_drop = 0.0;
  std::uint64_t perturb_seed = 1;
};

// Scores options.results (a CSV, or "truth") against options.dataset, writes summary.json,
// report.html and results.csv into options.out_dir, prints the headline figures, and returns the
// report. Throws std::runtime_error / std::invalid_argument on bad input.
sim::ScoreReport ScoreDataset(const ScoreCommandOptions& options);

}  // namespace palletlab::tools
