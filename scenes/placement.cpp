#include "scenes/placement.h"

#include <algorithm>
#include <cmath>

namespace palletlab::scenes {

Eigen::Isometry3d WorldFromPartOnPallet(const Eigen::Isometry3d& rest_from_part,
                                        double yaw_rad,
                                        const Eigen::Vector2d& xy_mm) {
  Eigen::Isometry3d world_from_rest = Eigen::Isometry3d::Identity();
  world_from_rest.linear() =
      Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  world_from_rest.translation() << xy_mm.x(), xy_mm.y(), 0.0;
  return world_from_rest * rest_from_part;
}

double RotationAngle(const Eigen::Matrix3d& rotation) {
  // atan2 of |axis·sinθ| and cosθ is accurate everywhere, unlike acos((trace − 1)/2) near 0.
  const Eigen::Vector3d sin_axis(rotation(2, 1) - rotation(1, 2),
                                 rotation(0, 2) - rotation(2, 0),
                                 rotation(1, 0) - rotation(0, 1));
  const double cos_angle = std::clamp((rotation.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::atan2(0.5 * sin_axis.norm(), cos_angle);
}

}  // namespace palletlab::scenes
