#include "sim/scoring.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <stdexcept>

#include "scenes/dataset_spec.h"
#include "sim/result_matching.h"

namespace palletlab::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInfinity = std::numeric_limits<double>::infinity();

Eigen::Isometry3d PoseOf(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation_mm) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = rotation;
  pose.translation() = translation_mm;
  return pose;
}

void CheckIncreasingPositive(const std::vector<double>& values, const char* field) {
  if (values.empty())
    throw std::invalid_argument(std::string("ScoringOptions::") + field + " is empty");
  for (size_t i = 0; i < values.size(); ++i) {
    if (!(values[i] > 0.0) || (i > 0 && !(values[i] > values[i - 1])))
      throw std::invalid_argument(std::string("ScoringOptions::") + field +
                                  " must be positive and increasing");
  }
}

double Median(std::vector<double> values) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const size_t mid = values.size() / 2;
  return values.size() % 2 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
}

double Mean(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

// The frame's values on the sweep axis, when the dataset was made by the sweep generator.
std::vector<double> SweepValues(const scenes::DatasetInfo& info, std::string* axis) {
  try {
    const scenes::DatasetSpec spec = scenes::DatasetSpecFromJson(info.spec_json, "dataset.json");
    if (spec.generator != "sweep") return {};
    *axis = spec.sweep.axis;
    return spec.sweep.Values();
  } catch (const std::exception& error) {
    // A spec this version cannot read still scores; it only loses the sweep strata.
    spdlog::warn("score: the dataset spec in dataset.json is not readable ({}); no sweep strata",
                 error.what());
    return {};
  }
}

std::string VisibBinLabel(const std::vector<double>& edges, double visib_fract) {
  for (size_t k = edges.size(); k-- > 0;) {
    if (visib_fract >= edges[k]) {
      const double upper = k + 1 < edges.size() ? edges[k + 1] : 1.0;
      return fmt::format("[{:.2f}, {:.2f}{}", edges[k], upper, k + 1 < edges.size() ? ")" : "]");
    }
  }
  return "below " + fmt::format("{:.2f}", edges.front());
}

// Hits of one metric at each threshold: MatchGreedy per threshold, a target hit when matched.
void AddHits(const std::vector<double>& scores,
             const Eigen::MatrixXd& errors,
             const std::vector<double>& thresholds,
             const std::vector<int>& target_index_of_truth,
             std::vector<TargetScore>& targets,
             std::vector<bool> TargetScore::*hits) {
  for (double threshold : thresholds) {
    const std::vector<int> matched = MatchGreedy(scores, errors, threshold);
    for (size_t g = 0; g < matched.size(); ++g) {
      if (target_index_of_truth[g] >= 0)
        (targets[target_index_of_truth[g]].*hits).push_back(matched[g] != -1);
    }
  }
}

double HitFraction(const std::vector<const TargetScore*>& targets,
                   std::vector<bool> TargetScore::*hits,
                   size_t index) {
  if (targets.empty()) return kNaN;
  int hit = 0;
  for (const TargetScore* target : targets) hit += (target->*hits)[index] ? 1 : 0;
  return static_cast<double>(hit) / static_cast<double>(targets.size());
}

}  // namespace

void ScoringOptions::Check() const {
  if (!(min_visib_fract >= 0.0 && min_visib_fract <= 1.0))
    throw std::invalid_argument("ScoringOptions::min_visib_fract must be in [0, 1]");
  pose_errors.Check();
  vsd.Check();
  CheckIncreasingPositive(vsd_thresholds, "vsd_thresholds");
  CheckIncreasingPositive(mssd_thresholds, "mssd_thresholds");
  CheckIncreasingPositive(mspd_thresholds_px, "mspd_thresholds_px");
  CheckIncreasingPositive(mssd_thresholds_mm, "mssd_thresholds_mm");
  if (visib_bin_edges.empty())
    throw std::invalid_argument("ScoringOptions::visib_bin_edges is empty");
  for (size_t i = 1; i < visib_bin_edges.size(); ++i) {
    if (!(visib_bin_edges[i] > visib_bin_edges[i - 1]))
      throw std::invalid_argument("ScoringOptions::visib_bin_edges must be increasing");
  }
}

