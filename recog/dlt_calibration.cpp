#include "recog/dlt_calibration.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

namespace palletlab::recog {
namespace {

using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;

void CheckCorrespondences(const std::vector<Eigen::Vector3d>& points,
                          const std::vector<Eigen::Vector2d>& pixels,
                          const std::string& who) {
  if (points.size() != pixels.size()) {
    throw std::invalid_argument(who + ": " + std::to_string(points.size()) + " points but " +
                                std::to_string(pixels.size()) + " pixels");
  }
  if (points.size() < 6) {
    throw std::invalid_argument(who + ": a camera matrix needs at least 6 correspondences, got " +
                                std::to_string(points.size()));
  }
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite() || !pixels[i].allFinite())
      throw std::invalid_argument(who + ": correspondence " + std::to_string(i) + " is not finite");
  }
}

// Hartley's normalisation: the similarity that moves the centroid to 0 and makes the mean
// distance from it sqrt(dim). Returns the (dim+1)×(dim+1) homogeneous matrix.
template <int Dim>
Eigen::Matrix<double, Dim + 1, Dim + 1> Normalisation(
    const std::vector<Eigen::Matrix<double, Dim, 1>>& points) {
  Eigen::Matrix<double, Dim, 1> centroid = Eigen::Matrix<double, Dim, 1>::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  double mean_distance = 0.0;
  for (const auto& p : points) mean_distance += (p - centroid).norm();
  mean_distance /= static_cast<double>(points.size());
  if (!(mean_distance > 0)) mean_distance = 1.0;  // all points equal: caught as degenerate later
  const double scale = std::sqrt(static_cast<double>(Dim)) / mean_distance;
  Eigen::Matrix<double, Dim + 1, Dim + 1> T = Eigen::Matrix<double, Dim + 1, Dim + 1>::Identity();
  T.template topLeftCorner<Dim, Dim>() *= scale;
  T.template topRightCorner<Dim, 1>() = -scale * centroid;
  return T;
}

ProjectionMatrix Normalised(const ProjectionMatrix& P) {
  ProjectionMatrix Q = P / P.norm();
  // Sign: points in front of the camera have a positive third coordinate when the left 3×3
  // block has a positive determinant (H&Z §6.2.3).
  if (Q.leftCols<3>().determinant() < 0) Q = -Q;
  return Q;
}

Vector12d Flatten(const ProjectionMatrix& P) {
  Vector12d p;
  for (Eigen::Index r = 0; r < 3; ++r) p.segment<4>(4 * r) = P.row(r).transpose();
  return p;
}

ProjectionMatrix Unflatten(const Vector12d& p) {
  ProjectionMatrix P;
  for (Eigen::Index r = 0; r < 3; ++r) P.row(r) = p.segment<4>(4 * r).transpose();
  return P;
}

void FillErrors(CameraCalibrationResult& result,
                const std::vector<Eigen::Vector3d>& points,
                const std::vector<Eigen::Vector2d>& pixels) {
  const std::vector<double> d = ReprojectionDistances(result.P, points, pixels);
  double sum = 0.0, sum2 = 0.0;
  for (double x : d) {
    sum += x;
    sum2 += x * x;
  }
  result.mean_reprojection_px = sum / static_cast<double>(d.size());
  result.rms_reprojection_px = std::sqrt(sum2 / static_cast<double>(d.size()));
}

}  // namespace

void DltOptions::Check() const {
  if (!(degeneracy_tolerance > 0))
    throw std::invalid_argument("DltOptions.degeneracy_tolerance must be > 0");
}

void RefineOptions::Check() const {
  if (max_iterations < 0) throw std::invalid_argument("RefineOptions.max_iterations must be >= 0");
  if (!(initial_lambda > 0))
    throw std::invalid_argument("RefineOptions.initial_lambda must be > 0");
  if (!(relative_tolerance >= 0))
    throw std::invalid_argument("RefineOptions.relative_tolerance must be >= 0");
}

