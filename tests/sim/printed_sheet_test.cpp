// Printed sheets (sim/printed_sheet.h): the analytic ink pattern, the sheet's box, the feature
// truth of its disks, and a render in which the disks come out dark where the pattern puts them.
#include "sim/printed_sheet.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "scenes/pinhole_camera.h"
#include "scenes/scene.h"
#include "sim/renderer.h"
#include "tests/testing/eigen_matchers.h"

namespace palletlab::sim {
namespace {

using testing::IsNear;

scenes::PrintedSheet TwoDisks() {
  scenes::PrintedSheet sheet;
  sheet.size_mm = Eigen::Vector2d(120, 80);
  sheet.xy_mm = Eigen::Vector2d(10, -5);
  sheet.yaw_deg = 30.0;
  sheet.circles = {{Eigen::Vector2d(-30, 0), 15.0}, {Eigen::Vector2d(30, 0), 15.0}};
  return sheet;
}

TEST(PrintedPattern, InkInsideTheDisksOnThePrintedFaceOnly) {
  PrintedPattern pattern;
  pattern.circles = TwoDisks().circles;
  EXPECT_TRUE(pattern.InkAt(Eigen::Vector3d(-30, 0, 0)));
  EXPECT_TRUE(pattern.InkAt(Eigen::Vector3d(30, 14.9, 0)));
  EXPECT_FALSE(pattern.InkAt(Eigen::Vector3d(30, 15.1, 0)));
  EXPECT_FALSE(pattern.InkAt(Eigen::Vector3d(0, 0, 0)));       // between the disks
  EXPECT_FALSE(pattern.InkAt(Eigen::Vector3d(-30, 0, -0.1)));  // the back face
}

TEST(PrintedSheet, MeshAndCirclesInTheWorld) {
  const scenes::PrintedSheet sheet = TwoDisks();
  const cad::TriangleMesh mesh = PrintedSheetMesh(sheet);
  double z_min = 1e9, z_max = -1e9;
  for (const Eigen::Vector3d& v : mesh.vertices_mm) {
    z_min = std::min(z_min, v.z());
    z_max = std::max(z_max, v.z());
  }
  EXPECT_NEAR(z_max, 0.0, 1e-12);
  EXPECT_NEAR(z_min, -sheet.thickness_mm, 1e-12);
  const std::vector<cad::Circle3d> circles = PrintedCirclesInWorld(sheet);
  ASSERT_EQ(circles.size(), 2u);
  // Lying on the pallet: printed face at z = thickness, disk (30, 0) turned by 30° about z.
  EXPECT_THAT(
      circles[1].centre_mm,
      IsNear(Eigen::Vector3d(
                 10 + 30 * std::cos(M_PI / 6), -5 + 30 * std::sin(M_PI / 6), sheet.thickness_mm),
             1e-9));
  EXPECT_THAT(circles[1].normal, IsNear(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_DOUBLE_EQ(circles[1].radius_mm, 15.0);
}

TEST(PrintedSheet, DisksRenderDarkOnBrightPaper) {
  scenes::Scene scene = scenes::DefaultScene();
  scene.printed_sheets = {TwoDisks()};
  scene.render.samples_per_pixel = 4;
  scenes::PinholeCamera camera;  // 96 × 96 px, 650 mm above the sheet, looking straight down
  camera.width_px = 96;
  camera.height_px = 96;
  camera.intrinsics = {500.0, 500.0, 47.5, 47.5};
  camera.world_from_cam.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  camera.world_from_cam.translation() << 10, -5, 650;
  const RenderInput input = BuildRenderInput(scene, {});
  ASSERT_EQ(input.objects.size(), 2u);  // the pallet and the sheet
  EXPECT_TRUE(input.objects[1].pattern);
  const RenderedImage image = RenderImage(input, camera, 0);
  const auto grey_at = [&](const Eigen::Vector3d& world) {
    const std::optional<Eigen::Vector2d> px = scenes::Project(camera, world);
    EXPECT_TRUE(px.has_value());
    const int x = static_cast<int>(std::lround(px->x())),
              y = static_cast<int>(std::lround(px->y()));
    return static_cast<int>(image.pixels[static_cast<size_t>(y) * image.width + x]);
  };
  const std::vector<cad::Circle3d> circles = PrintedCirclesInWorld(scene.printed_sheets[0]);
  const Eigen::Vector3d between = 0.5 * (circles[0].centre_mm + circles[1].centre_mm);
  const int paper = grey_at(between);
  for (const cad::Circle3d& c : circles) {
    const int ink = grey_at(c.centre_mm);
    EXPECT_LT(ink * 4, paper) << "ink " << ink << ", paper " << paper;  // albedo 0.04 vs 0.8
  }
  EXPECT_GT(paper, 60);
  // The pallet (albedo 0.35) beside the sheet is darker than the paper.
  EXPECT_LT(grey_at(Eigen::Vector3d(10, 50, 0)), paper);
}

}  // namespace
}  // namespace palletlab::sim
