#include "recog/wireframe_matcher.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "cad/part_catalogue.h"
#include "cad/revolution.h"
#include "recog/start_features.h"
#include "recog/symmetric_pose.h"
#include "tests/testing/eigen_matchers.h"

namespace palletlab::recog {
namespace {

using ::testing::HasSubstr;

const std::vector<cad::Part>& Catalogue() {
  static const std::vector<cad::Part> parts = cad::BuildCatalogue({});
  return parts;
}

const std::vector<MatcherModel>& Models() {
  static const std::vector<MatcherModel> models = PrepareModels(Catalogue());
  return models;
}

Eigen::Isometry3d RandomPose(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
                      .normalized()
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(50.0 * normal(rng), 50.0 * normal(rng), 650.0);
  return pose;
}

// Circle normals get 0.0175 rad (1°) of noise per mm of position noise: about what circle stereo
// achieves (thesis Table 4-3: about 1°).
constexpr double kNormalNoisePerMm = 0.0175;
// Radii get 1.7 % relative noise per mm (thesis Table 4-3: radius s.d. 1.7 %).
constexpr double kRadiusNoisePerMm = 0.017;

struct ObservationOptions {
  double drop_edge_fraction = 0.0;
  double noise_mm = 0.0;
};

// The visible features of `part` under `cam_from_part`, appended to `observed`, perturbed and
// thinned out as asked.
void AddObservation(const cad::Part& part,
                    const Eigen::Isometry3d& cam_from_part,
                    const ObservationOptions& options,
                    std::mt19937& rng,
                    ObservedWireframe& observed) {
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int first_vertex = static_cast<int>(observed.vertices_mm.size());
  for (const Eigen::Vector3d& v : part.wireframe.vertices_mm) {
    observed.vertices_mm.push_back(
        cam_from_part * v + options.noise_mm * Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  for (const cad::WireframeEdge& edge : part.wireframe.edges) {
    if (edge.seam) continue;
    if (uniform(rng) < options.drop_edge_fraction) continue;
    ObservedEdge observed_edge;
    observed_edge.start = first_vertex + edge.start;
    observed_edge.end = first_vertex + edge.end;
    observed.edges.push_back(observed_edge);
  }
  for (const cad::Circle3d& circle : part.wireframe.circles) {
    ObservedCircle observed_circle;
    observed_circle.circle.centre_mm =
        cam_from_part * circle.centre_mm +
        options.noise_mm * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    observed_circle.circle.normal =
        (cam_from_part.linear() * circle.normal +
         kNormalNoisePerMm * options.noise_mm * Eigen::Vector3d(noise(rng), noise(rng), noise(rng)))
            .normalized();
    observed_circle.circle.radius_mm =
        circle.radius_mm * (1.0 + kRadiusNoisePerMm * options.noise_mm * noise(rng));
    observed.circles.push_back(observed_circle);
  }
}

const MatchedPart* FindPart(const MatcherResult& result, int obj_id) {
  for (const MatchedPart& part : result.parts) {
    if (part.obj_id == obj_id) return &part;
  }
  return nullptr;
}

TEST(WireframeMatcher, RecoversTheTransformOfEveryCatalogueModel) {
  const WireframeMatcher matcher(MatcherOptions{}, Models());
  std::mt19937 rng(11);
  for (const cad::Part& part : Catalogue()) {
    const Eigen::Isometry3d truth = RandomPose(rng);
    ObservedWireframe observed;
    AddObservation(part, truth, {}, rng, observed);
    const MatcherResult result = matcher.Match(observed);
    ASSERT_FALSE(result.parts.empty()) << part.name << ": " << result.stats;
    const MatchedPart& best = result.parts.front();
    EXPECT_EQ(best.name, part.name) << result.stats;
    const PoseDifference error =
        MinimalPoseDifference(part.wireframe.symmetries, best.cam_from_part, truth);
    EXPECT_LT(error.rotation_rad, 1e-6) << part.name << " " << error;
    EXPECT_LT(error.translation_mm, 1e-6) << part.name << " " << error;
    EXPECT_EQ(result.parts.size(), 1u) << part.name << ": " << result.parts.back();
  }
}

TEST(HypothesisGeneration, SymmetricPartsGiveOneHypothesisPerSymmetryClass) {
  std::mt19937 rng(5);
  for (const char* name : {"small_block", "hex_prism_bore", "flange", "pin", "l_bracket"}) {
    const auto part = cad::FindCataloguePart({}, name);
    ASSERT_TRUE(part.has_value());
    const std::vector<MatcherModel> models = {PrepareModel(part->name, 1, part->wireframe)};
    cad::WireframeModel asymmetric = part->wireframe;
    asymmetric.symmetries = cad::SymmetryGroup{};
    const std::vector<MatcherModel> asymmetric_models = {PrepareModel(part->name, 1, asymmetric)};
    const Eigen::Isometry3d truth = RandomPose(rng);
    ObservedWireframe observed;
    AddObservation(*part, truth, {}, rng, observed);
    const MatcherOptions options;
    const GenerationResult with = GenerateHypotheses(options, observed, models);
    const GenerationResult without = GenerateHypotheses(options, observed, asymmetric_models);
    // use_symmetries = false (thesis §6.4) compares up to the identity only, as if the model had
    // no symmetries.
    MatcherOptions no_symmetries = options;
    no_symmetries.use_symmetries = false;
    EXPECT_EQ(GenerateHypotheses(no_symmetries, observed, models).hypotheses.size(),
              without.hypotheses.size())
        << name;
    // No two hypotheses are the same up to a symmetry.
    for (size_t i = 0; i < with.hypotheses.size(); ++i) {
      for (size_t j = i + 1; j < with.hypotheses.size(); ++j) {
        if (with.hypotheses[i].rotation_unresolved != with.hypotheses[j].rotation_unresolved) {
          continue;
        }
        const PoseDifference d = MinimalPoseDifference(part->wireframe.symmetries,
                                                       with.hypotheses[i].cam_from_part,
                                                       with.hypotheses[j].cam_from_part);
        EXPECT_TRUE(d.rotation_rad > options.symmetry_max_angle_rad ||
                    d.translation_mm > options.symmetry_max_translation_mm)
            << name << " hypotheses " << i << ", " << j << ": " << d;
      }
    }
    // The class of the true pose is there exactly once (resolved start features only).
    int true_class = 0;
    for (const Hypothesis& h : with.hypotheses) {
      const PoseDifference d =
          MinimalPoseDifference(part->wireframe.symmetries, h.cam_from_part, truth);
      if (!h.rotation_unresolved && d.rotation_rad < 1e-6 && d.translation_mm < 1e-6) ++true_class;
    }
    if (!models.front().lines.empty()) {
      EXPECT_EQ(true_class, 1) << name;
    }
    // Without the symmetry group, the symmetric copies stay.
    if (part->wireframe.symmetries.discrete.size() > 1 ||
        !part->wireframe.symmetries.continuous.empty()) {
      EXPECT_LT(with.hypotheses.size(), without.hypotheses.size()) << name;
    }
    EXPECT_GT(with.stats.symmetric_duplicates, 0) << name;
  }
}

TEST(WireframeMatcher, FindsBothPartsOfATwoPartScene) {
  const WireframeMatcher matcher(MatcherOptions{}, Models());
  const auto bracket = cad::FindCataloguePart({}, "l_bracket");
  const auto hex = cad::FindCataloguePart({}, "hex_prism_bore");
  std::mt19937 rng(3);
  Eigen::Isometry3d bracket_pose = RandomPose(rng);
  Eigen::Isometry3d hex_pose = RandomPose(rng);
  bracket_pose.translation() = Eigen::Vector3d(-80, 0, 650);
  hex_pose.translation() = Eigen::Vector3d(80, 20, 640);
  ObservedWireframe observed;
  AddObservation(*bracket, bracket_pose, {.noise_mm = 0.3}, rng, observed);
  AddObservation(*hex, hex_pose, {.noise_mm = 0.3}, rng, observed);
  const MatcherResult result = matcher.Match(observed);
  ASSERT_EQ(result.parts.size(), 2u) << result.stats;
  const MatchedPart* found_bracket = FindPart(result, bracket->obj_id);
  const MatchedPart* found_hex = FindPart(result, hex->obj_id);
  ASSERT_NE(found_bracket, nullptr);
  ASSERT_NE(found_hex, nullptr);
  const PoseDifference bracket_error = MinimalPoseDifference(
      bracket->wireframe.symmetries, found_bracket->cam_from_part, bracket_pose);
  const PoseDifference hex_error =
      MinimalPoseDifference(hex->wireframe.symmetries, found_hex->cam_from_part, hex_pose);
  EXPECT_LT(bracket_error.rotation_rad, 0.02) << bracket_error;
  EXPECT_LT(bracket_error.translation_mm, 0.5) << bracket_error;
  EXPECT_LT(hex_error.rotation_rad, 0.02) << hex_error;
  EXPECT_LT(hex_error.translation_mm, 0.5) << hex_error;
}

// A pallet of twelve parts: each pass of generation uses a few start features and often accepts
// one or two parts, so three passes (the default until session 15) leave some of them; the
// passes continue while they find parts (MatcherOptions::max_passes).
TEST(WireframeMatcher, FindsEveryPartOfATwelvePartPallet) {
  const std::vector<std::string> names = {"small_block",
                                          "stepped_block",
                                          "l_bracket",
                                          "dovetail_block",
                                          "slotted_block",
                                          "hex_prism_bore"};
  std::mt19937 rng(5);
  ObservedWireframe observed;
  std::vector<std::pair<const cad::Part*, Eigen::Isometry3d>> truth;
  for (int k = 0; k < 12; ++k) {
    const cad::Part* part =
        &*std::find_if(Catalogue().begin(), Catalogue().end(), [&](const cad::Part& p) {
          return p.name == names[k % names.size()];
        });
    Eigen::Isometry3d pose = RandomPose(rng);
    const int column = k % 4;  // a 4 × 3 grid, 90 mm apart
    const int row = k / 4;
    pose.translation() = Eigen::Vector3d(-135.0 + 90.0 * column, -90.0 + 90.0 * row, 650.0);
    AddObservation(*part, pose, {.noise_mm = 0.3}, rng, observed);
    truth.emplace_back(part, pose);
  }
  const auto found = [&](const MatcherOptions& options) {
    const MatcherResult result = WireframeMatcher(options, Models()).Match(observed);
    int right = 0;
    for (const auto& [part, pose] : truth) {
      for (const MatchedPart& m : result.parts) {
        if (m.obj_id != part->obj_id) continue;
        const PoseDifference error =
            MinimalPoseDifference(part->wireframe.symmetries, m.cam_from_part, pose);
        if (error.rotation_rad < 0.02 && error.translation_mm < 0.5) ++right;
      }
    }
    return std::pair<int, int>(right, static_cast<int>(result.parts.size()));
  };
  const MatcherOptions defaults;
  EXPECT_EQ(found(defaults), std::pair(12, 12));
  MatcherOptions three_passes;
  three_passes.max_passes = 3;
  EXPECT_LT(found(three_passes).first, 12);
}

TEST(WireframeMatcher, RecognisesWithThirtyPercentOfEdgesMissingAndOneMillimetreNoise) {
  const WireframeMatcher matcher(MatcherOptions{}, Models());
  std::mt19937 rng(17);
  int recognised = 0;
  int parts_with_edges = 0;
  for (const cad::Part& part : Catalogue()) {
    const Eigen::Isometry3d truth = RandomPose(rng);
    ObservedWireframe observed;
    AddObservation(part, truth, {.drop_edge_fraction = 0.3, .noise_mm = 1.0}, rng, observed);
    if (observed.edges.empty() && observed.circles.empty()) continue;
    ++parts_with_edges;
    const MatcherResult result = matcher.Match(observed);
    if (result.parts.empty() || result.parts.front().name != part.name) {
      ADD_FAILURE() << part.name << " not recognised: "
                    << (result.parts.empty() ? std::string("nothing") : result.parts.front().name)
                    << "; " << result.stats << "; truth " << truth.translation().transpose();
      for (const MatchedPart& found : result.parts) ADD_FAILURE() << found;
      continue;
    }
    const PoseDifference error =
        MinimalPoseDifference(part.wireframe.symmetries, result.parts.front().cam_from_part, truth);
    EXPECT_LT(error.rotation_rad, 0.1) << part.name << " " << error;
    EXPECT_LT(error.translation_mm, 2.5) << part.name << " " << error;
    // One part, not a second one beside it on part of the evidence (a long shaft seen by its two
    // end circles had come out twice before s4: MatcherOptions::use_s4).
    EXPECT_EQ(result.parts.size(), 1U) << part.name << "; " << result.stats;
    ++recognised;
  }
  EXPECT_EQ(recognised, parts_with_edges);
}

TEST(WireframeMatcher, ParallelTestingGivesTheSerialResult) {
  std::mt19937 rng(23);
  ObservedWireframe observed;
  const auto bracket = cad::FindCataloguePart({}, "l_bracket");
  const auto spool = cad::FindCataloguePart({}, "spool");
  Eigen::Isometry3d a = RandomPose(rng);
  Eigen::Isometry3d b = RandomPose(rng);
  a.translation() = Eigen::Vector3d(-70, 0, 650);
  b.translation() = Eigen::Vector3d(70, 0, 650);
  AddObservation(*bracket, a, {.drop_edge_fraction = 0.2, .noise_mm = 0.5}, rng, observed);
  AddObservation(*spool, b, {.drop_edge_fraction = 0.2, .noise_mm = 0.5}, rng, observed);
  const WireframeMatcher serial(MatcherOptions{.num_threads = 1}, Models());
  const WireframeMatcher parallel(MatcherOptions{.num_threads = 4}, Models());
  const MatcherResult s = serial.Match(observed);
  const MatcherResult p = parallel.Match(observed);
  ASSERT_EQ(s.parts.size(), p.parts.size());
  ASSERT_FALSE(s.parts.empty());
  for (size_t i = 0; i < s.parts.size(); ++i) {
    EXPECT_EQ(s.parts[i].obj_id, p.parts[i].obj_id);
    EXPECT_EQ(s.parts[i].support_mm, p.parts[i].support_mm);
    EXPECT_EQ(s.parts[i].cam_from_part.matrix(), p.parts[i].cam_from_part.matrix())
        << s.parts[i] << " vs " << p.parts[i];
  }
  EXPECT_EQ(s.stats.tests, p.stats.tests);
  EXPECT_EQ(s.stats.rejected_conflict, p.stats.rejected_conflict);
}

// A camera 650 mm above the table (world z = 0), looking straight down.
Eigen::Isometry3d CameraAboveTable() {
  Eigen::Isometry3d cam_from_world = Eigen::Isometry3d::Identity();
  cam_from_world.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  cam_from_world.translation() = Eigen::Vector3d(0, 0, 650);
  return cam_from_world;
}

// The stepped block (60 × 40 × 30, centred on its origin) lying on its base on the table.
Eigen::Isometry3d BlockOnItsBase() {
  Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
  world_from_part.translation() = Eigen::Vector3d(0, 0, 15);
  return world_from_part;
}

TEST(WireframeMatcher, UsesTheTableToRejectPosesBelowIt) {
  // A block lying on the table, seen from 650 mm above; the same observation with a table 200 mm
  // higher leaves the block far below it.
  const auto block = cad::FindCataloguePart({}, "stepped_block");
  const Eigen::Isometry3d cam_from_world = CameraAboveTable();
  const Eigen::Isometry3d world_from_part = BlockOnItsBase();
  std::mt19937 rng(2);
  ObservedWireframe observed;
  AddObservation(*block, cam_from_world * world_from_part, {}, rng, observed);
  const WireframeMatcher matcher(MatcherOptions{}, Models());
  const MatcherResult on_table = matcher.Match(observed, TableInCamera(cam_from_world));
  ASSERT_FALSE(on_table.parts.empty());
  EXPECT_EQ(on_table.parts.front().name, "stepped_block");
  Eigen::Isometry3d raised = Eigen::Isometry3d::Identity();
  raised.translation() = Eigen::Vector3d(0, 0, -200);  // world z = 200 is the new table
  const MatcherResult below = matcher.Match(observed, TableInCamera(cam_from_world * raised));
  EXPECT_TRUE(below.parts.empty()) << below.parts.front();
  // Dropped at generation (MatcherOptions::table_limits_in_generation) or in testing.
  EXPECT_GT(below.stats.generation.outside_table, 0);
  MatcherOptions in_testing;
  in_testing.table_limits_in_generation = false;
  const MatcherResult tested = WireframeMatcher(in_testing, Models())
                                   .Match(observed, TableInCamera(cam_from_world * raised));
  EXPECT_TRUE(tested.parts.empty()) << tested.parts.front();
  EXPECT_GT(tested.stats.rejected_table, 0);
  EXPECT_EQ(tested.stats.generation.outside_table, 0);
}

// The stepped block's whole wireframe at `world_from_part`, noise-free, seen by CameraAboveTable.
ObservedWireframe BlockSeenFromAbove(const Eigen::Isometry3d& world_from_part) {
  const auto block = cad::FindCataloguePart({}, "stepped_block");
  std::mt19937 rng(2);
  ObservedWireframe observed;
  AddObservation(*block, CameraAboveTable() * world_from_part, {}, rng, observed);
  return observed;
}

// The block 14 mm into the table: within the thesis's limits for hypotheses (5 r = 20 mm), but
// not where a refined part can lie (MatcherOptions::final_table_below_factor, 1.5 r = 6 mm),
// and too far for the table snap to put it on the table.
TEST(WireframeMatcher, RejectsARefinedPartSunkIntoTheTable) {
  Eigen::Isometry3d sunk = BlockOnItsBase();
  sunk.translation().z() -= 14.0;
  const ObservedWireframe observed = BlockSeenFromAbove(sunk);
  const TablePlane table = TableInCamera(CameraAboveTable());

  MatcherOptions thesis_limits;
  thesis_limits.final_table_below_factor = 0.0;
  const MatcherResult loose = WireframeMatcher(thesis_limits, Models()).Match(observed, table);
  ASSERT_EQ(loose.parts.size(), 1u) << loose.stats;  // the case the option is for
  EXPECT_EQ(loose.parts.front().name, "stepped_block");

  const MatcherResult checked = WireframeMatcher(MatcherOptions{}, Models()).Match(observed, table);
  EXPECT_TRUE(checked.parts.empty()) << checked.parts.front();
  // The sunk block, and wrong hypotheses sunk after a refinement (rest_checks_in_refinement).
  EXPECT_GE(checked.stats.rejected_sunk, 1) << checked.stats;
  EXPECT_EQ(loose.stats.rejected_sunk, 0) << loose.stats;
}

// The block 14 mm above the table, all of it observed: within the thesis's limits (10 r =
// 40 mm above), but held up by nothing (MatcherOptions::max_float_r, 1.5 r = 6 mm), and too far
// for the table snap to put it on the table.
TEST(WireframeMatcher, RejectsARefinedPartFloatingAboveTheTable) {
  Eigen::Isometry3d raised = BlockOnItsBase();
  raised.translation().z() += 14.0;
  const ObservedWireframe observed = BlockSeenFromAbove(raised);
  const TablePlane table = TableInCamera(CameraAboveTable());

  MatcherOptions unchecked;
  unchecked.max_float_r = 0.0;
  const MatcherResult kept = WireframeMatcher(unchecked, Models()).Match(observed, table);
  ASSERT_EQ(kept.parts.size(), 1u) << kept.stats;  // the case the option is for
  EXPECT_EQ(kept.parts.front().name, "stepped_block");

  const MatcherResult checked = WireframeMatcher(MatcherOptions{}, Models()).Match(observed, table);
  EXPECT_TRUE(checked.parts.empty()) << checked.parts.front();
  EXPECT_GE(checked.stats.rejected_floating, 1) << checked.stats;

  // On the table it is found (wrong hypotheses floating after a refinement are rejected too).
  const MatcherResult resting = WireframeMatcher(MatcherOptions{}, Models())
                                    .Match(BlockSeenFromAbove(BlockOnItsBase()), table);
  ASSERT_EQ(resting.parts.size(), 1u) << resting.stats;
  EXPECT_EQ(resting.parts.front().name, "stepped_block");
}

// A puck (Ø40 × 10) on the table and a wrong model that explains more of what is seen: a Ø40 × 20
// drum with a small boss on top, whose boss a spurious circle on the puck's top face fits. The
// drum sharing the puck's top lies 10 mm into the table (upside down, with the boss into the
// puck, it floats 9 mm above it) and wins their conflict on support; rejected as sunk or
// floating only at the end, it leaves nothing (thesis224 frame 204: a sleeve on a spool's
// flange face). With the table checks after each refinement too
// (MatcherOptions::rest_checks_in_refinement) it is gone before the conflict.
TEST(WireframeMatcher, APartSunkIntoTheTableDoesNotOustTheRightOneInAConflict) {
  const auto revolved =
      [](const std::string& name, int obj_id, std::vector<Eigen::Vector2d> profile) {
        const cad::GeneratedSolid solid = cad::Revolve({.profile_rz_mm = std::move(profile)});
        return PrepareModel(name, obj_id, solid.wireframe, solid.mesh);
      };
  const std::vector<MatcherModel> models = {
      revolved("puck", 1, {{0, 0}, {20, 0}, {20, 10}, {0, 10}}),
      revolved("drum", 2, {{0, 0}, {20, 0}, {20, 20}, {8, 20}, {8, 21}, {0, 21}})};
  const Eigen::Isometry3d cam_from_world = CameraAboveTable();
  const TablePlane table = TableInCamera(cam_from_world);
  const Eigen::Vector3d up = cam_from_world.linear() * Eigen::Vector3d::UnitZ();
  const auto circle_at = [&](double height_mm, double radius_mm) {
    ObservedCircle circle;
    circle.circle.centre_mm = cam_from_world * Eigen::Vector3d(5.0, -10.0, height_mm);
    circle.circle.normal = up;
    circle.circle.radius_mm = radius_mm;
    return circle;
  };
  ObservedWireframe observed;
  observed.circles = {circle_at(10.0, 20.0), circle_at(10.5, 8.0)};  // the rim; the spurious one
  MatcherOptions options;
  options.min_visible_coverage = 0.0;  // two circles: the negative evidence is off here

  MatcherOptions at_the_end = options;
  at_the_end.rest_checks_in_refinement = false;
  const MatcherResult lost = WireframeMatcher(at_the_end, models).Match(observed, table);
  EXPECT_TRUE(lost.parts.empty()) << lost.parts.front();  // the case the option is for
  EXPECT_GE(lost.stats.rejected_sunk + lost.stats.rejected_floating, 1) << lost.stats;

  const MatcherResult found = WireframeMatcher(options, models).Match(observed, table);
  ASSERT_EQ(found.parts.size(), 1u) << found.stats;
  EXPECT_EQ(found.parts.front().name, "puck");
}

// A sleeve standing on the table seen by its two top circles alone: each hypothesis comes from
// one circle, whose turn about its axis is arbitrary for most models but not for a solid of
// revolution about it. Such a hypothesis is resolved, so 8 mm into the table (below 1.5 r = 6 mm)
// it is judged sunk like any other part; it was spared as unresolved before (thesis224 frame
// 204: a sleeve 7.5 mm into the table on a spool's flange face).
TEST(WireframeMatcher, ASolidOfRevolutionSeenByOneCircleIsResolvedAndMayBeSunk) {
  const auto sleeve = cad::FindCataloguePart({}, "sleeve");
  ASSERT_TRUE(sleeve.has_value());
  const Eigen::Isometry3d cam_from_world = CameraAboveTable();
  const TablePlane table = TableInCamera(cam_from_world);
  // Its axis is the part's z axis; `bottom_mm` the part z of its base.
  double bottom_mm = 1e9;
  for (const cad::Circle3d& circle : sleeve->wireframe.circles) {
    bottom_mm = std::min(bottom_mm, circle.centre_mm.z());
  }
  // The sleeve upright with its base `height_mm` above the table, seen by its top circles.
  const auto top_circles = [&](double height_mm) {
    Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
    world_from_part.translation() = Eigen::Vector3d(10.0, -5.0, height_mm - bottom_mm);
    std::mt19937 rng(3);
    ObservedWireframe full;
    AddObservation(*sleeve, cam_from_world * world_from_part, {}, rng, full);
    ObservedWireframe observed;
    const Eigen::Vector3d up_in_cam = cam_from_world.linear() * Eigen::Vector3d::UnitZ();
    double top = -1e9;  // the highest circles' height along up_in_cam
    for (const ObservedCircle& circle : full.circles) {
      top = std::max(top, circle.circle.centre_mm.dot(up_in_cam));
    }
    for (const ObservedCircle& circle : full.circles) {
      if (circle.circle.centre_mm.dot(up_in_cam) > top - 1e-6) observed.circles.push_back(circle);
    }
    return observed;
  };
  const std::vector<MatcherModel> models = PrepareModels({*sleeve});

  // Two features of the few visible: the negative evidence of the coverage check is off here.
  MatcherOptions options;
  options.min_visible_coverage = 0.0;
  const ObservedWireframe standing = top_circles(0.0);
  ASSERT_EQ(standing.circles.size(), 2u);
  const MatcherResult on_table = WireframeMatcher(options, models).Match(standing, table);
  ASSERT_EQ(on_table.parts.size(), 1u) << on_table.stats;
  EXPECT_FALSE(on_table.parts.front().rotation_unresolved) << on_table.parts.front();

  const ObservedWireframe sunk = top_circles(-8.0);
  MatcherOptions unchecked = options;
  unchecked.final_table_below_factor = 0.0;
  const MatcherResult kept = WireframeMatcher(unchecked, models).Match(sunk, table);
  ASSERT_EQ(kept.parts.size(), 1u) << kept.stats;  // the case the check is for
  const Eigen::Vector3d sunk_at = kept.parts.front().cam_from_part.translation();
  const MatcherResult checked = WireframeMatcher(options, models).Match(sunk, table);
  EXPECT_GE(checked.stats.rejected_sunk, 1) << checked.stats;
  // Not accepted there (a hypothesis it had ousted, from the bore's circle, may be instead).
  for (const MatchedPart& part : checked.parts) {
    EXPECT_GT((part.cam_from_part.translation() - sunk_at).norm(), 1.0) << part;
  }
}

// The block tilted by 1° about its long side's normal, so that a bottom corner lies 0.5 mm below
// the table, with the limit at 0.1 r (0.4 mm): the table snap puts it on the table, so it stays;
// with the snap off nothing spares it.
TEST(WireframeMatcher, TheFinalTableLimitSparesAPartTheTableSnapPutsOnTheTable) {
  Eigen::Isometry3d tilted = BlockOnItsBase();
  tilted.linear() = Eigen::AngleAxisd(std::numbers::pi / 180.0, Eigen::Vector3d::UnitY()).matrix();
  const ObservedWireframe observed = BlockSeenFromAbove(tilted);
  const TablePlane table = TableInCamera(CameraAboveTable());

  MatcherOptions tight;
  tight.final_table_below_factor = 0.1;
  // The final check alone: in refinement (rest_checks_in_refinement) a limit this tight also
  // rejects the block's rougher hypotheses, and, with the snap off, lets a worse fit of another
  // model that they had ousted survive.
  tight.rest_checks_in_refinement = false;
  const MatcherResult snapped = WireframeMatcher(tight, Models()).Match(observed, table);
  ASSERT_EQ(snapped.parts.size(), 1u) << snapped.stats;
  EXPECT_EQ(snapped.parts.front().name, "stepped_block");
  EXPECT_GE(snapped.parts.front().stable_pose, 0) << snapped.parts.front();
  EXPECT_EQ(snapped.stats.rejected_sunk, 0) << snapped.stats;

  MatcherOptions no_snap = tight;
  no_snap.table_snap.max_tilt_rad = 0.0;
  const MatcherResult sunk = WireframeMatcher(no_snap, Models()).Match(observed, table);
  EXPECT_TRUE(sunk.parts.empty()) << sunk.parts.front();
  EXPECT_EQ(sunk.stats.rejected_sunk, 1) << sunk.stats;
}

// Stereo puts its error along the lines of sight: a block lying on the table, seen from straight
// above with its vertices' depths noisy, comes out tilted from a free fit; put back on the table
// (MatcherOptions::table_snap) it rests flat, and its rotation error is far smaller.
TEST(WireframeMatcher, PutsAPartLyingOnTheTableBackOnIt) {
  const auto block = cad::FindCataloguePart({}, "stepped_block");
  const Eigen::Isometry3d cam_from_world = CameraAboveTable();
  const Eigen::Isometry3d world_from_part = BlockOnItsBase();
  const Eigen::Isometry3d truth = cam_from_world * world_from_part;
  MatcherOptions free_options;
  free_options.table_snap.max_tilt_rad = 0.0;
  const WireframeMatcher snapping(MatcherOptions{}, Models());
  const WireframeMatcher free(free_options, Models());
  const TablePlane table = TableInCamera(cam_from_world);
  const auto rotation_error = [&](const MatchedPart& part) {
    return Eigen::AngleAxisd(part.cam_from_part.linear() * truth.linear().transpose()).angle();
  };
  double snapped_sum = 0.0, free_sum = 0.0;
  std::mt19937 rng(5);
  std::normal_distribution<double> depth_noise(0.0, 0.4);
  for (int trial = 0; trial < 5; ++trial) {
    ObservedWireframe observed;
    AddObservation(*block, truth, {}, rng, observed);
    for (Eigen::Vector3d& v : observed.vertices_mm) v += depth_noise(rng) * v.normalized();
    const MatcherResult snapped = snapping.Match(observed, table);
    const MatcherResult unsnapped = free.Match(observed, table);
    const MatchedPart* resting = FindPart(snapped, block->obj_id);
    const MatchedPart* tilted = FindPart(unsnapped, block->obj_id);
    ASSERT_TRUE(resting != nullptr && tilted != nullptr) << "trial " << trial;
    EXPECT_GE(resting->stable_pose, 0);
    EXPECT_EQ(snapped.stats.rested_on_table, 1);
    EXPECT_EQ(tilted->stable_pose, -1);
    EXPECT_EQ(unsnapped.stats.rested_on_table, 0);
    // Resting: its base on the table, to rounding.
    EXPECT_NEAR(table.signedDistance(resting->cam_from_part.translation()), 15.0, 1e-6);
    snapped_sum += rotation_error(*resting);
    free_sum += rotation_error(*tilted);
  }
  EXPECT_LT(snapped_sum, 0.5 * free_sum) << "snapped " << snapped_sum << " free " << free_sum;
}

TEST(MatcherOptions, CheckNamesTheBadField) {
  EXPECT_NO_THROW(MatcherOptions{}.Check());
  const auto message = [](const MatcherOptions& options) {
    try {
      options.Check();
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  EXPECT_THAT(message({.scale_mm = 0.0}), HasSubstr("MatcherOptions.scale_mm"));
  EXPECT_THAT(message({.max_start_features = 0}), HasSubstr("MatcherOptions.max_start_features"));
  EXPECT_THAT(message({.upper_end_point_limit = 0.5}),
              HasSubstr("MatcherOptions.upper_end_point_limit"));
  EXPECT_THAT(message({.max_radius_ratio = 0.9}), HasSubstr("MatcherOptions.max_radius_ratio"));
  EXPECT_THAT(message({.min_visible_coverage = 1.5}),
              HasSubstr("MatcherOptions.min_visible_coverage"));
  EXPECT_THAT(message({.min_distinctive_observed_r = -1.0}),
              HasSubstr("MatcherOptions.min_distinctive_observed_r"));
  EXPECT_THAT(message({.max_silhouette_only_float_r = -1.0}),
              HasSubstr("MatcherOptions.max_silhouette_only_float_r"));
  EXPECT_THAT(message({.floating_limb_fraction = 0.0}),
              HasSubstr("MatcherOptions.floating_limb_fraction"));
  EXPECT_THAT(message({.final_table_below_factor = -1.0}),
              HasSubstr("MatcherOptions.final_table_below_factor"));
  EXPECT_THAT(message({.min_distinctive_evidence_fraction = 1.5}),
              HasSubstr("MatcherOptions.min_distinctive_evidence_fraction"));
  EXPECT_THAT(message({.num_threads = -1}), HasSubstr("MatcherOptions.num_threads"));
  EXPECT_THROW(WireframeMatcher(MatcherOptions{.refinement_rounds = -1}, {}),
               std::invalid_argument);
}

TEST(MatcherOptions, DefaultsAreThoseOfTable51) {
  const MatcherOptions options;
  EXPECT_EQ(options.scale_mm, 4.0);
  EXPECT_EQ(options.max_relative_length_difference, 0.3);
  EXPECT_EQ(options.max_cosine_difference, 0.2);
  EXPECT_EQ(options.max_start_features, 10);
  EXPECT_EQ(options.used_start_features, 3);
  EXPECT_EQ(options.max_feature_pairs_per_model, 1000);
  EXPECT_EQ(options.lower_end_point_limit, 0.3);
  EXPECT_EQ(options.upper_end_point_limit, 1.2);
  EXPECT_EQ(options.max_radius_ratio, 1.3);
  EXPECT_EQ(options.min_support_fraction, 0.01);
  EXPECT_EQ(options.max_overlap_fraction, 0.0);
  EXPECT_EQ(options.close_support_fraction, 0.05);
  EXPECT_EQ(options.table_below_factor, 5.0);
  EXPECT_EQ(options.table_above_factor, 10.0);
  EXPECT_EQ(options.table_weight_below, 0.1);
  EXPECT_EQ(options.table_weight_above, 0.01);
  EXPECT_EQ(options.refinement_rounds, 3);
}

}  // namespace
}  // namespace palletlab::recog

namespace palletlab::recog {
namespace {

// The bore of the hex prism and one outer edge: s3 alone leaves the rotation about the bore axis
// open (with the rotation sweep off), s5 (line + circle) fixes it.
TEST(StartFeatures, S5ResolvesTheRotationThatS3LeavesOpen) {
  const auto hex = cad::FindCataloguePart({}, "hex_prism_bore");
  ASSERT_TRUE(hex.has_value());
  std::mt19937 rng(29);
  const Eigen::Isometry3d truth = RandomPose(rng);
  ObservedWireframe full;
  AddObservation(*hex, truth, {}, rng, full);
  // Keep the first circle and the longest edge not parallel to the circle's plane.
  ObservedWireframe observed;
  observed.vertices_mm = full.vertices_mm;
  observed.circles = {full.circles.front()};
  const Eigen::Vector3d n = full.circles.front().circle.normal;
  for (const ObservedEdge& edge : full.edges) {
    const Eigen::Vector3d d =
        (full.vertices_mm[edge.end] - full.vertices_mm[edge.start]).normalized();
    if (std::abs(d.dot(n)) > 0.9) {
      observed.edges = {edge};
      break;
    }
  }
  ASSERT_EQ(observed.edges.size(), 1u);
  const std::vector<MatcherModel> models = {PrepareModel(hex->name, hex->obj_id, hex->wireframe)};
  // Two features of many: the negative evidence of the coverage check is off here.
  const MatcherOptions without{.unresolved_rotation_steps = 0, .min_visible_coverage = 0.0};
  const MatcherOptions with{
      .use_s5 = true, .unresolved_rotation_steps = 0, .min_visible_coverage = 0.0};
  const MatcherResult s3_only = WireframeMatcher(without, models).Match(observed);
  const MatcherResult s5 = WireframeMatcher(with, models).Match(observed);
  ASSERT_FALSE(s3_only.parts.empty());
  EXPECT_TRUE(s3_only.parts.front().rotation_unresolved);
  ASSERT_FALSE(s5.parts.empty());
  EXPECT_FALSE(s5.parts.front().rotation_unresolved);
  const PoseDifference error =
      MinimalPoseDifference(hex->wireframe.symmetries, s5.parts.front().cam_from_part, truth);
  EXPECT_LT(error.rotation_rad, 1e-6) << error;
  EXPECT_LT(error.translation_mm, 1e-6) << error;
}

TEST(StartFeatures, S4PairsCirclesOnOneAxisOnly) {
  ObservedWireframe observed;
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  observed.circles.push_back({{Eigen::Vector3d(0, 0, 600), z, 6.0}, 0.0, -1, -1});
  observed.circles.push_back({{Eigen::Vector3d(0, 1, 750), z, 6.0}, 0.0, -1, -1});   // on the axis
  observed.circles.push_back({{Eigen::Vector3d(40, 0, 600), z, 8.0}, 0.0, -1, -1});  // beside it
  const std::vector<StartFeature> features =
      SelectStartFeatures(MatcherOptions{}, observed, /*pairs_without_common_vertex=*/false);
  std::vector<StartFeature> pairs;
  std::copy_if(features.begin(), features.end(), std::back_inserter(pairs), [](const auto& f) {
    return f.kind == StartFeatureKind::kCirclePair;
  });
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs.front().first, 0);
  EXPECT_EQ(pairs.front().second, 1);
  EXPECT_NEAR(pairs.front().preference_mm2, std::hypot(1.0, 150.0) * 6.0, 1e-9);
  // Ranked above either circle alone (r² = 36 mm²).
  EXPECT_EQ(features.front().kind, StartFeatureKind::kCirclePair);
  const MatcherOptions without{.use_s4 = false};
  for (const StartFeature& f : SelectStartFeatures(without, observed, false)) {
    EXPECT_NE(f.kind, StartFeatureKind::kCirclePair);
  }
}

// The long shaft seen by its two end circles alone, with the noise of circle stereo. Without s4
// the pose from either circle could miss the other one (a degree of normal error moves the far
// end, 150 mm away, by more than r), and the two single-circle poses, sharing no evidence, were
// both accepted: the right shaft and one shifted by its length. The pair's pose explains both.
TEST(StartFeatures, S4PutsALongShaftOnBothEndCircles) {
  const auto shaft = cad::FindCataloguePart({}, "long_shaft");
  ASSERT_TRUE(shaft.has_value());
  double circumferences = 0.0;
  for (const cad::Circle3d& circle : shaft->wireframe.circles) {
    circumferences += 2.0 * std::numbers::pi * circle.radius_mm;
  }
  const WireframeMatcher with(MatcherOptions{}, Models());
  const WireframeMatcher without(MatcherOptions{.use_s4 = false}, Models());
  // Seeds where the matcher without s4 found more than one part or explained only one circle.
  int failed_without = 0;
  for (unsigned seed = 0; seed < 20; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    std::mt19937 rng(seed);
    const Eigen::Isometry3d truth = RandomPose(rng);
    ObservedWireframe observed;
    AddObservation(*shaft, truth, {.drop_edge_fraction = 1.0, .noise_mm = 1.0}, rng, observed);
    const MatcherResult old = without.Match(observed);
    failed_without += old.parts.size() != 1 || old.parts.front().support_mm < 0.9 * circumferences;
    const MatcherResult result = with.Match(observed);
    ASSERT_EQ(result.parts.size(), 1u) << result.stats;
    const MatchedPart& found = result.parts.front();
    EXPECT_EQ(found.name, "long_shaft");
    EXPECT_GT(found.support_mm, 0.9 * circumferences) << found;
    const PoseDifference error =
        MinimalPoseDifference(shaft->wireframe.symmetries, found.cam_from_part, truth);
    EXPECT_LT(error.translation_mm, 2.5) << error;
    EXPECT_LT(error.rotation_rad, 0.05) << error;
  }
  EXPECT_GT(failed_without, 0);  // 1 of the 20 seeds
}

}  // namespace
}  // namespace palletlab::recog

namespace palletlab::recog {
namespace {

// A plain rod of radius 6 mm and the given length, as a matcher model.
MatcherModel Rod(const std::string& name, int obj_id, double length_mm) {
  const cad::GeneratedSolid solid =
      cad::Revolve({.profile_rz_mm = {{0.0, 0.0}, {6.0, 0.0}, {6.0, length_mm}, {0.0, length_mm}}});
  return PrepareModel(name, obj_id, solid.wireframe, solid.mesh);
}

// What stereo sees of a rod lying obliquely 650 mm in front of the camera: its two silhouette
// lines, nothing else (its end faces edge-on give no circle).
ObservedWireframe RodOutline(const MatcherModel& rod, const Eigen::Isometry3d& cam_from_part) {
  ObservedWireframe observed;
  for (const ModelLine& limb : LimbLines(rod, cam_from_part.inverse().translation())) {
    const int first = static_cast<int>(observed.vertices_mm.size());
    observed.vertices_mm.push_back(cam_from_part * limb.start_mm);
    observed.vertices_mm.push_back(cam_from_part * limb.end_mm);
    observed.edges.push_back({first, first + 1});
  }
  return observed;
}

Eigen::Isometry3d LyingRodPose() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(0.52, Eigen::Vector3d::UnitX()) *
                   Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(-15.0, 5.0, 650.0);
  return pose;
}

// The silhouette checks alone: the feature coverage (its end circles are not observed) and the
// general floating check (MatcherOptions::max_float_r, RejectsARefinedPartFloatingAboveTheTable)
// are off.
MatcherOptions OutlineOnly(double min_silhouette_coverage) {
  MatcherOptions options;
  options.min_visible_coverage = 0.0;
  options.min_silhouette_coverage = min_silhouette_coverage;
  options.max_float_r = 0.0;
  return options;
}

// Two solids of revolution of one radius: the 30 mm rod's two silhouette lines fit the 60 mm
// rod along half its length, and on positive support alone it is accepted; its outline goes on
// 30 mm past the observed lines, which rejects it.
TEST(Silhouettes, ARodIsNotTakenForALongerRodOfTheSameRadius) {
  const MatcherModel short_rod = Rod("short_rod", 1, 30.0);
  const ObservedWireframe observed = RodOutline(short_rod, LyingRodPose());
  ASSERT_EQ(observed.edges.size(), 2u);
  const std::vector<MatcherModel> long_only = {Rod("long_rod", 2, 60.0)};

  const MatcherResult positive = WireframeMatcher(OutlineOnly(0.0), long_only).Match(observed);
  ASSERT_FALSE(positive.parts.empty()) << positive.stats;  // the case the check is for
  EXPECT_EQ(positive.stats.rejected_silhouette, 0) << positive.stats;

  const MatcherResult checked =
      WireframeMatcher(OutlineOnly(MatcherOptions{}.min_silhouette_coverage), long_only)
          .Match(observed);
  EXPECT_TRUE(checked.parts.empty()) << checked.parts.front();
  EXPECT_GT(checked.stats.rejected_silhouette, 0) << checked.stats;
}

// The same with a chord of the short rod's end circle observed too: the long rod, placed flush
// with that end, has 12 % of its support off its silhouette lines, and is still checked
// (MatcherOptions::silhouette_only_fraction) and rejected.
TEST(Silhouettes, ARodWithAChordOfItsEndIsNotTakenForALongerRodOfTheSameRadius) {
  const MatcherModel short_rod = Rod("short_rod", 1, 30.0);
  ObservedWireframe observed = RodOutline(short_rod, LyingRodPose());
  ASSERT_EQ(observed.edges.size(), 2u);
  // A quarter of its end circle's rim seen as one straight line (8.5 mm, 1.8 mm off the rim at
  // its middle: a chord, MatcherOptions::edges_on_circles).
  const int first = static_cast<int>(observed.vertices_mm.size());
  observed.vertices_mm.push_back(LyingRodPose() * Eigen::Vector3d(6.0, 0.0, 0.0));
  observed.vertices_mm.push_back(LyingRodPose() * Eigen::Vector3d(0.0, 6.0, 0.0));
  observed.edges.push_back({first, first + 1});
  const std::vector<MatcherModel> long_only = {Rod("long_rod", 2, 60.0)};

  const MatcherResult positive = WireframeMatcher(OutlineOnly(0.0), long_only).Match(observed);
  ASSERT_FALSE(positive.parts.empty()) << positive.stats;  // the case the check is for
  // At the former 0.9 it went unchecked.
  MatcherOptions former = OutlineOnly(MatcherOptions{}.min_silhouette_coverage);
  former.silhouette_only_fraction = 0.9;
  EXPECT_FALSE(WireframeMatcher(former, long_only).Match(observed).parts.empty());
  const MatcherResult checked =
      WireframeMatcher(OutlineOnly(MatcherOptions{}.min_silhouette_coverage), long_only)
          .Match(observed);
  EXPECT_TRUE(checked.parts.empty()) << checked.parts.front();
  EXPECT_GT(checked.stats.rejected_silhouette, 0) << checked.stats;
}

// The short rod lying across the camera's view on the table, seen by its silhouette lines
// alone; the same lines 8 mm higher are a rod held up by nothing (as a pin laid on a stepped
// pin's thin end), which MatcherOptions::max_silhouette_only_float_r rejects.
TEST(Silhouettes, ARodSeenByItsOutlineMustRestOnTheTable) {
  const std::vector<MatcherModel> models = {Rod("short_rod", 1, 30.0)};
  const Eigen::Isometry3d cam_from_world = CameraAboveTable();
  const TablePlane table = TableInCamera(cam_from_world);
  const auto lying_at = [](double axis_height_mm) {
    Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
    world_from_part.linear() =
        Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitY()).toRotationMatrix();
    world_from_part.translation() = Eigen::Vector3d(-15.0, 10.0, axis_height_mm);
    return world_from_part;
  };
  const MatcherOptions options = OutlineOnly(MatcherOptions{}.min_silhouette_coverage);

  const ObservedWireframe resting = RodOutline(models[0], cam_from_world * lying_at(6.0));
  const MatcherResult on_table = WireframeMatcher(options, models).Match(resting, table);
  ASSERT_EQ(on_table.parts.size(), 1u) << on_table.stats;
  EXPECT_EQ(on_table.stats.rejected_floating, 0) << on_table.stats;

  const ObservedWireframe raised = RodOutline(models[0], cam_from_world * lying_at(14.0));
  MatcherOptions unchecked = options;
  unchecked.max_silhouette_only_float_r = 0.0;
  const MatcherResult floating = WireframeMatcher(unchecked, models).Match(raised, table);
  ASSERT_EQ(floating.parts.size(), 1u) << floating.stats;  // the case the check is for
  const MatcherResult checked = WireframeMatcher(options, models).Match(raised, table);
  EXPECT_TRUE(checked.parts.empty()) << checked.parts.front();
  EXPECT_EQ(checked.stats.rejected_floating, 1) << checked.stats;
}

// The same rod with a chord of each end circle observed (its limbs 78 % of its support): a rod
// held up by nothing is rejected too (MatcherOptions::floating_limb_fraction), where the former
// rule, which checked only parts with 80 % of their support on limbs, kept it. A stepped pin
// laid on a spool's axle, with the flanges' rims seen as short lines, is such a case.
TEST(Silhouettes, ARodSeenMostlyByItsOutlineMustRestOnTheTable) {
  const std::vector<MatcherModel> models = {Rod("short_rod", 1, 30.0)};
  const Eigen::Isometry3d cam_from_world = CameraAboveTable();
  const TablePlane table = TableInCamera(cam_from_world);
  const auto observed_at = [&](double axis_height_mm) {
    Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
    world_from_part.linear() =
        Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitY()).toRotationMatrix();
    world_from_part.translation() = Eigen::Vector3d(-15.0, 10.0, axis_height_mm);
    const Eigen::Isometry3d cam_from_part = cam_from_world * world_from_part;
    ObservedWireframe observed = RodOutline(models[0], cam_from_part);
    for (const double z : {0.0, 30.0}) {  // a chord of each end circle, as in the test above
      const int first = static_cast<int>(observed.vertices_mm.size());
      observed.vertices_mm.push_back(cam_from_part * Eigen::Vector3d(6.0, 0.0, z));
      observed.vertices_mm.push_back(cam_from_part * Eigen::Vector3d(0.0, 6.0, z));
      observed.edges.push_back({first, first + 1});
    }
    return observed;
  };
  const MatcherOptions options = OutlineOnly(MatcherOptions{}.min_silhouette_coverage);

  const MatcherResult on_table = WireframeMatcher(options, models).Match(observed_at(6.0), table);
  ASSERT_EQ(on_table.parts.size(), 1u) << on_table.stats;
  EXPECT_EQ(on_table.stats.rejected_floating, 0) << on_table.stats;

  const ObservedWireframe raised = observed_at(14.0);
  // The final check alone: in refinement (rest_checks_in_refinement) the floating rod goes
  // before its conflicts, and a 17 mm fit of its chords that it had ousted survives.
  MatcherOptions final_only = options;
  final_only.rest_checks_in_refinement = false;
  MatcherOptions former = final_only;
  former.floating_limb_fraction = former.silhouette_only_fraction;
  const MatcherResult kept = WireframeMatcher(former, models).Match(raised, table);
  ASSERT_EQ(kept.parts.size(), 1u) << kept.stats;  // the case the check is for
  EXPECT_EQ(kept.stats.rejected_floating, 0) << kept.stats;
  const MatcherResult checked = WireframeMatcher(final_only, models).Match(raised, table);
  EXPECT_TRUE(checked.parts.empty()) << checked.parts.front();
  EXPECT_EQ(checked.stats.rejected_floating, 1) << checked.stats;
}

TEST(Silhouettes, OfTwoRodsOfTheSameRadiusTheObservedOneIsFound) {
  const std::vector<MatcherModel> models = {Rod("long_rod", 2, 60.0), Rod("short_rod", 1, 30.0)};
  const Eigen::Isometry3d truth = LyingRodPose();
  const MatcherResult result =
      WireframeMatcher(OutlineOnly(MatcherOptions{}.min_silhouette_coverage), models)
          .Match(RodOutline(models[1], truth));
  ASSERT_EQ(result.parts.size(), 1u) << result.stats;
  EXPECT_EQ(result.parts.front().name, "short_rod") << result.parts.front();
  // Its axis and position along it are those of the truth (the rotation about it is free).
  const Eigen::Vector3d axis =
      result.parts.front().cam_from_part.linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(std::abs(axis.dot(truth.linear() * Eigen::Vector3d::UnitZ())), 1.0, 1e-6);
  const Eigen::Vector3d centre = result.parts.front().cam_from_part * Eigen::Vector3d(0, 0, 15.0);
  EXPECT_THAT(centre, testing::IsNear(truth * Eigen::Vector3d(0, 0, 15.0), 0.5));
}

}  // namespace
}  // namespace palletlab::recog

