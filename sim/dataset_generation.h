// Dataset generation (DESIGN §1, §3.2, §4): expands a dataset spec frame by frame, renders both
// cameras of every frame, computes its ground truth (masks, depth, poses, visibility, visible
// features) and writes it with scenes::DatasetWriter, resumably and in shards. The bytes written
// depend only on the spec and the options that shape frames (spp), never on the thread count,
// the shard split or an interruption.
#pragma once

#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "scenes/dataset_layout.h"
#include "scenes/dataset_spec.h"
#include "scenes/dataset_writer.h"
#include "scenes/scene_geometry.h"
#include "sim/feature_visibility.h"
#include "sim/generator_version.h"
#include "sim/ground_truth.h"
#include "sim/renderer.h"

namespace palletlab::sim {

struct DatasetGenerationOptions {
  std::string out_folder;  // the dataset folder; created when missing
  // Worker threads (TBB); 0 = all cores. The output does not depend on it.
  int threads = 0;
  // This run writes the frames k with k % shard_count == shard_index. 0 <= index < count.
  int shard_index = 0;
  int shard_count = 1;
  // When false, a folder that already holds files is refused (std::runtime_error); when true, a
  // dataset there is resumed (frames already finished are skipped).
  bool resume = false;
  // Only frames in [first, end) (clipped to the spec's frames); nothing = every frame.
  std::optional<std::pair<int, int>> frames;
  // Samples per pixel for every frame, overriding the spec's; 0 = as the spec says.
  int samples_per_pixel = 0;
  // Adaptive sampling's cap (scenes::RenderSettings::adaptive_max_samples_per_pixel) for every
  // frame, overriding the spec's; < 0 = as the spec says, 0 = off.
  int adaptive_max_samples_per_pixel = -1;
  // Smooth shading (scenes::RenderSettings::smooth_shading) for every frame, overriding the
  // spec's; nothing = as the spec says.
  std::optional<bool> smooth_shading;
  // Every selected frame (this shard's frames of `frames`) must be physically possible
  // (scenes::FindSceneProblems): otherwise nothing is written and the error lists each problem
  // by frame and field. Off only to render an impossible scene on purpose.
  bool validate_scenes = true;
  // DatasetInfo::generator_version: a resume refuses a dataset of another.
  std::string generator_version = GeneratorVersion();
  scenes::DatasetWriterOptions writer;
  GroundTruthOptions ground_truth;
  FeatureVisibilityOptions features;
  RendererOptions renderer;

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

struct DatasetGenerationResult {
  int frames_total = 0;         // frames of the spec
  int frames_selected = 0;      // of those, frames of this shard and subset
  int frames_written = 0;       // rendered and written by this run
  int frames_skipped = 0;       // already finished in the folder
  double seconds = 0.0;         // wall-clock time of the whole run
  double render_seconds = 0.0;  // summed over written frames: render + ground truth + writing
  scenes::DatasetResumeReport resume;
};

// Everything of one frame: render both cameras of `scene` (resolved as `resolved`, BOP object
// ids `obj_ids` per part) and compute the ground truth; im_id = `im_id`.
scenes::FrameTruth RenderFrameTruth(int im_id,
                                    const scenes::Scene& scene,
                                    const scenes::ResolvedScene& resolved,
                                    const GroundTruthOptions& ground_truth = {},
                                    const FeatureVisibilityOptions& features = {},
                                    const RendererOptions& renderer = {});

// Generates (or resumes) the dataset of `spec` into options.out_folder: dataset.json, models/
// (the parts the spec's frames use), calibration.yml (the rig of frame 0), every selected frame
// not yet finished, then the folder-level JSON files (DatasetWriter::Finish). `progress` is
// called (from one thread at a time) with the frames done so far and the frames to do; never
// when there is nothing to do.
DatasetGenerationResult GenerateDataset(
    const DatasetGenerationOptions& options,
    const scenes::DatasetSpec& spec,
    const std::function<void(int done, int total)>& progress = {});

std::ostream& operator<<(std::ostream& os, const DatasetGenerationOptions& options);
std::ostream& operator<<(std::ostream& os, const DatasetGenerationResult& result);

}  // namespace palletlab::sim
