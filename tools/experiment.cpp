// `palletlab experiment thesis`: the experiments of thesis chapter 6 reproduced with ground truth
// on the thesis-protocol dataset — the confusion matrix (Table 6-2), the reject threshold δ1 from
// 0 to 0.2 (Fig. 6-9, §6.5), the scale r (Fig. 6-10, §6.6), recognition with and without
// symmetries (Fig. 6-8, §6.4) and the execution times (Table 6-3, §6.3.3), each with its
// positional accuracy. The observations (2-D stage + stereo, or the ground-truth wireframe) are
// made once per frame and shared by every matcher setting; the default setting is scored in full
// (with VSD, report in default/report/), the others without VSD. Writes experiment.json and
// experiment.html (tools/experiment_report.h) and prints a compact table.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

#include "cad/file_io.h"
#include "scenes/bop_results.h"
#include "scenes/dataset_reader.h"
#include "sim/scoring.h"
#include "tools/command.h"
#include "tools/experiment_report.h"
#include "tools/number_checks.h"
#include "tools/pipeline.h"
#include "tools/recognize.h"
#include "tools/score.h"

namespace palletlab::tools {
namespace {

struct ExperimentOptions {
  std::string dataset;  // an existing dataset instead of --spec
  std::string spec = "thesis_protocol_quick";
  std::string out_dir = "palletlab-experiment";
  std::string frames;  // "a:b"; empty = every frame
  std::string observations = "stereo";
  int samples_per_pixel = 16;
  double noise_mm = 0.0;  // truth observations: Gaussian noise on the vertices
  std::uint64_t seed = 1;
  int threads = 1;  // matcher threads; 1 keeps the timings comparable
  bool no_vsd = false;
  int timing_repeats = 3;  // runs of the with/without-symmetries pair; the fastest time counts
};

// One matcher setting of the sweeps.
struct Setting {
  double reject_threshold = 0.01;  // δ1
  double scale_mm = 4.0;           // r
  bool symmetries = true;

