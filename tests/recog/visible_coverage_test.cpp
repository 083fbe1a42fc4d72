#include "recog/visible_coverage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cad/part_catalogue.h"
#include "cad/triangle_intersection.h"
#include "recog/symmetric_pose.h"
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

// Indices into model.samples of `samples` (pointers into it).
std::vector<long> SampleIndices(const MatcherModel& model,
                                const std::vector<const FeatureSample*>& samples) {
  std::vector<long> indices;
  for (const FeatureSample* sample : samples) indices.push_back(sample - model.samples.data());
  return indices;
}

// MatcherModel::mesh_closed_outward: skipping the faces turned away from the camera changes no
// sample's visibility, for every catalogue part from several directions.
TEST(VisibleCoverage, SkippingBackFacesOfAClosedMeshHidesTheSameSamples) {
  const MatcherOptions options;
  const PreparedObservation none = PrepareObservation(options, ObservedWireframe{});
  int closed = 0;
  for (const cad::Part& part : Catalogue()) {
    const MatcherModel model = PrepareModel(part.name, part.obj_id, part.wireframe, part.mesh);
    MatcherModel all_faces = model;
    all_faces.mesh_closed_outward = false;
    closed += model.mesh_closed_outward ? 1 : 0;
    for (const double angle : {0.0, 0.9, 2.0, 3.5, 5.0}) {
      Eigen::Isometry3d pose = ObliquePose();
      pose.linear() =
          pose.linear() *
          Eigen::AngleAxisd(angle, Eigen::Vector3d(1.0, 2.0, 0.5).normalized()).toRotationMatrix();
      const Eigen::Vector3d camera_in_part = pose.inverse().translation();
      EXPECT_EQ(SampleIndices(model, VisibleFeatureSamples(model, camera_in_part)),
                SampleIndices(all_faces, VisibleFeatureSamples(all_faces, camera_in_part)))
          << part.name << " angle " << angle;
      EXPECT_NEAR(ComputeLimbCoverage(options, none, model, pose).predicted_visible_mm,
                  ComputeLimbCoverage(options, none, all_faces, pose).predicted_visible_mm,
                  1e-9)
          << part.name << " angle " << angle;
    }
  }
  // The catalogue's meshes are closed and wound outwards, so the faster test is the one used.
  EXPECT_EQ(closed, static_cast<int>(Catalogue().size()));
}

// The samples of `model` that no face of its mesh hides from `camera_in_part`, every face tested
// (the definition VisibleFeatureSamples's binned faces must reproduce): a hit nearer than 0.25 mm
// before the sample along the ray (recog/visible_coverage.cpp's kSurfaceMarginMm) hides it.
std::vector<long> VisibleByEveryFace(const MatcherModel& model,
                                     const Eigen::Vector3d& camera_in_part) {
  std::vector<long> visible;
  for (size_t s = 0; s < model.samples.size(); ++s) {
    const Eigen::Vector3d ray = model.samples[s].point_mm - camera_in_part;
    const double distance = ray.norm();
    bool hidden = false;
    for (const Eigen::Vector3i& t : model.mesh.triangles) {
      const std::optional<double> hit = cad::RayTriangleHit(camera_in_part,
                                                            ray / distance,
                                                            {model.mesh.vertices_mm[t[0]],
                                                             model.mesh.vertices_mm[t[1]],
                                                             model.mesh.vertices_mm[t[2]]});
      if (distance > 0.25 && hit && *hit < distance - 0.25) hidden = true;
    }
    if (!hidden) visible.push_back(static_cast<long>(s));
  }
  return visible;
}

