#include "recog/circle_stereo.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace palletlab::recog {
namespace {

// Planes tried per section. The thesis finds one or two (the circle and the eccentric
// interpretation); a long, curved eccentric conic proposes several planes, which must not crowd
// out the circle's, so a few more are tried, each judged by its circle fit.
constexpr size_t kMaxPlanes = 4;
// Largest plane thickness relative to the expected radius.
constexpr double kThicknessPerRadius = 0.2;
// Planes of the section closer in orientation than this are one plane (6°).
constexpr double kDistinctPlaneRad = 0.1;
// A circle's radius may differ this much (relative) from semi-major axis × depth / focal length,
// which is what the left ellipse's size says it is; perspective makes the two differ by a few
// per cent, the eccentric interpretation by far more.
constexpr double kRadiusTolerance = 0.25;

Eigen::Matrix3d ConicMatrix(const Ellipse2d& ellipse) {
  const auto& q = ellipse.conic;
  Eigen::Matrix3d m;
  m << q[0], q[1] / 2, q[3] / 2, q[1] / 2, q[2], q[4] / 2, q[3] / 2, q[4] / 2, q[5];
  return m;
}

// A point of the ellipse by its parameter φ (eq. 22), pixels.
Eigen::Vector2d EllipsePoint(const Ellipse2d& ellipse, double phi) {
  const double c = std::cos(ellipse.angle_rad), s = std::sin(ellipse.angle_rad);
  const double x = ellipse.semi_axes_px.x() * std::cos(phi);
  const double y = ellipse.semi_axes_px.y() * std::sin(phi);
  return ellipse.centre_px + Eigen::Vector2d(c * x - s * y, s * x + c * y);
}

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double Distance(const Eigen::Vector3d& x) const { return std::abs(normal.dot(x - point)); }
};

// Least-squares plane (principal axes); nothing for fewer than 3 points or collinear ones.
std::optional<Plane> FitPlane(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 3) return std::nullopt;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  if (!(solver.eigenvalues()[1] > 1e-9 * solver.eigenvalues()[2])) return std::nullopt;
  return Plane{solver.eigenvectors().col(0), mean};
}

struct CircleFit {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
  double error = 0.0;  // ε: RMS of (d_i − r) / r
};

// Circle in a plane: the algebraic (Kåsa) least-squares circle of the points projected into the
// plane, refined by Gauss–Newton on the geometric distances.
std::optional<CircleFit> FitCircle(const std::vector<Eigen::Vector3d>& points, const Plane& plane) {
  if (points.size() < 3) return std::nullopt;
  const Eigen::Vector3d e1 = plane.normal.unitOrthogonal();
  const Eigen::Vector3d e2 = plane.normal.cross(e1);
  std::vector<Eigen::Vector2d> flat;
  flat.reserve(points.size());
  for (const auto& p : points)
    flat.emplace_back((p - plane.point).dot(e1), (p - plane.point).dot(e2));
  Eigen::MatrixXd a(flat.size(), 3);
  Eigen::VectorXd b(flat.size());
  for (size_t i = 0; i < flat.size(); ++i) {
    a.row(i) << flat[i].x(), flat[i].y(), 1.0;
    b[i] = -flat[i].squaredNorm();
  }
  const Eigen::Vector3d abc = a.colPivHouseholderQr().solve(b);
  Eigen::Vector2d centre(-abc[0] / 2, -abc[1] / 2);
  double r2 = centre.squaredNorm() - abc[2];
  if (!(r2 > 0)) return std::nullopt;
  double radius = std::sqrt(r2);
  for (int iteration = 0; iteration < 5; ++iteration) {
    Eigen::MatrixXd jacobian(flat.size(), 3);
    Eigen::VectorXd residual(flat.size());
    for (size_t i = 0; i < flat.size(); ++i) {
      const Eigen::Vector2d d = flat[i] - centre;
      const double distance = std::max(d.norm(), 1e-12);
      residual[i] = distance - radius;
      jacobian.row(i) << -d.x() / distance, -d.y() / distance, -1.0;
    }
    const Eigen::Vector3d step = jacobian.colPivHouseholderQr().solve(-residual);
    centre += step.head<2>();
    radius += step[2];
    if (step.norm() < 1e-12 * std::max(1.0, radius)) break;
  }
  if (!(radius > 0) || !std::isfinite(radius)) return std::nullopt;
  CircleFit fit;
  fit.centre = plane.point + centre.x() * e1 + centre.y() * e2;
  fit.radius = radius;
  double sum = 0.0;
  for (const auto& f : flat) sum += std::pow(((f - centre).norm() - radius) / radius, 2);
  fit.error = std::sqrt(sum / static_cast<double>(flat.size()));
  return fit;
}

