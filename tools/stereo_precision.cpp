#include "tools/stereo_precision.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace palletlab::tools {
namespace {

double DistanceToSegment(const Eigen::Vector3d& p, const PrecisionTruthSegment& s) {
  const Eigen::Vector3d d = s.b - s.a;
  const double length2 = d.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - s.a).dot(d) / length2, 0.0, 1.0) : 0.0;
  return (s.a + t * d - p).norm();
}

// sqrt(trace of the sample covariance) of points, with the component along `along` (unit)
// removed when it is non-zero.
double PointSpread(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& along) {
  if (points.size() < 2) return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double sum = 0.0;
  for (const Eigen::Vector3d& p : points) {
    Eigen::Vector3d d = p - mean;
    d -= d.dot(along) * along;
    sum += d.squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(points.size() - 1));
}

}  // namespace

int PrecisionAngleBin(double angle_deg) {
  int bin = 0;
  while (bin + 2 < static_cast<int>(kPrecisionAngleBinsDeg.size()) &&
         angle_deg >= kPrecisionAngleBinsDeg[bin + 1]) {
    ++bin;
  }
  return bin;
}

std::vector<RenderedLine> AssociateLines(int render,
                                         const std::vector<PrecisionTruthSegment>& truth,
                                         const std::vector<std::array<Eigen::Vector3d, 2>>& lines,
                                         const std::vector<double>& epipolar_angle_deg,
                                         double match_mm) {
  std::map<int, RenderedLine> best;  // truth index → the nearest line of this render
  for (size_t k = 0; k < lines.size(); ++k) {
    int nearest = -1;
    double nearest_d = std::numeric_limits<double>::infinity();
    for (size_t t = 0; t < truth.size(); ++t) {
      const double da = DistanceToSegment(lines[k][0], truth[t]);
      const double db = DistanceToSegment(lines[k][1], truth[t]);
      if (std::max(da, db) <= match_mm && da + db < nearest_d) {
        nearest_d = da + db;
        nearest = static_cast<int>(t);
      }
    }
    if (nearest < 0) continue;
    const auto it = best.find(nearest);
    if (it != best.end() && it->second.distance_mm <= nearest_d) continue;
    RenderedLine line;
    line.render = render;
    line.truth = nearest;
    const Eigen::Vector3d& a = truth[nearest].a;
    const bool swap = (lines[k][1] - a).norm() < (lines[k][0] - a).norm();
    line.start_mm = swap ? lines[k][1] : lines[k][0];
    line.end_mm = swap ? lines[k][0] : lines[k][1];
    line.distance_mm = nearest_d;
    line.epipolar_angle_deg = k < epipolar_angle_deg.size() ? epipolar_angle_deg[k] : 0.0;
    best[nearest] = line;
  }
  std::vector<RenderedLine> out;
  for (const auto& [key, line] : best) out.push_back(line);
  return out;
}

std::vector<RenderedCircle> AssociateCircles(int render,
                                             const std::vector<cad::Circle3d>& truth,
                                             const std::vector<cad::Circle3d>& circles) {
  std::map<int, std::pair<double, RenderedCircle>> best;
  for (const cad::Circle3d& c : circles) {
    int nearest = -1;
    double nearest_d = std::numeric_limits<double>::infinity();
    for (size_t t = 0; t < truth.size(); ++t) {
      const double d =
          (truth[t].centre_mm - c.centre_mm).norm() + std::abs(truth[t].radius_mm - c.radius_mm);
      if (d <= truth[t].radius_mm && d < nearest_d) {
        nearest_d = d;
        nearest = static_cast<int>(t);
      }
    }
    if (nearest < 0) continue;
    const auto it = best.find(nearest);
    if (it != best.end() && it->second.first <= nearest_d) continue;
    best[nearest] = {nearest_d, RenderedCircle{render, nearest, c}};
  }
  std::vector<RenderedCircle> out;
  for (const auto& [key, entry] : best) out.push_back(entry.second);
  return out;
}

