// `palletlab recognize --dataset DIR --out results.csv`: runs the wireframe matcher (thesis
// chapter 5) on every frame of a dataset and writes BOP results (poses in the left camera frame)
// plus a JSON of per-image details. The observation comes from a source: `truth` builds it from
// the ground truth (features visible in both views, optional noise), `stereo` runs
// DetectPrimitives on both images and reconstructs the wireframe (recog/stereo.h).
// With ground truth present it prints the thesis's §6.1 counts (correct / incorrect / no
// detection) and the median pose errors (minimised over the part's symmetries).
#include "tools/recognize.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cad/file_io.h"
#include "recog/guided_ellipses.h"
#include "recog/primitives.h"
#include "recog/stereo.h"
#include "recog/symmetric_pose.h"
#include "recog/truth_observation.h"
#include "recog/wireframe_matcher.h"
#include "scenes/bop_results.h"
#include "scenes/calibration_file.h"
#include "scenes/dataset_reader.h"
#include "scenes/model_files.h"
#include "tools/command.h"
#include "tools/frame_range.h"
#include "tools/number_checks.h"
#include "tools/progress_bar.h"

namespace palletlab::tools {
namespace {

// Makes the observation of one frame. A new source is one more case in MakeSource.
struct ObservationSource {
  // What of a frame it needs: the truth alone (DatasetReader::ReadFrameTruth), with the grey
  // images (ReadFrameGray), or everything, depth and masks included (ReadFrame).
  enum class Reads { kTruth, kGreyImages, kEverything };
  Reads reads = Reads::kTruth;
  std::function<FrameObservation(const scenes::FrameTruth&)> observe;
};

// The frame with what `source` needs of it (only the truth without one).
scenes::FrameTruth ReadFrameFor(const ObservationSource* source,
                                const scenes::DatasetReader& reader,
                                int im_id) {
  switch (source ? source->reads : ObservationSource::Reads::kTruth) {
    case ObservationSource::Reads::kEverything:
      return reader.ReadFrame(im_id);
    case ObservationSource::Reads::kGreyImages:
      return reader.ReadFrameGray(im_id);
    case ObservationSource::Reads::kTruth:
      break;
  }
  return reader.ReadFrameTruth(im_id);
}

cv::Mat AsMat(const scenes::GrayImage& image) {
  return cv::Mat(
      image.height_px, image.width_px, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
}

// `part_by_obj_id` points into `parts`.
ObservationSource MakeSource(const RecognizeCommandOptions& options,
                             const scenes::DatasetReader& reader,
                             const std::vector<cad::Part>& parts,
                             const std::map<int, const cad::Part*>& part_by_obj_id) {
  if (options.observations == "truth") {
    recog::TruthObservationOptions truth;
    truth.min_visible_fraction = options.min_visible_fraction;
    truth.noise_mm = options.noise_mm;
    truth.seed = options.seed;
    truth.Check();
    // The silhouette lines of the parts' cylinders, as stereo sees them too
    // (recog/truth_observation.h).
    std::shared_ptr<const recog::TruthSilhouettes> silhouettes;
    if (options.truth_silhouettes) {
      recog::TruthSilhouettes made;
      made.models = recog::PrepareModels(parts);
      made.rig = (options.calibration.empty() ? reader.ReadCalibration()
                                              : scenes::ReadCalibrationFile(options.calibration))
                     .rig;
      silhouettes = std::make_shared<const recog::TruthSilhouettes>(std::move(made));
    }
    return {silhouettes ? ObservationSource::Reads::kEverything : ObservationSource::Reads::kTruth,
            [truth, silhouettes, &part_by_obj_id](const scenes::FrameTruth& frame) {
              FrameObservation observation;
              observation.im_id = frame.im_id;
              observation.wireframe =
                  recog::TruthObservation(truth, frame, part_by_obj_id, silhouettes.get());
              return observation;
            }};
  }
  if (options.observations == "stereo") {
    const scenes::StereoCalibration calibration =
        options.calibration.empty() ? reader.ReadCalibration()
                                    : scenes::ReadCalibrationFile(options.calibration);
    const recog::StereoCameras cameras = recog::StereoCamerasFromRig(calibration.rig);
    const recog::StereoOptions stereo = recog::RecognitionStereoOptions(calibration.rig);
    const std::string calibration_file =
        options.calibration.empty()
            ? (std::filesystem::path(options.dataset_dir) / scenes::kCalibrationFile).string()
            : options.calibration;
    stereo.Check();
    // The 2-D stage tuned for rendered images (`palletlab primitives --preset render`).
    const recog::PrimitiveOptions primitives =
        recog::RenderedImagePrimitiveOptions(recog::EdgeMethod::kThesis);
    recog::GuidedEllipseOptions guided;
    guided.enabled = options.guided_ellipses;
    guided.Check();
    return {
        ObservationSource::Reads::kGreyImages,
        [cameras, stereo, primitives, guided, rig = calibration.rig, calibration_file](
            const scenes::FrameTruth& frame) {
          scenes::CheckGrayImagesMatchRig(frame, rig, calibration_file);
          const auto start = std::chrono::steady_clock::now();
          recog::ImagePrimitives left = recog::DetectPrimitives(primitives, AsMat(frame.left.gray));
          recog::ImagePrimitives right =
              recog::DetectPrimitives(primitives, AsMat(frame.right.gray));
          const auto stereo_start = std::chrono::steady_clock::now();
          // Counted as stereo: it needs the calibration.
          recog::CompleteEllipsesAcrossViews(
              guided, primitives.ellipses, stereo, cameras, left, right);
          FrameObservation observation;
          observation.im_id = frame.im_id;
          observation.wireframe = recog::ReconstructWireframe(stereo, cameras, left, right);
          const auto end = std::chrono::steady_clock::now();
          observation.primitives_s = std::chrono::duration<double>(stereo_start - start).count();
          observation.stereo_s = std::chrono::duration<double>(end - stereo_start).count();
          return observation;
        }};
  }
  throw std::runtime_error("unknown observation source '" + options.observations +
                           "' (truth or stereo)");
}

Eigen::Isometry3d Pose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation_mm) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = rotation;
  pose.translation() = translation_mm;
  return pose;
}

// Silhouettes of curved surfaces are seen from between the cameras: the middle of the baseline
// in the left camera frame, from the frame's camera poses (like the table plane).
Eigen::Vector3d BaselineMiddle(const scenes::FrameTruth& frame) {
  const Eigen::Isometry3d left_from_world =
      Pose(frame.left.camera.cam_R_w2c, frame.left.camera.cam_t_w2c_mm);
  const Eigen::Isometry3d right_from_world =
      Pose(frame.right.camera.cam_R_w2c, frame.right.camera.cam_t_w2c_mm);
  return 0.5 * (left_from_world * right_from_world.inverse()).translation();
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::vector<int> SelectedFrames(const RecognizeCommandOptions& options,
                                const scenes::DatasetReader& reader) {
  return SelectFrames(reader.FrameIds(), options.frames, options.dataset_dir);
}

// The per-image details JSON: --details, else --out with the extension .json. Checked before any
// work, so that the one file cannot overwrite the other.
std::filesystem::path DetailsPath(const RecognizeCommandOptions& options) {
  std::filesystem::path details = options.details_json;
  if (details.empty()) details = std::filesystem::path(options.out_csv).replace_extension(".json");
  const auto same_file = [](const std::filesystem::path& a, const std::filesystem::path& b) {
    return std::filesystem::weakly_canonical(a) == std::filesystem::weakly_canonical(b);
  };
  if (same_file(details, options.out_csv)) {
    throw std::invalid_argument(
        options.details_json.empty()
            ? "--out " + options.out_csv +
                  ": the details JSON would take the same name (--out with the extension .json); "
                  "name the results CSV *.csv or give --details"
            : "--details " + options.details_json + " is the results CSV (--out); choose another");
  }
  return details;
}

}  // namespace

std::vector<FrameObservation> ObserveDataset(const RecognizeCommandOptions& options) {
  const scenes::DatasetReader reader(options.dataset_dir);
  const std::vector<cad::Part> parts =
      options.models_dir.empty() ? reader.ReadModels() : scenes::ReadModelFiles(options.models_dir);
  std::map<int, const cad::Part*> part_by_obj_id;
  for (const cad::Part& part : parts) part_by_obj_id[part.obj_id] = &part;
  const ObservationSource source = MakeSource(options, reader, parts, part_by_obj_id);
  const std::vector<int> frame_ids = SelectedFrames(options, reader);
  std::vector<FrameObservation> observations;
  std::unique_ptr<ProgressBar> progress;
  if (!options.quiet)
    progress =
        std::make_unique<ProgressBar>("observe", static_cast<long>(frame_ids.size()), "pairs");
  for (const int im_id : frame_ids) {
    if (progress) progress->Update(static_cast<long>(observations.size()));
    observations.push_back(source.observe(ReadFrameFor(&source, reader, im_id)));
  }
  if (progress) progress->Finish();
  return observations;
}

RecognizeSummary RecognizeDataset(const RecognizeCommandOptions& options,
                                  const std::vector<FrameObservation>* observations) {
  const std::filesystem::path details = DetailsPath(options);
  const scenes::DatasetReader reader(options.dataset_dir);
  const std::vector<cad::Part> parts =
      options.models_dir.empty() ? reader.ReadModels() : scenes::ReadModelFiles(options.models_dir);
  std::map<int, const cad::Part*> part_by_obj_id;
  for (const cad::Part& part : parts) part_by_obj_id[part.obj_id] = &part;
  // Without cached observations, frames are observed one by one as they are matched.
  std::optional<ObservationSource> source;
  if (observations == nullptr) source = MakeSource(options, reader, parts, part_by_obj_id);

  // With one matcher thread the time per pair is a one-core figure (issue 8): OpenCV's filters
  // in the 2-D stage then run on that core too, instead of its own thread pool.
  struct OpenCvThreads {
    int before = cv::getNumThreads();
    ~OpenCvThreads() { cv::setNumThreads(before); }
  } restore_opencv_threads;
  if (options.threads == 1) cv::setNumThreads(1);

  recog::MatcherOptions matcher_options;
  matcher_options.scale_mm = options.scale_mm;
  matcher_options.symmetry_max_translation_mm = options.scale_mm;
  matcher_options.vertex_pair_distance_mm = 0.5 * options.scale_mm;
  matcher_options.min_support_fraction = options.reject_threshold;
  matcher_options.min_visible_coverage = options.min_visible_coverage;
  matcher_options.final_table_below_factor = options.final_table_below_r;
  matcher_options.max_float_r = options.max_float_r;
  matcher_options.max_passes = options.max_passes;
  matcher_options.rest_checks_in_refinement = options.rest_checks_in_refinement;
  matcher_options.use_symmetries = !options.no_symmetries;
  matcher_options.use_s4 = options.s4;
  matcher_options.use_s5 = options.s5;
  matcher_options.single_limb_hypotheses = options.single_limb;
  matcher_options.second_best_check = options.second_best;
  matcher_options.num_threads = options.threads;
  matcher_options.debug = options.debug;
  if (options.thesis_only) {
    // Switch off every addition to the thesis's procedure (see recog/matcher_options.h).
    matcher_options.unresolved_rotation_steps = 0;
    matcher_options.use_s4 = false;
    matcher_options.refine_before_conflicts = false;
    matcher_options.max_passes = 1;
    matcher_options.vertex_pair_distance_mm = 0.0;
    matcher_options.min_visible_coverage = 0.0;
    matcher_options.use_silhouettes = false;
    matcher_options.table_limits_in_generation = false;
    matcher_options.edges_on_circles = false;
    matcher_options.min_silhouette_coverage = 0.0;
    matcher_options.single_limb_hypotheses = false;
    matcher_options.table_snap.max_tilt_rad = 0.0;
    matcher_options.reject_ambiguous = false;
    matcher_options.distinctive_evidence_decides = false;
    matcher_options.final_table_below_factor = 0.0;
    matcher_options.max_silhouette_only_float_r = 0.0;
    matcher_options.max_float_r = 0.0;
    matcher_options.rest_checks_in_refinement = false;
  }
  const recog::WireframeMatcher matcher(matcher_options, recog::PrepareModels(parts));

  const std::vector<int> frame_ids = SelectedFrames(options, reader);
  // Create the output folder before the work, not after it.
  const std::filesystem::path out_folder = std::filesystem::path(options.out_csv).parent_path();
  if (!out_folder.empty()) std::filesystem::create_directories(out_folder);
  if (observations != nullptr) {
    bool same = observations->size() == frame_ids.size();
    for (size_t i = 0; same && i < frame_ids.size(); ++i)
      same = (*observations)[i].im_id == frame_ids[i];
    if (!same) {
      throw std::invalid_argument(
          "RecognizeDataset: the cached observations are not those of the selected frames of " +
          options.dataset_dir);
    }
  }
  RecognizeSummary out;

  std::vector<scenes::BopResult> results;
  nlohmann::json images = nlohmann::json::array();
  int correct = 0, incorrect = 0, no_detection = 0, with_wrong_part = 0, with_truth = 0;
  std::vector<double> rotation_errors_deg, translation_errors_mm, times_s;
  std::unique_ptr<ProgressBar> progress;
  if (!options.quiet) {
    progress =
        std::make_unique<ProgressBar>("recognize", static_cast<long>(frame_ids.size()), "pairs");
  }
  for (const int im_id : frame_ids) {
    if (progress) progress->Update(static_cast<long>(images.size()));
    const scenes::FrameTruth frame = ReadFrameFor(source ? &*source : nullptr, reader, im_id);
    const FrameObservation observation =
        source ? source->observe(frame) : (*observations)[images.size()];
    const recog::ObservedWireframe& observed = observation.wireframe;
    std::optional<recog::TablePlane> table;
    if (!options.no_table) {
      table =
          recog::TableInCamera(Pose(frame.left.camera.cam_R_w2c, frame.left.camera.cam_t_w2c_mm));
    }
    const recog::MatcherResult result = matcher.Match(observed, table, BaselineMiddle(frame));
    const recog::MatcherStats& stats = result.stats;
    // The time of the whole recognition of the pair: 2-D stage, stereo and matching.
    const double time_s = observation.primitives_s + observation.stereo_s + stats.total_s;
    times_s.push_back(time_s);
    out.primitives_s.push_back(observation.primitives_s);
    out.stereo_s.push_back(observation.stereo_s);
    out.matching_s.push_back(stats.total_s);

    nlohmann::json detections = nlohmann::json::array();
    for (const recog::MatchedPart& found : result.parts) {
      scenes::BopResult bop;
      bop.scene_id = reader.SceneIdOf(im_id);
      bop.im_id = im_id;
      bop.obj_id = found.obj_id;
      bop.score = found.score;
      bop.cam_R_m2c = found.cam_from_part.linear();
      bop.cam_t_m2c_mm = found.cam_from_part.translation();
      bop.time_s = time_s;
      results.push_back(bop);
      detections.push_back({{"obj_id", found.obj_id},
                            {"name", found.name},
                            {"score", found.score},
                            {"support_mm", found.support_mm},
                            {"rotation_unresolved", found.rotation_unresolved},
                            {"stable_pose", found.stable_pose}});
    }

    // §6.1: correct when a right part is among the accepted hypotheses; incorrect counts every
    // accepted hypothesis of a wrong model (zero or more per image, so an image can be correct
    // and incorrect at once, and the three counts need not sum to the images); no detection when
    // no hypothesis is accepted. The same definitions as `palletlab score`.
    std::string outcome = "no truth";
    nlohmann::json errors = nlohmann::json::array();
    if (!frame.left.gt.empty()) {
      ++with_truth;
      bool right = false;
      int wrong = 0;
      for (const recog::MatchedPart& found : result.parts) {
        const bool in_truth =
            std::any_of(frame.left.gt.begin(), frame.left.gt.end(), [&](const scenes::GtPose& gt) {
              return gt.obj_id == found.obj_id;
            });
        if (in_truth) {
          right = true;
        } else {
          ++wrong;
        }
      }
      incorrect += wrong;
      if (wrong > 0) ++with_wrong_part;
      if (right) ++correct;
      if (right && wrong > 0) {
        outcome = "correct and incorrect";
      } else if (right) {
        outcome = "correct";
      } else if (wrong > 0) {
        outcome = "incorrect";
      } else {
        ++no_detection;
        outcome = "no detection";
      }
      // Pose error of each ground-truth instance against the best accepted part of its obj_id.
      for (const scenes::GtPose& gt : frame.left.gt) {
        for (const recog::MatchedPart& found : result.parts) {
          if (found.obj_id != gt.obj_id) continue;
          const recog::PoseDifference error =
              recog::MinimalPoseDifference(part_by_obj_id.at(gt.obj_id)->wireframe.symmetries,
                                           found.cam_from_part,
                                           Pose(gt.cam_R_m2c, gt.cam_t_m2c_mm));
          rotation_errors_deg.push_back(error.rotation_rad * 180.0 / std::numbers::pi);
          translation_errors_mm.push_back(error.translation_mm);
          errors.push_back({{"obj_id", gt.obj_id},
                            {"rotation_deg", error.rotation_rad * 180.0 / std::numbers::pi},
                            {"translation_mm", error.translation_mm},
                            {"rotation_unresolved", found.rotation_unresolved}});
          break;
        }
      }
    }
    images.push_back({{"im_id", im_id},
                      {"scene_id", reader.SceneIdOf(im_id)},
                      {"outcome", outcome},
                      {"observed_edges", observed.edges.size()},
                      {"observed_circles", observed.circles.size()},
                      {"start_features", stats.generation.start_features},
                      {"used_start_features", stats.generation.used_start_features},
                      {"feature_pairs", stats.generation.feature_pairs},
                      {"symmetric_duplicates", stats.generation.symmetric_duplicates},
                      {"hypotheses", stats.hypotheses},
                      {"tests", stats.tests},
                      {"passes", stats.passes},
                      {"rejected",
                       {{"support", stats.rejected_support},
                        {"table", stats.rejected_table},
                        {"conflict", stats.rejected_conflict},
                        {"refinement", stats.rejected_refinement},
                        {"rigidity", stats.rejected_rigidity},
                        {"second_best", stats.rejected_second_best},
                        {"coverage", stats.rejected_coverage},
                        {"silhouette", stats.rejected_silhouette},
                        {"ambiguous", stats.rejected_ambiguous},
                        {"sunk", stats.rejected_sunk},
                        {"floating", stats.rejected_floating},
                        {"merged_single_limb", stats.merged_single_limb}}},
                      {"accepted", stats.accepted},
                      {"rested_on_table", stats.rested_on_table},
                      {"times_s",
                       {{"generation", stats.generation_s},
                        {"testing", stats.testing_s},
                        {"refinement", stats.refinement_s},
                        {"removal", stats.removal_s},
                        {"total", stats.total_s}}},
                      {"detections", detections},
                      {"errors", errors}});
  }

  if (progress) progress->Finish();
  scenes::WriteResultsCsv(results, options.out_csv);
  double mean_s = 0.0, max_s = 0.0;
  for (const double t : times_s) {
    mean_s += t;
    max_s = std::max(max_s, t);
  }
  if (!times_s.empty()) mean_s /= static_cast<double>(times_s.size());
  const nlohmann::json summary = {{"images", frame_ids.size()},
                                  {"observations", options.observations},
                                  {"noise_mm", options.noise_mm},
                                  {"s4", options.s4 && !options.thesis_only},
                                  {"s5", options.s5},
                                  {"single_limb", options.single_limb && !options.thesis_only},
                                  {"guided_ellipses", options.guided_ellipses},
                                  {"second_best", options.second_best},
                                  {"table", !options.no_table},
                                  {"thesis_only", options.thesis_only},
                                  {"scale_mm", options.scale_mm},
                                  {"reject_threshold", options.reject_threshold},
                                  {"min_visible_coverage", options.min_visible_coverage},
                                  {"symmetries", !options.no_symmetries},
                                  {"correct", correct},
                                  {"incorrect", incorrect},
                                  {"no_detection", no_detection},
                                  {"images_with_a_wrong_part", with_wrong_part},
                                  {"median_rotation_error_deg", Median(rotation_errors_deg)},
                                  {"median_translation_error_mm", Median(translation_errors_mm)},
                                  {"mean_time_s", mean_s},
                                  {"max_time_s", max_s}};
  cad::WriteFileAtomically(details,
                           nlohmann::json{{"summary", summary}, {"images", images}}.dump(1) + "\n");

  const bool observed_images = source ? source->reads == ObservationSource::Reads::kGreyImages
                                      : options.observations == "stereo";
  if (!options.quiet) {
    std::cout << fmt::format("palletlab recognize: {} images, {} detections → {} ({})\n",
                             frame_ids.size(),
                             results.size(),
                             options.out_csv,
                             details.string());
    if (with_truth > 0) {
      const auto percent = [&](int count) { return 100.0 * count / with_truth; };
      std::cout << fmt::format(
          "  correct {} ({:.1f} %), incorrect {} ({:.1f} %), no detection {} ({:.1f} %); images "
          "with "
          "a "
          "wrong part accepted {}\n",
          correct,
          percent(correct),
          incorrect,
          percent(incorrect),
          no_detection,
          percent(no_detection),
          with_wrong_part);
      std::cout << fmt::format("  median error {:.3f} mm, {:.3f}° over {} matched instances\n",
                               Median(translation_errors_mm),
                               Median(rotation_errors_deg),
                               translation_errors_mm.size());
    }
    std::cout << fmt::format(
        "  time per pair ({}matching): mean {:.2f} ms, max {:.2f} ms ({} matcher thread{})\n",
        observed_images ? "2-D stage, stereo and " : "",
        1e3 * mean_s,
        1e3 * max_s,
        options.threads,
        options.threads == 1 ? "" : "s");
  }
  out.images = static_cast<int>(frame_ids.size());
  out.detections = static_cast<int>(results.size());
  out.correct = correct;
  out.incorrect = incorrect;
  out.no_detection = no_detection;
  out.median_rotation_deg = Median(rotation_errors_deg);
  out.median_translation_mm = Median(translation_errors_mm);
  out.mean_time_s = mean_s;
  out.max_time_s = max_s;
  return out;
}

Command AddRecognizeCommand(CLI::App& parent) {
  auto options = std::make_shared<RecognizeCommandOptions>();
  CLI::App* app = parent.add_subcommand(
      "recognize",
      "Recognise the parts of every frame of a dataset with the wireframe matcher (thesis ch. 5) "
      "and write BOP results");
  app->add_option("--dataset", options->dataset_dir, "Dataset folder")->required();
  app->add_option("--models", options->models_dir, "Models folder; default: the dataset's models/");
  app->add_option("--out", options->out_csv, "BOP results CSV to write")->required();
  app->add_option("--details",
                  options->details_json,
                  "Per-image details JSON; default: --out with the extension .json");
  app->add_option("--observations",
                  options->observations,
                  "Observation source: stereo (2-D stage + stereo on the images) or truth (the "
                  "ground-truth wireframe and silhouette lines, to test the matcher alone)")
      ->check(CLI::IsMember({"truth", "stereo"}))
      ->capture_default_str();
  app->add_option("--calibration",
                  options->calibration,
                  "stereo: calibration file (calibration.yml format, e.g. from palletlab "
                  "calibrate); default the dataset's own");
  app->add_option("--noise-mm", options->noise_mm, "truth: Gaussian noise σ on the vertices, mm")
      ->check(NonNegative())
      ->capture_default_str();
  app->add_option("--seed", options->seed, "truth: seed of the noise")->capture_default_str();
  app->add_option("--min-visible",
                  options->min_visible_fraction,
                  "truth: smallest visible fraction of a feature in both views")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app->add_flag("--truth-silhouettes,!--no-truth-silhouettes",
                options->truth_silhouettes,
                "truth: add the silhouette lines of the parts' cylinders visible in both views, as "
                "stereo reconstructs them (needs the calibration, depth and masks; default on)");
  app->add_option("--frames", options->frames, "Only frames a to b − 1, as a:b");
  app->add_flag("--s4,!--no-s4",
                options->s4,
                "Use start preference function s4 (two circles on one axis; not in the thesis); "
                "on by default");
  app->add_flag("--s5", options->s5, "Use start preference function s5 (line + circle)");
  app->add_flag("--guided-ellipses,!--no-guided-ellipses",
                options->guided_ellipses,
                "stereo: complete in each image the ellipses the other image's ellipses predict "
                "(recog/guided_ellipses.h; default on; --no-guided-ellipses switches it off)");
  // On by default; --single-limb is kept so that earlier command lines still run.
  app->add_flag("--single-limb,!--no-single-limb",
                options->single_limb,
                "Hypotheses of lying solids of revolution from one silhouette line and the table "
                "(default on; --no-single-limb switches them off)");
  app->add_flag("--second-best",
                options->second_best,
                "Reject a best hypothesis that is not clearly "
                "better than a rival of another part (§7.6.4)");
  app->add_flag(
      "--thesis-only",
      options->thesis_only,
      "Switch off the matcher's additions to the thesis (rotation sweep for single circles, "
      "conflicts after the first refinement, passes on unexplained features, vertex pairs, "
      "visible-feature coverage, silhouette lines, single-limb hypotheses, straight edges as "
      "chords of circles, the ambiguity reject, distinctive evidence deciding conflicts, the final "
      "table limits, resting parts put on the table)");
  app->add_flag("--no-table", options->no_table, "Do not use the table plane (§5.7.2)");
  app->add_option("--threads", options->threads, "Threads for hypothesis testing; 0 = all cores")
      ->check(NonNegative())
      ->capture_default_str();
  app->add_option("--scale-mm", options->scale_mm, "Scale r of the matcher (Table 5-1), mm")
      ->check(Positive())
      ->capture_default_str();
  app->add_option("--reject", options->reject_threshold, "Reject threshold δ1 (Table 5-1)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app->add_option("--min-coverage",
                  options->min_visible_coverage,
                  "Least visible-feature coverage of an accepted part; 0 = off")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app->add_option("--final-below-r",
                  options->final_table_below_r,
                  "Reject an accepted part whose lowest point lies more than this many r below "
                  "the table and that cannot be put on it (MatcherOptions::"
                  "final_table_below_factor); 0 = off")
      ->check(NonNegative())
      ->capture_default_str();
  app->add_option("--max-passes",
                  options->max_passes,
                  "Passes of hypothesis generation and testing, each on the observed features "
                  "the parts accepted so far leave unexplained (MatcherOptions::max_passes; "
                  "each pass uses up to three start features)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app->add_option("--max-float-r",
                  options->max_float_r,
                  "Reject an accepted part whose lowest point lies more than this many r above "
                  "the table and that cannot be put on it (MatcherOptions::max_float_r; a part "
                  "lying on another is lost too); 0 = off")
      ->check(NonNegative())
      ->capture_default_str();
  app->add_flag("--rest-checks-in-refinement,!--no-rest-checks-in-refinement",
                options->rest_checks_in_refinement,
                "The sunk and floating checks after each refinement round too, before its "
                "conflicts (MatcherOptions::rest_checks_in_refinement; default on)");
  app->add_flag("--no-symmetries",
                options->no_symmetries,
                "Remove only exact duplicate hypotheses, not symmetric ones (§6.4)");
  app->add_flag("--debug", options->debug, "Log the matcher's per-stage statistics");
  return {app, [options] { RecognizeDataset(*options); }};
}

}  // namespace palletlab::tools