std::vector<Eigen::Vector3d> NearPlane(const std::vector<Eigen::Vector3d>& points,
                                       const Plane& plane,
                                       double thickness_mm) {
  std::vector<Eigen::Vector3d> near;
  for (const auto& p : points) {
    if (plane.Distance(p) <= thickness_mm) near.push_back(p);
  }
  return near;
}

bool PassesPairConstraints(const CircleStereoOptions& options,
                           const StereoCameras& cameras,
                           const Ellipse2d& left,
                           const Ellipse2d& right) {
  if (EpipolarDistancePx(cameras, left.centre_px, right.centre_px) >
      options.max_centre_epipolar_px) {
    return false;
  }
  const double al = left.semi_axes_px.x(), ar = right.semi_axes_px.x();
  return std::abs(al - ar) <= options.max_major_axis_difference * std::max(al, ar);
}

// Thesis method (§4.5.4): section points of the left cone with the right ellipse's rays, planes
// by a sliding window, a circle per plane.
std::optional<ObservedCircle> ThesisCircle(const CircleStereoOptions& options,
                                           const RegionOfInterest& region,
                                           const StereoCameras& cameras,
                                           const Ellipse2d& left,
                                           const Ellipse2d& right) {
  // The left cone as a quadric of the left camera frame: Xᵀ C_lᵀ Q C_l X = 0 (eq. 34).
  const Eigen::Matrix4d cone =
      cameras.left_projection.transpose() * ConicMatrix(left) * cameras.left_projection;
  const Eigen::Vector3d centre_r = cameras.Centre(StereoSide::kRight);
  const Eigen::Vector4d origin = centre_r.homogeneous();
  const int n = options.section_points;
  // Each ray of the right ellipse crosses the cone twice (the circle and the eccentric ellipse
  // interpretation, Fig. 4-17); the nearer and the farther crossings form two sequences.
  std::array<std::vector<std::optional<Eigen::Vector3d>>, 2> sequences;
  sequences[0].resize(n);
  sequences[1].resize(n);
  std::vector<Eigen::Vector3d> all;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = EllipsePoint(right, 2.0 * M_PI * i / n);
    const Eigen::Vector3d d = RayDirection(cameras, StereoSide::kRight, p);
    const Eigen::Vector4d d4(d.x(), d.y(), d.z(), 0.0);
    const double a = d4.dot(cone * d4), b = 2.0 * origin.dot(cone * d4),
                 c = origin.dot(cone * origin);
    const double discriminant = b * b - 4 * a * c;
    if (!(discriminant >= 0) || a == 0.0) continue;
    const double root = std::sqrt(discriminant);
    // Numerically stable roots of a s² + b s + c.
    const double q = -0.5 * (b + std::copysign(root, b));
    std::array<double, 2> s = {q / a, q != 0.0 ? c / q : q / a};
    if (s[0] > s[1]) std::swap(s[0], s[1]);
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d x = centre_r + s[k] * d;
      if (s[k] <= 0.0 || x.z() <= 0.0) continue;  // behind the right camera or the left's nappe
      sequences[k][i] = x;
      all.push_back(x);
    }
  }
  if (static_cast<int>(all.size()) < options.window_points) return std::nullopt;

  // Sliding window: every run of n consecutive points that is planar within d proposes its plane;
  // a plane's support is every section point within d of it.
  struct Candidate {
    Plane plane;
    std::vector<Eigen::Vector3d> support;
  };
  std::vector<Candidate> candidates;
  // The thesis's d = 4 mm suits its 15–35 mm circles; for small circles a slab that thick holds
  // both interpretations, so d is capped at a fifth of the radius the left ellipse suggests
  // (semi-major axis × median depth of the section / focal length).
  std::vector<double> depths;
  for (const auto& x : all) depths.push_back(x.z());
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  const double radius_guess =
      left.semi_axes_px.x() * depths[depths.size() / 2] / cameras.rig.left.intrinsics.fx;
  const double d = std::min(options.plane_thickness_mm, kThicknessPerRadius * radius_guess);
  for (const auto& sequence : sequences) {
    for (int i = 0; i < n; ++i) {
      std::vector<Eigen::Vector3d> window;
      for (int k = 0; k < options.window_points; ++k) {
        const auto& x = sequence[(i + k) % n];
        if (!x) break;
        window.push_back(*x);
      }
      if (static_cast<int>(window.size()) < options.window_points) continue;
      const std::optional<Plane> plane = FitPlane(window);
      if (!plane) continue;
      const bool planar = std::all_of(
          window.begin(), window.end(), [&](const auto& x) { return plane->Distance(x) <= d; });
      if (!planar) continue;
      candidates.push_back({*plane, NearPlane(all, *plane, d)});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.support.size() > b.support.size();
  });
  // Up to two distinct planes (the circle and the eccentric-ellipse interpretation), the best
  // supported first; distinct by orientation or offset, as for small circles the two slabs share
  // most points. Each is refitted to its support until stable.
  std::vector<Plane> planes;
  std::vector<std::vector<Eigen::Vector3d>> supports;
  const size_t min_support = std::max<size_t>(6, static_cast<size_t>(n / 10));
  for (const Candidate& candidate : candidates) {
    if (planes.size() == kMaxPlanes || candidate.support.size() < min_support) break;
    const auto distinct = [&](const Plane& plane) {
      return std::all_of(planes.begin(), planes.end(), [&](const Plane& chosen) {
        return std::abs(chosen.normal.dot(plane.normal)) < std::cos(kDistinctPlaneRad) ||
               chosen.Distance(plane.point) > d;
      });
    };
    if (!distinct(candidate.plane)) continue;
    Plane plane = candidate.plane;
    std::vector<Eigen::Vector3d> support = candidate.support;
    for (int iteration = 0; iteration < 3; ++iteration) {
      const std::optional<Plane> refitted = FitPlane(support);
      if (!refitted) break;
      plane = *refitted;
      support = NearPlane(all, plane, d);
    }
    if (support.size() < min_support || !distinct(plane)) continue;
    planes.push_back(plane);
    supports.push_back(support);
  }
  // A circle per plane, its ε (eq. 35) over the plane's points; the plausible one (explaining
  // enough of the section rays, centre in the region, radius consistent with the left ellipse's
  // size) with the smaller ε wins (Table 4-1).
  std::optional<ObservedCircle> best;
  double best_section_error = 0.0;
  for (size_t k = 0; k < planes.size(); ++k) {
    const std::optional<CircleFit> first = FitCircle(supports[k], planes[k]);
    if (!first || !(first->error <= options.max_fit_error)) continue;
    // Final fit to the points on this circle only: residuals (to the plane and the circle) up
    // to four times their median, which drops the points of the other interpretation that lie
    // inside the slab.
    Plane plane = planes[k];
    CircleFit circle = *first;
    std::vector<Eigen::Vector3d> on_circle = supports[k];
    for (int iteration = 0; iteration < 4; ++iteration) {
      std::vector<double> residuals;
      for (const auto& x : on_circle) {
        const Eigen::Vector3d in_plane = x - plane.normal.dot(x - circle.centre) * plane.normal;
        residuals.push_back(
            std::hypot(plane.Distance(x), (in_plane - circle.centre).norm() - circle.radius));
      }
      std::vector<double> sorted = residuals;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      const double limit = std::max(4.0 * sorted[sorted.size() / 2], 1e-9 * circle.radius);
      std::vector<Eigen::Vector3d> kept;
      for (size_t i = 0; i < on_circle.size(); ++i) {
        if (residuals[i] <= limit) kept.push_back(on_circle[i]);
      }
      if (kept.size() < min_support || kept.size() == on_circle.size()) break;
      const std::optional<Plane> refitted = FitPlane(kept);
      if (!refitted) break;
      const std::optional<CircleFit> fit = FitCircle(kept, *refitted);
      if (!fit) break;
      plane = *refitted;
      circle = *fit;
      on_circle = kept;
    }
    if (static_cast<double>(on_circle.size()) < options.min_section_coverage * n) continue;
    if (!region.Contains(circle.centre)) continue;
    const double expected_radius =
        left.semi_axes_px.x() * circle.centre.z() / cameras.rig.left.intrinsics.fx;
    if (std::abs(circle.radius - expected_radius) > kRadiusTolerance * circle.radius) continue;
    if (best && !(first->error < best_section_error)) continue;
    best_section_error = first->error;
    ObservedCircle observed;
    observed.circle.centre_mm = circle.centre;
    observed.circle.normal = plane.normal;
    observed.circle.radius_mm = circle.radius;
    observed.fit_residual = circle.error;
    best = observed;
  }
  return best;
}

