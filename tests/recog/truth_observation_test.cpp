#include "recog/truth_observation.h"

#include <gtest/gtest.h>

#include <numbers>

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
