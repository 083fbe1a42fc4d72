// BOP's greedy matching and the thesis §6.1 identity classes on small hand-made images.
#include "sim/result_matching.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

namespace palletlab::sim {
namespace {

using ::testing::ElementsAre;

constexpr double kInf = std::numeric_limits<double>::infinity();
const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

TEST(MatchGreedy, HigherScoreChoosesFirstAndThresholdIsStrict) {
  // Estimate 1 scores higher and takes instance 0 (its best); estimate 0 gets instance 1.
  Eigen::MatrixXd errors(2, 2);
  errors << 1.0, 2.0,  //
      0.5, 3.0;
  EXPECT_THAT(MatchGreedy({0.2, 0.9}, errors, 10.0), ElementsAre(1, 0));
  // At threshold 2 estimate 0's remaining instance (error 2) is not strictly below.
  EXPECT_THAT(MatchGreedy({0.2, 0.9}, errors, 2.0), ElementsAre(1, -1));
  Eigen::MatrixXd other_object(1, 1);
  other_object << kInf;
  EXPECT_THAT(MatchGreedy({1.0}, other_object, kInf), ElementsAre(-1));
  EXPECT_THROW(MatchGreedy({1.0, 2.0}, other_object, 1.0), std::invalid_argument);
}

TEST(TopEstimatesPerObject, KeepsAsManyPerObjectAsTargets) {
  const std::vector<MatchEstimate> estimates = {
      {3, 0.1, kZero}, {3, 0.9, kZero}, {3, 0.5, kZero}, {4, 0.3, kZero}, {5, 1.0, kZero}};
  const std::vector<MatchTruth> truths = {{3, true, kZero}, {3, true, kZero}, {4, false, kZero}};
  EXPECT_THAT(TopEstimatesPerObject(estimates, truths), ElementsAre(1, 2));
}

TEST(ClassifyIdentity, OnePartPerImageIsTheThesisCount) {
  const std::vector<MatchTruth> truth = {{10, true, {0, 0, 600}}};
  // Correct plus one wrong part: correct, 1 incorrect charged to the target, not no detection.
  const IdentityResult both =
      ClassifyIdentity({{11, 0.5, {1, 0, 600}}, {10, 0.4, {50, 0, 600}}}, truth);
  EXPECT_THAT(both.correct, ElementsAre(true));
  EXPECT_EQ(both.incorrect, 1);
  EXPECT_THAT(both.truth_charged, ElementsAre(0, -1));
  EXPECT_THAT(both.no_detection, ElementsAre(false));
  // Only a wrong part: incorrect, not no detection.
  const IdentityResult wrong = ClassifyIdentity({{11, 0.5, kZero}}, truth);
  EXPECT_THAT(wrong.correct, ElementsAre(false));
  EXPECT_THAT(wrong.no_detection, ElementsAre(false));
  EXPECT_EQ(wrong.incorrect, 1);
  // The right part twice: correct, the second a duplicate, not incorrect.
  const IdentityResult twice =
      ClassifyIdentity({{10, 0.5, {1, 0, 600}}, {10, 0.4, {50, 0, 600}}}, truth);
  EXPECT_THAT(twice.correct, ElementsAre(true));
  EXPECT_THAT(twice.duplicate, ElementsAre(false, true));
  EXPECT_EQ(twice.incorrect, 0);
  EXPECT_THAT(twice.truth_charged, ElementsAre(-1, -1));
  // Nothing: no detection.
  const IdentityResult none = ClassifyIdentity({}, truth);
  EXPECT_THAT(none.no_detection, ElementsAre(true));
  EXPECT_EQ(none.incorrect, 0);
}

TEST(ClassifyIdentity, SeveralInstancesNearestFirstAndNonTargetsIgnored) {
  const std::vector<MatchTruth> truths = {
      {7, true, {0, 0, 600}}, {7, true, {100, 0, 600}}, {8, false, {-100, 0, 600}}};
  const IdentityResult result = ClassifyIdentity(
      {{7, 0.9, {98, 0, 600}}, {8, 0.8, {-99, 0, 600}}, {9, 0.1, {2, 0, 600}}}, truths);
  EXPECT_THAT(result.estimate_of_truth, ElementsAre(-1, 0, 1));
  EXPECT_THAT(result.correct, ElementsAre(false, true, false));  // instance 2 is no target
  EXPECT_EQ(result.incorrect, 1);
  EXPECT_THAT(result.truth_charged, ElementsAre(-1, -1, 0));  // nearest target of any part
  EXPECT_THAT(result.no_detection, ElementsAre(false, false, false));
}

}  // namespace
}  // namespace palletlab::sim