  std::string Name() const {
    return fmt::format("d1_{}_r_{}{}", reject_threshold, scale_mm, symmetries ? "" : "_nosym");
  }
  auto Key() const { return std::make_tuple(reject_threshold, scale_mm, symmetries); }
};

// The swept values. δ1 over the thesis's range 0–0.2 (§6.5); r around its default 4 mm (§6.6;
// the values of Fig. 6-10 are not in the thesis's text).
const std::vector<double> kRejectThresholds = {0.0, 0.025, 0.05, 0.1, 0.15, 0.2};
const std::vector<double> kScalesMm = {1.0, 2.0, 4.0, 6.0, 8.0};

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// NaN (no value) becomes JSON null.
nlohmann::json Value(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json TimeStatistics(const std::vector<double>& seconds) {
  if (seconds.empty()) return nullptr;
  const double total = std::accumulate(seconds.begin(), seconds.end(), 0.0);
  const double mean = total / static_cast<double>(seconds.size());
  double square_sum = 0.0;
  for (const double s : seconds) square_sum += (s - mean) * (s - mean);
  return {
      {"min_s", *std::min_element(seconds.begin(), seconds.end())},
      {"max_s", *std::max_element(seconds.begin(), seconds.end())},
      {"total_s", total},
      {"mean_s", mean},
      {"sd_s",
       seconds.size() > 1 ? std::sqrt(square_sum / static_cast<double>(seconds.size() - 1)) : 0.0}};
}

// The figures of one setting: identity (thesis §6.1, per target), accuracy and matching time.
nlohmann::json SettingJson(const Setting& setting,
                           const RecognizeSummary& recognized,
                           const sim::ScoreReport& report,
                           double seconds) {
  const sim::RecallSummary& s = report.overall;
  nlohmann::json mssd_mm = nlohmann::json::array();
  for (size_t i = 0; i < s.mssd_mm_recall.size(); ++i) {
    mssd_mm.push_back({{"threshold_mm", report.options.mssd_thresholds_mm[i]},
                       {"recall", Value(s.mssd_mm_recall[i])}});
  }
  const auto percent = [&](int n) { return s.targets > 0 ? 100.0 * n / s.targets : 0.0; };
  return {{"name", setting.Name()},
          {"reject_threshold", setting.reject_threshold},
          {"scale_mm", setting.scale_mm},
          {"symmetries", setting.symmetries},
          {"targets", s.targets},
          {"correct", s.correct},
          {"incorrect", s.incorrect},
          {"no_detection", s.no_detection},
          {"correct_percent", percent(s.correct)},
          {"incorrect_percent", percent(s.incorrect)},
          {"no_detection_percent", percent(s.no_detection)},
          {"detections", recognized.detections},
          {"median_translation_mm", Value(s.median_translation_mm)},
          {"median_rotation_deg", Value(s.median_rotation_deg)},
          {"ar_mssd", Value(s.ar_mssd)},
          {"ar_mspd", Value(s.ar_mspd)},
          {"ar_vsd", Value(s.ar_vsd)},
          {"mssd_mm_recall", mssd_mm},
          {"matching", TimeStatistics(recognized.matching_s)},
          {"matching_s_per_pair", recognized.matching_s},
          {"seconds", seconds}};
}

nlohmann::json ConfusionJson(const sim::ScoreReport& report) {
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& [cell, count] : report.confusion.count)
    cells.push_back(
        {{"true_obj_id", cell.first}, {"detected_obj_id", cell.second}, {"count", count}});
  nlohmann::json no_detection = nlohmann::json::object();
  for (const auto& [obj_id, count] : report.confusion.no_detection)
    no_detection[std::to_string(obj_id)] = count;
  nlohmann::json entries = nlohmann::json::object();
  for (const auto& [obj_id, count] : report.confusion.entries)
    entries[std::to_string(obj_id)] = count;
  nlohmann::json names = nlohmann::json::object();
  for (const auto& [obj_id, name] : report.part_names) names[std::to_string(obj_id)] = name;
  return {{"obj_ids", report.confusion.obj_ids},
          {"part_names", names},
          {"cells", cells},
          {"no_detection", no_detection},
          {"entries", entries}};
}

void Experiment(const ExperimentOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::filesystem::path out(options.out_dir);
  std::filesystem::create_directories(out);
  std::cout << "palletlab experiment thesis: everything goes to "
            << std::filesystem::absolute(out).string() << "\n";

  std::filesystem::path dataset = options.dataset;
  if (dataset.empty()) {
    GenerateRenderOptions generate;
    generate.spec = options.spec;
    generate.out_dir = out.string();
    generate.frames = options.frames;
    generate.samples_per_pixel = options.samples_per_pixel;
    dataset = GenerateAndRender(generate);
  }

  RecognizeCommandOptions recognize;
  recognize.dataset_dir = dataset.string();
  recognize.observations = options.observations;
  recognize.noise_mm = options.noise_mm;
  recognize.seed = options.seed;
  recognize.frames = options.frames;
  recognize.threads = options.threads;
  recognize.quiet = true;
  const auto observe_start = std::chrono::steady_clock::now();
  const std::vector<FrameObservation> observations = ObserveDataset(recognize);
  if (observations.empty())
    throw std::runtime_error("no frames of " + dataset.string() + " selected");
  std::cout << fmt::format("  observe    {} pairs ({}), {:.1f} s\n",
                           observations.size(),
                           options.observations,
                           SecondsSince(observe_start));

  // Every distinct setting once; the default is shared by the three sweeps.
  const Setting default_setting;
  std::vector<Setting> settings = {default_setting};
  for (const double d1 : kRejectThresholds) settings.push_back({d1, 4.0, true});
  for (const double r : kScalesMm) settings.push_back({0.01, r, true});
  settings.push_back({0.01, 4.0, false});
  std::map<std::tuple<double, double, bool>, nlohmann::json> figures;
  std::map<std::tuple<double, double, bool>, RecognizeSummary> summaries;
  nlohmann::json confusion, default_report_path;

  bool header_printed = false;
  for (const Setting& setting : settings) {
    if (figures.contains(setting.Key())) continue;
    const auto setting_start = std::chrono::steady_clock::now();
    const std::filesystem::path folder = out / "settings" / setting.Name();
    std::filesystem::create_directories(folder);
    RecognizeCommandOptions run = recognize;
    run.out_csv = (folder / "results.csv").string();
    run.reject_threshold = setting.reject_threshold;
    run.scale_mm = setting.scale_mm;
    run.no_symmetries = !setting.symmetries;
    const RecognizeSummary recognized = RecognizeDataset(run, &observations);

    sim::ScoreReport report;
    if (setting.Key() == default_setting.Key()) {
      // The default in full, with the score command's own report.
      ScoreCommandOptions score;
      score.dataset = dataset.string();
      score.results = run.out_csv;
      score.out_dir = (out / "default" / "report").string();
      score.no_vsd = options.no_vsd;
      score.frames = options.frames;
      std::cout << "  ";
      report = ScoreDataset(score);
      confusion = ConfusionJson(report);
      default_report_path = std::filesystem::path("default/report/report.html").string();
    } else {
      sim::ScoringOptions scoring;
      scoring.compute_vsd = false;
      for (const FrameObservation& observation : observations)
        scoring.im_ids.push_back(observation.im_id);
      report = sim::ScoreResults(scoring, dataset, scenes::ReadResultsCsv(run.out_csv));
    }
    nlohmann::json json = SettingJson(setting, recognized, report, SecondsSince(setting_start));
    const sim::RecallSummary& s = report.overall;
    if (!header_printed) {
      std::cout << fmt::format(
          "  {:>6} {:>5} {:>4} | {:>7} {:>9} {:>9} | {:>8} {:>7} {:>8} | {:>9} {:>9}\n",
          "δ1",
          "r mm",
          "sym",
          "correct",
          "incorrect",
          "no detect",
          "med. mm",
          "med. °",
          "MSSD 4mm",
          "match ms",
          "max ms");
      header_printed = true;
    }
    double mssd4 = std::nan("");
    for (size_t i = 0; i < s.mssd_mm_recall.size(); ++i)
      if (report.options.mssd_thresholds_mm[i] == 4.0) mssd4 = s.mssd_mm_recall[i];
    std::cout << fmt::format(
        "  {:>6} {:>5} {:>4} | {:>7} {:>9} {:>9} | {:>8.2f} {:>7.2f} {:>8.3f} | {:>9.1f} "
        "{:>9.1f}\n",
        setting.reject_threshold,
        setting.scale_mm,
        setting.symmetries ? "on" : "off",
        fmt::format("{:.1f}%", json["correct_percent"].get<double>()),
        fmt::format("{:.1f}%", json["incorrect_percent"].get<double>()),
        fmt::format("{:.1f}%", json["no_detection_percent"].get<double>()),
        s.median_translation_mm,
        s.median_rotation_deg,
        mssd4,
        1e3 * json["matching"]["mean_s"].get<double>(),
        1e3 * json["matching"]["max_s"].get<double>());
    figures[setting.Key()] = json;
    summaries[setting.Key()] = recognized;
  }

  nlohmann::json reject_sweep = nlohmann::json::array();
  for (const double d1 : kRejectThresholds) reject_sweep.push_back(figures.at({d1, 4.0, true}));
  nlohmann::json scale_sweep = nlohmann::json::array();
  for (const double r : kScalesMm) scale_sweep.push_back(figures.at({0.01, r, true}));

  // Fig. 6-8: matching time integrated over the set, with and without symmetries. The machine
  // may be shared, so both runs are repeated alternately and each pair's fastest time is kept.
  RecognizeSummary with = summaries.at(default_setting.Key());
  RecognizeSummary without = summaries.at({0.01, 4.0, false});
  for (int repeat = 1; repeat < options.timing_repeats; ++repeat) {
    for (RecognizeSummary* summary : {&with, &without}) {
      RecognizeCommandOptions run = recognize;
      run.no_symmetries = summary == &without;
      run.out_csv = (out / "settings" / "timing_repeat.csv").string();
      const RecognizeSummary again = RecognizeDataset(run, &observations);
      for (size_t i = 0; i < summary->matching_s.size(); ++i)
        summary->matching_s[i] = std::min(summary->matching_s[i], again.matching_s[i]);
    }
  }
  std::filesystem::remove(out / "settings" / "timing_repeat.csv");
  std::filesystem::remove(out / "settings" / "timing_repeat.json");
  std::vector<double> cumulative_with, cumulative_without;
  std::partial_sum(
      with.matching_s.begin(), with.matching_s.end(), std::back_inserter(cumulative_with));
  std::partial_sum(
      without.matching_s.begin(), without.matching_s.end(), std::back_inserter(cumulative_without));
  const double total_with = cumulative_with.back(), total_without = cumulative_without.back();
  const double gain = total_without > 0.0 ? 1.0 - total_with / total_without : 0.0;

  // Table 6-3: the default setting's times per pair.
  std::vector<double> stereo_vision;
  for (size_t i = 0; i < with.primitives_s.size(); ++i)
    stereo_vision.push_back(with.primitives_s[i] + with.stereo_s[i]);

  std::vector<int> im_ids;
  for (const FrameObservation& observation : observations) im_ids.push_back(observation.im_id);
  nlohmann::json experiment = {{"dataset", std::filesystem::absolute(dataset).string()},
                               {"observations", options.observations},
                               {"noise_mm", options.noise_mm},
                               {"frames", observations.size()},
                               {"im_ids", im_ids},
                               {"matcher_threads", options.threads},
                               {"default", figures.at(default_setting.Key())},
                               {"default_report", default_report_path},
                               {"confusion", confusion},
                               {"reject_threshold_sweep", reject_sweep},
                               {"scale_sweep", scale_sweep},
                               {"symmetries",
                                {{"on", figures.at(default_setting.Key())},
                                 {"off", figures.at({0.01, 4.0, false})},
                                 {"cumulative_matching_s_on", cumulative_with},
                                 {"cumulative_matching_s_off", cumulative_without},
                                 {"time_gain", gain},
                                 {"timing_repeats", options.timing_repeats}}},
                               {"timing",
                                {{"primitives", TimeStatistics(with.primitives_s)},
                                 {"stereo", TimeStatistics(with.stereo_s)},
                                 {"stereo_vision", TimeStatistics(stereo_vision)},
                                 {"matching", TimeStatistics(with.matching_s)}}},
                               {"thesis", ThesisFiguresJson()},
                               {"seconds", SecondsSince(start)}};
  cad::WriteFileAtomically(out / "experiment.json", experiment.dump(1) + "\n");
  cad::WriteFileAtomically(out / "experiment.html", ExperimentReportHtml(experiment));

  const nlohmann::json& timing = experiment["timing"];
  const auto ms = [&](const char* stage, const char* field) {
    return timing[stage].is_null() ? 0.0 : 1e3 * timing[stage][field].get<double>();
  };
  std::cout << fmt::format(
      "\n  symmetries (Fig. 6-8)   matching over the set {:.2f} s with, {:.2f} s without: gain "
      "{:.0f} % (thesis 17 %)\n"
      "  times per pair (6-3)    2-D stage mean {:.0f} ms (max {:.0f}), stereo {:.0f} ms ({:.0f}), "
      "matching {:.1f} ms ({:.1f})\n"
      "  report                  {}\n"
      "  total                   {:.0f} s\n",
      total_with,
      total_without,
      100.0 * gain,
      ms("primitives", "mean_s"),
      ms("primitives", "max_s"),
      ms("stereo", "mean_s"),
      ms("stereo", "max_s"),
      ms("matching", "mean_s"),
      ms("matching", "max_s"),
      std::filesystem::absolute(out / "experiment.html").string(),
      SecondsSince(start));
}

}  // namespace

Command AddExperimentCommand(CLI::App& parent) {
  auto options = std::make_shared<ExperimentOptions>();
  CLI::App* app = parent.add_subcommand(
      "experiment",
      "Reproduce an experiment of the thesis with ground truth; `experiment thesis`: chapter 6 "
      "(Table 6-2, Fig. 6-8, 6-9, 6-10, Table 6-3) with positional accuracy, in one report");
  app->require_subcommand(1);
  CLI::App* thesis = app->add_subcommand(
      "thesis",
      "Confusion matrix, reject threshold δ1 0–0.2, scale r, with/without symmetries and "
      "execution times on the thesis-protocol dataset, beside the thesis's figures");
  thesis->add_option("--dataset", options->dataset, "Use this existing dataset instead of --spec")
      ->check(CLI::ExistingDirectory);
  thesis->add_option("--spec", options->spec, "Dataset spec to generate: a built-in name or a file")
      ->capture_default_str()
      ->excludes("--dataset");
  thesis->add_option("--out", options->out_dir, "Output folder (created if missing)")
      ->capture_default_str();
  thesis->add_option("--frames", options->frames, "Only frames a to b − 1, as a:b");
  thesis
      ->add_option("--observations",
                   options->observations,
                   "stereo: 2-D stage + stereo on the images; truth: the ground-truth "
                   "wireframe (the matcher alone)")
      ->check(CLI::IsMember({"stereo", "truth"}))
      ->capture_default_str();
  thesis->add_option("--noise-mm", options->noise_mm, "truth: Gaussian noise σ on the vertices, mm")
      ->check(NonNegative())
      ->capture_default_str();
  thesis->add_option("--seed", options->seed, "truth: seed of the noise")->capture_default_str();
  thesis->add_option("--spp", options->samples_per_pixel, "Samples per pixel when rendering")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  thesis->add_option("--threads", options->threads, "Matcher threads; 0 = all cores")
      ->check(NonNegative())
      ->capture_default_str();
  thesis
      ->add_option("--timing-repeats",
                   options->timing_repeats,
                   "Runs with and without symmetries for Fig. 6-8 (fastest time per pair kept)")
      ->check(Positive())
      ->capture_default_str();
  thesis->add_flag("--no-vsd", options->no_vsd, "Leave VSD out of the default setting's score too");
  return {app, [options] { Experiment(*options); }};
}

}  // namespace palletlab::tools
