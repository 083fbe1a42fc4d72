// The limb truth on a view drawn in closed form (tests/recog/cylinder_view.h): a cylinder lying
// across the view of a camera that looks straight at it, whose silhouette lines lie at
// y = cy ± f·R/√(D² − R²).
#include "recog/limb_truth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "tests/recog/cylinder_view.h"

namespace palletlab::recog {
namespace {

constexpr double kFocalPx = 500.0;
constexpr double kDistanceMm = 400.0;  // of the axis from the camera
constexpr double kRadiusMm = 20.0;
constexpr double kLengthMm = 200.0;
constexpr int kSizePx = 512;

const testing::CylinderScene kScene{kFocalPx, kDistanceMm, kRadiusMm, kLengthMm, false, kSizePx};

scenes::PinholeCamera Camera() { return kScene.Camera(); }
MatcherModel CylinderModel() { return kScene.Model(); }
scenes::ViewTruth View() { return kScene.View(); }

double LimbRowPx(double sign) {
  return 255.5 +
         sign * kFocalPx * kRadiusMm / std::sqrt(kDistanceMm * kDistanceMm - kRadiusMm * kRadiusMm);
}

TEST(ComputeViewLimbs, FindsBothSilhouetteLinesOfAnUnoccludedCylinder) {
  const ViewLimbs limbs = ComputeViewLimbs({}, {CylinderModel()}, Camera(), View());
  ASSERT_EQ(limbs.size(), 1u);
  ASSERT_EQ(limbs[0].size(), 2u);
  const double end_px =
      kFocalPx * (kLengthMm / 2) / (kDistanceMm - kRadiusMm * kRadiusMm / kDistanceMm);
  for (const ProjectedLimb& limb : limbs[0]) {
    SCOPED_TRACE(::testing::Message() << limb);
    ASSERT_EQ(limb.segments_px.size(), 1u);
    const Eigen::Vector4d& s = limb.segments_px[0];
    const double sign = s[1] > 255.5 ? 1.0 : -1.0;
    EXPECT_NEAR(s[1], LimbRowPx(sign), 1e-6);
    EXPECT_NEAR(s[3], LimbRowPx(sign), 1e-6);
    // From end to end, within a sample of the projected ends.
    EXPECT_NEAR(std::min(s[0], s[2]), 255.5 - end_px, 1.5);
    EXPECT_NEAR(std::max(s[0], s[2]), 255.5 + end_px, 1.5);
  }
  EXPECT_NE(limbs[0][0].side, limbs[0][1].side);
  EXPECT_NEAR(limbs[0][0].length_px, 2 * end_px, 1e-6);
  EXPECT_NEAR(limbs[0][0].VisibleFraction(), 1.0, 2.0 / (2 * end_px));  // a sample at each end
}

TEST(ComputeViewLimbs, AnOccluderSplitsTheLimbs) {
  scenes::ViewTruth view = View();
  for (int v = 0; v < kSizePx; ++v) {
    for (int u = 240; u < 280; ++u) view.masks_visib[0].At(u, v) = 0;
  }
  const ViewLimbs limbs = ComputeViewLimbs({}, {CylinderModel()}, Camera(), view);
  ASSERT_EQ(limbs[0].size(), 2u);
  for (const ProjectedLimb& limb : limbs[0]) {
    SCOPED_TRACE(::testing::Message() << limb);
    ASSERT_EQ(limb.segments_px.size(), 2u);
    const double gap_start = std::max(limb.segments_px[0][0], limb.segments_px[0][2]);
    const double gap_end = std::min(limb.segments_px[1][0], limb.segments_px[1][2]);
    EXPECT_NEAR(gap_start, 239.0, 1.0);
    EXPECT_NEAR(gap_end, 280.0, 1.0);
    EXPECT_NEAR(limb.VisibleFraction(), 1.0 - 41.0 / limb.length_px, 3.0 / limb.length_px);
  }
}

TEST(ComputeViewLimbs, AnotherSurfaceOfThePartInFrontHidesTheLimb) {
  // The instance stays visible there, but 5 mm nearer than its mantle: a flange over an axle.
  scenes::ViewTruth view = View();
  for (int v = 0; v < kSizePx; ++v) {
    for (int u = 0; u < 200; ++u) {
      if (view.depth.At(u, v) > 0) view.depth.At(u, v) -= 50;
    }
  }
  const ViewLimbs limbs = ComputeViewLimbs({}, {CylinderModel()}, Camera(), view);
  ASSERT_EQ(limbs[0].size(), 2u);
  for (const ProjectedLimb& limb : limbs[0]) {
    ASSERT_EQ(limb.segments_px.size(), 1u);
    EXPECT_NEAR(std::min(limb.segments_px[0][0], limb.segments_px[0][2]), 200.0, 1.0);
  }
}

TEST(ComputeViewLimbs, NothingFromInsideTheCylinderOrOfAHiddenOne) {
  scenes::ViewTruth inside = View();
  inside.gt[0].cam_t_m2c_mm = Eigen::Vector3d(0, 0, 0.5 * kRadiusMm);
  EXPECT_TRUE(ComputeViewLimbs({}, {CylinderModel()}, Camera(), inside)[0].empty());
  scenes::ViewTruth hidden = View();
  std::fill(hidden.masks_visib[0].pixels.begin(), hidden.masks_visib[0].pixels.end(), 0);
  EXPECT_TRUE(ComputeViewLimbs({}, {CylinderModel()}, Camera(), hidden)[0].empty());
}

TEST(ComputeViewLimbs, BadInputIsRefusedWithItsName) {
  const auto message = [](const LimbTruthOptions& options,
                          const std::vector<MatcherModel>& models,
                          const scenes::PinholeCamera& camera,
                          const scenes::ViewTruth& view) -> std::string {
    try {
      ComputeViewLimbs(options, models, camera, view);
    } catch (const std::invalid_argument& error) {
      return error.what();
    }
    return "no error";
  };
  const scenes::ViewTruth view = View();
  EXPECT_NE(message({}, {}, Camera(), view).find("obj_id 3"), std::string::npos);
  scenes::ViewTruth no_depth = view;
  no_depth.depth = {};
  scenes::ViewTruth empty = no_depth;
  empty.gt.clear();
  empty.masks_visib.clear();
  EXPECT_EQ(message({}, {}, Camera(), empty), "no error");  // no instance, nothing needed
  EXPECT_NE(message({}, {CylinderModel()}, Camera(), no_depth).find("no depth"), std::string::npos);
  scenes::ViewTruth no_masks = view;
  no_masks.masks_visib.clear();
  EXPECT_NE(message({}, {CylinderModel()}, Camera(), no_masks).find("0 visible masks"),
            std::string::npos);
  scenes::PinholeCamera small = Camera();
  small.width_px = 256;
  EXPECT_NE(message({}, {CylinderModel()}, small, view).find("512 x 512 px"), std::string::npos);
  LimbTruthOptions bad;
  bad.inset_px = 0.0;
  EXPECT_NE(message(bad, {CylinderModel()}, Camera(), view).find("inset_px"), std::string::npos);
}

}  // namespace
}  // namespace palletlab::recog