namespace palletlab::recog {
namespace {

// A 40 × 30 × 20 box wireframe (no mesh: every feature counts as visible) with one more edge
// across its top face, from `a` to `b`.
MatcherModel BoxWithTopLines(
    const std::string& name,
    int obj_id,
    const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& lines) {
  cad::WireframeModel wire;
  for (int k = 0; k < 8; ++k) {
    wire.vertices_mm.emplace_back(k & 1 ? 20.0 : -20.0, k & 2 ? 15.0 : -15.0, k & 4 ? 20.0 : 0.0);
  }
  for (int k = 0; k < 8; ++k) {
    for (const int bit : {1, 2, 4}) {
      if (!(k & bit)) wire.edges.push_back({k, k | bit});
    }
  }
  for (const auto& [a, b] : lines) {
    const int first = static_cast<int>(wire.vertices_mm.size());
    wire.vertices_mm.push_back(a);
    wire.vertices_mm.push_back(b);
    wire.edges.push_back({first, first + 1});
  }
  return PrepareModel(name, obj_id, wire);
}

MatcherModel BoxWithTopLine(const std::string& name,
                            int obj_id,
                            const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b) {
  return BoxWithTopLines(name, obj_id, {{a, b}});
}

// The twelve box edges of BoxWithTopLine at `cam_from_part`, without the top line.
ObservedWireframe BoxEdges(const MatcherModel& model, const Eigen::Isometry3d& cam_from_part) {
  ObservedWireframe observed;
  for (int k = 0; k < 8; ++k)
    observed.vertices_mm.push_back(cam_from_part * model.wireframe.vertices_mm[k]);
  for (int e = 0; e < 12; ++e) {
    observed.edges.push_back({model.wireframe.edges[e].start, model.wireframe.edges[e].end});
  }
  return observed;
}

Eigen::Isometry3d ObliqueBoxPose() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()) *
                   Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()))
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(10.0, -5.0, 650.0);
  return pose;
}

