// `palletlab run`: the main job, the whole loop of DESIGN §1 in one command — generate and
// validate the scenes of a dataset spec, render them into a BOP dataset with full ground truth,
// recognise the parts (2-D stage, stereo, wireframe matcher), score the results against the
// truth and write the report. Everything goes under one folder; rendering resumes, so a second
// run (or one after an interruption) redoes only what is missing. `--dataset` skips generation
// and recognises an existing dataset instead.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "cad/file_io.h"
#include "recog/primitives.h"
#include "scenes/dataset_layout.h"
#include "scenes/dataset_reader.h"
#include "scenes/dataset_spec.h"
#include "scenes/scene_generators.h"
#include "scenes/scene_geometry.h"
#include "scenes/scene_json.h"
#include "scenes/scene_validation.h"
#include "sim/dataset_generation.h"
#include "tools/command.h"
#include "tools/frame_range.h"
#include "tools/progress_bar.h"
#include "tools/recognize.h"
#include "tools/score.h"

namespace palletlab::tools {
namespace {

struct RunOptions {
  std::string out_dir = "palletlab-out";
  std::string spec = "thesis_protocol_quick";
  std::string dataset;  // an existing dataset instead of --spec
  std::string frames;   // "a:b"; empty = every frame
  int samples_per_pixel = 16;
  std::string observations = "stereo";
  int overlay_frames = 2;  // frames whose 2-D primitives are drawn into primitives/
};

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void WriteImage(const std::filesystem::path& file, const cv::Mat& image) {
  std::filesystem::create_directories(file.parent_path());
  if (!cv::imwrite(file.string(), image))
    throw std::runtime_error(file.string() + ": cannot write");
}

// Expands the spec, validates every frame and writes its scene file into scenes/.
std::vector<scenes::GeneratedFrame> GenerateScenes(const RunOptions& options,
                                                   const scenes::DatasetSpec& spec,
                                                   const std::filesystem::path& out) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<scenes::GeneratedFrame> frames = scenes::ExpandDatasetSpec(spec);
  scenes::PartResolver resolver({});
  std::filesystem::create_directories(out / "scenes");
  int problems = 0;
  for (const scenes::GeneratedFrame& frame : frames) {
    problems += static_cast<int>(
        scenes::FindSceneProblems({}, frame.scene, scenes::ResolveScene(resolver, frame.scene))
            .size());
    cad::WriteFileAtomically(out / "scenes" / fmt::format("{:06}.json", frame.frame_index),
                             scenes::SceneToJson(frame.scene));
  }
  if (problems > 0)
    throw std::runtime_error(fmt::format("{} problems in the generated scenes", problems));
  std::cout << fmt::format(
      "  generate   {} frames of {} ({}), all valid, scene files in scenes/ ({:.1f} s)\n",
      frames.size(),
      options.spec,
      spec.generator,
      SecondsSince(start));
  return frames;
}

void Render(const RunOptions& options,
            const scenes::DatasetSpec& spec,
            const std::filesystem::path& dataset) {
  sim::DatasetGenerationOptions generation;
  generation.out_folder = dataset.string();
  generation.resume = true;  // a second run reuses the frames a first one finished
  if (!options.frames.empty()) generation.frames = ParseFrameRange(options.frames);
  generation.samples_per_pixel = options.samples_per_pixel;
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

// The 2-D primitives of the first frames drawn over their images, and the pairs side by side,
// for a quick look without the report.
void DrawOverlays(const RunOptions& options,
                  const scenes::DatasetReader& reader,
                  const std::vector<int>& frame_ids,
                  const std::filesystem::path& out) {
  const recog::PrimitiveOptions primitives =
      recog::RenderedImagePrimitiveOptions(recog::EdgeMethod::kThesis);
  const int count = std::min<int>(options.overlay_frames, static_cast<int>(frame_ids.size()));
  for (int i = 0; i < count; ++i) {
    const scenes::FrameTruth frame = reader.ReadFrame(frame_ids[i]);
    const std::string stem = fmt::format("{:06}", frame_ids[i]);
    cv::Mat images[2];
    for (const int side : {0, 1}) {
      const scenes::GrayImage& gray = side == 0 ? frame.left.gray : frame.right.gray;
      images[side] =
          cv::Mat(
              gray.height_px, gray.width_px, CV_8UC1, const_cast<std::uint8_t*>(gray.pixels.data()))
              .clone();
      WriteImage(
          out / "primitives" / (stem + (side == 0 ? "_left.png" : "_right.png")),
          recog::DrawPrimitives(images[side], recog::DetectPrimitives(primitives, images[side])));
    }
    cv::Mat pair;
    cv::hconcat(images[0], images[1], pair);
    WriteImage(out / "preview" / (stem + "_pair.png"), pair);
  }
}

std::vector<int> SelectedFrames(const RunOptions& options,
                                const scenes::DatasetReader& reader,
                                const std::filesystem::path& dataset) {
  std::vector<int> ids = reader.FrameIds();
  if (!options.frames.empty()) {
    const auto [first, end] = ParseFrameRange(options.frames);
    std::erase_if(ids, [&](int id) { return id < first || id >= end; });
  }
  if (ids.empty()) throw std::runtime_error("no frames of " + dataset.string() + " selected");
  return ids;
}

void Run(const RunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::filesystem::path out(options.out_dir);
  std::filesystem::create_directories(out);
  std::cout << "palletlab run: everything goes to " << std::filesystem::absolute(out).string()
            << "\n";

  std::filesystem::path dataset = options.dataset;
  if (dataset.empty()) {
    // The spec first, so a bad spec fails before anything is rendered.
    scenes::DatasetSpec spec = std::filesystem::exists(options.spec)
                                   ? scenes::ReadDatasetSpecFile(options.spec)
                                   : scenes::BuiltInDatasetSpec(options.spec);
    GenerateScenes(options, spec, out);
    dataset = out / "dataset";
    Render(options, spec, dataset);
  }
  const scenes::DatasetReader reader(dataset);
  const std::vector<int> frame_ids = SelectedFrames(options, reader, dataset);
  DrawOverlays(options, reader, frame_ids, out);

  RecognizeCommandOptions recognize;
  recognize.dataset_dir = dataset.string();
  recognize.out_csv = (out / "results.csv").string();
  recognize.observations = options.observations;
  recognize.frames = options.frames;
  std::cout << "  recognize  ";
  std::cout.flush();
  const RecognizeSummary recognized = RecognizeDataset(recognize);

  ScoreCommandOptions score;
  score.dataset = dataset.string();
  score.results = recognize.out_csv;
  score.out_dir = (out / "report").string();
  std::cout << "  score      ";
  std::cout.flush();
  const sim::ScoreReport report = ScoreDataset(score);

  const sim::RecallSummary& s = report.overall;
  const auto percent = [&](int n) { return s.targets > 0 ? 100.0 * n / s.targets : 0.0; };
  std::cout << fmt::format(
      "\npalletlab run: {} stereo pairs, {} parts to find\n"
      "  identity (thesis §6.1)  correct {} ({:.1f} %), incorrect {} ({:.1f} %), no detection {} "
      "({:.1f} %)\n"
      "  pose                    median error {:.2f} mm, {:.2f}°; BOP average recall {:.3f}\n"
      "  time per pair           mean {:.0f} ms, max {:.0f} ms (2-D stage, stereo, matching)\n"
      "  report                  {}\n"
      "  total                   {:.0f} s\n",
      frame_ids.size(),
      s.targets,
      s.correct,
      percent(s.correct),
      s.incorrect,
      percent(s.incorrect),
      s.no_detection,
      percent(s.no_detection),
      s.median_translation_mm,
      s.median_rotation_deg,
      s.ar,
      1e3 * recognized.mean_time_s,
      1e3 * recognized.max_time_s,
      std::filesystem::absolute(out / "report" / "report.html").string(),
      SecondsSince(start));
}

}  // namespace

Command AddRunCommand(CLI::App& parent) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* app = parent.add_subcommand(
      "run",
      "The main job: generate and render a dataset (default: thesis_protocol_quick, every "
      "realistic stable position of the 13 DIAC parts at two yaws, 56 stereo pairs), recognise "
      "the parts, score them against the truth, write the HTML report");
  app->add_option("--out", options->out_dir, "Output folder (created if missing)")
      ->capture_default_str();
  app->add_option("--spec", options->spec, "Dataset spec: a built-in name or a spec file")
      ->capture_default_str();
  app->add_option("--dataset",
                  options->dataset,
                  "Recognise and score this existing dataset instead of generating one")
      ->check(CLI::ExistingDirectory)
      ->excludes("--spec");
  app->add_option("--frames", options->frames, "Only frames a to b − 1, as a:b");
  app->add_option("--spp", options->samples_per_pixel, "Samples per pixel of the renderer")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  app->add_option("--observations",
                  options->observations,
                  "stereo: the whole recogniser on the images; truth: the matcher alone on the "
                  "ground-truth wireframe")
      ->check(CLI::IsMember({"stereo", "truth"}))
      ->capture_default_str();
  app->add_option("--overlay-frames",
                  options->overlay_frames,
                  "Frames whose 2-D primitives are drawn into primitives/")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  return {app, [options] { Run(*options); }};
}

}  // namespace palletlab::tools
