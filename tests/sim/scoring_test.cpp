// Scoring end to end on a tiny rendered dataset (2 frames of 128 × 96 px, 1 sample per pixel,
// parts with discrete and continuous symmetries): the truth scored against itself and against
// itself composed with every symmetry scores perfectly; shifted, wrong and missing estimates
// score as expected; results naming unknown frames are errors naming the CSV line.
#include "sim/scoring.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "scenes/dataset_spec.h"
#include "scenes/default_rig.h"
#include "sim/dataset_generation.h"
#include "tests/scenes/dataset_fixtures.h"

namespace palletlab::sim {
namespace {

using ::testing::HasSubstr;

class ScoringTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new scenes::testing::TempFolder("scoring");
    scenes::DatasetSpec spec;
    spec.generator = "random_pallet";
    spec.seed = 5;
    scenes::DefaultRigOptions rig;
    rig.width_px = 128;
    rig.height_px = 96;
    rig.margin_px = 2;
    spec.base.rig = scenes::DefaultRig(rig);
    spec.base.render.samples_per_pixel = 1;
    spec.random_pallet.frames = 2;
    spec.random_pallet.parts = {{"pin", 1.0}, {"hex_prism_bore", 1.0}, {"l_bracket", 1.0}};
    spec.random_pallet.min_parts = 2;
    spec.random_pallet.max_parts = 3;
    DatasetGenerationOptions options;
    options.out_folder = Folder().string();
    options.ground_truth.exact_samples_per_axis = 1;
    GenerateDataset(options, spec);
  }
  static void TearDownTestSuite() {
    delete folder_;
    folder_ = nullptr;
  }
  static std::filesystem::path Folder() { return folder_->Path() / "dataset"; }
  static std::vector<scenes::BopResult> Truth() {
    return ResultsFromTruth(scenes::DatasetReader(Folder()));
  }

  static scenes::testing::TempFolder* folder_;
};

scenes::testing::TempFolder* ScoringTest::folder_ = nullptr;

const ScoringOptions& Defaults() {
  static const ScoringOptions options;
  return options;
}

ScoringOptions WithoutVsd() {
  ScoringOptions options;
  options.compute_vsd = false;
  return options;
}

ScoringOptions BadVisibility() {
  ScoringOptions options;
  options.min_visib_fract = 2.0;
  return options;
}

void ExpectPerfect(const ScoreReport& report) {
  ASSERT_GT(report.overall.targets, 0);
  EXPECT_EQ(report.overall.correct, report.overall.targets);
  EXPECT_EQ(report.overall.incorrect, 0);
  EXPECT_EQ(report.overall.no_detection, 0);
  EXPECT_NEAR(report.overall.ar, 1.0, 1e-12);
  EXPECT_NEAR(report.overall.ar_vsd, 1.0, 1e-12);
  EXPECT_NEAR(report.overall.ar_mssd, 1.0, 1e-12);
  EXPECT_NEAR(report.overall.ar_mspd, 1.0, 1e-12);
  for (double recall : report.overall.mssd_mm_recall) EXPECT_NEAR(recall, 1.0, 1e-12);
  for (const TargetScore& target : report.targets) {
    ASSERT_TRUE(target.pose) << target;
    EXPECT_NEAR(target.pose->rotation_deg, 0.0, 1e-4) << target;
    EXPECT_NEAR(target.pose->translation_mm, 0.0, 1e-6) << target;
    // Continuous symmetries are sampled at 1°: MSSD within half a step at the diameter.
    EXPECT_NEAR(target.pose->mssd_mm, 0.0, 0.5) << target;
    for (double vsd : target.pose->vsd) EXPECT_NEAR(vsd, 0.0, 0.02) << target;
  }
}