// Two boxes that differ only by a line across the top face (along y, 30 mm, or along x, 40 mm).
std::vector<MatcherModel> TwoMarkedBoxes() {
  return {BoxWithTopLine("box_y", 1, {0.0, -15.0, 20.0}, {0.0, 15.0, 20.0}),
          BoxWithTopLine("box_x", 2, {-20.0, 0.0, 20.0}, {20.0, 0.0, 20.0})};
}

// Only the common box edges observed: nothing tells the two models apart. The whole coverage
// favours box_y (its unobserved line is the shorter); MatcherOptions::reject_ambiguous rejects
// that guess.
TEST(WireframeMatcher, RejectsAGuessBetweenTwoModelsThatOnlyTheirUnobservedFeaturesTellApart) {
  const std::vector<MatcherModel> models = TwoMarkedBoxes();
  const ObservedWireframe observed = BoxEdges(models[1], ObliqueBoxPose());
  MatcherOptions guess;
  guess.reject_ambiguous = false;
  const MatcherResult guessed = WireframeMatcher(guess, models).Match(observed);
  ASSERT_EQ(guessed.parts.size(), 1u) << guessed.stats;  // the case the check is for
  EXPECT_EQ(guessed.parts.front().name, "box_y") << guessed.parts.front();

  const MatcherResult checked = WireframeMatcher(MatcherOptions{}, models).Match(observed);
  EXPECT_TRUE(checked.parts.empty()) << checked.parts.front();
  EXPECT_GT(checked.stats.rejected_ambiguous, 0) << checked.stats;
}

