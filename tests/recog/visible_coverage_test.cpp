#include "recog/visible_coverage.h"

#include <gtest/gtest.h>

#include "cad/part_catalogue.h"
#include "recog/wireframe_matcher.h"

namespace palletlab::recog {
namespace {

const std::vector<cad::Part>& Catalogue() {
  static const std::vector<cad::Part> parts = cad::BuildCatalogue({});
  return parts;
}

const cad::Part& PartNamed(const std::string& name) {
  for (const cad::Part& part : Catalogue()) {
    if (part.name == name) return part;
  }
  throw std::runtime_error("no part " + name);
}

// The part 650 mm in front of the camera, tilted so that three faces of a block face it.
Eigen::Isometry3d ObliquePose() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()) *
                   Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(5.0, -10.0, 650.0);
  return pose;
}

// Every straight edge and circle of the part at the pose, hidden ones included.
ObservedWireframe AllFeatures(const cad::Part& part, const Eigen::Isometry3d& cam_from_part) {
  ObservedWireframe observed;
  for (const Eigen::Vector3d& v : part.wireframe.vertices_mm)
    observed.vertices_mm.push_back(cam_from_part * v);
  for (const cad::WireframeEdge& edge : part.wireframe.edges) {
    if (!edge.seam) observed.edges.push_back({edge.start, edge.end});
  }
  return observed;
}

TEST(VisibleCoverage, TheOwnMeshHidesTheBackEdgesOfABlock) {
  const cad::Part& block = PartNamed("small_block");
  const MatcherModel model = PrepareModel(block.name, block.obj_id, block.wireframe, block.mesh);
  const MatcherOptions options;
  const PreparedObservation all = PrepareObservation(options, AllFeatures(block, ObliquePose()));
  const VisibleCoverage full = ComputeVisibleCoverage(options, all, model, ObliquePose());
  // A box seen in general position shows 9 of its 12 edges; the 3 at the hidden corner meet
  // there, one of each length (30, 20, 15 mm): 260 − 65 = 195 mm visible.
  EXPECT_NEAR(full.predicted_visible_mm, 195.0, 1e-6) << full;
  EXPECT_NEAR(full.Fraction(), 1.0, 1e-9) << full;

  const PreparedObservation none = PrepareObservation(options, ObservedWireframe{});
  const VisibleCoverage empty = ComputeVisibleCoverage(options, none, model, ObliquePose());
  EXPECT_NEAR(empty.predicted_visible_mm, 195.0, 1e-6) << empty;
  EXPECT_EQ(empty.observed_mm, 0.0) << empty;

  // Without a mesh every feature counts as visible.
  const MatcherModel wire_only = PrepareModel(block.name, block.obj_id, block.wireframe);
  EXPECT_NEAR(ComputeVisibleCoverage(options, none, wire_only, ObliquePose()).predicted_visible_mm,
              260.0,
              1e-6);
}

// What stereo makes of a cylinder (Ø20 × 60) lying on a table that the camera sees 650 mm away
// at 30° from its normal: its two silhouette lines and its end circles seen edge-on as two
// short lines, a 60 × 20 rectangle.
ObservedWireframe LyingCylinderOutline() {
  const Eigen::Isometry3d cam_from_table =
      Eigen::Translation3d(0.0, 0.0, 650.0) * Eigen::AngleAxisd(0.52, Eigen::Vector3d::UnitX());
  ObservedWireframe observed;
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(-30.0, -10.0, 0.0),
                                   Eigen::Vector3d(30.0, -10.0, 0.0),
                                   Eigen::Vector3d(30.0, 10.0, 0.0),
                                   Eigen::Vector3d(-30.0, 10.0, 0.0)}) {
    observed.vertices_mm.push_back(cam_from_table * v);
  }
  observed.edges = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  return observed;
}

TEST(VisibleCoverage, ACylinderOutlineIsNotAcceptedAsABlock) {
  std::vector<cad::Part> blocks;
  for (const cad::Part& part : Catalogue()) {
    if (part.wireframe.circles.empty()) blocks.push_back(part);
  }
  const std::vector<MatcherModel> models = PrepareModels(blocks);
  MatcherOptions without;
  without.min_visible_coverage = 0.0;
  const MatcherResult positive_only =
      WireframeMatcher(without, models).Match(LyingCylinderOutline());
  // Positive support alone accepts some block on the rectangle: the case the term is for.
  ASSERT_FALSE(positive_only.parts.empty()) << positive_only.stats;

  const MatcherResult verified =
      WireframeMatcher(MatcherOptions{}, models).Match(LyingCylinderOutline());
  EXPECT_TRUE(verified.parts.empty()) << verified.parts.front();
  EXPECT_GT(verified.stats.rejected_coverage, 0) << verified.stats;
}

TEST(VisibleCoverage, AFullyObservedBlockIsAccepted) {
  const std::vector<MatcherModel> models = PrepareModels(Catalogue());
  const cad::Part& block = PartNamed("slotted_block");
  const MatcherResult result =
      WireframeMatcher(MatcherOptions{}, models).Match(AllFeatures(block, ObliquePose()));
  ASSERT_FALSE(result.parts.empty()) << result.stats;
  EXPECT_EQ(result.parts.front().name, "slotted_block");
  EXPECT_EQ(result.stats.rejected_coverage, 0) << result.stats;
}

}  // namespace
}  // namespace palletlab::recog
