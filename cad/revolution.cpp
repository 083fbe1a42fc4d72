#include "cad/revolution.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace palletlab::cad {
namespace {

double TwiceSignedArea(const std::vector<Eigen::Vector2d>& p) {
  double area = 0.0;
  for (size_t k = 0; k < p.size(); ++k) {
    area += p[k].x() * p[(k + 1) % p.size()].y() - p[k].y() * p[(k + 1) % p.size()].x();
  }
  return area;
}

bool OnAxis(const Eigen::Vector2d& p) { return p.x() == 0.0; }

}  // namespace

void RevolutionOptions::Check() const {
  const size_t n = profile_rz_mm.size();
  if (n < 3) {
    throw std::invalid_argument(
        "cad/revolution.cpp: RevolutionOptions.profile_rz_mm needs at least 3 corners");
  }
  for (size_t k = 0; k < n; ++k) {
    if (profile_rz_mm[k].x() < 0.0) {
      throw std::invalid_argument("cad/revolution.cpp: RevolutionOptions.profile_rz_mm[" +
                                  std::to_string(k) + "] has r < 0");
    }
    const Eigen::Vector2d u = profile_rz_mm[k] - profile_rz_mm[(k + n - 1) % n];
    const Eigen::Vector2d v = profile_rz_mm[(k + 1) % n] - profile_rz_mm[k];
    if (std::abs(u.x() * v.y() - u.y() * v.x()) <= 1e-9 * u.norm() * v.norm()) {
      throw std::invalid_argument("cad/revolution.cpp: RevolutionOptions.profile_rz_mm[" +
                                  std::to_string(k) + "] is repeated or collinear");
    }
  }
  if (std::none_of(profile_rz_mm.begin(), profile_rz_mm.end(), [](const Eigen::Vector2d& p) {
        return p.x() > 0.0;
      })) {
    throw std::invalid_argument(
        "cad/revolution.cpp: RevolutionOptions.profile_rz_mm is on the axis");
  }
  if (!(max_sagitta_mm > 0.0)) {
    throw std::invalid_argument("cad/revolution.cpp: RevolutionOptions.max_sagitta_mm must be > 0");
  }
}

int RevolutionSegments(const RevolutionOptions& options) {
  double max_radius_mm = 0.0;
  for (const Eigen::Vector2d& p : options.profile_rz_mm)
    max_radius_mm = std::max(max_radius_mm, p.x());
  return CircleSegments(max_radius_mm, options.max_sagitta_mm);
}