RecallSummary Summarise(const ScoringOptions& options,
                        const std::vector<const TargetScore*>& targets) {
  RecallSummary summary;
  summary.targets = static_cast<int>(targets.size());
  std::vector<double> rotations;
  std::vector<double> translations;
  for (const TargetScore* target : targets) {
    summary.correct += target->correct ? 1 : 0;
    summary.no_detection += target->no_detection ? 1 : 0;
    summary.incorrect += target->incorrect_charged;
    if (target->pose) {
      rotations.push_back(target->pose->rotation_deg);
      translations.push_back(target->pose->translation_mm);
    }
  }
  summary.median_rotation_deg = Median(rotations);
  summary.median_translation_mm = Median(translations);
  for (size_t k = 0; k < options.mssd_thresholds.size(); ++k)
    summary.mssd_recall.push_back(HitFraction(targets, &TargetScore::mssd_hits, k));
  for (size_t k = 0; k < options.mspd_thresholds_px.size(); ++k)
    summary.mspd_recall.push_back(HitFraction(targets, &TargetScore::mspd_hits, k));
  for (size_t k = 0; k < options.mssd_thresholds_mm.size(); ++k)
    summary.mssd_mm_recall.push_back(HitFraction(targets, &TargetScore::mssd_mm_hits, k));
  summary.ar_mssd = Mean(summary.mssd_recall);
  summary.ar_mspd = Mean(summary.mspd_recall);
  if (options.compute_vsd) {
    const size_t thresholds = options.vsd_thresholds.size();
    std::vector<double> all;
    for (size_t k = 0; k < thresholds; ++k) {
      std::vector<double> over_taus;
      for (size_t tau = 0; tau < options.vsd.taus.size(); ++tau)
        over_taus.push_back(HitFraction(targets, &TargetScore::vsd_hits, tau * thresholds + k));
      summary.vsd_recall.push_back(Mean(over_taus));
      all.insert(all.end(), over_taus.begin(), over_taus.end());
    }
    summary.ar_vsd = Mean(all);
    summary.ar = (summary.ar_vsd + summary.ar_mssd + summary.ar_mspd) / 3.0;
  } else {
    summary.ar_vsd = kNaN;
    summary.ar = (summary.ar_mssd + summary.ar_mspd) / 2.0;
  }
  return summary;
}

