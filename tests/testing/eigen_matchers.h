// GoogleMock matchers for Eigen types that print both values on failure, with the tolerance
// stated at the call site:
//   EXPECT_THAT(estimate, IsNear(truth, 1e-9));
//   EXPECT_THAT(cam_from_world, IsometryNear(truth, /*max_angle_rad=*/1e-6,
//   /*max_distance_mm=*/1e-6));
#pragma once

#include <gmock/gmock.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <string>

namespace palletlab::testing {

template <typename Derived>
std::string Describe(const Eigen::DenseBase<Derived>& m) {
  std::ostringstream os;
  const Eigen::IOFormat format(Eigen::FullPrecision, 0, ", ", ";\n", "[", "]", "[", "]");
  os << m.format(format);
  return os.str();
}

// Every coefficient within `tolerance` of the expected one (max-abs norm).
MATCHER_P2(IsNear,
           expected,
           tolerance,
           "is within " + ::testing::PrintToString(tolerance) + " of\n" + Describe(expected)) {
  if (arg.rows() != expected.rows() || arg.cols() != expected.cols()) {
    *result_listener << "has size " << arg.rows() << "x" << arg.cols();
    return false;
  }
  const double error = (arg - expected).cwiseAbs().maxCoeff();
  *result_listener << "is\n" << Describe(arg) << "\nlargest difference " << error;
  return error <= tolerance;
}

// Two rigid transforms agree within a rotation angle (radians) and a translation distance.
MATCHER_P3(IsometryNear,
           expected,
           max_angle_rad,
           max_distance,
           "is a rigid transform within " + ::testing::PrintToString(max_angle_rad) + " rad and " +
               ::testing::PrintToString(max_distance) + " of\n" + Describe(expected.matrix())) {
  const Eigen::Matrix3d delta = arg.linear() * expected.linear().transpose();
  const double angle = Eigen::AngleAxisd(delta).angle();
  const double distance = (arg.translation() - expected.translation()).norm();
  *result_listener << "is\n"
                   << Describe(arg.matrix()) << "\nrotation differs by " << angle
                   << " rad, translation by " << distance;
  return angle <= max_angle_rad && distance <= max_distance;
}

}  // namespace palletlab::testing
