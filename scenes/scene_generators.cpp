#include "scenes/scene_generators.h"

#include <charconv>
#include <filesystem>
#include <stdexcept>

#include "scenes/frame_random.h"
#include "scenes/random_pallet.h"
#include "scenes/scene_json.h"
#include "scenes/sweep.h"
#include "scenes/thesis_protocol.h"

namespace palletlab::scenes {

int FrameCount(const DatasetSpec& spec) {
  spec.Check();
  if (spec.generator == "thesis_protocol") return ThesisProtocolFrameCount(spec.thesis_protocol);
  if (spec.generator == "random_pallet") return spec.random_pallet.frames;
  if (spec.generator == "sweep") return static_cast<int>(spec.sweep.Values().size());
  return static_cast<int>(spec.scenes.files.size());
}

GeneratedFrame GenerateFrame(const DatasetSpec& spec, int frame_index) {
  const int count = FrameCount(spec);
  if (frame_index < 0 || frame_index >= count) {
    throw std::invalid_argument("GenerateFrame: frame index " + std::to_string(frame_index) +
                                " out of range [0, " + std::to_string(count) + ") for generator " +
                                spec.generator);
  }
  if (spec.generator == "scenes") {
    const std::filesystem::path file = spec.scenes.files[frame_index];
    GeneratedFrame frame;
    frame.frame_index = frame_index;
    frame.scene = ReadSceneFile(file.is_absolute() ? file : spec.scenes.base_dir / file);
    frame.labels = {{"generator", "scenes"}, {"scene_file", spec.scenes.files[frame_index]}};
    return frame;
  }
  Scene base = spec.base;
  // Each frame its own render noise, derived from (dataset seed, frame index, purpose) as all
  // randomness is (DESIGN §2), so frame k renders the same alone, in a shard or in a full run.
  base.render.seed = FrameStreamKey(spec.seed, frame_index, "render");
  if (spec.generator == "thesis_protocol") {
    return ThesisProtocolFrame(spec.thesis_protocol, base, frame_index);
  }
  if (spec.generator == "random_pallet") {
    return RandomPalletFrame(spec.random_pallet, base, spec.seed, frame_index);
  }
  return SweepFrame(spec.sweep, base, frame_index);
}

std::vector<GeneratedFrame> ExpandDatasetSpec(const DatasetSpec& spec) {
  const int count = FrameCount(spec);
  std::vector<GeneratedFrame> frames;
  frames.reserve(count);
  for (int k = 0; k < count; ++k) frames.push_back(GenerateFrame(spec, k));
  return frames;
}

std::string LabelNumber(double value) {
  char buffer[64];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::ostream& operator<<(std::ostream& os, const GeneratedFrame& frame) {
  os << "GeneratedFrame{" << frame.frame_index << ", " << frame.scene << ", labels {";
  bool first = true;
  for (const auto& [key, value] : frame.labels) {
    os << (first ? "" : ", ") << key << "=" << value;
    first = false;
  }
  return os << "}}";
}

}  // namespace palletlab::scenes
