// Pose errors against hand-computed values: zero for the truth and for the truth composed with
// every symmetry of every catalogue part, the expected numbers for a shifted or turned pose.
#include "sim/pose_errors.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "cad/part_catalogue.h"

namespace palletlab::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d SomePose() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(12, -30, 640);
  return pose;
}

// A unit cube's corners scaled to a 20 × 10 × 6 mm box centred on the origin, no symmetry.
PoseErrorModel BoxModel() {
  cad::TriangleMesh mesh;
  for (int i = 0; i < 8; ++i)
    mesh.vertices_mm.emplace_back(i & 1 ? 10 : -10, i & 2 ? 5 : -5, i & 4 ? 3 : -3);
  return MakePoseErrorModel({}, mesh, cad::Diameter(mesh), {});
}

const Eigen::Matrix3d kK =
    (Eigen::Matrix3d() << 1200, 0, 255.5, 0, 1200, 255.5, 0, 0, 1).finished();

TEST(PoseErrors, TruthAndTruthComposedWithEverySymmetryOfEveryPartHaveZeroError) {
  for (const cad::Part& part : cad::BuildCatalogue({})) {
    const PoseErrorModel model =
        MakePoseErrorModel({}, part.mesh, cad::Diameter(part.mesh), part.wireframe.symmetries);
    const Eigen::Isometry3d cam_from_gt = SomePose();
    std::vector<Eigen::Isometry3d> symmetric = part.wireframe.symmetries.discrete;
    for (const cad::ContinuousSymmetry& axis : part.wireframe.symmetries.continuous) {
      // An angle off the sampling grid: MSSD then sees the sampling, bounded by the step.
      Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
      turn.linear() = Eigen::AngleAxisd(1.2345, axis.axis).toRotationMatrix();
      turn.translation() = axis.offset_mm - turn.linear() * axis.offset_mm;
      symmetric.push_back(turn);
    }
    for (const Eigen::Isometry3d& symmetry : symmetric) {
      const Eigen::Isometry3d cam_from_est = cam_from_gt * symmetry;
      const RotationTranslationError rt = SymmetricPoseError(model, cam_from_est, cam_from_gt);
      EXPECT_NEAR(rt.rotation_deg, 0.0, 1e-4) << part.name;
      EXPECT_NEAR(rt.translation_mm, 0.0, 1e-6) << part.name;
      // Sampling at 1°: a point at radius r is at most r · 0.5° · π/180 from a sample.
      const double sampling_mm = model.diameter_mm * 0.5 * kPi / 180.0;
      EXPECT_NEAR(MssdError(model, cam_from_est, cam_from_gt), 0.0, sampling_mm) << part.name;
      EXPECT_NEAR(MspdError(model, kK, cam_from_est, cam_from_gt), 0.0, sampling_mm * 2.0)
          << part.name;
    }
    EXPECT_NEAR(AddError(model, cam_from_gt, cam_from_gt), 0.0, 1e-9) << part.name;
    EXPECT_NEAR(AddSError(model, cam_from_gt, cam_from_gt), 0.0, 1e-9) << part.name;
  }
}

TEST(PoseErrors, ShiftedPoseGivesTheShiftEverywhere) {
  const PoseErrorModel model = BoxModel();
  const Eigen::Isometry3d cam_from_gt = SomePose();
  Eigen::Isometry3d cam_from_est = cam_from_gt;
  cam_from_est.translation() += Eigen::Vector3d(3, 4, 0);  // 5 mm across the optical axis
  const RotationTranslationError rt = SymmetricPoseError(model, cam_from_est, cam_from_gt);
  EXPECT_NEAR(rt.translation_mm, 5.0, 1e-9);
  EXPECT_NEAR(rt.rotation_deg, 0.0, 1e-6);
  EXPECT_NEAR(AddError(model, cam_from_est, cam_from_gt), 5.0, 1e-9);
  EXPECT_NEAR(MssdError(model, cam_from_est, cam_from_gt), 5.0, 1e-9);
  // 5 mm at about 640 mm depth and f = 1200 px: about 9.4 px (perspective changes it slightly).
  EXPECT_NEAR(MspdError(model, kK, cam_from_est, cam_from_gt), 5.0 * 1200.0 / 640.0, 0.3);
}

TEST(PoseErrors, TurnedPoseGivesTheAngleAndTheFarthestCornerDistance) {
  const PoseErrorModel model = BoxModel();
  const Eigen::Isometry3d cam_from_gt = SomePose();
  Eigen::Isometry3d part_turn = Eigen::Isometry3d::Identity();
  part_turn.linear() =
      Eigen::AngleAxisd(10.0 * kPi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Isometry3d cam_from_est = cam_from_gt * part_turn;
  const RotationTranslationError rt = SymmetricPoseError(model, cam_from_est, cam_from_gt);
  EXPECT_NEAR(rt.rotation_deg, 10.0, 1e-9);
  EXPECT_NEAR(rt.translation_mm, 0.0, 1e-9);
  // Every corner lies at radius √(10² + 5²) from the z axis: chord 2 r sin(5°).
  const double chord = 2.0 * std::sqrt(125.0) * std::sin(5.0 * kPi / 180.0);
  EXPECT_NEAR(MssdError(model, cam_from_est, cam_from_gt), chord, 1e-9);
  EXPECT_NEAR(AddError(model, cam_from_est, cam_from_gt), chord, 1e-9);
}

TEST(PoseErrors, ContinuousSymmetryIsSolvedExactlyForRotationError) {
  cad::TriangleMesh mesh;
  for (int i = 0; i < 36; ++i) {
    const double a = i * 10.0 * kPi / 180.0;
    mesh.vertices_mm.emplace_back(8 * std::cos(a), 8 * std::sin(a), 0.0);
    mesh.vertices_mm.emplace_back(8 * std::cos(a), 8 * std::sin(a), 40.0);
  }
  cad::SymmetryGroup symmetries;
  symmetries.continuous.push_back({Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero()});
  const PoseErrorModel model = MakePoseErrorModel({}, mesh, cad::Diameter(mesh), symmetries);
  const Eigen::Isometry3d cam_from_gt = SomePose();
  // A spin of 37° about the axis (no error) followed by a tilt of 3° about x.
  Eigen::Isometry3d error = Eigen::Isometry3d::Identity();
  error.linear() = (Eigen::AngleAxisd(3.0 * kPi / 180.0, Eigen::Vector3d::UnitX()) *
                    Eigen::AngleAxisd(37.0 * kPi / 180.0, Eigen::Vector3d::UnitZ()))
                       .toRotationMatrix();
  const RotationTranslationError rt = SymmetricPoseError(model, cam_from_gt * error, cam_from_gt);
  EXPECT_NEAR(rt.rotation_deg, 3.0, 1e-9);
}

TEST(PoseErrors, BadOptionsAndModelsThrow) {
  const cad::TriangleMesh one_point{{Eigen::Vector3d::Zero()}, {}};
  EXPECT_THROW(MakePoseErrorModel({.continuous_step_deg = 0.0}, one_point, 1.0, {}),
               std::invalid_argument);
  EXPECT_THROW(MakePoseErrorModel({}, cad::TriangleMesh{}, 1.0, {}), std::invalid_argument);
  EXPECT_THROW(MakePoseErrorModel({}, one_point, 0.0, {}), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::sim