// The faces binned by their projection from the camera hide the same samples as testing every
// face, for every catalogue part from many directions and distances (close ones too, where faces
// may reach behind the camera and the binning is left out).
TEST(VisibleCoverage, BinnedFacesHideTheSameSamplesAsEveryFace) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  int hidden_somewhere = 0;
  for (const cad::Part& part : Catalogue()) {
    const MatcherModel model = PrepareModel(part.name, part.obj_id, part.wireframe, part.mesh);
    double radius_mm = 0.0;  // of the mesh about the part origin
    for (const Eigen::Vector3d& v : model.mesh.vertices_mm)
      radius_mm = std::max(radius_mm, v.norm());
    for (int k = 0; k < 12; ++k) {
      const Eigen::Vector3d direction =
          Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      // Every fourth camera just outside the part (outside: skipping back faces assumes it).
      const double distance = k % 4 == 3 ? 1.2 * radius_mm : 650.0;
      const Eigen::Vector3d camera_in_part = distance * direction;
      const std::vector<long> expected = VisibleByEveryFace(model, camera_in_part);
      EXPECT_EQ(SampleIndices(model, VisibleFeatureSamples(model, camera_in_part)), expected)
          << part.name << " camera " << camera_in_part.transpose();
      if (expected.size() < model.samples.size()) ++hidden_somewhere;
    }
  }
  EXPECT_GT(hidden_somewhere, 100);  // the comparison is not between empty sets of hidden samples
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
  EXPECT_EQ(result.parts.size(), 1u) << result.stats;
  // Wrong poses are rejected on their coverage on the way; the right one is fully covered.
  const PreparedObservation observation =
      PrepareObservation(MatcherOptions{}, AllFeatures(block, ObliquePose()));
  const std::vector<MatcherModel>::const_iterator model =
      std::find_if(models.begin(), models.end(), [](const MatcherModel& m) {
        return m.name == "slotted_block";
      });
  EXPECT_NEAR(ComputeVisibleCoverage(
                  MatcherOptions{}, observation, *model, result.parts.front().cam_from_part)
                  .Fraction(),
              1.0,
              1e-6);
}

}  // namespace
}  // namespace palletlab::recog

namespace palletlab::recog {
namespace {

TEST(MatcherModel, FindsTheCylindersOfSolidsOfRevolutionOnTheirMesh) {
  const auto cylinders = [](const std::string& name) {
    const cad::Part& part = PartNamed(name);
    return PrepareModel(part.name, part.obj_id, part.wireframe, part.mesh).cylinders;
  };
  // The pin: Ø10 × 40 with 1 mm chamfers at both ends.
  const std::vector<ModelCylinder> pin = cylinders("pin");
  ASSERT_EQ(pin.size(), 1u);
  EXPECT_NEAR(pin[0].radius_mm, 5.0, 1e-9);
  EXPECT_NEAR(pin[0].length_mm, 38.0, 1e-9);
  // The sleeve: outside Ø40 × 50; its bore (Ø24) has no silhouette line, so it is no cylinder.
  const std::vector<ModelCylinder> sleeve = cylinders("sleeve");
  ASSERT_EQ(sleeve.size(), 1u);
  EXPECT_NEAR(sleeve[0].radius_mm, 20.0, 1e-9);
  // The glass tube: the outer surfaces only (Ø30 and the Ø36 collars), not its Ø26 bore.
  const std::vector<ModelCylinder> tube = cylinders("glass_tube");
  EXPECT_FALSE(tube.empty());
  for (const ModelCylinder& cylinder : tube)
    EXPECT_GT(cylinder.radius_mm, 14.0) << cylinder.radius_mm;
  // No continuous symmetry: none (the hex prism's bore is a cylinder, but the matcher has no use
  // for it).
  EXPECT_TRUE(cylinders("hex_prism_bore").empty());
  EXPECT_TRUE(cylinders("small_block").empty());
  // Without a mesh nothing can be verified: none.
  const cad::Part& shaft = PartNamed("long_shaft");
  EXPECT_TRUE(PrepareModel(shaft.name, shaft.obj_id, shaft.wireframe).cylinders.empty());
  EXPECT_EQ(cylinders("long_shaft").size(), 1u);
}

}  // namespace
}  // namespace palletlab::recog

