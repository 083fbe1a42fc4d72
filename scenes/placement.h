// Placing a part on the pallet (DESIGN §3.1): a stable resting pose, turned by a yaw about the
// world z axis and moved to (x, y) on the pallet top (z = 0).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace palletlab::scenes {

// world_from_part for a part whose resting pose `rest_from_part` puts its lowest point on z = 0
// with its support below the origin, turned by `yaw_rad` about +z and moved to `xy_mm`.
Eigen::Isometry3d WorldFromPartOnPallet(const Eigen::Isometry3d& rest_from_part,
                                        double yaw_rad,
                                        const Eigen::Vector2d& xy_mm);

// Angle of the rotation `rotation` (radians, in [0, π]), robust near 0 and π.
double RotationAngle(const Eigen::Matrix3d& rotation);

}  // namespace palletlab::scenes
