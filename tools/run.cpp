// `palletlab run`: the main job on a built-in default. It runs as much of the loop of DESIGN §1
// (generate → render → recognise → score → report) as the project has built, writes everything
// under one folder, and says plainly which stages are not built yet.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "cad/part_catalogue.h"
#include "recog/primitives.h"
#include "scenes/dataset_layout.h"
#include "scenes/dataset_spec.h"
#include "scenes/material.h"
#include "scenes/model_files.h"
#include "scenes/scene_generators.h"
#include "scenes/scene_geometry.h"
#include "scenes/scene_json.h"
#include "scenes/scene_validation.h"
#include "sim/dataset_generation.h"
#include "tools/command.h"
#include "tools/progress_bar.h"

namespace palletlab::tools {
namespace {

struct RunOptions {
  std::string out_dir = "palletlab-out";
  std::string spec = "thesis_protocol";
  int render_frames = 2;
  int samples_per_pixel = 16;
};

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void WriteImage(const std::filesystem::path& file, const cv::Mat& image) {
  std::filesystem::create_directories(file.parent_path());
  if (!cv::imwrite(file.string(), image))
    throw std::runtime_error(file.string() + ": cannot write");
}

struct PrimitivesSummary {
  int lines = 0;
  int ellipses = 0;
  double seconds = 0.0;
};

void Run(const RunOptions& options) {
  const std::filesystem::path out(options.out_dir);
  std::filesystem::create_directories(out);
  std::cout << "palletlab run: everything goes to " << std::filesystem::absolute(out).string()
            << "\n";

  // The dataset spec first, so a bad spec fails before anything is written.
  // (Generate, below, expands it and validates every frame.)
  auto start = std::chrono::steady_clock::now();
  scenes::DatasetSpec spec = std::filesystem::exists(options.spec)
                                 ? scenes::ReadDatasetSpecFile(options.spec)
                                 : scenes::BuiltInDatasetSpec(options.spec);
  spec.base.render.samples_per_pixel = options.samples_per_pixel;

  // Models: the catalogue as a BOP models folder.
  auto models_start = std::chrono::steady_clock::now();
  const std::vector<cad::Part> catalogue = cad::BuildCatalogue({});
  scenes::WriteModelFiles(catalogue, out / "models");
  std::cout << fmt::format("  models     {} parts written to models/ ({:.1f} s)\n",
                           catalogue.size(),
                           SecondsSince(models_start));

  // Generate: every frame of the spec, validated, written as a scene file.
  const std::vector<scenes::GeneratedFrame> frames = scenes::ExpandDatasetSpec(spec);
  scenes::PartResolver resolver({});
  std::filesystem::create_directories(out / "scenes");
  int problems = 0;
  for (const scenes::GeneratedFrame& frame : frames) {
    scenes::Scene scene = frame.scene;
    scene.render.samples_per_pixel = options.samples_per_pixel;
    problems += static_cast<int>(
        scenes::FindSceneProblems({}, scene, scenes::ResolveScene(resolver, scene)).size());
    std::ofstream(out / "scenes" / fmt::format("{:06}.json", frame.frame_index))
        << scenes::SceneToJson(scene);
  }
  if (problems > 0)
    throw std::runtime_error(fmt::format("{} problems in the generated scenes", problems));
  std::cout << fmt::format(
      "  generate   {} frames of {} ({}), all valid, scene files in scenes/ ({:.1f} s)\n",
      frames.size(),
      options.spec,
      spec.generator,
      SecondsSince(start));

  // Render the first frames into a BOP dataset with full ground truth (sim/dataset_generation),
  // then run the 2-D primitives of the recogniser on their images.
  const int count = std::min<int>(options.render_frames, static_cast<int>(frames.size()));
  if (count > 0) {
    sim::DatasetGenerationOptions generation;
    generation.out_folder = (out / "dataset").string();
    generation.resume = true;  // a second run reuses the frames a first one finished
    generation.frames = std::pair{0, count};
    generation.samples_per_pixel = options.samples_per_pixel;
    ProgressBar bar("rendering", count, "pairs");
    const sim::DatasetGenerationResult result =
        sim::GenerateDataset(generation, spec, [&](int done, int /*total*/) { bar.Update(done); });
    bar.Finish();
    std::cout << fmt::format(
        "  render     {} stereo pairs at {} spp into dataset/ (BOP layout: images, depth, masks, "
        "poses, visible features), {} rendered now, {} already there, {:.1f} s per pair\n",
        count,
        options.samples_per_pixel,
        result.frames_written,
        result.frames_skipped,
        result.frames_written > 0 ? result.seconds / result.frames_written : 0.0);

    PrimitivesSummary primitives_total;
    for (int i = 0; i < count; ++i) {
      const std::string stem = fmt::format("{:06}", frames[i].frame_index);
      const int im_id = frames[i].frame_index;
      const std::filesystem::path scene_folder =
          out / "dataset" /
          scenes::SceneFolder(scenes::SceneIdOfFrame(im_id, scenes::kDefaultFramesPerScene));
      cv::Mat images[2];
      for (const int side : {0, 1}) {
        const std::string name = side == 0 ? "left" : "right";
        const scenes::Side view = side == 0 ? scenes::Side::kLeft : scenes::Side::kRight;
        images[side] = cv::imread((scene_folder / scenes::GrayFile(view, im_id)).string(),
                                  cv::IMREAD_GRAYSCALE);
        if (images[side].empty())
          throw std::runtime_error("cannot read the rendered " + name + " image of frame " + stem);
        const recog::ImagePrimitives found = recog::DetectPrimitives({}, images[side]);
        primitives_total.lines += static_cast<int>(found.lines.segments.size());
        primitives_total.ellipses += static_cast<int>(found.ellipses.size());
        primitives_total.seconds += found.times.TotalSeconds();
        WriteImage(out / "primitives" / (stem + "_" + name + ".png"),
                   recog::DrawPrimitives(images[side], found));
      }
      cv::Mat pair;
      cv::hconcat(images[0], images[1], pair);
      WriteImage(out / "preview" / (stem + "_pair.png"), pair);
    }
    std::cout << fmt::format(
        "  primitives {} lines and {} ellipses in {} images, {:.1f} ms per image, overlays in "
        "primitives/, stereo pairs side by side in preview/\n",
        primitives_total.lines,
        primitives_total.ellipses,
        2 * count,
        1000.0 * primitives_total.seconds / (2 * count));
  }
  std::cout << "  not built yet: stereo, matching and recognition (recog issues), scoring and the "
               "report (scoring issue)\n";
}

}  // namespace

Command AddRunCommand(CLI::App& parent) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* app = parent.add_subcommand(
      "run",
      "The main job: generate the built-in default dataset, render, recognise, score, report");
  app->add_option("--out", options->out_dir, "Output folder (created if missing)")
      ->capture_default_str();
  app->add_option("--spec", options->spec, "Dataset spec: a built-in name or a spec file")
      ->capture_default_str();
  app->add_option(
         "--render-frames", options->render_frames, "Frames of the spec to render as stereo pairs")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app->add_option("--spp", options->samples_per_pixel, "Samples per pixel of the renderer")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  return {app, [options] { Run(*options); }};
}

}  // namespace palletlab::tools
