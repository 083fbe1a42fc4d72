// `palletlab score --dataset DIR --results FILE|truth --out REPORT/`: scores BOP results against
// a dataset's truth (sim/scoring.h) and writes REPORT/summary.json, REPORT/report.html
// (tools/report_html.h) and REPORT/results.csv (the results scored). `--results truth` scores the
// ground truth itself; the --perturb-* options degrade the results first (fixed seed), so the
// report can be shown and tested without a recogniser.
#include "tools/score.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "cad/file_io.h"
#include "scenes/bop_results.h"
#include "scenes/dataset_reader.h"
#include "scenes/frame_random.h"
#include "sim/scoring.h"
#include "tools/command.h"
#include "tools/frame_range.h"
#include "tools/number_checks.h"
#include "tools/report_html.h"

namespace palletlab::tools {
namespace {

// Standard normal from two uniforms (Box–Muller), from the portable draws of frame_random.h.
double Gaussian(std::mt19937_64& random) {
  const double u = scenes::UniformReal(random, 1e-300, 1.0);
  const double v = scenes::UniformReal(random, 0.0, 1.0);
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * std::numbers::pi * v);
}

// Degrades results for demos: Gaussian translation noise (σ per axis, mm), a rotation about a
// random axis by a Gaussian angle (σ, degrees), some estimates given another part, some dropped.
std::vector<scenes::BopResult> Perturbed(const ScoreCommandOptions& options,
                                         const std::vector<scenes::BopResult>& results,
                                         const std::vector<int>& obj_ids) {
  std::vector<scenes::BopResult> perturbed;
  std::map<int, int> index_in_frame;
  for (const scenes::BopResult& original : results) {
    std::mt19937_64 random =
        scenes::FrameRandom(options.perturb_seed,
                            original.im_id,
                            "perturb_" + std::to_string(index_in_frame[original.im_id]++));
    if (scenes::UniformReal(random, 0.0, 1.0) < options.perturb_drop) continue;
    scenes::BopResult result = original;
    const Eigen::Vector3d shift(Gaussian(random), Gaussian(random), Gaussian(random));
    result.cam_t_m2c_mm += options.perturb_mm * shift;
    const Eigen::Vector3d axis =
        Eigen::Vector3d(Gaussian(random), Gaussian(random), Gaussian(random)).normalized();
    const double angle = options.perturb_deg * Gaussian(random) * std::numbers::pi / 180.0;
    result.cam_R_m2c = Eigen::AngleAxisd(angle, axis).toRotationMatrix() * result.cam_R_m2c;
    if (obj_ids.size() > 1 && scenes::UniformReal(random, 0.0, 1.0) < options.perturb_wrong) {
      int other = obj_ids[scenes::UniformIndex(random, static_cast<int>(obj_ids.size()) - 1)];
      if (other == result.obj_id) other = obj_ids.back();
      result.obj_id = other;
    }
    result.score = scenes::UniformReal(random, 0.5, 1.0);
    perturbed.push_back(result);
  }
  return perturbed;
}

// NaN (no value) becomes JSON null.
nlohmann::json Value(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json Values(const std::vector<double>& values) {
  nlohmann::json array = nlohmann::json::array();
  for (double value : values) array.push_back(Value(value));
  return array;
}

nlohmann::json SummaryJson(const sim::RecallSummary& s) {
  return {{"targets", s.targets},
          {"correct", s.correct},
          {"incorrect", s.incorrect},
          {"no_detection", s.no_detection},
          {"ar", Value(s.ar)},
          {"ar_vsd", Value(s.ar_vsd)},
          {"ar_mssd", Value(s.ar_mssd)},
          {"ar_mspd", Value(s.ar_mspd)},
          {"vsd_recall", Values(s.vsd_recall)},
          {"mssd_recall", Values(s.mssd_recall)},
          {"mspd_recall", Values(s.mspd_recall)},
          {"mssd_mm_recall", Values(s.mssd_mm_recall)},
          {"median_rotation_deg", Value(s.median_rotation_deg)},
          {"median_translation_mm", Value(s.median_translation_mm)}};
}

std::string SummaryText(const ScoreCommandOptions& options, const sim::ScoreReport& report) {
  const sim::ScoringOptions& o = report.options;
  nlohmann::json json;
  json["dataset"] = std::filesystem::absolute(options.dataset).string();
  json["results"] = options.results;
  json["results_count"] = report.results_total;
  json["frame_count"] = report.frames.size();
  json["seconds"] = report.seconds;
  json["thresholds"] = {{"min_visib_fract", o.min_visib_fract},
                        {"vsd_delta_mm", o.vsd.delta_mm},
                        {"vsd_taus", o.vsd.taus},
                        {"vsd", o.vsd_thresholds},
                        {"mssd_fraction_of_diameter", o.mssd_thresholds},
                        {"mspd_px_at_640", o.mspd_thresholds_px},
                        {"mssd_mm", o.mssd_thresholds_mm},
                        {"compute_vsd", o.compute_vsd}};
  json["overall"] = SummaryJson(report.overall);
  nlohmann::json strata = nlohmann::json::array();
  for (const sim::Stratum& stratum : report.strata) {
    nlohmann::json entry = SummaryJson(stratum.summary);
    entry["axis"] = stratum.axis;
    entry["label"] = stratum.label;
    strata.push_back(entry);
  }
  json["strata"] = strata;
  nlohmann::json confusion = nlohmann::json::array();
  for (const auto& [cell, count] : report.confusion.count)
    confusion.push_back(
        {{"true_obj_id", cell.first}, {"detected_obj_id", cell.second}, {"count", count}});
  nlohmann::json no_detection = nlohmann::json::object();
  for (const auto& [obj_id, count] : report.confusion.no_detection)
    no_detection[std::to_string(obj_id)] = count;
  json["confusion"] = {{"cells", confusion}, {"no_detection", no_detection}};
  nlohmann::json parts = nlohmann::json::object();
  for (const auto& [obj_id, name] : report.part_names) parts[std::to_string(obj_id)] = name;
  json["parts"] = parts;
  nlohmann::json frames = nlohmann::json::array();
  for (const sim::FrameScore& frame : report.frames) {
    nlohmann::json entry = {{"im_id", frame.im_id},
                            {"scene_id", frame.scene_id},
                            {"estimates", frame.estimates.size()},
                            {"targets", frame.targets},
                            {"correct", frame.correct},
                            {"incorrect", frame.incorrect},
                            {"no_detection", frame.no_detection},
                            {"average_recall", Value(frame.average_recall)},
                            {"time_s", frame.time_s}};
    if (frame.sweep_value) entry[report.sweep_axis] = *frame.sweep_value;
    frames.push_back(entry);
  }
  json["frames"] = frames;
  nlohmann::json targets = nlohmann::json::array();
  for (const sim::TargetScore& target : report.targets) {
    nlohmann::json entry = {{"im_id", target.im_id},
                            {"gt_index", target.gt_index},
                            {"obj_id", target.obj_id},
                            {"visib_fract", target.visib_fract},
                            {"stable_pose", target.stable_pose},
                            {"correct", target.correct},
                            {"no_detection", target.no_detection}};
    if (target.pose) {
      entry["rotation_deg"] = target.pose->rotation_deg;
      entry["translation_mm"] = target.pose->translation_mm;
      entry["add_mm"] = target.pose->add_mm;
      entry["adds_mm"] = target.pose->adds_mm;
      entry["mssd_mm"] = Value(target.pose->mssd_mm);
      entry["mspd_px"] = Value(target.pose->mspd_px);
      entry["vsd"] = Values(target.pose->vsd);
    }
    targets.push_back(entry);
  }
  json["targets"] = targets;
  return json.dump(2) + "\n";
}

}  // namespace

sim::ScoreReport ScoreDataset(const ScoreCommandOptions& options) {
  const scenes::DatasetReader dataset(options.dataset);
  std::vector<scenes::BopResult> results = options.results == "truth"
                                               ? sim::ResultsFromTruth(dataset)
                                               : scenes::ReadResultsCsv(options.results);
  const bool perturbed = options.perturb_mm > 0 || options.perturb_deg > 0 ||
                         options.perturb_wrong > 0 || options.perturb_drop > 0;
  if (perturbed) {
    std::vector<int> obj_ids;
    for (const auto& [obj_id, info] : dataset.ReadModelsInfo()) obj_ids.push_back(obj_id);
    results = Perturbed(options, results, obj_ids);
  }
  sim::ScoringOptions scoring;
  scoring.compute_vsd = !options.no_vsd;
  scoring.min_visib_fract = options.min_visib_fract;
  if (!options.frames.empty())
    scoring.im_ids = SelectFrames(dataset.FrameIds(), options.frames, options.dataset);
  sim::ScoreReport report = sim::ScoreResults(scoring, options.dataset, results);

  const std::filesystem::path out(options.out_dir);
  std::filesystem::create_directories(out);
  cad::WriteFileAtomically(out / "results.csv", scenes::ResultsToCsv(results));
  cad::WriteFileAtomically(out / "summary.json", SummaryText(options, report));
  ReportHtmlOptions html;
  html.results_name = options.results;
  if (perturbed) {
    html.results_name +=
        fmt::format(", perturbed (σ {} mm, {}°; {} wrong part, {} dropped; seed {})",
                    options.perturb_mm,
                    options.perturb_deg,
                    options.perturb_wrong,
                    options.perturb_drop,
                    options.perturb_seed);
  }
  html.dataset_name = options.dataset;
  html.gallery_frames = options.gallery_frames;
  cad::WriteFileAtomically(out / "report.html", ReportHtml(html, report, results, dataset));

  const sim::RecallSummary& s = report.overall;
  std::cout << fmt::format(
      "palletlab score: {} frames, {} targets, {} estimates: {} correct ({:.1f} %), {} incorrect, "
      "{} no detection; AR {:.3f} (VSD {}, MSSD {:.3f}, MSPD {:.3f}); median errors {:.3f}° "
      "{:.3f} mm; {:.2f} s\n  {}\n",
      report.frames.size(),
      s.targets,
      report.results_total,
      s.correct,
      s.targets ? 100.0 * s.correct / s.targets : 0.0,
      s.incorrect,
      s.no_detection,
      s.ar,
      std::isfinite(s.ar_vsd) ? fmt::format("{:.3f}", s.ar_vsd) : std::string("not computed"),
      s.ar_mssd,
      s.ar_mspd,
      s.median_rotation_deg,
      s.median_translation_mm,
      report.seconds,
      std::filesystem::absolute(out / "report.html").string());
  return report;
}

Command AddScoreCommand(CLI::App& parent) {
  auto options = std::make_shared<ScoreCommandOptions>();
  CLI::App* app = parent.add_subcommand(
      "score",
      "Score BOP results against a dataset's truth: identity (thesis §6.1), pose errors, BOP "
      "VSD/MSSD/MSPD recalls; writes summary.json and a self-contained report.html");
  app->add_option("--dataset", options->dataset, "The dataset folder (palletlab dataset / run)")
      ->required();
  app->add_option("--results",
                  options->results,
                  "BOP results CSV (scene_id,im_id,obj_id,score,R,t,time), or 'truth' to score "
                  "the ground truth itself")
      ->required();
  app->add_option("--out", options->out_dir, "Report folder (created)")->required();
  app->add_option(
         "--gallery", options->gallery_frames, "Frames in the report's gallery, worst first")
      ->check(NonNegative())
      ->capture_default_str();
  app->add_flag("--no-vsd", options->no_vsd, "Skip VSD (its rendering); AR is then (MSSD+MSPD)/2");
  app->add_option("--frames", options->frames, "Only frames a to b − 1, as a:b");
  app->add_option("--min-visib",
                  options->min_visib_fract,
                  "Instances less visible than this (visib_fract) are not targets (BOP: 0.1)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app->add_option("--perturb-mm",
                  options->perturb_mm,
                  "Demo: add Gaussian translation noise, σ per axis, mm")
      ->check(NonNegative())
      ->capture_default_str();
  app->add_option("--perturb-deg",
                  options->perturb_deg,
                  "Demo: rotate each estimate about a random axis, Gaussian angle σ, degrees")
      ->check(NonNegative())
      ->capture_default_str();
  app->add_option("--perturb-wrong",
                  options->perturb_wrong,
                  "Demo: fraction of estimates given another part's obj_id")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app->add_option("--perturb-drop", options->perturb_drop, "Demo: fraction of estimates dropped")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app->add_option("--perturb-seed", options->perturb_seed, "Seed of the perturbation")
      ->capture_default_str();
  return {app, [options] { ScoreDataset(*options); }};
}

}  // namespace palletlab::tools
