#include "recog/ellipse_search.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace palletlab::recog {
namespace {

// Takahashi's conic a x² + h xy + b y² + d x + e y − 1 = 0, in coordinates centred on the mean of
// the points (inside any ellipse through them, so the constant term cannot vanish).
std::optional<Ellipse2d> FitTakahashiConic(const std::vector<Eigen::Vector2d>& points) {
  const int n = static_cast<int>(points.size());
  if (n < 5) return std::nullopt;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= n;
  double spread = 0.0;
  for (const auto& p : points) spread += (p - mean).squaredNorm();
  const double scale = std::sqrt(spread / n);
  if (!(scale > 1e-9)) return std::nullopt;
  Eigen::Matrix<double, 5, 5> normal = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> rhs = Eigen::Matrix<double, 5, 1>::Zero();
  for (const auto& p : points) {
    const Eigen::Vector2d q = (p - mean) / scale;
    Eigen::Matrix<double, 5, 1> row;
    row << q.x() * q.x(), q.x() * q.y(), q.y() * q.y(), q.x(), q.y();
    // The upper triangle only (the search's inner loop): products commute, so the mirrored
    // matrix equals the full outer-product sum bit for bit.
    for (int j = 0; j < 5; ++j) {
      for (int i = 0; i <= j; ++i) normal(i, j) += row[i] * row[j];
    }
    rhs += row;
  }
  normal.triangularView<Eigen::StrictlyLower>() = normal.transpose();
  const Eigen::Matrix<double, 5, 1> s = normal.ldlt().solve(rhs);
  Eigen::Matrix3d normalised;
  normalised << s[0], s[1] / 2, s[3] / 2, s[1] / 2, s[2], s[4] / 2, s[3] / 2, s[4] / 2, -1.0;
  Eigen::Matrix3d to_normalised = Eigen::Matrix3d::Identity() / scale;
  to_normalised(0, 2) = -mean.x() / scale;
  to_normalised(1, 2) = -mean.y() / scale;
  to_normalised(2, 2) = 1.0;
  const Eigen::Matrix3d pixel = to_normalised.transpose() * normalised * to_normalised;
  Eigen::Matrix<double, 6, 1> conic;
  conic << pixel(0, 0), 2 * pixel(0, 1), pixel(1, 1), 2 * pixel(0, 2), 2 * pixel(1, 2), pixel(2, 2);
  return EllipseFromConic(conic);
}

// Axis-aligned bounding box of points, (min x, min y, max x, max y).
Eigen::Vector4d Bounds(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector4d box(1e300, 1e300, -1e300, -1e300);
  for (const auto& p : points) {
    box.head<2>() = box.head<2>().cwiseMin(p);
    box.tail<2>() = box.tail<2>().cwiseMax(p);
  }
  return box;
}

// Largest per-axis gap between two boxes (0 when they overlap).
double BoxGap(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  const double gap_x = std::max({0.0, b[0] - a[2], a[0] - b[2]});
  const double gap_y = std::max({0.0, b[1] - a[3], a[1] - b[3]});
  return std::max(gap_x, gap_y);
}

Eigen::Vector4d Union(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  return {std::min(a[0], b[0]), std::min(a[1], b[1]), std::max(a[2], b[2]), std::max(a[3], b[3])};
}

struct Search {
  const EllipseSearchOptions& options;
  const std::vector<std::vector<Eigen::Vector2d>>& segments;
  std::vector<int> order;              // segment indices by descending length
  std::vector<Eigen::Vector4d> boxes;  // per segment
  EllipseSearchResult result;

  // Search(n) of the paper: extends `set` by each segment from order[range_start] on, while the
  // tests spent inside this call (children included) stay below `budget`. `points` holds the
  // set's points; each test appends a segment's and truncates them again (no copy per test).
  void Level(std::vector<int>& set,
             std::vector<Eigen::Vector2d>& points,
             const Eigen::Vector4d& box,
             int range_start,
             double budget) {
    const size_t set_points = points.size();
    const int64_t spent_before = result.tests_used;
    for (int i = range_start; i < static_cast<int>(order.size()); ++i) {
      if (static_cast<double>(result.tests_used - spent_before) >= budget) {
        result.budget_exhausted = true;
        return;
      }
      // The neighbourhood restriction costs no validity test.
      if (!set.empty() && options.max_gap_px > 0 &&
          BoxGap(box, boxes[order[i]]) > options.max_gap_px) {
        continue;
      }
      const auto& segment = segments[order[i]];
      points.resize(set_points);
      points.insert(points.end(), segment.begin(), segment.end());
      ++result.tests_used;
      const std::optional<Ellipse2d> ellipse = ValidEllipse(options, points);
      // With seed_any_segment a lone segment is extended even when it is no ellipse by itself.
      if (!ellipse && !(set.empty() && options.seed_any_segment)) continue;
      set.push_back(order[i]);
      if (ellipse) result.candidates.push_back({set, *ellipse});
      Level(set,
            points,
            set.size() == 1 ? boxes[order[i]] : Union(box, boxes[order[i]]),
            i + 1,
            budget * options.budget_ratio);
      set.pop_back();
    }
    points.resize(set_points);
  }
};

}  // namespace

