#include "recog/truth_observation.h"

#include <gtest/gtest.h>

#include <map>
#include <numbers>
#include <string>

#include "tests/recog/cylinder_view.h"

namespace palletlab::recog {
namespace {

TEST(VisibleEdgeFraction, IsTheVisiblePixelLengthOverTheProjectedLength) {
  cad::WireframeModel model;
  model.vertices_mm = {{-50, 0, 0}, {50, 0, 0}};
  model.edges = {{0, 1, false}};
  Eigen::Isometry3d cam_from_part = Eigen::Isometry3d::Identity();
  cam_from_part.translation() = Eigen::Vector3d(0, 0, 500);
  Eigen::Matrix3d k;
  k << 1000, 0, 256, 0, 1000, 256, 0, 0, 1;
  // The edge spans x = 156..356 px (200 px); 60 + 40 px of it are visible.
  scenes::InstanceFeatures features;
  features.lines.push_back(
      {0, {Eigen::Vector4d(156, 256, 216, 256), Eigen::Vector4d(316, 256, 356, 256)}});
  EXPECT_NEAR(VisibleEdgeFraction(features, 0, model, cam_from_part, k), 0.5, 1e-12);
  EXPECT_EQ(VisibleEdgeFraction(scenes::InstanceFeatures{}, 0, model, cam_from_part, k), 0.0);
}

TEST(VisibleCircleFraction, SumsTheVisibleArcs) {
  scenes::InstanceFeatures features;
  scenes::ProjectedCircle circle;
  circle.model_circle = 2;
  circle.visible_arcs_rad = {Eigen::Vector2d(0.0, std::numbers::pi / 2),
                             Eigen::Vector2d(std::numbers::pi, 2 * std::numbers::pi)};
  features.circles.push_back(circle);
  EXPECT_NEAR(VisibleCircleFraction(features, 2), 0.75, 1e-12);
  EXPECT_EQ(VisibleCircleFraction(features, 0), 0.0);
}

// A stereo frame of a cylinder standing across the baseline (axis along y, cameras 100 mm apart
// along x), with no model edge or circle visible: only its silhouette lines can be observed.
struct CylinderFrame {
  testing::CylinderScene scene{.axis_along_y = true};
  static constexpr double kBaselineMm = 100.0;
  scenes::FrameTruth frame;
  TruthSilhouettes silhouettes;
  cad::Part part;
  std::map<int, const cad::Part*> parts;

  CylinderFrame() {
    frame.left = scene.View(0.0);
    frame.right = scene.View(kBaselineMm);
    frame.left.features.resize(1);
    frame.right.features.resize(1);
    silhouettes.models = {scene.Model()};
    silhouettes.rig.left = silhouettes.rig.right = scene.Camera();
    silhouettes.rig.right.world_from_cam.translation() = Eigen::Vector3d(kBaselineMm, 0, 0);
    part.name = "cylinder";
    part.obj_id = scene.obj_id;
    parts[part.obj_id] = &part;
  }
};

// The distance from the cylinder's axis (left camera frame) to the plane through `centre` and
// the observed line a → b.
double AxisDistanceToPlane(const CylinderFrame& c,
                           const Eigen::Vector3d& centre,
                           const Eigen::Vector3d& a,
                           const Eigen::Vector3d& b) {
  const Eigen::Vector3d normal = (a - centre).cross(b - centre).normalized();
  return std::abs(normal.dot(Eigen::Vector3d(0, 0, c.scene.distance_mm) - centre));
}

TEST(TruthObservation, SilhouettesAreTheTangentPlanesOfBothCameras) {
  const CylinderFrame c;
  EXPECT_TRUE(TruthObservation({}, c.frame, c.parts).edges.empty());  // without silhouettes
  const ObservedWireframe observed = TruthObservation({}, c.frame, c.parts, &c.silhouettes);
  ASSERT_EQ(observed.edges.size(), 2u);
  for (const ObservedEdge& edge : observed.edges) {
    const Eigen::Vector3d a = observed.vertices_mm[edge.start];
    const Eigen::Vector3d b = observed.vertices_mm[edge.end];
    SCOPED_TRACE(::testing::Message() << a.transpose() << " -> " << b.transpose());
    // Along the axis, over the cylinder's length, and just outside the mantle.
    EXPECT_NEAR((b - a).normalized().cwiseAbs().y(), 1.0, 1e-12);
    EXPECT_NEAR((b - a).norm(), c.scene.length_mm, 1e-9);
    const double from_axis = std::hypot(a.x(), a.z() - c.scene.distance_mm);
    EXPECT_GT(from_axis, c.scene.radius_mm);
    EXPECT_LT(from_axis, c.scene.radius_mm + 1.0);
    // Tangent to the mantle as seen from each camera centre.
    EXPECT_NEAR(AxisDistanceToPlane(c, Eigen::Vector3d::Zero(), a, b), c.scene.radius_mm, 1e-9);
    EXPECT_NEAR(AxisDistanceToPlane(c, Eigen::Vector3d(CylinderFrame::kBaselineMm, 0, 0), a, b),
                c.scene.radius_mm,
                1e-9);
  }
  // One limb on each side of the axis.
  EXPECT_LT(observed.vertices_mm[observed.edges[0].start].x() *
                observed.vertices_mm[observed.edges[1].start].x(),
            0.0);
}

TEST(TruthObservation, ASilhouetteMustBeVisibleEnoughInBothViews) {
  CylinderFrame c;
  // The right view loses the top 60 % of the cylinder's image.
  for (int v = 0; v < 256 + 30; ++v) {
    for (int u = 0; u < c.scene.size_px; ++u) c.frame.right.masks_visib[0].At(u, v) = 0;
  }
  EXPECT_TRUE(TruthObservation({}, c.frame, c.parts, &c.silhouettes).edges.empty());
  TruthObservationOptions lenient;
  lenient.min_visible_fraction = 0.3;
  EXPECT_EQ(TruthObservation(lenient, c.frame, c.parts, &c.silhouettes).edges.size(), 2u);
  c.frame.left.depth = {};
  try {
    TruthObservation({}, c.frame, c.parts, &c.silhouettes);
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("no depth"), std::string::npos) << error.what();
  }
}

TEST(TruthObservationOptions, CheckNamesTheBadField) {
  try {
    TruthObservationOptions{.noise_mm = -1.0}.Check();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("TruthObservationOptions.noise_mm"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace palletlab::recog