// Closed form: the candidate circles of each view's cone; the pair of candidates whose normals
// agree and whose centre rays meet decides; the centre is triangulated from the centre rays.
std::optional<ObservedCircle> ClosedFormCircle(const CircleStereoOptions& options,
                                               const StereoCameras& cameras,
                                               const Ellipse2d& left,
                                               const Ellipse2d& right) {
  const auto in_left = CirclesOfCone(cameras.rig.left.intrinsics, left);
  const auto in_right = CirclesOfCone(cameras.rig.right.intrinsics, right);
  if (!in_left || !in_right) return std::nullopt;
  const Eigen::Matrix3d left_from_right = cameras.rig.right.world_from_cam.linear();
  const Eigen::Vector3d centre_r = cameras.Centre(StereoSide::kRight);
  struct Choice {
    double score = std::numeric_limits<double>::infinity();
    double angle = 0.0;
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double radius = 0.0;
  } best;
  for (const ConeCircle& l : *in_left) {
    for (const ConeCircle& r_in_right : *in_right) {
      const Eigen::Vector3d nr = left_from_right * r_in_right.normal;
      const Eigen::Vector3d dr = left_from_right * r_in_right.centre_direction;
      const double cosine = std::min(1.0, std::abs(l.normal.dot(nr)));
      const double angle = std::acos(cosine);
      const auto closest =
          ClosestPointsOfLines(Eigen::Vector3d::Zero(), l.centre_direction, centre_r, dr);
      if (!closest || closest->s <= 0.0 || closest->t <= 0.0) continue;
      const Eigen::Vector3d centre =
          0.5 * (closest->s * l.centre_direction + centre_r + closest->t * dr);
      // Normal disagreement plus the angle the centre rays' gap subtends (centre reprojection).
      const double score = angle + closest->gap / centre.norm();
      if (score < best.score) {
        best.score = score;
        best.angle = angle;
        best.normal = (l.normal + (l.normal.dot(nr) < 0 ? -nr : nr)).normalized();
        best.centre = centre;
        best.radius = 0.5 * (closest->s / l.distance_per_radius +
                             closest->t / r_in_right.distance_per_radius);
      }
    }
  }
  if (!std::isfinite(best.score) || best.angle > options.max_normal_disagreement_rad) {
    return std::nullopt;
  }
  // ε of the result: the rays of both ellipses crossed with the circle's plane.
  double sum = 0.0;
  int count = 0;
  for (const StereoSide side : {StereoSide::kLeft, StereoSide::kRight}) {
    const Ellipse2d& ellipse = side == StereoSide::kLeft ? left : right;
    const Eigen::Vector3d origin = cameras.Centre(side);
    for (int i = 0; i < 36; ++i) {
      const Eigen::Vector3d ray = RayDirection(cameras, side, EllipsePoint(ellipse, M_PI * i / 18));
      const double along = best.normal.dot(ray);
      if (std::abs(along) < 1e-12) continue;
      const Eigen::Vector3d x = origin + (best.normal.dot(best.centre - origin) / along) * ray;
      sum += std::pow(((x - best.centre).norm() - best.radius) / best.radius, 2);
      ++count;
    }
  }
  ObservedCircle observed;
  observed.circle.centre_mm = best.centre;
  observed.circle.normal = best.normal;
  observed.circle.radius_mm = best.radius;
  observed.fit_residual = count > 0 ? std::sqrt(sum / count) : 0.0;
  if (!(observed.fit_residual <= options.max_fit_error)) return std::nullopt;
  return observed;
}

}  // namespace

