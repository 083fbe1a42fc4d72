// `palletlab dataset SPEC --out DIR`: generates the dataset of a spec (sim/dataset_generation.h)
// with a progress bar, resumably and in shards, and prints a summary.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>

#include "scenes/dataset_spec.h"
#include "sim/dataset_generation.h"
#include "tools/command.h"
#include "tools/frame_range.h"
#include "tools/number_checks.h"
#include "tools/progress_bar.h"

namespace palletlab::tools {
namespace {

struct DatasetCommandOptions {
  std::string spec;
  std::string out_dir;
  bool resume = false;
  std::string shard = "0/1";
  int threads = 0;
  int samples_per_pixel = 0;
  int adaptive_max_samples_per_pixel = -1;  // < 0: as the spec or scene says
  std::string smooth_shading = "spec";      // spec, on or off
  std::string frames;
  bool no_validate = false;
};

// "i/N" → (i, N).
std::pair<int, int> ParseShard(const std::string& text) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    size_t used = 0;
    const int index = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("");
    const std::string count_text = text.substr(slash + 1);
    const int count = std::stoi(count_text, &used);
    if (used != count_text.size() || count < 1 || index < 0 || index >= count)
      throw std::invalid_argument("");
    return {index, count};
  } catch (const std::exception&) {
    throw std::invalid_argument("--shard '" + text + "': expected i/N with 0 <= i < N");
  }
}

void Run(const DatasetCommandOptions& options) {
  const scenes::DatasetSpec spec = std::filesystem::exists(options.spec)
                                       ? scenes::ReadDatasetSpecFile(options.spec)
                                       : scenes::BuiltInDatasetSpec(options.spec);
  sim::DatasetGenerationOptions generation;
  generation.out_folder = options.out_dir;
  generation.resume = options.resume;
  generation.threads = options.threads;
  generation.samples_per_pixel = options.samples_per_pixel;
  generation.adaptive_max_samples_per_pixel = options.adaptive_max_samples_per_pixel;
  if (options.smooth_shading != "spec") generation.smooth_shading = options.smooth_shading == "on";
  std::tie(generation.shard_index, generation.shard_count) = ParseShard(options.shard);
  if (!options.frames.empty()) generation.frames = ParseFrameRange(options.frames);
  generation.validate_scenes = !options.no_validate;
  generation.Check();
  const std::filesystem::path out(options.out_dir);
  if (!options.resume && std::filesystem::exists(out) &&
      !(std::filesystem::is_directory(out) && std::filesystem::is_empty(out))) {
    throw std::runtime_error(out.string() +
                             " is not empty; pass --resume to continue the dataset there, or "
                             "choose an empty or new folder");
  }

  std::unique_ptr<ProgressBar> bar;
  const sim::DatasetGenerationResult result =
      sim::GenerateDataset(generation, spec, [&](int done, int total) {
        if (!bar) bar = std::make_unique<ProgressBar>("dataset", total, "frames");
        bar->Update(done);
      });
  if (bar) bar->Finish();
  std::cout << fmt::format(
      "palletlab dataset: {} frames written, {} already done, to {} ({} frames in the spec, {} "
      "in this shard and range); {:.1f} s",
      result.frames_written,
      result.frames_skipped,
      std::filesystem::absolute(out).string(),
      result.frames_total,
      result.frames_selected,
      result.seconds);
  if (result.frames_written > 0) {
    // Wall clock per pair (what a long run costs), and the work in one pair (frames overlap).
    std::cout << fmt::format(", {:.2f} s per stereo pair ({:.2f} s of work in each)",
                             result.seconds / result.frames_written,
                             result.render_seconds / result.frames_written);
  }
  std::cout << "\n";
  for (const std::string& redone : result.resume.redone)
    std::cout << "  redone: " << redone << "\n";
}

}  // namespace

Command AddDatasetCommand(CLI::App& parent) {
  auto options = std::make_shared<DatasetCommandOptions>();
  CLI::App* app = parent.add_subcommand(
      "dataset",
      "Render a dataset spec into a BOP-style stereo dataset with complete ground truth");
  app->add_option("spec",
                  options->spec,
                  "A dataset spec file or a built-in spec name (thesis_protocol, "
                  "thesis_protocol_quick, soma_protocol, "
                  "random_pallet, sweep_<axis>, ...)")
      ->required();
  app->add_option(
         "--out", options->out_dir, "Dataset folder (created; must be empty unless --resume)")
      ->required();
  app->add_flag(
      "--resume",
      options->resume,
      "Continue the dataset in --out: keep finished frames, redo missing or corrupt ones");
  app->add_option("--shard", options->shard, "Write only frames k with k % N == i, as i/N")
      ->capture_default_str();
  app->add_option("--threads", options->threads, "Worker threads; 0 = all cores")
      ->check(NonNegative())
      ->capture_default_str();
  app->add_option("--spp",
                  options->samples_per_pixel,
                  "Samples per pixel for every frame; 0 = as the spec says")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  app->add_option(
         "--adaptive-max-spp",
         options->adaptive_max_samples_per_pixel,
         "Adaptive sampling: at most this many samples per pixel where the noise is high "
         "(render.adaptive_max_samples_per_pixel of every frame; < 0 = as the spec says; 0 = off)")
      ->check(CLI::Range(-1, 65536))
      ->capture_default_str();
  app->add_option("--smooth-shading",
                  options->smooth_shading,
                  "render.smooth_shading of every frame (interpolated normals on opaque "
                  "surfaces): on, off, or spec (as the spec says)")
      ->check(CLI::IsMember({"spec", "on", "off"}))
      ->capture_default_str();
  app->add_option("--frames", options->frames, "Only frames a to b − 1, as a:b");
  app->add_flag("--no-validate",
                options->no_validate,
                "Render frames that could not be physically real (intersecting or floating parts, "
                "lights inside solids), which are refused otherwise");
  return {app, [options] { Run(*options); }};
}

}  // namespace palletlab::tools