namespace palletlab::recog {
namespace {

// A pin lying on a table seen obliquely: stereo sees its two silhouette lines and no circle.
TEST(Silhouettes, ALyingPinIsRecognisedFromItsSilhouetteLines) {
  const cad::Part& pin = PartNamed("pin");
  const MatcherModel model = PrepareModel(pin.name, pin.obj_id, pin.wireframe, pin.mesh);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = (Eigen::AngleAxisd(0.52, Eigen::Vector3d::UnitX()) *
                    Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitY()))
                       .toRotationMatrix();
  truth.translation() = Eigen::Vector3d(10.0, 5.0, 650.0);
  ObservedWireframe observed;
  for (const ModelLine& limb : LimbLines(model, truth.inverse().translation())) {
    const int first = static_cast<int>(observed.vertices_mm.size());
    observed.vertices_mm.push_back(truth * limb.start_mm);
    observed.vertices_mm.push_back(truth * limb.end_mm);
    observed.edges.push_back({first, first + 1});
  }
  ASSERT_EQ(observed.edges.size(), 2u);
  const MatcherResult result = WireframeMatcher(MatcherOptions{}, PrepareModels(Catalogue()))
                                   .Match(observed, std::nullopt, Eigen::Vector3d::Zero());
  ASSERT_FALSE(result.parts.empty()) << result.stats;
  EXPECT_EQ(result.parts.front().name, "pin") << result.parts.front();
  const PoseDifference error =
      MinimalPoseDifference(pin.wireframe.symmetries, result.parts.front().cam_from_part, truth);
  EXPECT_LT(error.rotation_rad, 1e-3) << error;
  EXPECT_LT(error.translation_mm, 0.5) << error;

  // Without silhouettes no hypothesis of a solid of revolution comes from two lines.
  const MatcherResult without =
      WireframeMatcher(MatcherOptions{.use_silhouettes = false}, PrepareModels(Catalogue()))
          .Match(observed);
  for (const MatchedPart& part : without.parts) EXPECT_NE(part.name, "pin");
}

}  // namespace
}  // namespace palletlab::recog

namespace palletlab::recog {
namespace {

// The pin lying as in ALyingPinIsRecognisedFromItsSilhouetteLines, and observed lines made from
// its two silhouette lines (Ø10, 38 mm between the chamfers) by `make(start, end)`.
struct LyingPin {
  MatcherModel model;
  Eigen::Isometry3d cam_from_part = Eigen::Isometry3d::Identity();

  LyingPin() {
    const cad::Part& pin = PartNamed("pin");
    model = PrepareModel(pin.name, pin.obj_id, pin.wireframe, pin.mesh);
    cam_from_part.linear() = (Eigen::AngleAxisd(0.52, Eigen::Vector3d::UnitX()) *
                              Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitY()))
                                 .toRotationMatrix();
    cam_from_part.translation() = Eigen::Vector3d(10.0, 5.0, 650.0);
  }