void CircleStereoOptions::Check() const {
  if (section_points < 12) throw std::invalid_argument("CircleStereoOptions.section_points < 12");
  if (window_points < 3 || window_points > section_points) {
    throw std::invalid_argument("CircleStereoOptions.window_points must be in [3, section_points]");
  }
  if (!(plane_thickness_mm > 0.0)) {
    throw std::invalid_argument("CircleStereoOptions.plane_thickness_mm <= 0");
  }
  if (!(max_fit_error > 0.0)) throw std::invalid_argument("CircleStereoOptions.max_fit_error <= 0");
  if (!(min_section_coverage >= 0.0 && min_section_coverage <= 1.0)) {
    throw std::invalid_argument("CircleStereoOptions.min_section_coverage must lie in [0, 1]");
  }
  if (!(max_centre_epipolar_px >= 0.0)) {
    throw std::invalid_argument("CircleStereoOptions.max_centre_epipolar_px < 0");
  }
  if (!(max_major_axis_difference >= 0.0)) {
    throw std::invalid_argument("CircleStereoOptions.max_major_axis_difference < 0");
  }
  if (!(max_normal_disagreement_rad >= 0.0)) {
    throw std::invalid_argument("CircleStereoOptions.max_normal_disagreement_rad < 0");
  }
}