CameraCalibrationResult CalibrateDlt(const std::vector<Eigen::Vector3d>& points_in_world,
                                     const std::vector<Eigen::Vector2d>& pixels,
                                     const DltOptions& options) {
  options.Check();
  CheckCorrespondences(points_in_world, pixels, "CalibrateDlt");
  const int n = static_cast<int>(points_in_world.size());
  const Eigen::Matrix4d U = Normalisation<3>(points_in_world);
  const Eigen::Matrix3d T = Normalisation<2>(pixels);

  // Coplanar or collinear points leave P undetermined (H&Z §7.1 "degenerate configurations").
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& X : points_in_world) {
    const Eigen::Vector3d x = (U * X.homogeneous()).head<3>();
    scatter += x * x.transpose();
  }
  scatter /= n;  // trace 3 for normalised points
  const Eigen::Vector3d spread =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();  // ascending
  if (spread[0] < options.degeneracy_tolerance * spread[2]) {
    throw std::invalid_argument(
        "CalibrateDlt: the 3-D points are coplanar or collinear, so the camera matrix is not "
        "determined (smallest/largest spread " +
        std::to_string(spread[0] / spread[2]) + ")");
  }

  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * static_cast<Eigen::Index>(n), 12);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector4d X = U * points_in_world[i].homogeneous();
    const Eigen::Vector3d x = T * pixels[i].homogeneous();
    // x × (P X) = 0: rows [0ᵀ, −w Xᵀ, y Xᵀ] and [w Xᵀ, 0ᵀ, −x Xᵀ] (H&Z eq. 7.2), w = 1.
    A.block<1, 4>(2 * i, 4) = -x.z() * X.transpose();
    A.block<1, 4>(2 * i, 8) = x.y() * X.transpose();
    A.block<1, 4>(2 * i + 1, 0) = x.z() * X.transpose();
    A.block<1, 4>(2 * i + 1, 8) = -x.x() * X.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  if (sigma[10] < options.degeneracy_tolerance * sigma[0]) {
    throw std::invalid_argument(
        "CalibrateDlt: the correspondences do not determine a unique camera matrix (design "
        "matrix of rank < 11)");
  }
  const Vector12d p = svd.matrixV().col(11);
  CameraCalibrationResult result;
  result.P = Normalised(T.inverse() * Unflatten(p) * U);
  FillErrors(result, points_in_world, pixels);
  return result;
}

CameraCalibrationResult RefineCalibration(const ProjectionMatrix& initial,
                                          const std::vector<Eigen::Vector3d>& points_in_world,
                                          const std::vector<Eigen::Vector2d>& pixels,
                                          const RefineOptions& options) {
  options.Check();
  CheckCorrespondences(points_in_world, pixels, "RefineCalibration");
  if (!initial.allFinite()) throw std::invalid_argument("RefineCalibration: initial P not finite");
  const int n = static_cast<int>(points_in_world.size());
  // Work in Hartley-normalised coordinates for conditioning. The pixel normalisation is a
  // similarity, so the normalised reprojection error is the pixel error times one scale factor
  // and both have the same minimiser.
  const Eigen::Matrix4d U = Normalisation<3>(points_in_world);
  const Eigen::Matrix3d T = Normalisation<2>(pixels);
  std::vector<Eigen::Vector4d> X(n);
  std::vector<Eigen::Vector2d> x(n);
  for (int i = 0; i < n; ++i) {
    X[i] = U * points_in_world[i].homogeneous();
    x[i] = (T * pixels[i].homogeneous()).head<2>();
  }
  const auto cost_and_normal_equations = [&](const Vector12d& p, Matrix12d* JtJ, Vector12d* Jtr) {
    const ProjectionMatrix P = Unflatten(p);
    double cost = 0.0;
    if (JtJ) JtJ->setZero();
    if (Jtr) Jtr->setZero();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d h = P * X[i];
      const Eigen::Vector2d r = h.head<2>() / h.z() - x[i];
      cost += r.squaredNorm();
      if (!JtJ) continue;
      Eigen::Matrix<double, 2, 12> J = Eigen::Matrix<double, 2, 12>::Zero();
      J.block<1, 4>(0, 0) = X[i].transpose() / h.z();
      J.block<1, 4>(1, 4) = X[i].transpose() / h.z();
      J.block<1, 4>(0, 8) = -h.x() / (h.z() * h.z()) * X[i].transpose();
      J.block<1, 4>(1, 8) = -h.y() / (h.z() * h.z()) * X[i].transpose();
      *JtJ += J.transpose() * J;
      *Jtr += J.transpose() * r;
    }
    return cost;
  };

  const ProjectionMatrix P0 = T * initial * U.inverse();
  Vector12d p = Flatten(P0 / P0.norm());
  Matrix12d JtJ;
  Vector12d Jtr;
  double cost = cost_and_normal_equations(p, &JtJ, &Jtr);
  double lambda = options.initial_lambda * JtJ.diagonal().mean();
  CameraCalibrationResult result;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    // The scale of p is a gauge freedom (JtJ p = 0); the damping makes the system regular.
    Matrix12d damped = JtJ;
    damped.diagonal().array() += lambda;
    const Vector12d step = damped.ldlt().solve(-Jtr);
    Vector12d candidate = p + step;
    candidate /= candidate.norm();
    const double new_cost = cost_and_normal_equations(candidate, nullptr, nullptr);
    result.iterations = iteration + 1;
    if (std::isfinite(new_cost) && new_cost < cost) {
      const double gain = (cost - new_cost) / std::max(cost, std::numeric_limits<double>::min());
      p = candidate;
      cost = cost_and_normal_equations(p, &JtJ, &Jtr);
      lambda *= 0.1;
      if (gain < options.relative_tolerance) break;
    } else {
      lambda *= 10.0;
      if (lambda > 1e12 * JtJ.diagonal().mean()) break;
    }
  }
  result.P = Normalised(T.inverse() * Unflatten(p) * U);
  FillErrors(result, points_in_world, pixels);
  return result;
}

