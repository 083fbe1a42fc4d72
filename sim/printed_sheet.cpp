#include "sim/printed_sheet.h"

#include "scenes/scene_geometry.h"

namespace palletlab::sim {

bool PrintedPattern::InkAt(const Eigen::Vector3d& point_in_sheet) const {
  if (point_in_sheet.z() < -0.5 * thickness_mm) return false;  // the back or a lower side
  const Eigen::Vector2d p = point_in_sheet.head<2>();
  // A linear scan: a sheet holds tens of disks, and the test is a few flops each.
  for (const scenes::PrintedCircle& c : circles) {
    if ((p - c.centre_mm).squaredNorm() <= c.radius_mm * c.radius_mm) return true;
  }
  return false;
}

std::shared_ptr<const PatternShading> MakePatternShading(
    const PrintedPattern& pattern, const Eigen::Isometry3d& world_from_sheet) {
  return std::make_shared<const PatternShading>(
      PatternShading{pattern, world_from_sheet.inverse(), Bsdf(pattern.ink)});
}

cad::TriangleMesh PrintedSheetMesh(const scenes::PrintedSheet& sheet) {
  cad::TriangleMesh mesh =
      scenes::BoxMesh(Eigen::Vector3d(sheet.size_mm.x(), sheet.size_mm.y(), sheet.thickness_mm));
  for (Eigen::Vector3d& v : mesh.vertices_mm) v.z() -= 0.5 * sheet.thickness_mm;
  return mesh;
}

std::vector<cad::Circle3d> PrintedCirclesInWorld(const scenes::PrintedSheet& sheet) {
  const Eigen::Isometry3d world_from_sheet = scenes::WorldFromSheet(sheet);
  std::vector<cad::Circle3d> circles;
  for (const scenes::PrintedCircle& c : sheet.circles) {
    cad::Circle3d circle;
    circle.centre_mm = world_from_sheet * Eigen::Vector3d(c.centre_mm.x(), c.centre_mm.y(), 0.0);
    circle.normal = world_from_sheet.linear() * Eigen::Vector3d::UnitZ();
    circle.radius_mm = c.radius_mm;
    circles.push_back(circle);
  }
  return circles;
}

std::ostream& operator<<(std::ostream& os, const PrintedPattern& pattern) {
  return os << "PrintedPattern{" << pattern.circles.size()
            << " disks, thickness_mm=" << pattern.thickness_mm << "}";
}

}  // namespace palletlab::sim