ScoreReport ScoreResults(const ScoringOptions& options,
                         const std::filesystem::path& dataset_folder,
                         const std::vector<scenes::BopResult>& results) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const scenes::DatasetReader dataset(dataset_folder);
  if (!dataset.FrameIds().empty() && !dataset.HasGroundTruth()) {
    throw std::runtime_error(dataset_folder.string() +
                             ": the dataset has no ground truth (no scene_gt_left.json in its "
                             "scene folders): nothing to score against");
  }
  ScoreReport report;
  report.options = options;
  report.results_total = static_cast<int>(results.size());

  // Models: mesh and wireframe from the files, diameter and symmetries from models_info.json.
  const std::map<int, scenes::ModelInfo> infos = dataset.ReadModelsInfo();
  std::map<int, cad::Part> parts;
  std::map<int, PoseErrorModel> error_models;
  for (cad::Part& part : dataset.ReadModels()) {
    const auto info = infos.find(part.obj_id);
    if (info == infos.end())
      throw std::runtime_error("models_info.json lacks obj_id " + std::to_string(part.obj_id));
    report.part_names[part.obj_id] = part.name;
    error_models.emplace(
        part.obj_id,
        MakePoseErrorModel(
            options.pose_errors, part.mesh, info->second.diameter_mm, info->second.symmetries));
    parts.emplace(part.obj_id, std::move(part));
  }

  // Results by frame, checked against the dataset.
  const std::vector<int> frame_ids = dataset.FrameIds();
  const std::set<int> known_frames(frame_ids.begin(), frame_ids.end());
  std::map<int, std::vector<int>> results_of_frame;
  for (size_t i = 0; i < results.size(); ++i) {
    const scenes::BopResult& result = results[i];
    const std::string where = fmt::format("result {} (CSV line {})", i + 1, i + 2);
    if (!known_frames.count(result.im_id))
      throw std::runtime_error(where + ": im_id " + std::to_string(result.im_id) +
                               " is not a frame of the dataset");
    if (dataset.SceneIdOf(result.im_id) != result.scene_id)
      throw std::runtime_error(where + ": im_id " + std::to_string(result.im_id) +
                               " lies in scene " + std::to_string(dataset.SceneIdOf(result.im_id)) +
                               ", not scene " + std::to_string(result.scene_id));
    if (!parts.count(result.obj_id))
      throw std::runtime_error(where + ": obj_id " + std::to_string(result.obj_id) +
                               " is not a model of the dataset");
    results_of_frame[result.im_id].push_back(static_cast<int>(i));
  }

  const std::vector<double> sweep_values = SweepValues(dataset.Info(), &report.sweep_axis);
  const scenes::StereoCalibration calibration = dataset.ReadCalibration();
  std::optional<CameraRays> rays;

  for (int im_id : frame_ids) {
    const auto frame_results = results_of_frame.find(im_id);
    if (options.only_frames_with_results && frame_results == results_of_frame.end()) continue;
    if (!options.im_ids.empty() &&
        std::find(options.im_ids.begin(), options.im_ids.end(), im_id) == options.im_ids.end())
      continue;
    const scenes::FrameTruth truth = dataset.ReadFrameTruth(im_id);
    FrameScore frame;
    frame.im_id = im_id;
    frame.scene_id = dataset.SceneIdOf(im_id);
    if (im_id < static_cast<int>(sweep_values.size())) frame.sweep_value = sweep_values[im_id];
    if (frame_results != results_of_frame.end()) frame.estimates = frame_results->second;
    for (int e : frame.estimates) frame.time_s = std::max(frame.time_s, results[e].time_s);

    // Identity (thesis §6.1).
    const scenes::ViewTruth& view = truth.left;
    const int instance_count = static_cast<int>(view.gt.size());
    std::vector<MatchEstimate> estimates;
    std::vector<double> scores;
    for (int e : frame.estimates) {
      estimates.push_back({results[e].obj_id, results[e].score, results[e].cam_t_m2c_mm});
      scores.push_back(results[e].score);
    }
    std::vector<MatchTruth> truths;
    std::vector<Eigen::Isometry3d> cam_from_gt;
    for (int g = 0; g < instance_count; ++g) {
      truths.push_back({view.gt[g].obj_id,
                        view.gt_info[g].visib_fract >= options.min_visib_fract,
                        view.gt[g].cam_t_m2c_mm});
      cam_from_gt.push_back(PoseOf(view.gt[g].cam_R_m2c, view.gt[g].cam_t_m2c_mm));
    }
    const IdentityResult identity = ClassifyIdentity(estimates, truths);
    std::vector<int> target_index_of_truth(instance_count, -1);
    for (int g = 0; g < instance_count; ++g) {
      if (!truths[g].is_target) continue;
      TargetScore target;
      target.im_id = im_id;
      target.scene_id = frame.scene_id;
      target.gt_index = g;
      target.obj_id = truths[g].obj_id;
      target.visib_fract = view.gt_info[g].visib_fract;
      if (g < static_cast<int>(truth.world.size())) {
        target.stable_pose = truth.world[g].stable_pose;
        target.yaw_deg = truth.world[g].yaw_deg;
      }
      target.correct = identity.correct[g];
      target.no_detection = identity.no_detection[g];
      target_index_of_truth[g] = static_cast<int>(report.targets.size());
      report.targets.push_back(target);
    }
    for (size_t k = 0; k < estimates.size(); ++k) {
      const int charged = identity.truth_charged[k];
      if (charged >= 0) ++report.targets[target_index_of_truth[charged]].incorrect_charged;
      bool matched = false;
      bool to_target = false;
      for (int g = 0; g < instance_count; ++g) {
        if (identity.estimate_of_truth[g] == static_cast<int>(k)) {
          matched = true;
          to_target = truths[g].is_target;
        }
      }
      frame.estimate_status.push_back(identity.duplicate[k] ? EstimateStatus::kDuplicate
                                      : !matched            ? EstimateStatus::kIncorrect
                                      : to_target           ? EstimateStatus::kCorrect
                                                            : EstimateStatus::kIgnored);
    }

    // Distance maps for VSD: the test depth and, lazily, each instance at its true pose.
    std::optional<DistanceMap> test_map;
    std::map<int, DistanceMap> truth_maps;
    if (options.compute_vsd) {
      scenes::PinholeCamera camera = calibration.rig.left;
      camera.intrinsics = {view.camera.cam_K(0, 0),
                           view.camera.cam_K(1, 1),
                           view.camera.cam_K(0, 2),
                           view.camera.cam_K(1, 2)};
      camera.world_from_cam = Eigen::Isometry3d::Identity();
      if (!rays || rays->Camera().intrinsics.fx != camera.intrinsics.fx ||
          rays->Camera().intrinsics.cx != camera.intrinsics.cx ||
          rays->Camera().intrinsics.cy != camera.intrinsics.cy ||
          rays->Camera().intrinsics.fy != camera.intrinsics.fy) {
        rays.emplace(camera);
      }
    }
    const double mspd_scale = calibration.rig.left.width_px / 640.0;

    // Pose: BOP's top-n estimates per object against every instance of the same object.
    const std::vector<int> top = TopEstimatesPerObject(estimates, truths);
    const Eigen::Index rows = static_cast<Eigen::Index>(top.size());
    Eigen::MatrixXd mssd = Eigen::MatrixXd::Constant(rows, instance_count, kInfinity);
    Eigen::MatrixXd mspd = mssd;
    std::vector<Eigen::MatrixXd> vsd(options.compute_vsd ? options.vsd.taus.size() : 0, mssd);
    std::vector<double> top_scores;
    for (Eigen::Index r = 0; r < rows; ++r) {
      const int k = top[r];
      const scenes::BopResult& result = results[frame.estimates[k]];
      top_scores.push_back(result.score);
      const Eigen::Isometry3d cam_from_est = PoseOf(result.cam_R_m2c, result.cam_t_m2c_mm);
      const PoseErrorModel& model = error_models.at(result.obj_id);
      std::optional<DistanceMap> estimate_map;
      for (int g = 0; g < instance_count; ++g) {
        if (truths[g].obj_id != result.obj_id) continue;
        mssd(r, g) = MssdError(model, cam_from_est, cam_from_gt[g]);
        mspd(r, g) = MspdError(model, view.camera.cam_K, cam_from_est, cam_from_gt[g]);
        if (!options.compute_vsd) continue;
        if (!test_map) {
          const std::filesystem::path depth_file = dataset_folder /
                                                   scenes::SceneFolder(frame.scene_id) /
                                                   scenes::DepthFile(scenes::Side::kLeft, im_id);
          test_map = DistanceMapFromDepth(
              *rays, scenes::ReadDepthPngFile(depth_file), view.camera.depth_scale);
        }
        if (!estimate_map)
          estimate_map = RenderDistanceMap(*rays, parts.at(result.obj_id).mesh, cam_from_est);
        if (!truth_maps.count(g))
          truth_maps.emplace(
              g, RenderDistanceMap(*rays, parts.at(result.obj_id).mesh, cam_from_gt[g]));
        const std::vector<double> errors =
            VsdErrors(options.vsd, *test_map, *estimate_map, truth_maps.at(g), model.diameter_mm);
        for (size_t tau = 0; tau < errors.size(); ++tau) vsd[tau](r, g) = errors[tau];
      }
    }
    // Recall hits at each threshold (BOP: matching per threshold).
    auto hits_relative = [&](const std::vector<double>& fractions,
                             const Eigen::MatrixXd& errors,
                             std::vector<bool> TargetScore::*hits) {
      // Thresholds relative to each instance's diameter: divide the errors instead.
      Eigen::MatrixXd relative = errors;
      for (int g = 0; g < instance_count; ++g)
        relative.col(g) /= error_models.at(truths[g].obj_id).diameter_mm;
      AddHits(top_scores, relative, fractions, target_index_of_truth, report.targets, hits);
    };
    hits_relative(options.mssd_thresholds, mssd, &TargetScore::mssd_hits);
    std::vector<double> mspd_thresholds;
    for (double px : options.mspd_thresholds_px) mspd_thresholds.push_back(px * mspd_scale);
    AddHits(top_scores,
            mspd,
            mspd_thresholds,
            target_index_of_truth,
            report.targets,
            &TargetScore::mspd_hits);
    AddHits(top_scores,
            mssd,
            options.mssd_thresholds_mm,
            target_index_of_truth,
            report.targets,
            &TargetScore::mssd_mm_hits);
    for (const Eigen::MatrixXd& errors : vsd) {
      AddHits(top_scores,
              errors,
              options.vsd_thresholds,
              target_index_of_truth,
              report.targets,
              &TargetScore::vsd_hits);
    }

    // Errors of the identity match of each correct target.
    for (int g = 0; g < instance_count; ++g) {
      if (target_index_of_truth[g] < 0 || !identity.correct[g]) continue;
      const int k = identity.estimate_of_truth[g];
      const scenes::BopResult& result = results[frame.estimates[k]];
      const Eigen::Isometry3d cam_from_est = PoseOf(result.cam_R_m2c, result.cam_t_m2c_mm);
      const PoseErrorModel& model = error_models.at(result.obj_id);
      PoseScore pose;
      pose.estimate = frame.estimates[k];
      const RotationTranslationError rt = SymmetricPoseError(model, cam_from_est, cam_from_gt[g]);
      pose.rotation_deg = rt.rotation_deg;
      pose.translation_mm = rt.translation_mm;
      pose.add_mm = AddError(model, cam_from_est, cam_from_gt[g]);
      pose.adds_mm = AddSError(model, cam_from_est, cam_from_gt[g]);
      const auto row = std::find(top.begin(), top.end(), k);
      if (row != top.end()) {
        const Eigen::Index r = row - top.begin();
        pose.mssd_mm = mssd(r, g);
        pose.mspd_px = mspd(r, g);
        for (const Eigen::MatrixXd& errors : vsd) pose.vsd.push_back(errors(r, g));
      } else {
        pose.mssd_mm = MssdError(model, cam_from_est, cam_from_gt[g]);
        pose.mspd_px = MspdError(model, view.camera.cam_K, cam_from_est, cam_from_gt[g]);
      }
      report.targets[target_index_of_truth[g]].pose = pose;
    }

    // Frame counts.
    std::vector<const TargetScore*> frame_targets;
    for (int g = 0; g < instance_count; ++g) {
      if (target_index_of_truth[g] >= 0)
        frame_targets.push_back(&report.targets[target_index_of_truth[g]]);
    }
    const RecallSummary frame_summary = Summarise(options, frame_targets);
    frame.targets = frame_summary.targets;
    frame.correct = frame_summary.correct;
    frame.no_detection = frame_summary.no_detection;
    frame.incorrect = identity.incorrect;
    frame.average_recall = frame_targets.empty() ? 1.0 : frame_summary.ar;
    // Wrong estimates in an image without targets go to the confusion matrix's row 0.
    for (size_t k = 0; k < estimates.size(); ++k) {
      if (frame.estimate_status[k] == EstimateStatus::kIncorrect && identity.truth_charged[k] < 0)
        ++report.confusion.count[{0, estimates[k].obj_id}];
    }
    for (size_t k = 0; k < estimates.size(); ++k) {
      const int charged = identity.truth_charged[k];
      if (charged >= 0) ++report.confusion.count[{truths[charged].obj_id, estimates[k].obj_id}];
    }
    report.frames.push_back(frame);
  }

  // Confusion matrix rows and the thesis's entries per row.
  std::set<int> ids;
  for (const auto& [obj_id, name] : report.part_names) ids.insert(obj_id);
  for (const TargetScore& target : report.targets) {
    if (target.correct) ++report.confusion.count[{target.obj_id, target.obj_id}];
    if (target.no_detection) ++report.confusion.no_detection[target.obj_id];
  }
  for (const auto& [cell, count] : report.confusion.count) {
    ids.insert(cell.first);
    report.confusion.entries[cell.first] += count;
  }
  for (const auto& [obj_id, count] : report.confusion.no_detection)
    report.confusion.entries[obj_id] += count;
  report.confusion.obj_ids.assign(ids.begin(), ids.end());

  // Strata.
  std::vector<const TargetScore*> all;
  std::map<std::pair<std::string, std::string>, std::vector<const TargetScore*>> groups;
  std::map<int, std::optional<double>> sweep_of_frame;
  for (const FrameScore& frame : report.frames) sweep_of_frame[frame.im_id] = frame.sweep_value;
  for (const TargetScore& target : report.targets) {
    all.push_back(&target);
    const std::string name = report.part_names.at(target.obj_id);
    groups[{"part", name}].push_back(&target);
    groups[{"stable_pose",
            target.stable_pose < 0 ? name + " (explicit)"
                                   : fmt::format("{} #{}", name, target.stable_pose)}]
        .push_back(&target);
    groups[{"visib_fract", VisibBinLabel(options.visib_bin_edges, target.visib_fract)}].push_back(
        &target);
    if (const std::optional<double>& value = sweep_of_frame[target.im_id])
      groups[{report.sweep_axis, fmt::format("{:g}", *value)}].push_back(&target);
  }
  report.overall = Summarise(options, all);
  // Images without targets still contribute their wrong estimates to the overall count.
  for (const auto& [cell, count] : report.confusion.count) {
    if (cell.first == 0) report.overall.incorrect += count;
  }
  for (const auto& [key, members] : groups)
    report.strata.push_back({key.first, key.second, Summarise(options, members)});
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

