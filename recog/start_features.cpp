#include "recog/start_features.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace palletlab::recog {
namespace {

void CheckIndices(const ObservedWireframe& observed) {
  const int count = static_cast<int>(observed.vertices_mm.size());
  for (const ObservedEdge& edge : observed.edges) {
    if (edge.start < 0 || edge.start >= count || edge.end < 0 || edge.end >= count) {
      throw std::invalid_argument(
          "SelectStartFeatures: an observed edge refers to a missing vertex");
    }
  }
}

// s4: every pair of circles whose normals both lie within options.s4_max_axis_angle_rad of the
// line through their centres.
void AddCirclePairs(const MatcherOptions& options,
                    const ObservedWireframe& observed,
                    std::vector<StartFeature>& features) {
  const double min_cosine = std::cos(options.s4_max_axis_angle_rad);
  const auto& circles = observed.circles;
  for (size_t a = 0; a < circles.size(); ++a) {
    for (size_t b = a + 1; b < circles.size(); ++b) {
      const cad::Circle3d& ca = circles[a].circle;
      const cad::Circle3d& cb = circles[b].circle;
      if (!(ca.radius_mm > 0.0) || !(cb.radius_mm > 0.0)) continue;
      const Eigen::Vector3d baseline = cb.centre_mm - ca.centre_mm;
      const double distance = baseline.norm();
      if (!(distance > 0.0)) continue;
      const Eigen::Vector3d axis = baseline / distance;
      if (std::abs(ca.normal.normalized().dot(axis)) < min_cosine ||
          std::abs(cb.normal.normalized().dot(axis)) < min_cosine) {
        continue;
      }
      features.push_back({StartFeatureKind::kCirclePair,
                          static_cast<int>(a),
                          static_cast<int>(b),
                          -1,
                          distance * 0.5 * (ca.radius_mm + cb.radius_mm)});
    }
  }
}

}  // namespace

std::vector<StartFeature> SelectStartFeatures(const MatcherOptions& options,
                                              const ObservedWireframe& observed,
                                              bool pairs_without_common_vertex) {
  options.Check();
  CheckIndices(observed);
  const auto& v = observed.vertices_mm;
  const auto& edges = observed.edges;
  std::vector<StartFeature> features;

  std::vector<int> degree(v.size(), 0);
  for (const ObservedEdge& edge : edges) {
    ++degree[edge.start];
    ++degree[edge.end];
  }
  const bool s1 = options.use_s1 && !pairs_without_common_vertex;
  const bool s2 = options.use_s2 && pairs_without_common_vertex;
  for (size_t i = 0; i < edges.size(); ++i) {
    for (size_t j = i + 1; j < edges.size(); ++j) {
      const ObservedEdge& a = edges[i];
      const ObservedEdge& b = edges[j];
      int shared = -1;
      if (a.start == b.start || a.start == b.end) shared = a.start;
      if (a.end == b.start || a.end == b.end) shared = a.end;
      const Eigen::Vector3d da = v[a.start] - v[a.end];
      const Eigen::Vector3d db = v[b.start] - v[b.end];
      if (shared >= 0 && s1) {
        const double preference = da.cross(db).norm();  // eq. 39
        if (preference > 0.0) {
          features.push_back({StartFeatureKind::kCorner,
                              static_cast<int>(i),
                              static_cast<int>(j),
                              shared,
                              preference});
        }
      } else if (shared < 0 && s2) {
        const double preference = da.norm() * db.norm() * degree[a.start] * degree[a.end] *
                                  degree[b.start] * degree[b.end];  // eq. 40
        if (preference > 0.0) {
          features.push_back({StartFeatureKind::kEdgePair,
                              static_cast<int>(i),
                              static_cast<int>(j),
                              -1,
                              preference});
        }
      }
    }
  }
  for (size_t c = 0; c < observed.circles.size(); ++c) {
    const cad::Circle3d& circle = observed.circles[c].circle;
    if (!(circle.radius_mm > 0.0)) continue;
    if (options.use_s3) {
      features.push_back({StartFeatureKind::kCircle,
                          static_cast<int>(c),
                          -1,
                          -1,
                          circle.radius_mm * circle.radius_mm});
    }
    if (!options.use_s5) continue;
    const Eigen::Vector3d n = circle.normal.normalized() * circle.radius_mm;
    for (size_t e = 0; e < edges.size(); ++e) {
      const Eigen::Vector3d a1 = v[edges[e].start];
      const Eigen::Vector3d d = a1 - v[edges[e].end];
      if (!(d.norm() > 0.0)) continue;
      // ρ: distance of the circle centre from the line.
      const double rho = (circle.centre_mm - a1).cross(d.normalized()).norm();
      const double cosine = std::abs(n.normalized().dot(d.normalized()));
      const double preference = n.cross(d).norm() + circle.radius_mm * rho * cosine;
      if (preference > 1e-9) {
        features.push_back({StartFeatureKind::kLineCircle,
                            static_cast<int>(e),
                            static_cast<int>(c),
                            -1,
                            preference});
      }
    }
  }
  if (options.use_s4) AddCirclePairs(options, observed, features);
  std::stable_sort(
      features.begin(), features.end(), [](const StartFeature& a, const StartFeature& b) {
        return a.preference_mm2 > b.preference_mm2;
      });
  if (features.size() > static_cast<size_t>(options.max_start_features)) {
    features.resize(options.max_start_features);
  }
  return features;
}

std::ostream& operator<<(std::ostream& os, StartFeatureKind kind) {
  switch (kind) {
    case StartFeatureKind::kCorner:
      return os << "s1";
    case StartFeatureKind::kEdgePair:
      return os << "s2";
    case StartFeatureKind::kCircle:
      return os << "s3";
    case StartFeatureKind::kCirclePair:
      return os << "s4";
    case StartFeatureKind::kLineCircle:
      return os << "s5";
  }
  return os << "?";
}

std::ostream& operator<<(std::ostream& os, const StartFeature& feature) {
  return os << "StartFeature{" << feature.kind << ", " << feature.first << ", " << feature.second
            << ", vertex " << feature.shared_vertex << ", " << feature.preference_mm2 << " mm²}";
}

}  // namespace palletlab::recog