std::vector<LineSpread> LineSpreads(const std::vector<RenderedLine>& lines,
                                    const std::vector<PrecisionTruthSegment>& truth,
                                    int min_renders) {
  std::map<int, std::vector<const RenderedLine*>> by_truth;
  for (const RenderedLine& line : lines) by_truth[line.truth].push_back(&line);
  std::vector<LineSpread> spreads;
  for (const auto& [key, group] : by_truth) {
    if (static_cast<int>(group.size()) < std::max(2, min_renders)) continue;
    if (key < 0 || key >= static_cast<int>(truth.size())) continue;
    std::vector<Eigen::Vector3d> starts, ends;
    LineSpread spread;
    spread.truth = key;
    spread.renders = static_cast<int>(group.size());
    for (const RenderedLine* line : group) {
      starts.push_back(line->start_mm);
      ends.push_back(line->end_mm);
      spread.epipolar_angle_deg += line->epipolar_angle_deg / static_cast<double>(group.size());
    }
    const Eigen::Vector3d none = Eigen::Vector3d::Zero();
    const Eigen::Vector3d d = truth[key].b - truth[key].a;
    const Eigen::Vector3d along = d.norm() > 0.0 ? Eigen::Vector3d(d.normalized()) : none;
    const double s0 = PointSpread(starts, none), s1 = PointSpread(ends, none);
    const double a0 = PointSpread(starts, along), a1 = PointSpread(ends, along);
    spread.end_point_sd_mm = std::sqrt(0.5 * (s0 * s0 + s1 * s1));
    spread.end_point_across_sd_mm = std::sqrt(0.5 * (a0 * a0 + a1 * a1));
    spreads.push_back(spread);
  }
  return spreads;
}

std::vector<CircleSpread> CircleSpreads(const std::vector<RenderedCircle>& circles,
                                        const std::vector<cad::Circle3d>& truth,
                                        int min_renders) {
  std::map<int, std::vector<const RenderedCircle*>> by_truth;
  for (const RenderedCircle& c : circles) by_truth[c.truth].push_back(&c);
  std::vector<CircleSpread> spreads;
  for (const auto& [key, group] : by_truth) {
    if (static_cast<int>(group.size()) < std::max(2, min_renders)) continue;
    if (key < 0 || key >= static_cast<int>(truth.size())) continue;
    const double n = static_cast<double>(group.size());
    CircleSpread spread;
    spread.truth = key;
    spread.renders = static_cast<int>(group.size());
    std::vector<Eigen::Vector3d> centres;
    double radius_mean = 0.0;
    Eigen::Vector3d normal_mean = Eigen::Vector3d::Zero();
    for (const RenderedCircle* c : group) {
      centres.push_back(c->circle.centre_mm);
      radius_mean += c->circle.radius_mm / n;
      const Eigen::Vector3d normal = c->circle.normal.normalized();
      normal_mean += normal.dot(truth[key].normal) < 0.0 ? -normal : normal;
    }
    normal_mean.normalize();
    double radius_sum = 0.0, angle_sum = 0.0;
    for (const RenderedCircle* c : group) {
      radius_sum += (c->circle.radius_mm - radius_mean) * (c->circle.radius_mm - radius_mean);
      const double cosine = std::min(1.0, std::abs(c->circle.normal.normalized().dot(normal_mean)));
      const double angle = std::acos(cosine) * 180.0 / M_PI;
      angle_sum += angle * angle;
    }
    spread.centre_sd_mm = PointSpread(centres, Eigen::Vector3d::Zero());
    spread.radius_sd_mm = std::sqrt(radius_sum / (n - 1));
    spread.normal_sd_deg = std::sqrt(angle_sum / (n - 1));
    spreads.push_back(spread);
  }
  return spreads;
}

std::ostream& operator<<(std::ostream& os, const RenderedLine& line) {
  return os << "RenderedLine{render=" << line.render << ", truth=" << line.truth << ", start_mm=["
            << line.start_mm.transpose() << "], end_mm=[" << line.end_mm.transpose()
            << "], distance_mm=" << line.distance_mm
            << ", epipolar_angle_deg=" << line.epipolar_angle_deg << "}";
}

std::ostream& operator<<(std::ostream& os, const LineSpread& spread) {
  return os << "LineSpread{truth=" << spread.truth << ", renders=" << spread.renders
            << ", epipolar_angle_deg=" << spread.epipolar_angle_deg
            << ", end_point_sd_mm=" << spread.end_point_sd_mm
            << ", end_point_across_sd_mm=" << spread.end_point_across_sd_mm << "}";
}

std::ostream& operator<<(std::ostream& os, const CircleSpread& spread) {
  return os << "CircleSpread{truth=" << spread.truth << ", renders=" << spread.renders
            << ", centre_sd_mm=" << spread.centre_sd_mm << ", radius_sd_mm=" << spread.radius_sd_mm
            << ", normal_sd_deg=" << spread.normal_sd_deg << "}";
}

}  // namespace palletlab::tools