void EllipseSearchOptions::Check() const {
  if (top_level_budget_tests < 1) {
    throw std::invalid_argument("EllipseSearchOptions.top_level_budget_tests must be >= 1");
  }
  if (!(budget_ratio > 0.0 && budget_ratio < 1.0)) {
    throw std::invalid_argument("EllipseSearchOptions.budget_ratio must be in (0, 1)");
  }
  if (!(quantisation_px > 0.0)) {
    throw std::invalid_argument("EllipseSearchOptions.quantisation_px must be > 0");
  }
  if (!(max_gap_px >= 0.0)) throw std::invalid_argument("EllipseSearchOptions.max_gap_px < 0");
  if (min_segment_points < 1) {
    throw std::invalid_argument("EllipseSearchOptions.min_segment_points must be >= 1");
  }
  if (!(min_semi_minor_px > 0.0 && max_semi_major_px > min_semi_minor_px)) {
    throw std::invalid_argument(
        "EllipseSearchOptions.min_semi_minor_px/max_semi_major_px must satisfy 0 < min < max");
  }
}

std::optional<Ellipse2d> ValidEllipse(const EllipseSearchOptions& options,
                                      const std::vector<Eigen::Vector2d>& points_px) {
  std::optional<Ellipse2d> ellipse = FitTakahashiConic(points_px);
  if (!ellipse) return std::nullopt;  // hyperbola, parabola, line or nothing
  const double a = ellipse->semi_axes_px.x(), b = ellipse->semi_axes_px.y();
  if (b < options.min_semi_minor_px || a > options.max_semi_major_px) return std::nullopt;
  const double sigma = options.quantisation_px;
  const Eigen::Vector2d u(std::cos(ellipse->angle_rad), std::sin(ellipse->angle_rad));
  const Eigen::Vector2d v(-u.y(), u.x());
  for (const auto& p : points_px) {
    const Eigen::Vector2d d = p - ellipse->centre_px;
    const double x = d.dot(u), y = d.dot(v);
    // E1 ≤ 0: inside the larger ellipse; E2 ≥ 0: outside the smaller one (empty when b ≤ σ).
    if (std::pow(x / (a + sigma), 2) + std::pow(y / (b + sigma), 2) > 1.0) return std::nullopt;
    if (b > sigma && std::pow(x / (a - sigma), 2) + std::pow(y / (b - sigma), 2) < 1.0) {
      return std::nullopt;
    }
  }
  EvaluateEllipse(points_px, *ellipse);
  return ellipse;
}

EllipseSearchResult SearchEllipses(const EllipseSearchOptions& options,
                                   const std::vector<std::vector<Eigen::Vector2d>>& segments_px) {
  options.Check();
  Search search{options, segments_px, {}, {}, {}};
  for (int i = 0; i < static_cast<int>(segments_px.size()); ++i) {
    if (static_cast<int>(segments_px[i].size()) >= options.min_segment_points) {
      search.order.push_back(i);
    }
  }
  std::stable_sort(search.order.begin(), search.order.end(), [&](int a, int b) {
    return segments_px[a].size() > segments_px[b].size();
  });
  for (const auto& segment : segments_px) search.boxes.push_back(Bounds(segment));
  std::vector<int> set;
  std::vector<Eigen::Vector2d> points;
  search.Level(
      set, points, Eigen::Vector4d::Zero(), 0, static_cast<double>(options.top_level_budget_tests));

  // Keep maximal sets: most points first, each segment used once.
  EllipseSearchResult& result = search.result;
  std::vector<int> by_support(result.candidates.size());
  std::iota(by_support.begin(), by_support.end(), 0);
  std::stable_sort(by_support.begin(), by_support.end(), [&](int a, int b) {
    return result.candidates[a].ellipse.point_count > result.candidates[b].ellipse.point_count;
  });
  std::vector<bool> used(segments_px.size(), false);
  for (int c : by_support) {
    const EllipseCandidate& candidate = result.candidates[c];
    if (std::any_of(
            candidate.segments.begin(), candidate.segments.end(), [&](int s) { return used[s]; })) {
      continue;
    }
    for (int s : candidate.segments) used[s] = true;
    result.ellipses.push_back(candidate);
  }
  return result;
}

std::ostream& operator<<(std::ostream& os, const EllipseCandidate& candidate) {
  os << "EllipseCandidate{segments";
  for (int s : candidate.segments) os << " " << s;
  return os << ", " << candidate.ellipse << "}";
}

}  // namespace palletlab::recog
