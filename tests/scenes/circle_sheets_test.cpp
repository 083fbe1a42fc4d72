// The scenes of the printed-circle experiment (scenes/circle_sheets.h): the thesis's radii and
// distances, grids that give about the thesis's counts of circles, and every disk inside both
// images of the experiment's rig.
#include "scenes/circle_sheets.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "scenes/pinhole_camera.h"

namespace palletlab::scenes {
namespace {

TEST(CircleSheetFrames, GridsCountsAndVisibility) {
  const CircleSheetOptions options;
  const std::vector<CircleSheetFrame> frames = CircleSheetFrames(options);
  ASSERT_EQ(frames.size(), 2u + 3u + 4u + 6u + 6u);
  std::vector<int> circles(options.radii_mm.size(), 0);
  for (const CircleSheetFrame& frame : frames) {
    ASSERT_EQ(frame.scene.printed_sheets.size(), 1u);
    const PrintedSheet& sheet = frame.scene.printed_sheets[0];
    ASSERT_EQ(static_cast<int>(sheet.circles.size()), frame.columns * frame.rows);
    circles[frame.radius_index] += static_cast<int>(sheet.circles.size());
    // Adjacent disks are one pitch apart.
    if (frame.columns > 1) {
      EXPECT_NEAR((sheet.circles[1].centre_mm - sheet.circles[0].centre_mm).norm(),
                  options.pitches_mm[frame.radius_index],
                  1e-9);
    }
    const Eigen::Isometry3d world_from_sheet = WorldFromSheet(sheet);
    for (const PrintedCircle& c : sheet.circles) {
      EXPECT_DOUBLE_EQ(c.radius_mm, options.radii_mm[frame.radius_index]);
      // The whole disk (four points of its rim) inside both images.
      for (int k = 0; k < 4; ++k) {
        const double a = k * M_PI / 2;
        const Eigen::Vector3d rim =
            world_from_sheet * Eigen::Vector3d(c.centre_mm.x() + c.radius_mm * std::cos(a),
                                               c.centre_mm.y() + c.radius_mm * std::sin(a),
                                               0.0);
        for (const PinholeCamera* camera : {&frame.scene.rig.left, &frame.scene.rig.right}) {
          const auto px = Project(*camera, rim);
          ASSERT_TRUE(px.has_value());
          EXPECT_TRUE(IsInImage(*camera, *px)) << px->transpose();
        }
      }
    }
  }
  // 24, 15, 12, 6, 6 disks per sheet (thesis Fig. 4-23: 15 of radius 2 cm).
  EXPECT_THAT(circles, ::testing::ElementsAre(48, 45, 48, 36, 36));
}

TEST(CircleSheetOptions, CheckNamesTheField) {
  CircleSheetOptions options;
  options.pitches_mm[0] = 20.0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = CircleSheetOptions{};
  options.placements.pop_back();
  try {
    options.Check();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("placements"));
  }
}

}  // namespace
}  // namespace palletlab::scenes