// With the distinguishing line observed, the model that has it is found, the check on.
TEST(WireframeMatcher, FindsTheModelWhoseDistinctiveFeatureIsObserved) {
  const std::vector<MatcherModel> models = TwoMarkedBoxes();
  ObservedWireframe observed = BoxEdges(models[1], ObliqueBoxPose());
  observed.vertices_mm.push_back(ObliqueBoxPose() * models[1].wireframe.vertices_mm[8]);
  observed.vertices_mm.push_back(ObliqueBoxPose() * models[1].wireframe.vertices_mm[9]);
  observed.edges.push_back({8, 9});
  const MatcherResult result = WireframeMatcher(MatcherOptions{}, models).Match(observed);
  ASSERT_EQ(result.parts.size(), 1u) << result.stats;
  EXPECT_EQ(result.parts.front().name, "box_x") << result.parts.front();
  EXPECT_EQ(result.stats.rejected_ambiguous, 0) << result.stats;
}

// box_two has three lines of its own on the top face, of which one (12 mm) is observed: 24 % of
// what box_two alone predicts visible; box_one has one (30 mm), unobserved. The supports differ by
// less than δ3, so the tie-breaks decide: the whole coverage favours box_one (it predicts less
// unobserved), the observed distinctive line box_two
// (MatcherOptions::distinctive_evidence_decides).
TEST(WireframeMatcher, ObservedDistinctiveFeaturesDecideBeforeTheWholeCoverage) {
  const Eigen::Vector3d seen_a(-18.0, 8.0, 20.0), seen_b(-6.0, 8.0, 20.0);
  const std::vector<MatcherModel> models = {
      BoxWithTopLine("box_one", 1, {0.0, -15.0, 20.0}, {0.0, 15.0, 20.0}),
      BoxWithTopLines("box_two",
                      2,
                      {{seen_a, seen_b},
                       {{10.0, -15.0, 20.0}, {10.0, 15.0, 20.0}},
                       {{14.0, -8.0, 20.0}, {14.0, 2.0, 20.0}}})};
  const Eigen::Isometry3d pose = ObliqueBoxPose();
  ObservedWireframe observed = BoxEdges(models[1], pose);
  observed.vertices_mm.push_back(pose * seen_a);
  observed.vertices_mm.push_back(pose * seen_b);
  observed.edges.push_back({8, 9});

  // The ambiguity reject off as well: box_one's conflicts with box_two at the box's flipped
  // poses (its own lines unobserved there) would otherwise reject box_one.
  MatcherOptions coverage_decides;
  coverage_decides.distinctive_evidence_decides = false;
  coverage_decides.reject_ambiguous = false;
  const MatcherResult by_coverage = WireframeMatcher(coverage_decides, models).Match(observed);
  ASSERT_EQ(by_coverage.parts.size(), 1u) << by_coverage.stats;  // the case the option is for
  EXPECT_EQ(by_coverage.parts.front().name, "box_one") << by_coverage.parts.front();

  const MatcherResult by_evidence = WireframeMatcher(MatcherOptions{}, models).Match(observed);
  ASSERT_EQ(by_evidence.parts.size(), 1u) << by_evidence.stats;
  EXPECT_EQ(by_evidence.parts.front().name, "box_two") << by_evidence.parts.front();
  EXPECT_LT((by_evidence.parts.front().cam_from_part.translation() - pose.translation()).norm(),
            1e-6);

  // With min_distinctive_evidence_fraction 0.3, box_two's 24 % is too little: the coverage
  // decides again.
  MatcherOptions strict = coverage_decides;
  strict.distinctive_evidence_decides = true;
  strict.min_distinctive_evidence_fraction = 0.3;
  const MatcherResult stray = WireframeMatcher(strict, models).Match(observed);
  ASSERT_EQ(stray.parts.size(), 1u) << stray.stats;
  EXPECT_EQ(stray.parts.front().name, "box_one") << stray.parts.front();
}

}  // namespace
}  // namespace palletlab::recog
