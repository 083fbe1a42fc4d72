// Visible pieces of model edges and circles, and the image conic of a circle.
#include "sim/feature_visibility.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "scenes/default_rig.h"
#include "scenes/scene_geometry.h"

namespace palletlab::sim {
namespace {

Eigen::Isometry3d At(const Eigen::Vector3d& t_mm) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = t_mm;
  return pose;
}

// The 12 edges of an axis-aligned box of half sizes (hx, hy, h) with its bottom at z = 0.
cad::WireframeModel BoxWireframe(double hx, double hy, double h) {
  cad::WireframeModel model;
  for (int i = 0; i < 8; ++i) {
    model.vertices_mm.emplace_back(i & 1 ? hx : -hx, i & 2 ? hy : -hy, i & 4 ? h : 0.0);
  }
  for (int i = 0; i < 8; ++i) {
    for (int bit : {1, 2, 4}) {
      if (!(i & bit)) model.edges.push_back({i, i | bit, false});
    }
  }
  return model;
}

struct BoxScene {
  EmbreeScene scene;
  BoxScene() {
    scene.AddInstance(scene.AddMesh(scenes::BoxMesh({1000, 1000, 20})), At({0, 0, -10}));
    scene.AddInstance(scene.AddMesh(scenes::BoxMesh({40, 40, 30})), At({0, 0, 15}));
    scene.Commit();
  }
};

double SegmentLength(const scenes::ProjectedEdge& edge) {
  double length = 0;
  for (const Eigen::Vector4d& s : edge.segments_px) length += std::hypot(s[2] - s[0], s[3] - s[1]);
  return length;
}

TEST(FeatureVisibility, BoxFromAboveShowsItsTopEdgesAndHidesItsBackBottomEdge) {
  const BoxScene box;
  const cad::WireframeModel model = BoxWireframe(20, 20, 30);
  const scenes::PinholeCamera camera = scenes::DefaultRig().left;
  const scenes::InstanceFeatures features =
      ProjectInstanceFeatures(box.scene, model, Eigen::Isometry3d::Identity(), camera);
  ASSERT_EQ(features.lines.size(), 12u);
  for (const scenes::ProjectedEdge& edge : features.lines) {
    const cad::WireframeEdge& e = model.edges[edge.model_edge];
    const Eigen::Vector3d a = model.vertices_mm[e.start], b = model.vertices_mm[e.end];
    const double full = (*scenes::Project(camera, b) - *scenes::Project(camera, a)).norm();
    if (a.z() == 30 && b.z() == 30) {
      // A top edge: one segment covering it to a sample step.
      ASSERT_EQ(edge.segments_px.size(), 1u) << a.transpose() << " - " << b.transpose();
      EXPECT_NEAR(SegmentLength(edge), full, 1.0);
    } else if (a.z() == 0 && b.z() == 0 && a.y() == 20 && b.y() == 20) {
      EXPECT_TRUE(edge.segments_px.empty()) << "back bottom edge seen";
    } else if (a.z() == 0 && b.z() == 0 && a.y() == -20 && b.y() == -20) {
      // The front bottom edge stands on the pallet, facing the cameras.
      EXPECT_NEAR(SegmentLength(edge), full, 1.0);
    } else if (a.x() == 20 && a.y() == 20 && b.x() == 20 && b.y() == 20) {
      // The vertical back edge on the side away from the left camera (x = +20) is hidden.
      EXPECT_TRUE(edge.segments_px.empty());
    }
  }
}

TEST(FeatureVisibility, ConicHoldsTheProjectedCirclePoints) {
  std::mt19937 random(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::Matrix3d k;
  k << 1200, 0, 255.5, 0, 1210, 250.5, 0, 0, 1;
  for (int trial = 0; trial < 20; ++trial) {
    cad::Circle3d circle;
    circle.centre_mm =
        Eigen::Vector3d(100 * unit(random), 100 * unit(random), 700 + 50 * unit(random));
    circle.normal = Eigen::Vector3d(unit(random), unit(random), unit(random)).normalized();
    circle.radius_mm = 10 + 20 * std::abs(unit(random));
    const Eigen::Matrix<double, 6, 1> q = CircleConic(k, circle);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    for (int i = 0; i < 16; ++i) {
      const Eigen::Vector3d image = k * CirclePoint(circle, 2 * std::numbers::pi * i / 16);
      const double x = image.x() / image.z(), y = image.y() / image.z();
      const Eigen::Matrix<double, 6, 1> terms =
          (Eigen::Matrix<double, 6, 1>() << x * x, x * y, y * y, x, y, 1).finished();
      const double residual = q.dot(terms);
      const double scale = q.cwiseAbs().dot(terms.cwiseAbs());
      EXPECT_LT(std::abs(residual), 1e-9 * scale) << "trial " << trial << " point " << i;
    }
  }
}

TEST(FeatureVisibility, CircleHalfUnderASlabShowsHalfItsArc) {
  EmbreeScene scene;
  scene.AddInstance(scene.AddMesh(scenes::BoxMesh({1000, 1000, 20})), At({0, 0, -10}));
  // A slab over x > 0.
  scene.AddInstance(scene.AddMesh(scenes::BoxMesh({100, 200, 5})), At({50, 0, 2.5}));
  scene.Commit();
  cad::WireframeModel model;
  model.circles.push_back({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 30.0});
  const scenes::PinholeCamera camera = scenes::DefaultRig().left;
  const scenes::InstanceFeatures features =
      ProjectInstanceFeatures(scene, model, Eigen::Isometry3d::Identity(), camera);
  ASSERT_EQ(features.circles.size(), 1u);
  const scenes::ProjectedCircle& circle = features.circles[0];
  double visible = 0;
  for (const Eigen::Vector2d& arc : circle.visible_arcs_rad) {
    EXPECT_LT(arc[0], arc[1]);
    visible += arc[1] - arc[0];
    EXPECT_LT(CirclePoint(model.circles[0], 0.5 * (arc[0] + arc[1])).x(), 0.0);
  }
  // Half the circle, to a few sample steps (a step is under 0.5 px on a circle of ~100 px
  // radius, ~0.005 rad).
  EXPECT_NEAR(visible, std::numbers::pi, 0.03);

  // Without the slab the whole circle: [0, 2π].
  EmbreeScene open;
  open.AddInstance(open.AddMesh(scenes::BoxMesh({1000, 1000, 20})), At({0, 0, -10}));
  open.Commit();
  const scenes::InstanceFeatures all =
      ProjectInstanceFeatures(open, model, Eigen::Isometry3d::Identity(), camera);
  ASSERT_EQ(all.circles[0].visible_arcs_rad.size(), 1u);
  EXPECT_DOUBLE_EQ(all.circles[0].visible_arcs_rad[0][0], 0.0);
  EXPECT_DOUBLE_EQ(all.circles[0].visible_arcs_rad[0][1], 2 * std::numbers::pi);
}

TEST(FeatureVisibility, ArcsThroughZeroAreMergedAcrossTwoPi) {
  EmbreeScene scene;
  scene.AddInstance(scene.AddMesh(scenes::BoxMesh({1000, 1000, 20})), At({0, 0, -10}));
  cad::WireframeModel model;
  model.circles.push_back({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 30.0});
  // Hide the side of the circle opposite θ = 0 under a slab.
  const Eigen::Vector3d zero_direction = CirclePoint(model.circles[0], 0.0).normalized();
  Eigen::Isometry3d slab = At(-50 * zero_direction + Eigen::Vector3d(0, 0, 2.5));
  slab.linear() = Eigen::AngleAxisd(std::atan2(zero_direction.y(), zero_direction.x()),
                                    Eigen::Vector3d::UnitZ())
                      .toRotationMatrix();
  scene.AddInstance(scene.AddMesh(scenes::BoxMesh({100, 200, 5})), slab);
  scene.Commit();
  const scenes::InstanceFeatures features = ProjectInstanceFeatures(
      scene, model, Eigen::Isometry3d::Identity(), scenes::DefaultRig().left);
  ASSERT_EQ(features.circles[0].visible_arcs_rad.size(), 1u);
  const Eigen::Vector2d arc = features.circles[0].visible_arcs_rad[0];
  EXPECT_GT(arc[1], 2 * std::numbers::pi);  // runs through θ = 0
  EXPECT_NEAR(arc[1] - arc[0], std::numbers::pi, 0.03);
}

}  // namespace
}  // namespace palletlab::sim
