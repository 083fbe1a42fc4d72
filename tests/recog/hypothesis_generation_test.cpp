#include "recog/hypothesis_generation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "cad/part_catalogue.h"
#include "recog/symmetric_pose.h"
#include "recog/wireframe_matcher.h"

namespace palletlab::recog {
namespace {

using ::testing::HasSubstr;

const std::vector<MatcherModel>& Models() {
  static const std::vector<MatcherModel> models = PrepareModels(cad::BuildCatalogue({}));
  return models;
}

int ModelIndex(const std::string& name) {
  const auto& models = Models();
  const auto it = std::find_if(
      models.begin(), models.end(), [&](const MatcherModel& m) { return m.name == name; });
  return static_cast<int>(it - models.begin());
}

// A camera 650 mm above the table looking straight down (world z up, table at z = 0).
Eigen::Isometry3d CamFromWorld() {
  Eigen::Isometry3d cam_from_world = Eigen::Isometry3d::Identity();
  cam_from_world.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  cam_from_world.translation() = Eigen::Vector3d(0, 0, 650);
  return cam_from_world;
}

// The stepped block (60 × 40 × 30, centred) resting on the table.
Eigen::Isometry3d CamFromBlock() {
  Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
  world_from_part.translation() = Eigen::Vector3d(0, 0, 15);
  return CamFromWorld() * world_from_part;
}

// A stereo mismatch first: one corner of a 62 mm and a 42 mm edge 170 mm above the table (its
// preference, 2604 mm², beats the block's best corner, 60 × 40), then every edge of the block.
ObservedWireframe SpuriousCornerAndBlock() {
  ObservedWireframe observed;
  const Eigen::Isometry3d cam_from_world = CamFromWorld();
  observed.vertices_mm = {cam_from_world * Eigen::Vector3d(100, 100, 170),
                          cam_from_world * Eigen::Vector3d(162, 100, 170),
                          cam_from_world * Eigen::Vector3d(100, 142, 170)};
  observed.edges = {{0, 1}, {0, 2}};
  const MatcherModel& block = Models()[ModelIndex("stepped_block")];
  const int first = static_cast<int>(observed.vertices_mm.size());
  for (const Eigen::Vector3d& v : block.wireframe.vertices_mm)
    observed.vertices_mm.push_back(CamFromBlock() * v);
  for (const cad::WireframeEdge& edge : block.wireframe.edges)
    observed.edges.push_back({first + edge.start, first + edge.end});
  return observed;
}

// One start feature only, so that the spurious corner takes the whole quota.
MatcherOptions OneStartFeature() {
  MatcherOptions options;
  options.max_start_features = 1;
  options.used_start_features = 1;
  return options;
}

bool HasHypothesisNearTruth(const GenerationResult& result) {
  const int block = ModelIndex("stepped_block");
  return std::any_of(result.hypotheses.begin(), result.hypotheses.end(), [&](const Hypothesis& h) {
    if (h.model != block) return false;
    const PoseDifference difference = MinimalPoseDifference(
        Models()[block].wireframe.symmetries, h.cam_from_part, CamFromBlock());
    return difference.translation_mm < 0.5 && difference.rotation_rad < 0.01;
  });
}

TEST(HypothesisGeneration, PassesOverAStartFeatureWhosePairsAllLieOutsideTheTableLimits) {
  const TablePlane table = TableInCamera(CamFromWorld());
  const GenerationResult result =
      GenerateHypotheses(OneStartFeature(), SpuriousCornerAndBlock(), Models(), table);
  EXPECT_EQ(result.stats.passed_over_start_features, 1);
  EXPECT_GT(result.stats.outside_table, 0);
  EXPECT_FALSE(result.stats.used_s2);
  ASSERT_GE(result.start_features.size(), 2u);
  EXPECT_EQ(result.start_features[0].first, 0);  // the spurious corner, tried first
  EXPECT_TRUE(HasHypothesisNearTruth(result));
}

TEST(HypothesisGeneration, KeepsOnlyFeaturePairsWithinTheTableLimits) {
  const MatcherOptions options = OneStartFeature();
  const TablePlane table = TableInCamera(CamFromWorld());
  const GenerationResult result =
      GenerateHypotheses(options, SpuriousCornerAndBlock(), Models(), table);
  ASSERT_FALSE(result.hypotheses.empty());
  for (const Hypothesis& h : result.hypotheses) {
    if (h.rotation_unresolved) continue;  // exempt: still to be rotated about the circle
    const double lowest = LowestHeightAboveTable(Models()[h.model], h.cam_from_part, table);
    EXPECT_TRUE(WithinTableLimits(options, lowest)) << h << ": lowest " << lowest << " mm";
  }
}

TEST(HypothesisGeneration, WithoutTheTableTheSpuriousCornerTakesTheQuota) {
  const GenerationResult without_table =
      GenerateHypotheses(OneStartFeature(), SpuriousCornerAndBlock(), Models());
  EXPECT_EQ(without_table.stats.passed_over_start_features, 0);
  EXPECT_EQ(without_table.stats.outside_table, 0);
  EXPECT_FALSE(HasHypothesisNearTruth(without_table));

  // The thesis's order: the table limits in testing only.
  MatcherOptions thesis = OneStartFeature();
  thesis.table_limits_in_generation = false;
  const GenerationResult thesis_result =
      GenerateHypotheses(thesis, SpuriousCornerAndBlock(), Models(), TableInCamera(CamFromWorld()));
  EXPECT_EQ(thesis_result.stats.outside_table, 0);
  EXPECT_FALSE(HasHypothesisNearTruth(thesis_result));
}

TEST(HypothesisGeneration, NoStartFeaturePassedOverWithAZeroAllowance) {
  MatcherOptions options = OneStartFeature();
  options.max_start_features_outside_table = 0;
  const GenerationResult result = GenerateHypotheses(
      options, SpuriousCornerAndBlock(), Models(), TableInCamera(CamFromWorld()));
  EXPECT_EQ(result.stats.passed_over_start_features, 0);
  EXPECT_GT(result.stats.outside_table, 0);
  // s1's only start feature gave no pair inside the limits, so s2 (§5.9.3) was tried.
  EXPECT_TRUE(result.stats.used_s2);
}

// `name` lying on the table, its (only) cylinder's axis along world x turned by `yaw` about
// world z and 120 mm off the camera's axis, so that the camera sees it obliquely.
Eigen::Isometry3d CamFromLyingCylinder(const std::string& name, double yaw) {
  const MatcherModel& model = Models()[ModelIndex(name)];
  const ModelCylinder& cylinder = model.cylinders.at(0);
  Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
  world_from_part.linear() =
      (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
       Eigen::Quaterniond::FromTwoVectors(cylinder.axis, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  world_from_part.translation() =
      Eigen::Vector3d(120, 40, cylinder.radius_mm) -
      world_from_part.linear() * (cylinder.start_mm + 0.5 * cylinder.length_mm * cylinder.axis);
  return CamFromWorld() * world_from_part;
}

// One silhouette line of the lying cylinder as seen from the camera (`side` 0 or 1), its end
// points moved `depth_error_mm` along their viewing rays (the stereo depth error).
ObservedWireframe OneLimbLine(const std::string& name,
                              double yaw,
                              int side,
                              double depth_error_mm) {
  const MatcherModel& model = Models()[ModelIndex(name)];
  const Eigen::Isometry3d cam_from_part = CamFromLyingCylinder(name, yaw);
  const std::vector<ModelLine> limbs =
      LimbLines(model, cam_from_part.inverse() * Eigen::Vector3d::Zero());
  ObservedWireframe observed;
  for (const Eigen::Vector3d& end : {limbs.at(side).start_mm, limbs.at(side).end_mm}) {
    const Eigen::Vector3d in_cam = cam_from_part * end;
    observed.vertices_mm.push_back(in_cam + depth_error_mm * in_cam.normalized());
  }
  observed.edges = {{0, 1}};
  return observed;
}

// The smallest pose difference of `name`'s hypotheses from the truth, up to its symmetries.
PoseDifference ClosestHypothesis(const GenerationResult& result,
                                 const std::string& name,
                                 const Eigen::Isometry3d& truth) {
  const int model = ModelIndex(name);
  PoseDifference best{1e9, 1e9};
  for (const Hypothesis& h : result.hypotheses) {
    if (h.model != model) continue;
    const PoseDifference difference =
        MinimalPoseDifference(Models()[model].wireframe.symmetries, h.cam_from_part, truth);
    if (difference.rotation_rad + 0.01 * difference.translation_mm <
        best.rotation_rad + 0.01 * best.translation_mm) {
      best = difference;
    }
  }
  return best;
}

TEST(HypothesisGeneration, OneSilhouetteLineOfALyingCylinderGivesAHypothesisWithTheTable) {
  const TablePlane table = TableInCamera(CamFromWorld());
  for (const std::string name : {"long_shaft", "sleeve"}) {
    for (const double yaw : {0.0, 0.7}) {
      for (const int side : {0, 1}) {
        for (const double depth_error_mm : {0.0, 3.0}) {
          const GenerationResult result =
              GenerateHypotheses(MatcherOptions{.single_limb_hypotheses = true},
                                 OneLimbLine(name, yaw, side, depth_error_mm),
                                 Models(),
                                 table);
          const PoseDifference closest =
              ClosestHypothesis(result, name, CamFromLyingCylinder(name, yaw));
          EXPECT_LT(closest.translation_mm, 1.0)
              << name << " yaw " << yaw << " side " << side << " depth " << depth_error_mm;
          EXPECT_LT(closest.rotation_rad, 1.0 * M_PI / 180.0)
              << name << " yaw " << yaw << " side " << side << " depth " << depth_error_mm;
        }
      }
    }
  }
}

TEST(HypothesisGeneration, OneSilhouetteLineGivesNothingWithoutTheTableOrTheOption) {
  const ObservedWireframe observed = OneLimbLine("long_shaft", 0.7, 0, 0.0);
  const Eigen::Isometry3d truth = CamFromLyingCylinder("long_shaft", 0.7);
  EXPECT_GT(
      ClosestHypothesis(
          GenerateHypotheses(MatcherOptions{.single_limb_hypotheses = true}, observed, Models()),
          "long_shaft",
          truth)
          .translation_mm,
      1.0);
  EXPECT_GT(ClosestHypothesis(GenerateHypotheses(MatcherOptions{.single_limb_hypotheses = false},
                                                 observed,
                                                 Models(),
                                                 TableInCamera(CamFromWorld())),
                              "long_shaft",
                              truth)
                .translation_mm,
            1.0);
}

// The lying cylinder of OneLimbLine with that line cut to its first `keep_fraction` and its ends
// moved `shift_mm` along it (its fuzzy ends: the generated hypotheses are off along the axis),
// and the model's circles observed.
ObservedWireframe OneShiftedLimbLineAndTheCircles(const std::string& name,
                                                  double yaw,
                                                  double shift_mm,
                                                  double keep_fraction) {
  ObservedWireframe observed = OneLimbLine(name, yaw, 0, 0.0);
  const Eigen::Vector3d line = observed.vertices_mm[1] - observed.vertices_mm[0];
  observed.vertices_mm[1] = observed.vertices_mm[0] + keep_fraction * line;
  for (Eigen::Vector3d& v : observed.vertices_mm) v += shift_mm * line.normalized();
  const Eigen::Isometry3d cam_from_part = CamFromLyingCylinder(name, yaw);
  for (const cad::Circle3d& circle : Models()[ModelIndex(name)].wireframe.circles) {
    observed.circles.push_back({{cam_from_part * circle.centre_mm,
                                 cam_from_part.linear() * circle.normal,
                                 circle.radius_mm},
                                0.0,
                                -1,
                                -1});
  }
  return observed;
}

// The single-limb hypotheses through the whole matcher: no start feature but the one line (s3,
// s4 and s5 off, so the circles are evidence only), its hypothesis slid along the axis in the first
// refinement round (for a short line, the three placements along it in one slide) and kept,
// with its removal verdicts, over the rounds that leave it as it is. Would fail if the slide's
// pruning (kSlidePruneFraction), the merging of the placements or the kept verdicts dropped
// the right hypothesis.
TEST(WireframeMatcher, SingleLimbHypothesisIsSlidToTheTruthAndAccepted) {
  const TablePlane table = TableInCamera(CamFromWorld());
  for (const auto& [shift_mm, keep_fraction] : std::vector<std::pair<double, double>>{
           {0.0, 1.0}, {6.0, 1.0}, {-9.0, 1.0}, {0.0, 0.6}, {5.0, 0.7}}) {
    SCOPED_TRACE(::testing::Message() << "shift " << shift_mm << " keep " << keep_fraction);
    const ObservedWireframe observed =
        OneShiftedLimbLineAndTheCircles("long_shaft", 0.7, shift_mm, keep_fraction);
    const Eigen::Isometry3d truth = CamFromLyingCylinder("long_shaft", 0.7);
    MatcherOptions options{.use_s3 = false, .use_s4 = false, .single_limb_hypotheses = true};
    const MatcherResult result = WireframeMatcher(options, Models()).Match(observed, table);
    const int model = ModelIndex("long_shaft");
    const auto found = std::find_if(result.parts.begin(),
                                    result.parts.end(),
                                    [&](const MatchedPart& part) { return part.model == model; });
    ASSERT_NE(found, result.parts.end()) << result.stats;
    // A short line gives three placements along it in each direction, slid as one.
    if (keep_fraction < 1.0) {
      EXPECT_GT(result.stats.merged_single_limb, 0) << result.stats;
    }
    const PoseDifference difference =
        MinimalPoseDifference(Models()[model].wireframe.symmetries, found->cam_from_part, truth);
    EXPECT_LT(difference.translation_mm, 1.5) << "shift " << shift_mm << ": " << *found;
    EXPECT_LT(difference.rotation_rad, 1.0 * M_PI / 180.0) << "shift " << shift_mm;

    options.single_limb_hypotheses = false;
    const MatcherResult without = WireframeMatcher(options, Models()).Match(observed, table);
    EXPECT_TRUE(std::none_of(without.parts.begin(),
                             without.parts.end(),
                             [&](const MatchedPart& part) { return part.model == model; }))
        << "shift " << shift_mm;
  }
}

TEST(HypothesisGeneration, CheckNamesTheSingleLimbOptions) {
  try {
    MatcherOptions{.single_limb_max_tilt_rad = 2.0}.Check();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), HasSubstr("MatcherOptions.single_limb_max_tilt_rad"));
  }
  try {
    MatcherOptions{.single_limb_max_depth_offset_mm = -1.0}.Check();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), HasSubstr("MatcherOptions.single_limb_max_depth_offset_mm"));
  }
  try {
    MatcherOptions{.single_limb_min_length_fraction = 1.5}.Check();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), HasSubstr("MatcherOptions.single_limb_min_length_fraction"));
  }
}

TEST(HypothesisGeneration, CheckNamesTheStartFeatureAllowance) {
  try {
    MatcherOptions{.max_start_features_outside_table = -1}.Check();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), HasSubstr("MatcherOptions.max_start_features_outside_table"));
  }
}

}  // namespace
}  // namespace palletlab::recog
