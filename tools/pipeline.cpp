// The generate and render steps of `palletlab run`, moved here so `palletlab experiment` can
// build its dataset the same way.
#include "tools/pipeline.h"

#include <fmt/format.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "cad/file_io.h"
#include "scenes/dataset_spec.h"
#include "scenes/scene_generators.h"
#include "scenes/scene_geometry.h"
#include "scenes/scene_json.h"
#include "scenes/scene_validation.h"
#include "sim/dataset_generation.h"
#include "tools/frame_range.h"
#include "tools/progress_bar.h"

namespace palletlab::tools {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Expands the spec and validates every frame.
std::vector<scenes::GeneratedFrame> GenerateScenes(const GenerateRenderOptions& options,
                                                   const scenes::DatasetSpec& spec) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<scenes::GeneratedFrame> frames = scenes::ExpandDatasetSpec(spec);
  scenes::PartResolver resolver({});
  std::vector<scenes::ResolvedScene> resolved;
  resolved.reserve(frames.size());
  for (const scenes::GeneratedFrame& frame : frames) {
    resolved.push_back(
        scenes::ResolveScene(resolver, frame.scene, scenes::FrameName(spec, frame.frame_index)));
  }
  std::vector<scenes::NamedScene> named;
  for (size_t i = 0; i < frames.size(); ++i) {
    named.push_back(
        {scenes::FrameName(spec, frames[i].frame_index), &frames[i].scene, &resolved[i]});
  }
  scenes::ValidateScenes({}, named, "nothing was rendered");
  std::cout << fmt::format("  generate   {} frames of {} ({}), all valid ({:.1f} s)\n",
                           frames.size(),
                           options.spec,
                           spec.generator,
                           SecondsSince(start));
  return frames;
}

// Writes every frame's scene file into scenes/: after the render, whose dataset writer refuses a
// dataset/ made from another spec, so that such a refusal leaves the old scene files alone.
void WriteScenes(const std::vector<scenes::GeneratedFrame>& frames,
                 const std::filesystem::path& out) {
  std::filesystem::create_directories(out / "scenes");
  for (const scenes::GeneratedFrame& frame : frames) {
    cad::WriteFileAtomically(out / "scenes" / fmt::format("{:06}.json", frame.frame_index),
                             scenes::SceneToJson(frame.scene));
  }
  std::cout << fmt::format("  scenes     {} scene files in scenes/\n", frames.size());
}

void Render(const GenerateRenderOptions& options,
            const scenes::DatasetSpec& spec,
            const std::filesystem::path& dataset) {
  sim::DatasetGenerationOptions generation;
  generation.out_folder = dataset.string();
  generation.resume = true;  // a second run reuses the frames a first one finished
  if (!options.frames.empty()) generation.frames = ParseFrameRange(options.frames);
  generation.samples_per_pixel = options.samples_per_pixel;
  generation.validate_scenes = false;  // GenerateScenes has validated every frame
  std::unique_ptr<ProgressBar> bar;
  const sim::DatasetGenerationResult result =
      sim::GenerateDataset(generation, spec, [&](int done, int total) {
        if (!bar) bar = std::make_unique<ProgressBar>("rendering", total, "pairs");
        bar->Update(done);
      });
  if (bar) bar->Finish();
  std::cout << fmt::format(
      "  render     {} stereo pairs at {} spp into dataset/ (BOP layout: images, depth, masks, "
      "poses, visible features), {} rendered now, {} already there{}\n",
      result.frames_written + result.frames_skipped,
      options.samples_per_pixel,
      result.frames_written,
      result.frames_skipped,
      result.frames_written > 0
          ? fmt::format(", {:.1f} s per pair", result.seconds / result.frames_written)
          : std::string());
}

}  // namespace

std::filesystem::path GenerateAndRender(const GenerateRenderOptions& options) {
  if (options.samples_per_pixel < 1)
    throw std::invalid_argument("GenerateRenderOptions.samples_per_pixel must be >= 1");
  const std::filesystem::path out(options.out_dir);
  // The spec first, so a bad spec fails before anything is rendered.
  const scenes::DatasetSpec spec = std::filesystem::exists(options.spec)
                                       ? scenes::ReadDatasetSpecFile(options.spec)
                                       : scenes::BuiltInDatasetSpec(options.spec);
  const std::vector<scenes::GeneratedFrame> frames = GenerateScenes(options, spec);
  std::filesystem::path dataset = out / "dataset";
  Render(options, spec, dataset);
  WriteScenes(frames, out);
  return dataset;
}

}  // namespace palletlab::tools