std::vector<scenes::BopResult> ResultsFromTruth(const scenes::DatasetReader& dataset) {
  std::vector<scenes::BopResult> results;
  for (int im_id : dataset.FrameIds()) {
    const scenes::FrameTruth truth = dataset.ReadFrameTruth(im_id);
    for (const scenes::GtPose& gt : truth.left.gt) {
      scenes::BopResult result;
      result.scene_id = dataset.SceneIdOf(im_id);
      result.im_id = im_id;
      result.obj_id = gt.obj_id;
      result.score = 1.0;
      result.cam_R_m2c = gt.cam_R_m2c;
      result.cam_t_m2c_mm = gt.cam_t_m2c_mm;
      result.time_s = -1.0;
      results.push_back(result);
    }
  }
  return results;
}

std::ostream& operator<<(std::ostream& os, EstimateStatus status) {
  switch (status) {
    case EstimateStatus::kCorrect:
      return os << "correct";
    case EstimateStatus::kIncorrect:
      return os << "incorrect";
    case EstimateStatus::kIgnored:
      return os << "ignored";
    case EstimateStatus::kDuplicate:
      return os << "duplicate";
  }
  return os << "EstimateStatus(" << static_cast<int>(status) << ")";
}

std::ostream& operator<<(std::ostream& os, const PoseScore& score) {
  return os << "PoseScore{estimate=" << score.estimate << ", rotation_deg=" << score.rotation_deg
            << ", translation_mm=" << score.translation_mm << ", add_mm=" << score.add_mm
            << ", adds_mm=" << score.adds_mm << ", mssd_mm=" << score.mssd_mm
            << ", mspd_px=" << score.mspd_px << ", vsd=" << score.vsd.size() << " values}";
}