TEST_F(ScoringTest, TruthAgainstItselfIsPerfect) {
  const std::vector<scenes::BopResult> truth = Truth();
  const ScoreReport report = ScoreResults(Defaults(), Folder(), truth);
  ExpectPerfect(report);
  for (const TargetScore& target : report.targets) {
    EXPECT_NEAR(target.pose->add_mm, 0.0, 1e-6) << target;
    EXPECT_NEAR(target.pose->adds_mm, 0.0, 1e-6) << target;
    for (double vsd : target.pose->vsd) EXPECT_NEAR(vsd, 0.0, 1e-12) << target;
  }
  EXPECT_EQ(report.frames.size(), 2u);
  EXPECT_EQ(report.confusion.no_detection.size(), 0u);
  // Every stratum axis is present; each part's row of the confusion matrix has its targets.
  std::set<std::string> axes;
  for (const Stratum& stratum : report.strata) axes.insert(stratum.axis);
  EXPECT_THAT(axes, ::testing::IsSupersetOf({"part", "stable_pose", "visib_fract"}));
  for (const TargetScore& target : report.targets)
    EXPECT_GE((report.confusion.count.at({target.obj_id, target.obj_id})), 1);
}

TEST_F(ScoringTest, TruthComposedWithEachSymmetryIsPerfect) {
  const scenes::DatasetReader dataset(Folder());
  const std::map<int, scenes::ModelInfo> infos = dataset.ReadModelsInfo();
  size_t most = 1;
  for (const auto& [obj_id, info] : infos) most = std::max(most, info.symmetries.discrete.size());
  for (size_t k = 0; k < most; ++k) {
    std::vector<scenes::BopResult> results = Truth();
    for (scenes::BopResult& result : results) {
      const cad::SymmetryGroup& group = infos.at(result.obj_id).symmetries;
      Eigen::Isometry3d symmetry = group.discrete[k % group.discrete.size()];
      for (const cad::ContinuousSymmetry& axis : group.continuous) {
        Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
        turn.linear() = Eigen::AngleAxisd(0.1 + k, axis.axis).toRotationMatrix();
        turn.translation() = axis.offset_mm - turn.linear() * axis.offset_mm;
        symmetry = symmetry * turn;
      }
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = result.cam_R_m2c;
      pose.translation() = result.cam_t_m2c_mm;
      pose = pose * symmetry;
      result.cam_R_m2c = pose.linear();
      result.cam_t_m2c_mm = pose.translation();
    }
    SCOPED_TRACE("symmetry " + std::to_string(k));
    ExpectPerfect(ScoreResults(Defaults(), Folder(), results));
  }
}

TEST_F(ScoringTest, ShiftedPoseGivesTheShiftAndTheAbsoluteRecallStep) {
  std::vector<scenes::BopResult> results = Truth();
  for (scenes::BopResult& result : results) result.cam_t_m2c_mm += Eigen::Vector3d(0, 3, 0);
  const ScoreReport report = ScoreResults(WithoutVsd(), Folder(), results);
  EXPECT_EQ(report.overall.correct, report.overall.targets);
  for (const TargetScore& target : report.targets) {
    ASSERT_TRUE(target.pose);
    EXPECT_NEAR(target.pose->translation_mm, 3.0, 1e-9) << target;
    EXPECT_NEAR(target.pose->mssd_mm, 3.0, 1e-9) << target;
    EXPECT_NEAR(target.pose->add_mm, 3.0, 1e-9) << target;
  }
  // Thresholds 2, 4, ... mm: a 3 mm error fails the first and passes the rest.
  EXPECT_NEAR(report.overall.mssd_mm_recall[0], 0.0, 1e-12);
  EXPECT_NEAR(report.overall.mssd_mm_recall[1], 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(report.overall.ar_vsd));
}