GeneratedSolid Revolve(const RevolutionOptions& options) {
  options.Check();
  // Work on a counter-clockwise profile (r to the right, z up): the interior is on the left of
  // each step, the outward normal of the face it sweeps on the right.
  std::vector<Eigen::Vector2d> profile = options.profile_rz_mm;
  if (TwiceSignedArea(profile) < 0) std::reverse(profile.begin(), profile.end());
  const int n = RevolutionSegments(options);
  const int corners = static_cast<int>(profile.size());

  GeneratedSolid solid;
  TriangleMesh& mesh = solid.mesh;
  // First mesh vertex of each corner's ring (a corner on the axis has a single vertex).
  std::vector<int> ring_start(corners);
  for (int c = 0; c < corners; ++c) {
    ring_start[c] = static_cast<int>(mesh.vertices_mm.size());
    const double r = profile[c].x();
    const double z = profile[c].y();
    if (OnAxis(profile[c])) {
      mesh.vertices_mm.emplace_back(0.0, 0.0, z);
      continue;
    }
    for (int k = 0; k < n; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / n;
      mesh.vertices_mm.emplace_back(r * std::cos(angle), r * std::sin(angle), z);
    }
  }
  const auto ring = [&](int c, int k) { return ring_start[c] + (k % n); };

  WireframeModel& wire = solid.wireframe;
  // Wireframe vertex per corner (at azimuth 0), created when a seam needs it.
  std::vector<int> seam_vertex(corners, -1);
  const auto seam_end = [&](int c) {
    if (seam_vertex[c] < 0) {
      seam_vertex[c] = static_cast<int>(wire.vertices_mm.size());
      wire.vertices_mm.push_back(mesh.vertices_mm[ring_start[c]]);
    }
    return seam_vertex[c];
  };

  for (int c = 0; c < corners; ++c) {
    const int d = (c + 1) % corners;
    const bool p_axis = OnAxis(profile[c]);
    const bool q_axis = OnAxis(profile[d]);
    if (p_axis && q_axis) continue;  // a stretch of the axis sweeps no surface
    // Sweeping p → q: quad (p_k, p_k+1, q_k+1, q_k) has normal e_θ × (q − p), the outward side.
    for (int k = 0; k < n; ++k) {
      if (p_axis) {
        mesh.triangles.emplace_back(ring(c, 0), ring(d, k + 1), ring(d, k));
      } else if (q_axis) {
        mesh.triangles.emplace_back(ring(c, k), ring(c, k + 1), ring(d, 0));
      } else {
        mesh.triangles.emplace_back(ring(c, k), ring(c, k + 1), ring(d, k + 1));
        mesh.triangles.emplace_back(ring(c, k), ring(d, k + 1), ring(d, k));
      }
    }
    // Planar faces (discs, annuli: equal z) need no seam; cylinders and cones get one.
    if (options.seams && profile[c].y() != profile[d].y()) {
      wire.edges.push_back({.start = seam_end(c), .end = seam_end(d), .seam = true});
    }
  }
  for (const Eigen::Vector2d& p : profile) {
    if (OnAxis(p)) continue;
    wire.circles.push_back(Circle3d{.centre_mm = Eigen::Vector3d(0.0, 0.0, p.y()),
                                    .normal = Eigen::Vector3d::UnitZ(),
                                    .radius_mm = p.x()});
  }

  // Symmetries: any rotation about z; the end-for-end flip when the profile is its own mirror
  // image about the mid-height (checked corner by corner, exactly up to rounding).
  wire.symmetries.continuous.push_back(ContinuousSymmetry{});
  double z_min = profile.front().y();
  double z_max = z_min;
  for (const Eigen::Vector2d& p : profile) {
    z_min = std::min(z_min, p.y());
    z_max = std::max(z_max, p.y());
  }
  const double z_mid = 0.5 * (z_min + z_max);
  const bool flip_symmetric = std::all_of(profile.begin(), profile.end(), [&](const auto& p) {
    const Eigen::Vector2d mirrored(p.x(), 2.0 * z_mid - p.y());
    return std::any_of(profile.begin(), profile.end(), [&](const auto& q) {
      return (q - mirrored).norm() <= 1e-9 * (1.0 + std::abs(z_max - z_min));
    });
  });
  if (flip_symmetric) {
    Eigen::Isometry3d flip = Eigen::Isometry3d::Identity();
    flip.linear() =
        Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    // Rotation about the x-axis through (0, 0, z_mid): z → 2 z_mid − z.
    flip.translation() = Eigen::Vector3d(0.0, 0.0, 2.0 * z_mid);
    wire.symmetries.discrete.push_back(flip);
  }

  // Volume by the frustum formula, summed with sign over the profile edges (Pappus for a
  // polygon): V = π/3 Σ (z_q − z_p)(r_p² + r_p r_q + r_q²) for a counter-clockwise profile.
  double volume = 0.0;
  for (int c = 0; c < corners; ++c) {
    const Eigen::Vector2d& p = profile[c];
    const Eigen::Vector2d& q = profile[(c + 1) % corners];
    volume += (q.y() - p.y()) * (p.x() * p.x() + p.x() * q.x() + q.x() * q.x());
  }
  solid.exact_volume_mm3 = std::numbers::pi / 3.0 * volume;
  return solid;
}

}  // namespace palletlab::cad