  template <typename Make>
  ObservedWireframe Observe(const Make& make) const {
    ObservedWireframe observed;
    for (const ModelLine& limb : LimbLines(model, cam_from_part.inverse().translation())) {
      const auto [a, b] = make(limb.start_mm, limb.end_mm);
      const int first = static_cast<int>(observed.vertices_mm.size());
      observed.vertices_mm.push_back(cam_from_part * a);
      observed.vertices_mm.push_back(cam_from_part * b);
      observed.edges.push_back({first, first + 1});
    }
    return observed;
  }
};

// Far clutter: the coverage counts a sample when an observed edge or circle passes within r of
// it, wherever the sample lies on the part (CoverageOfSamples tests only the features near the
// samples' ball), and hundreds of features elsewhere on the pallet change nothing.
TEST(VisibleCoverage, NearFeaturesCountWhereverTheSampleLiesAndFarClutterChangesNothing) {
  const cad::Part& part = PartNamed("hex_prism_bore");
  const MatcherModel model = PrepareModel(part.name, part.obj_id, part.wireframe, part.mesh);
  const MatcherOptions options;
  const double r = options.scale_mm;
  const Eigen::Isometry3d pose = ObliquePose();
  const std::vector<const FeatureSample*> samples =
      VisibleFeatureSamples(model, pose.inverse().translation());
  ASSERT_GT(samples.size(), 20u);
  std::vector<Eigen::Vector3d> points;
  for (const FeatureSample* sample : samples) points.push_back(pose * sample->point_mm);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  // The samples farthest from the middle of the part first: the ones a wrong ball would miss.
  std::vector<size_t> order(points.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return (points[a] - centre).norm() > (points[b] - centre).norm();
  });

  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const auto random_unit = [&]() {
    Eigen::Vector3d v;
    do v = Eigen::Vector3d(uniform(random), uniform(random), uniform(random));
    while (v.norm() < 0.1 || v.norm() > 1.0);
    return v.normalized();
  };
  ObservedWireframe near;
  // A 2 mm edge 0.95 r from each of the eight outermost samples, pointing away from the part.
  for (size_t k = 0; k < 8; ++k) {
    const Eigen::Vector3d p = points[order[k]];
    const Eigen::Vector3d out = (p - centre).normalized();
    const Eigen::Vector3d a = p + 0.95 * r * out;
    const Eigen::Vector3d along = out.cross(random_unit()).normalized();
    near.vertices_mm.push_back(a - along);
    near.vertices_mm.push_back(a + along);
    near.edges.push_back({2 * static_cast<int>(k), 2 * static_cast<int>(k) + 1});
  }
  // A circle whose curve passes 0.9 r outside each of the next four: in the plane through the
  // sample with the outward direction in it, centred 10 mm out, of radius 10 − 0.9 r.
  for (size_t k = 8; k < 12; ++k) {
    const Eigen::Vector3d p = points[order[k]];
    const Eigen::Vector3d out = (p - centre).normalized();
    cad::Circle3d circle;
    circle.centre_mm = p + 10.0 * out;
    circle.normal = out.cross(random_unit()).normalized();
    circle.radius_mm = 10.0 - 0.9 * r;
    near.circles.push_back({circle});
  }
  ObservedWireframe cluttered = near;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d a = centre + (200.0 + 200.0 * std::abs(uniform(random))) * random_unit();
    cluttered.vertices_mm.push_back(a);
    cluttered.vertices_mm.push_back(a + 30.0 * random_unit());
    const int n = static_cast<int>(cluttered.vertices_mm.size());
    cluttered.edges.push_back({n - 2, n - 1});
    cad::Circle3d circle;
    circle.centre_mm = centre + (200.0 + 200.0 * std::abs(uniform(random))) * random_unit();
    circle.normal = random_unit();
    circle.radius_mm = 5.0 + 20.0 * std::abs(uniform(random));
    cluttered.circles.push_back({circle});
  }

  // The verdict of every sample against every feature, by hand.
  double expected_mm = 0.0;
  std::vector<bool> supported_by_hand(points.size(), false);
  for (size_t i = 0; i < points.size(); ++i) {
    bool supported = false;
    for (const ObservedEdge& edge : near.edges) {
      const Eigen::Vector3d a = near.vertices_mm[edge.start];
      const Eigen::Vector3d ab = near.vertices_mm[edge.end] - a;
      const double t = std::clamp((points[i] - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      supported |= (points[i] - (a + t * ab)).norm() < r;
    }
    for (const ObservedCircle& observed : near.circles) {
      const Eigen::Vector3d offset = points[i] - observed.circle.centre_mm;
      const double d1 = observed.circle.normal.dot(offset);
      const double d3 = (offset - d1 * observed.circle.normal).norm() - observed.circle.radius_mm;
      supported |= std::hypot(d1, d3) < r;
    }
    if (supported) expected_mm += samples[i]->length_mm;
    supported_by_hand[i] = supported;
  }
  for (size_t k = 0; k < 12; ++k) ASSERT_TRUE(supported_by_hand[order[k]]) << k;

  const VisibleCoverage alone =
      CoverageOfSamples(options, PrepareObservation(options, near), samples, pose);
  const VisibleCoverage with_clutter =
      CoverageOfSamples(options, PrepareObservation(options, cluttered), samples, pose);
  EXPECT_NEAR(alone.observed_mm, expected_mm, 1e-9) << alone;
  EXPECT_EQ(with_clutter.observed_mm, alone.observed_mm) << with_clutter;
  EXPECT_EQ(with_clutter.predicted_visible_mm, alone.predicted_visible_mm) << with_clutter;
}

TEST(VisibleCoverage, LimbCoverageIsTheOutlineObservedAlongIt) {
  const LyingPin pin;
  const MatcherOptions options;
  const auto coverage = [&](const ObservedWireframe& observed) {
    return ComputeLimbCoverage(
        options, PrepareObservation(options, observed), pin.model, pin.cam_from_part);
  };
  using Points = std::pair<Eigen::Vector3d, Eigen::Vector3d>;
  // Both silhouette lines whole: both predicted visible (2 × 38 mm), all observed.
  const VisibleCoverage whole = coverage(
      pin.Observe([](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return Points(a, b); }));
  EXPECT_NEAR(whole.predicted_visible_mm, 76.0, 1e-9) << whole;
  EXPECT_NEAR(whole.Fraction(), 1.0, 1e-9) << whole;
  // Only their first 18 mm observed: of the 19 samples (2 mm apart, at 1, 3, ..., 37 mm) of
  // each, those less than r = 4 mm from it, 1–21 mm.
  const VisibleCoverage part =
      coverage(pin.Observe([](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        return Points(a, a + 18.0 / 38.0 * (b - a));
      }));
  EXPECT_NEAR(part.Fraction(), 11.0 / 19.0, 1e-9) << part;
  // A 20 mm line across each silhouette line at its middle (a disc's face seen edge-on) runs
  // along none of it.
  const VisibleCoverage across =
      coverage(pin.Observe([&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        const Eigen::Vector3d middle = 0.5 * (a + b);
        const Eigen::Vector3d side = (b - a).cross(middle - pin.model.cylinders[0].start_mm);
        return Points(middle - 10.0 * side.normalized(), middle + 10.0 * side.normalized());
      }));
  EXPECT_NEAR(across.predicted_visible_mm, 76.0, 1e-9) << across;
  EXPECT_EQ(across.observed_mm, 0.0) << across;
  // A model without cylinders predicts no outline.
  const cad::Part& block = PartNamed("small_block");
  const MatcherModel block_model =
      PrepareModel(block.name, block.obj_id, block.wireframe, block.mesh);
  EXPECT_EQ(
      ComputeLimbCoverage(
          options, PrepareObservation(options, ObservedWireframe{}), block_model, ObliquePose())
          .predicted_visible_mm,
      0.0);
}

}  // namespace
}  // namespace palletlab::recog