std::ostream& operator<<(std::ostream& os, const TargetScore& score) {
  os << "TargetScore{im_id=" << score.im_id << ", gt_index=" << score.gt_index
     << ", obj_id=" << score.obj_id << ", visib_fract=" << score.visib_fract
     << ", correct=" << score.correct << ", no_detection=" << score.no_detection
     << ", incorrect_charged=" << score.incorrect_charged;
  if (score.pose) os << ", " << *score.pose;
  return os << "}";
}

std::ostream& operator<<(std::ostream& os, const FrameScore& score) {
  return os << "FrameScore{im_id=" << score.im_id << ", estimates=" << score.estimates.size()
            << ", targets=" << score.targets << ", correct=" << score.correct
            << ", incorrect=" << score.incorrect << ", no_detection=" << score.no_detection
            << ", average_recall=" << score.average_recall << ", time_s=" << score.time_s << "}";
}

std::ostream& operator<<(std::ostream& os, const RecallSummary& summary) {
  return os << "RecallSummary{targets=" << summary.targets << ", correct=" << summary.correct
            << ", incorrect=" << summary.incorrect << ", no_detection=" << summary.no_detection
            << ", ar=" << summary.ar << ", ar_vsd=" << summary.ar_vsd
            << ", ar_mssd=" << summary.ar_mssd << ", ar_mspd=" << summary.ar_mspd << "}";
}

std::ostream& operator<<(std::ostream& os, const ScoringOptions& options) {
  return os << "ScoringOptions{min_visib_fract=" << options.min_visib_fract
            << ", only_frames_with_results=" << options.only_frames_with_results
            << ", compute_vsd=" << options.compute_vsd << ", " << options.pose_errors << ", "
            << options.vsd << "}";
}

}  // namespace palletlab::sim
