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

#include "recog/primitives.h"
#include "scenes/dataset_layout.h"
#include "scenes/dataset_reader.h"
#include "tools/command.h"
#include "tools/frame_range.h"
#include "tools/number_checks.h"
#include "tools/pipeline.h"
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

void Run(const RunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::filesystem::path out(options.out_dir);
  // Created once the spec has been read (GenerateAndRender reads it first): a bad spec leaves
  // no empty folder behind.
  std::cout << "palletlab run: everything goes to " << std::filesystem::absolute(out).string()
            << "\n";

  std::filesystem::path dataset = options.dataset;
  if (dataset.empty()) {
    GenerateRenderOptions generate;
    generate.spec = options.spec;
    generate.out_dir = out.string();
    generate.frames = options.frames;
    generate.samples_per_pixel = options.samples_per_pixel;
    dataset = GenerateAndRender(generate);
  }
  std::filesystem::create_directories(out);
  const scenes::DatasetReader reader(dataset);
  const std::vector<int> frame_ids =
      SelectFrames(reader.FrameIds(), options.frames, dataset.string());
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
  score.frames = options.frames;
  score.out_dir = (out / "report").string();
  std::cout << "  score      ";
  std::cout.flush();
  const sim::ScoreReport report = ScoreDataset(score);

  const sim::RecallSummary& s = report.overall;
  const auto percent = [&](int n) { return s.targets > 0 ? 100.0 * n / s.targets : 0.0; };
  std::cout << fmt::format(
      "\npalletlab run: {} stereo pairs, {} parts to find\n"
      "  identity (thesis §6.1)  correct {} ({:.1f} %), no detection {} ({:.1f} %), {} wrong parts "
      "accepted\n"
      "  pose                    median error {:.2f} mm, {:.2f}°; BOP average recall {:.3f}\n"
      "  time per pair           mean {:.0f} ms, max {:.0f} ms (2-D stage, stereo, matching)\n"
      "  report                  {}\n"
      "  total                   {:.0f} s\n",
      frame_ids.size(),
      s.targets,
      s.correct,
      percent(s.correct),
      s.no_detection,
      percent(s.no_detection),
      s.incorrect,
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
  CLI::Option* dataset =
      app->add_option("--dataset",
                      options->dataset,
                      "Recognise and score this existing dataset instead of generating one")
          ->check(CLI::ExistingDirectory)
          ->excludes("--spec");
  app->add_option("--frames", options->frames, "Only frames a to b − 1, as a:b");
  // An existing dataset is not rendered: --spp would be ignored.
  app->add_option("--spp", options->samples_per_pixel, "Samples per pixel of the renderer")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str()
      ->excludes(dataset);
  app->add_option("--observations",
                  options->observations,
                  "stereo: the whole recogniser on the images; truth: the matcher alone on the "
                  "ground-truth wireframe and the silhouette lines of the parts' cylinders")
      ->check(CLI::IsMember({"stereo", "truth"}))
      ->capture_default_str();
  app->add_option("--overlay-frames",
                  options->overlay_frames,
                  "Frames whose 2-D primitives are drawn into primitives/")
      ->check(NonNegative())
      ->capture_default_str();
  return {app, [options] { Run(*options); }};
}

}  // namespace palletlab::tools