std::optional<std::array<ConeCircle, 2>> CirclesOfCone(const scenes::Intrinsics& intrinsics,
                                                       const Ellipse2d& ellipse) {
  const Eigen::Matrix3d k = scenes::CameraMatrix(intrinsics);
  Eigen::Matrix3d q = k.transpose() * ConicMatrix(ellipse) * k;
  q = 0.5 * (q + q.transpose());
  q /= q.norm();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(q);
  // A real elliptic cone has eigenvalues of both signs, two of one; make two of them positive.
  const int positive = static_cast<int>((solver.eigenvalues().array() > 0).count());
  if (positive == 1) {
    solver.compute(-q);
  } else if (positive != 2) {
    return std::nullopt;
  }
  const Eigen::Vector3d lambda = solver.eigenvalues();  // ascending: λ3 < 0 < λ2 ≤ λ1
  if (!(lambda[0] < 0 && lambda[1] > 0)) return std::nullopt;
  const double l3 = lambda[0], l2 = lambda[1], l1 = lambda[2];
  const Eigen::Vector3d e3 = solver.eigenvectors().col(0), e1 = solver.eigenvectors().col(2);
  // xᵀ(Q − λ2 I)x = (g e1·x − h e3·x)(g e1·x + h e3·x) and, on the cone, = −λ2 |x|²: so a plane
  // m1·x = 1 with m1 = g e1 ∓ h e3 cuts the cone where it meets the sphere
  // |x|² + (m2·x)/λ2 = 0 (m2 = g e1 ± h e3), which is a circle.
  const double g = std::sqrt(std::max(0.0, l1 - l2)), h = std::sqrt(std::max(0.0, l2 - l3));
  std::array<ConeCircle, 2> circles;
  for (int k_sign = 0; k_sign < 2; ++k_sign) {
    const double sigma = k_sign == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d m1 = g * e1 - sigma * h * e3;
    const Eigen::Vector3d m2 = g * e1 + sigma * h * e3;
    const Eigen::Vector3d sphere_centre = -m2 / (2.0 * l2);
    const Eigen::Vector3d normal = m1.normalized();
    const double offset = 1.0 / m1.norm() - normal.dot(sphere_centre);
    Eigen::Vector3d centre = sphere_centre + offset * normal;
    const double r2 = sphere_centre.squaredNorm() - offset * offset;
    if (!(r2 > 0)) return std::nullopt;
    if (centre.z() < 0) centre = -centre;  // the other sign of the plane offset: the front nappe
    ConeCircle& circle = circles[k_sign];
    circle.normal = normal.dot(centre) > 0 ? -normal : normal;
    circle.centre_direction = centre.normalized();
    circle.distance_per_radius = centre.norm() / std::sqrt(r2);
  }
  return circles;
}