namespace palletlab::recog {
namespace {

// The distinctive features of a small block against a larger block placed on its corner: the
// edges of the small block away from the shared corner; against itself at the same pose, none.
TEST(VisibleCoverage, DistinctiveCoverageCountsOnlyFeaturesTheRivalDoesNotPredict) {
  const cad::Part& block = PartNamed("small_block");
  const MatcherModel model = PrepareModel(block.name, block.obj_id, block.wireframe);
  const MatcherOptions options;
  const PreparedObservation all = PrepareObservation(options, AllFeatures(block, ObliquePose()));
  const VisibleCoverage self =
      ComputeDistinctiveCoverage(options, all, model, ObliquePose(), model, ObliquePose());
  EXPECT_EQ(self.predicted_visible_mm, 0.0) << self;

  // The rival moved 100 mm away shares nothing: every feature is distinctive, and observed.
  Eigen::Isometry3d away = ObliquePose();
  away.translation().x() += 100.0;
  const VisibleCoverage apart =
      ComputeDistinctiveCoverage(options, all, model, ObliquePose(), model, away);
  EXPECT_NEAR(apart.predicted_visible_mm, model.length_mm, 1e-6) << apart;
  EXPECT_NEAR(apart.Fraction(), 1.0, 1e-9) << apart;

  // Moved 10 mm along one edge: the edges along it overlap but for 10 mm at one end each.
  Eigen::Isometry3d along = ObliquePose();
  along.translation() += ObliquePose().linear() * Eigen::Vector3d(10.0, 0.0, 0.0);
  const VisibleCoverage shifted =
      ComputeDistinctiveCoverage(options, all, model, ObliquePose(), model, along);
  EXPECT_GT(shifted.predicted_visible_mm, 0.0) << shifted;
  EXPECT_LT(shifted.predicted_visible_mm, 0.9 * model.length_mm) << shifted;
}

}  // namespace
}  // namespace palletlab::recog