Eigen::Vector2d ProjectWithMatrix(const ProjectionMatrix& P,
                                  const Eigen::Vector3d& point_in_world) {
  const Eigen::Vector3d h = P * point_in_world.homogeneous();
  if (h.z() == 0.0) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return h.head<2>() / h.z();
}

std::vector<double> ReprojectionDistances(const ProjectionMatrix& P,
                                          const std::vector<Eigen::Vector3d>& points_in_world,
                                          const std::vector<Eigen::Vector2d>& pixels) {
  if (points_in_world.size() != pixels.size())
    throw std::invalid_argument("ReprojectionDistances: sizes differ");
  std::vector<double> d;
  d.reserve(pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i)
    d.push_back((ProjectWithMatrix(P, points_in_world[i]) - pixels[i]).norm());
  return d;
}

Eigen::Vector3d TriangulateLinear(const ProjectionMatrix& P_left,
                                  const ProjectionMatrix& P_right,
                                  const Eigen::Vector2d& left_pixel,
                                  const Eigen::Vector2d& right_pixel) {
  Eigen::Matrix4d A;
  A.row(0) = left_pixel.x() * P_left.row(2) - P_left.row(0);
  A.row(1) = left_pixel.y() * P_left.row(2) - P_left.row(1);
  A.row(2) = right_pixel.x() * P_right.row(2) - P_right.row(0);
  A.row(3) = right_pixel.y() * P_right.row(2) - P_right.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d X = svd.matrixV().col(3);
  if (std::abs(X.w()) < 1e-15 * X.head<3>().norm())
    throw std::invalid_argument("TriangulateLinear: the point lies at infinity");
  return X.head<3>() / X.w();
}

double ProjectionMatrixDistance(const ProjectionMatrix& A, const ProjectionMatrix& B) {
  const double aa = A.squaredNorm();
  const double s = aa > 0 ? (A.array() * B.array()).sum() / aa : 0.0;
  return (s * A - B).norm() / B.norm();
}

DecomposedCamera DecomposeProjectionMatrix(const ProjectionMatrix& P) {
  ProjectionMatrix Q = P;
  if (Q.leftCols<3>().determinant() < 0) Q = -Q;
  const Eigen::Matrix3d M = Q.leftCols<3>();
  if (!(std::abs(M.determinant()) > 1e-300) || !M.allFinite())
    throw std::invalid_argument("DecomposeProjectionMatrix: the left 3x3 block is singular");
  cv::Matx33d m, k, r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = M(i, j);
  cv::RQDecomp3x3(m, k, r);
  Eigen::Matrix3d K, R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      K(i, j) = k(i, j);
      R(i, j) = r(i, j);
    }
  // Make K's diagonal positive: K R = (K D)(D R) for D = diag(±1).
  const Eigen::Vector3d signs = K.diagonal().array().sign();
  K = K * signs.asDiagonal();
  R = signs.asDiagonal() * R;
  // RQDecomp3x3 returns R orthonormal to about 1e-8 only; snap it to the nearest rotation.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  R = svd.matrixU() * svd.matrixV().transpose();
  K = M * R.transpose();  // M = K R exactly again with the snapped R
  const double scale = K(2, 2);
  const Eigen::Vector3d t = K.inverse() * Q.col(3);
  K /= scale;
  Eigen::Isometry3d cam_from_world = Eigen::Isometry3d::Identity();
  cam_from_world.linear() = R;
  cam_from_world.translation() = t;
  DecomposedCamera camera;
  camera.intrinsics = {K(0, 0), K(1, 1), K(0, 2), K(1, 2)};
  camera.skew = K(0, 1);
  camera.world_from_cam = cam_from_world.inverse();
  return camera;
}

std::ostream& operator<<(std::ostream& os, const CameraCalibrationResult& result) {
  return os << "CameraCalibrationResult{mean " << result.mean_reprojection_px << " px, rms "
            << result.rms_reprojection_px << " px, " << result.iterations << " iterations, P\n"
            << result.P << "}";
}

std::ostream& operator<<(std::ostream& os, const DecomposedCamera& camera) {
  return os << "DecomposedCamera{" << camera.intrinsics << ", skew " << camera.skew << ", centre "
            << camera.world_from_cam.translation().transpose() << " mm}";
}

}  // namespace palletlab::recog