std::optional<ObservedCircle> ReconstructCirclePair(const CircleStereoOptions& options,
                                                    const RegionOfInterest& region,
                                                    const StereoCameras& cameras,
                                                    const Ellipse2d& left,
                                                    const Ellipse2d& right) {
  options.Check();
  region.Check();
  if (!PassesPairConstraints(options, cameras, left, right)) return std::nullopt;
  std::optional<ObservedCircle> circle = options.method == CircleStereoMethod::kThesis
                                             ? ThesisCircle(options, region, cameras, left, right)
                                             : ClosedFormCircle(options, cameras, left, right);
  if (!circle || !region.Contains(circle->circle.centre_mm)) return std::nullopt;
  return circle;
}

std::vector<ObservedCircle> ReconstructCircles(const CircleStereoOptions& options,
                                               const RegionOfInterest& region,
                                               const StereoCameras& cameras,
                                               const std::vector<Ellipse2d>& left,
                                               const std::vector<Ellipse2d>& right) {
  options.Check();
  region.Check();
  std::vector<ObservedCircle> candidates;
  for (size_t i = 0; i < left.size(); ++i) {
    for (size_t j = 0; j < right.size(); ++j) {
      std::optional<ObservedCircle> circle =
          ReconstructCirclePair(options, region, cameras, left[i], right[j]);
      if (!circle) continue;
      circle->left_ellipse = static_cast<int>(i);
      circle->right_ellipse = static_cast<int>(j);
      candidates.push_back(*circle);
    }
  }
  if (!options.unique) return candidates;
  std::vector<int> best_of_left(left.size(), -1), best_of_right(right.size(), -1);
  for (size_t k = 0; k < candidates.size(); ++k) {
    int& bl = best_of_left[candidates[k].left_ellipse];
    if (bl < 0 || candidates[k].fit_residual < candidates[bl].fit_residual)
      bl = static_cast<int>(k);
    int& br = best_of_right[candidates[k].right_ellipse];
    if (br < 0 || candidates[k].fit_residual < candidates[br].fit_residual)
      br = static_cast<int>(k);
  }
  std::vector<ObservedCircle> circles;
  for (size_t k = 0; k < candidates.size(); ++k) {
    if (best_of_left[candidates[k].left_ellipse] == static_cast<int>(k) &&
        best_of_right[candidates[k].right_ellipse] == static_cast<int>(k)) {
      circles.push_back(candidates[k]);
    }
  }
  return circles;
}

std::ostream& operator<<(std::ostream& os, CircleStereoMethod method) {
  return os << (method == CircleStereoMethod::kThesis ? "thesis" : "closed-form");
}

std::ostream& operator<<(std::ostream& os, const CircleStereoOptions& options) {
  return os << "CircleStereoOptions{method=" << options.method
            << ", section_points=" << options.section_points
            << ", window_points=" << options.window_points
            << ", plane_thickness_mm=" << options.plane_thickness_mm
            << ", max_fit_error=" << options.max_fit_error
            << ", min_section_coverage=" << options.min_section_coverage
            << ", max_centre_epipolar_px=" << options.max_centre_epipolar_px
            << ", max_major_axis_difference=" << options.max_major_axis_difference
            << ", max_normal_disagreement_rad=" << options.max_normal_disagreement_rad
            << ", unique=" << options.unique << "}";
}

std::ostream& operator<<(std::ostream& os, const ConeCircle& circle) {
  return os << "ConeCircle{normal (" << circle.normal.transpose() << "), centre direction ("
            << circle.centre_direction.transpose() << "), distance/radius "
            << circle.distance_per_radius << "}";
}

}  // namespace palletlab::recog