TEST_F(ScoringTest, WrongPartAndMissingEstimatesCountAsTheThesisDefines) {
  const std::vector<scenes::BopResult> truth = Truth();
  ASSERT_GE(truth.size(), 2u);
  // Frame 0 loses every estimate; the first estimate of frame 1 names another part.
  std::vector<scenes::BopResult> results;
  int wrong_obj = 0;
  int true_obj = 0;
  for (const scenes::BopResult& result : truth) {
    if (result.im_id == 0) continue;
    results.push_back(result);
  }
  ASSERT_FALSE(results.empty());
  true_obj = results[0].obj_id;
  const scenes::DatasetReader dataset(Folder());
  for (const auto& [obj_id, info] : dataset.ReadModelsInfo()) {
    // A part absent from the frame (the same part twice would be a duplicate, not incorrect).
    bool in_frame = false;
    for (const scenes::BopResult& result : results) in_frame |= result.obj_id == obj_id;
    if (!in_frame) wrong_obj = obj_id;
  }
  ASSERT_NE(wrong_obj, 0) << "every model is in frame 1";
  results[0].obj_id = wrong_obj;
  const ScoreReport report = ScoreResults(WithoutVsd(), Folder(), results);
  const int frame0_targets = report.frames[0].targets;
  EXPECT_EQ(report.frames[0].no_detection, frame0_targets);
  EXPECT_EQ(report.frames[1].incorrect, 1);
  EXPECT_EQ(report.overall.correct, report.overall.targets - frame0_targets - 1);
  EXPECT_GE((report.confusion.count.at({true_obj, wrong_obj})), 1);
  EXPECT_LT(report.overall.ar, 1.0);
}

TEST_F(ScoringTest, ResultsNamingUnknownFramesOrPartsAreErrorsWithTheCsvLine) {
  std::vector<scenes::BopResult> results = Truth();
  results[0].im_id = 77;
  try {
    ScoreResults(Defaults(), Folder(), results);
    FAIL() << "no error";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("CSV line 2"));
    EXPECT_THAT(error.what(), HasSubstr("im_id 77"));
  }
  results = Truth();
  results[1].obj_id = 999;
  EXPECT_THROW(
      {
        try {
          ScoreResults(Defaults(), Folder(), results);
        } catch (const std::runtime_error& error) {
          EXPECT_THAT(error.what(), HasSubstr("CSV line 3"));
          throw;
        }
      },
      std::runtime_error);
  EXPECT_THROW(ScoreResults(BadVisibility(), Folder(), Truth()), std::invalid_argument);
}

TEST(Scoring, SweepDatasetsAreStratifiedByTheirAxis) {
  const scenes::testing::TempFolder folder("scoring_sweep");
  scenes::DatasetSpec spec = scenes::BuiltInDatasetSpec("sweep_occlusion");
  scenes::DefaultRigOptions rig;
  rig.width_px = 96;
  rig.height_px = 72;
  rig.margin_px = 2;
  spec.base.rig = scenes::DefaultRig(rig);
  spec.base.render.samples_per_pixel = 1;
  spec.sweep.values = {-60.0, 60.0};
  DatasetGenerationOptions options;
  options.out_folder = (folder.Path() / "dataset").string();
  options.ground_truth.exact_samples_per_axis = 1;
  GenerateDataset(options, spec);
  const std::vector<scenes::BopResult> truth =
      ResultsFromTruth(scenes::DatasetReader(folder.Path() / "dataset"));
  const ScoreReport report = ScoreResults(WithoutVsd(), folder.Path() / "dataset", truth);
  EXPECT_EQ(report.sweep_axis, "occlusion");
  ASSERT_EQ(report.frames.size(), 2u);
  EXPECT_EQ(report.frames[0].sweep_value, std::optional<double>(-60.0));
  EXPECT_EQ(report.frames[1].sweep_value, std::optional<double>(60.0));
  std::set<std::string> labels;
  for (const Stratum& stratum : report.strata) {
    if (stratum.axis == "occlusion") labels.insert(stratum.label);
  }
  EXPECT_THAT(labels, ::testing::ElementsAre("-60", "60"));
}

}  // namespace
}  // namespace palletlab::sim
