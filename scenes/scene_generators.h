// Expanding a dataset spec (scenes/dataset_spec.h) into one scene per frame (DESIGN §3.1): the
// thesis protocol (thesis §6.2), random pallets, one-axis sweeps and explicit scene lists. Every
// random choice of frame k comes from streams keyed by (spec seed, k, purpose)
// (scenes/frame_random.h), so GenerateFrame(spec, k) alone equals ExpandDatasetSpec(spec)[k].
#pragma once

#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "scenes/dataset_spec.h"
#include "scenes/scene.h"

namespace palletlab::scenes {

struct GeneratedFrame {
  int frame_index = 0;
  Scene scene;
  // Stratification labels for the scorer: always "generator"; thesis_protocol: "part",
  // "stable_pose", "pose_probability", "yaw_deg"; random_pallet: "layout", "part_count",
  // "requested_part_count", "parts", "touching_pairs"; sweep: "sweep_axis", "sweep_value",
  // "part" (the target part), and for occlusion "occluder_offset_mm"; scenes: "scene_file".
  std::map<std::string, std::string> labels;
};

// Number of frames `spec` expands to. Runs spec.Check().
int FrameCount(const DatasetSpec& spec);

// Frame `frame_index` (in [0, FrameCount(spec))) of `spec`. The frame's scene is spec.base with
// the generator's changes, its render seed spec.seed (except for explicit scene files, which are
// used as they are). Throws std::invalid_argument for an index out of range, std::runtime_error
// for a scene file that cannot be read.
GeneratedFrame GenerateFrame(const DatasetSpec& spec, int frame_index);

// All frames, in order.
std::vector<GeneratedFrame> ExpandDatasetSpec(const DatasetSpec& spec);

// A number as a label: the shortest text that reads back as the same double ("45", "0.1").
std::string LabelNumber(double value);

std::ostream& operator<<(std::ostream& os, const GeneratedFrame& frame);

}  // namespace palletlab::scenes
