// The silhouette (limb) lines of recog/matcher_model.h against what line stereo reconstructs from
// a cylinder's outline: the intersection of the left and the right camera's tangent planes (each
// through its own camera centre, tangent to the cylinder on the same side).
#include "recog/matcher_model.h"

#include <gtest/gtest.h>

#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "cad/part_catalogue.h"
#include "cad/triangle_mesh.h"
#include "tests/recog/stereo_test_scene.h"

namespace palletlab::recog {
namespace {

const cad::Part& PartNamed(const std::string& name) {
  static const std::vector<cad::Part> parts = cad::BuildCatalogue({});
  for (const cad::Part& part : parts) {
    if (part.name == name) return part;
  }
  throw std::runtime_error("no part " + name);
}

// The line where the tangent planes to `cylinder` through `first` and `second` (part frame) on
// side `side` (of LimbLines: −1 first, +1 second) cross: a point of it in the plane of the
// cylinder's start circle.
Eigen::Vector3d TangentPlanesCrossing(const ModelCylinder& cylinder,
                                      const Eigen::Vector3d& first,
                                      const Eigen::Vector3d& second,
                                      double side) {
  const auto tangent_normal = [&](const Eigen::Vector3d& camera) {
    const Eigen::Vector3d offset = camera - cylinder.start_mm;
    const Eigen::Vector3d across = offset - offset.dot(cylinder.axis) * cylinder.axis;
    const Eigen::Vector3d d = across.normalized();
    const double cosine = cylinder.radius_mm / across.norm();
    return (cosine * d + side * std::sqrt(1.0 - cosine * cosine) * cylinder.axis.cross(d)).eval();
  };
  Eigen::Matrix3d planes;
  planes.row(0) = tangent_normal(first);
  planes.row(1) = tangent_normal(second);
  planes.row(2) = cylinder.axis;
  return cylinder.start_mm + planes.colPivHouseholderQr().solve(
                                 Eigen::Vector3d(cylinder.radius_mm, cylinder.radius_mm, 0.0));
}

double DistanceToLine(const ModelLine& line, const Eigen::Vector3d& point) {
  const Eigen::Vector3d v = (line.end_mm - line.start_mm).normalized();
  const Eigen::Vector3d offset = point - line.start_mm;
  return (offset - offset.dot(v) * v).norm();
}

// The long shaft (Ø12) and the sleeve (Ø40) lying on the pallet 650 mm below the default rig
// (baseline 120 mm, along world x), the axis across the baseline and 33° and 61° off it: the limb
// lines seen from the middle of the baseline lie about R (1 / cos(Δθ / 2) − 1) off the stereo
// crossing, Δθ ≈ 0.18 the angle between the two tangent planes: under 0.15 mm (measured 0.12 mm
// for the sleeve across the baseline), far inside the matcher's scale r (4 mm); seen from the
// left camera alone they are further off. So the matcher needs no right camera centre to predict
// silhouette lines. (With the axis along the baseline the two planes coincide: no crossing.)
TEST(LimbLines, FromTheBaselineMiddleTheyLieOnTheStereoCrossingOfTheTangentPlanes) {
  const StereoCameras cameras = testing::DefaultCameras();
  const Eigen::Vector3d right_centre = cameras.rig.right.world_from_cam.translation();
  const Eigen::Isometry3d left_from_world = testing::LeftFromWorld();
  for (const std::string name : {"long_shaft", "sleeve"}) {
    const cad::Part& part = PartNamed(name);
    const MatcherModel model = PrepareModel(part.name, part.obj_id, part.wireframe, part.mesh);
    ASSERT_EQ(model.cylinders.size(), 1u) << name;
    const ModelCylinder& cylinder = model.cylinders.front();
    for (const double yaw : {0.5 * std::numbers::pi, 1.0, 0.5}) {
      // Axis horizontal (part z → world x, turned by `yaw` about world z), lying on the pallet.
      Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
      world_from_part.linear() =
          (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitY()))
              .toRotationMatrix();
      world_from_part.translation() =
          Eigen::Vector3d(0, 0, cylinder.radius_mm) -
          world_from_part.linear() * (cylinder.start_mm + 0.5 * cylinder.length_mm * cylinder.axis);
      const Eigen::Isometry3d part_from_cam = (left_from_world * world_from_part).inverse();
      const Eigen::Vector3d left_in_part = part_from_cam.translation();
      const Eigen::Vector3d right_in_part = part_from_cam * right_centre;
      const std::vector<ModelLine> middle = LimbLines(model, part_from_cam * (0.5 * right_centre));
      const std::vector<ModelLine> left_only = LimbLines(model, left_in_part);
      ASSERT_EQ(middle.size(), 2u);
      ASSERT_EQ(left_only.size(), 2u);
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector3d crossing =
            TangentPlanesCrossing(cylinder, left_in_part, right_in_part, k == 0 ? -1.0 : 1.0);
        EXPECT_LT(DistanceToLine(middle[k], crossing), 0.15) << name << " yaw " << yaw;
        EXPECT_GT(DistanceToLine(left_only[k], crossing), DistanceToLine(middle[k], crossing))
            << name << " yaw " << yaw;
      }
    }
  }
}

// Back-face culling in the visibility tests needs every shell wound outwards: a second, smaller
// shell turned inside out leaves the whole mesh closed with a positive volume, yet must switch
// the culling off (its faces turned away from a camera are the ones that hide).
TEST(PrepareModel, MeshIsClosedOutwardOnlyWhenEveryShellIs) {
  const cad::Part& part = PartNamed("small_block");
  const auto with_second_shell = [&part](bool inside_out) {
    cad::TriangleMesh mesh = part.mesh;
    const int offset = static_cast<int>(mesh.vertices_mm.size());
    for (const Eigen::Vector3d& v : part.mesh.vertices_mm) {
      mesh.vertices_mm.push_back(0.5 * v + Eigen::Vector3d(200.0, 0.0, 0.0));
    }
    for (const Eigen::Vector3i& t : part.mesh.triangles) {
      const Eigen::Vector3i shifted = t.array() + offset;
      mesh.triangles.push_back(inside_out ? Eigen::Vector3i(shifted[0], shifted[2], shifted[1])
                                          : shifted);
    }
    return PrepareModel(part.name, part.obj_id, part.wireframe, mesh);
  };
  EXPECT_TRUE(PrepareModel(part.name, part.obj_id, part.wireframe, part.mesh).mesh_closed_outward);
  EXPECT_TRUE(with_second_shell(false).mesh_closed_outward);
  const MatcherModel inverted = with_second_shell(true);
  EXPECT_GT(cad::Volume(inverted.mesh), 0.0);  // the whole mesh's volume cannot tell
  EXPECT_FALSE(inverted.mesh_closed_outward);
}

}  // namespace
}  // namespace palletlab::recog
