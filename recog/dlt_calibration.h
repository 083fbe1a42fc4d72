// Camera calibration from known 3-D points and their image positions (thesis §4.6; DESIGN §4.3
// step 5): the camera matrix P (3×4, world mm → homogeneous pixels; the thesis's C, §4.4.3) by the
// direct linear transform with Hartley's normalisation, optionally refined by minimising the
// reprojection error (Levenberg–Marquardt); reprojection distances (Table 4-4); linear
// triangulation with two calibrated matrices (Table 4-5); and the decomposition of P into K, R, t.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ostream>
#include <vector>

#include "scenes/pinhole_camera.h"

namespace palletlab::recog {

using ProjectionMatrix = Eigen::Matrix<double, 3, 4>;

struct DltOptions {
  // The points are degenerate (no unique P) when the smallest singular value of the centred,
  // normalised 3-D points is below this (coplanar or collinear points), or when the design
  // matrix's second-smallest singular value is below it relative to its largest.
  double degeneracy_tolerance = 1e-9;
  void Check() const;  // throws std::invalid_argument for a tolerance <= 0
};

struct RefineOptions {
  int max_iterations = 20;       // Levenberg–Marquardt steps
  double initial_lambda = 1e-3;  // damping, relative to the mean diagonal of JᵀJ
  // Stop when a step lowers the sum of squared reprojection errors by less than this fraction.
  double relative_tolerance = 1e-12;
  void Check() const;  // throws std::invalid_argument naming the field
};

struct CameraCalibrationResult {
  ProjectionMatrix P = ProjectionMatrix::Zero();  // scaled to unit Frobenius norm, P(2,:)·X > 0
  double mean_reprojection_px = 0.0;  // mean distance between the pixels and the projections
  double rms_reprojection_px = 0.0;
  int iterations = 0;  // refinement steps taken (0 for plain DLT)
};

// The DLT: P minimising the algebraic error |A p| with |p| = 1 after normalising the pixels
// (centroid 0, mean distance √2) and the points (centroid 0, mean distance √3), Hartley &
// Zisserman Alg. 7.1; SVD by Eigen. The pixels must be undistorted (the DLT models a pinhole).
// Throws std::invalid_argument for fewer than 6 correspondences, sizes that disagree, non-finite
// input, or degenerate points (coplanar, collinear; see DltOptions).
CameraCalibrationResult CalibrateDlt(const std::vector<Eigen::Vector3d>& points_in_world,
                                     const std::vector<Eigen::Vector2d>& pixels,
                                     const DltOptions& options = {});

// Refines P by Levenberg–Marquardt on the reprojection error (the geometric error, H&Z §7.2),
// starting at `initial`. Hand-written: 12 parameters and analytic derivatives; cv::solvePnP
// would instead fix K. Throws like CalibrateDlt for bad input.
CameraCalibrationResult RefineCalibration(const ProjectionMatrix& initial,
                                          const std::vector<Eigen::Vector3d>& points_in_world,
                                          const std::vector<Eigen::Vector2d>& pixels,
                                          const RefineOptions& options = {});

// The projection of a world point (mm) by P, pixels; NaN for a point on P's principal plane.
Eigen::Vector2d ProjectWithMatrix(const ProjectionMatrix& P, const Eigen::Vector3d& point_in_world);

// Distances (px) between each pixel and the projection of its point.
std::vector<double> ReprojectionDistances(const ProjectionMatrix& P,
                                          const std::vector<Eigen::Vector3d>& points_in_world,
                                          const std::vector<Eigen::Vector2d>& pixels);

// The linear (DLT) triangulation of one correspondence of undistorted pixels, as
// cv::triangulatePoints computes it: the null vector of the 4×4 system by SVD. Throws
// std::invalid_argument when the point comes out at infinity.
Eigen::Vector3d TriangulateLinear(const ProjectionMatrix& P_left,
                                  const ProjectionMatrix& P_right,
                                  const Eigen::Vector2d& left_pixel,
                                  const Eigen::Vector2d& right_pixel);

// Scale-free distance between camera matrices: min over s of |s·A − B| / |B| (Frobenius), with
// s chosen by least squares; 0 when A and B are equal up to scale.
double ProjectionMatrixDistance(const ProjectionMatrix& A, const ProjectionMatrix& B);

struct DecomposedCamera {
  scenes::Intrinsics intrinsics;  // fx, fy, cx, cy of K
  double skew = 0.0;              // K(0, 1), which scenes::Intrinsics cannot hold
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
};

// P = K [R | t] with K upper triangular, positive diagonal, and R a rotation, by the RQ
// decomposition of P's left 3×3 block (cv::RQDecomp3x3). Throws std::invalid_argument when that
// block is singular.
DecomposedCamera DecomposeProjectionMatrix(const ProjectionMatrix& P);

std::ostream& operator<<(std::ostream& os, const CameraCalibrationResult& result);
std::ostream& operator<<(std::ostream& os, const DecomposedCamera& camera);

}  // namespace palletlab::recog
