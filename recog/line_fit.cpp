#include "recog/line_fit.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <tuple>

namespace palletlab::recog {
namespace {

struct FittedLine {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  // unit
  double Distance(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d d = p - centroid;
    return std::abs(direction.x() * d.y() - direction.y() * d.x());
  }
};

// Total least squares: the line through the centroid along the principal axis of the scatter.
FittedLine FitLine(const std::vector<Eigen::Vector2d>& points, int first, int last) {
  FittedLine line;
  const int count = last - first + 1;
  for (int i = first; i <= last; ++i) line.centroid += points[i];
  line.centroid /= count;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (int i = first; i <= last; ++i) {
    const Eigen::Vector2d d = points[i] - line.centroid;
    scatter += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(scatter);
  line.direction = solver.eigenvectors().col(1);
  if (line.direction.dot(points[last] - points[first]) < 0) line.direction = -line.direction;
  return line;
}

int FarthestFromChord(const std::vector<Eigen::Vector2d>& points, int first, int last) {
  const Eigen::Vector2d chord = points[last] - points[first];
  const double length = chord.norm();
  int farthest = -1;
  double best = -1.0;
  for (int i = first + 1; i < last; ++i) {
    const Eigen::Vector2d d = points[i] - points[first];
    const double distance =
        length > 1e-9 ? std::abs(chord.x() * d.y() - chord.y() * d.x()) / length : d.norm();
    if (distance > best) {
      best = distance;
      farthest = i;
    }
  }
  return farthest;
}

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Crossing of the lines through p along u and through q along v (not parallel).
Eigen::Vector2d Crossing(const Eigen::Vector2d& p,
                         const Eigen::Vector2d& u,
                         const Eigen::Vector2d& q,
                         const Eigen::Vector2d& v) {
  const double t = Cross(q - p, v) / Cross(u, v);
  return p + t * u;
}

// Merges collinear segments (LineFitOptions::merge_collinear), closest gaps first, until no pair
// qualifies. `points` holds the fitted points of each segment and is merged alongside.
void MergeCollinear(const LineFitOptions& options,
                    std::vector<LineSegment2d>& segments,
                    std::vector<std::vector<Eigen::Vector2d>>& points,
                    std::vector<bool>& weak) {
  const double min_cos = std::cos(options.merge_angle_rad);
  std::vector<bool> alive(segments.size(), true);
  const auto line_distance = [](const LineSegment2d& s, const Eigen::Vector2d& p) {
    const Eigen::Vector2d u = (s.end_px - s.start_px).normalized();
    return std::abs(Cross(u, p - s.start_px));
  };
  // The gap between a and b along a's direction (negative when they overlap), or nothing when
  // they do not qualify.
  const auto gap_between = [&](const LineSegment2d& a,
                               const LineSegment2d& b) -> std::optional<double> {
    const Eigen::Vector2d u = (a.end_px - a.start_px).normalized();
    const Eigen::Vector2d v = (b.end_px - b.start_px).normalized();
    if (std::abs(u.dot(v)) < min_cos) return std::nullopt;
    if (a.polarity != 0 && b.polarity != 0 && a.polarity * (u.dot(v) > 0 ? 1 : -1) != b.polarity) {
      return std::nullopt;
    }
    // The shorter one's ends against the longer one's line (the longer's direction is the better
    // known; a short piece's direction error, carried over the long one's length, is not an
    // offset). straight_union checks every point afterwards.
    const LineSegment2d& longer = a.LengthPx() >= b.LengthPx() ? a : b;
    const LineSegment2d& shorter = a.LengthPx() >= b.LengthPx() ? b : a;
    for (const Eigen::Vector2d& p : {shorter.start_px, shorter.end_px}) {
      if (line_distance(longer, p) > options.merge_offset_px) return std::nullopt;
    }
    const double a1 = a.LengthPx();
    const double b0 = u.dot(b.start_px - a.start_px);
    const double b1 = u.dot(b.end_px - a.start_px);
    const double low = std::min(b0, b1), high = std::max(b0, b1);
    // Gap: b after a, or b before a; an overlap of more than the offset tolerance is a double
    // edge, not one edge in pieces.
    const double gap = low >= a1 / 2 ? low - a1 : -high;
    if (gap > options.merge_gap_px || gap < -2.0 * options.merge_offset_px - 1.0) {
      return std::nullopt;
    }
    return gap;
  };
  const auto straight_union = [&](int i, int j) {
    std::vector<Eigen::Vector2d> both = points[i];
    both.insert(both.end(), points[j].begin(), points[j].end());
    const FittedLine fit = FitLine(both, 0, static_cast<int>(both.size()) - 1);
    return std::all_of(both.begin(), both.end(), [&](const Eigen::Vector2d& p) {
      return fit.Distance(p) <= options.max_distance_px;
    });
  };
  // Rounds: every qualifying pair, closest gap first; a segment merged in this round waits for
  // the next (its geometry changed).
  const int n = static_cast<int>(segments.size());
  for (bool merged_any = true; merged_any;) {
    merged_any = false;
    std::vector<std::tuple<double, int, int>> pairs;
    for (int i = 0; i < n; ++i) {
      if (!alive[i]) continue;
      for (int j = i + 1; j < n; ++j) {
        if (!alive[j]) continue;
        if (const auto gap = gap_between(segments[i], segments[j])) pairs.emplace_back(*gap, i, j);
      }
    }
    std::sort(pairs.begin(), pairs.end());
    std::vector<bool> touched(n, false);
    for (const auto& [gap, best_i, best_j] : pairs) {
      if (touched[best_i] || touched[best_j] || !straight_union(best_i, best_j)) continue;
      touched[best_i] = touched[best_j] = true;
      merged_any = true;
      LineSegment2d& a = segments[best_i];
      const LineSegment2d& b = segments[best_j];
      std::vector<Eigen::Vector2d>& union_points = points[best_i];
      union_points.insert(union_points.end(), points[best_j].begin(), points[best_j].end());
      points[best_j].clear();
      alive[best_j] = false;
      weak[best_i] = weak[best_i] && weak[best_j];
      FittedLine fit = FitLine(union_points, 0, static_cast<int>(union_points.size()) - 1);
      const Eigen::Vector2d u = (a.end_px - a.start_px).normalized();
      if (fit.direction.dot(u) < 0) fit.direction = -fit.direction;
      // The extreme ends of the two, projected onto the refitted line, with their corner reach.
      struct End {
        Eigen::Vector2d point;
        double reach;
      };
      const bool same_way = (b.end_px - b.start_px).dot(u) > 0;
      const std::array<End, 4> ends = {End{a.start_px, a.start_reach_px},
                                       End{a.end_px, a.end_reach_px},
                                       End{b.start_px, b.start_reach_px},
                                       End{b.end_px, b.end_reach_px}};
      const End* first = &ends[0];
      const End* last = &ends[1];
      for (const End& e : ends) {
        const double t = fit.direction.dot(e.point - fit.centroid);
        if (t < fit.direction.dot(first->point - fit.centroid)) first = &e;
        if (t > fit.direction.dot(last->point - fit.centroid)) last = &e;
      }
      LineSegment2d m = a.LengthPx() >= b.LengthPx() ? a : b;
      m.polarity = a.polarity != 0 ? a.polarity : (same_way ? b.polarity : -b.polarity);
      m.start_px = fit.centroid + fit.direction * fit.direction.dot(first->point - fit.centroid);
      m.end_px = fit.centroid + fit.direction * fit.direction.dot(last->point - fit.centroid);
      m.start_reach_px = first->reach;
      m.end_reach_px = last->reach;
      double sum_sq = 0.0;
      for (const Eigen::Vector2d& p : union_points) sum_sq += std::pow(fit.Distance(p), 2);
      m.rms_px = std::sqrt(sum_sq / static_cast<double>(union_points.size()));
      a = m;
    }
  }
  std::vector<LineSegment2d> kept;
  std::vector<std::vector<Eigen::Vector2d>> kept_points;
  std::vector<bool> kept_weak;
  for (size_t i = 0; i < segments.size(); ++i) {
    if (!alive[i]) continue;
    kept.push_back(segments[i]);
    kept_points.push_back(std::move(points[i]));
    kept_weak.push_back(weak[i]);
  }
  segments = std::move(kept);
  points = std::move(kept_points);
  weak = std::move(kept_weak);
}

}  // namespace

void LineFitOptions::Check() const {
  if (!(max_distance_px > 0.0)) throw std::invalid_argument("LineFitOptions.max_distance_px <= 0");
  if (!(trim_distance_px > 0.0)) {
    throw std::invalid_argument("LineFitOptions.trim_distance_px <= 0");
  }
  if (min_pixels < 2) throw std::invalid_argument("LineFitOptions.min_pixels must be >= 2");
  if (!(min_length_px >= 0.0)) throw std::invalid_argument("LineFitOptions.min_length_px < 0");
  if (!(merge_angle_rad >= 0.0 && merge_angle_rad < M_PI / 4)) {
    throw std::invalid_argument("LineFitOptions.merge_angle_rad must be in [0, pi/4)");
  }
  if (!(merge_offset_px >= 0.0)) throw std::invalid_argument("LineFitOptions.merge_offset_px < 0");
  if (!(merge_gap_px >= 0.0)) throw std::invalid_argument("LineFitOptions.merge_gap_px < 0");
  if (!(weak_max_rms_px > 0.0)) {
    throw std::invalid_argument("LineFitOptions.weak_max_rms_px <= 0");
  }
}

void LineGraphOptions::Check() const {
  if (!(max_gap_px > 0.0)) throw std::invalid_argument("LineGraphOptions.max_gap_px <= 0");
  if (!(min_crossing_angle_rad > 0.0 && min_crossing_angle_rad < M_PI / 2)) {
    throw std::invalid_argument("LineGraphOptions.min_crossing_angle_rad must be in (0, pi/2)");
  }
  if (!(merge_radius_px > 0.0)) {
    throw std::invalid_argument("LineGraphOptions.merge_radius_px <= 0");
  }
  if (!(max_link_px >= 0.0)) throw std::invalid_argument("LineGraphOptions.max_link_px < 0");
}

std::vector<LineSegment2d> FitLines(const LineFitOptions& options,
                                    const std::vector<Chain>& chains,
                                    const EdgeMap& edges) {
  options.Check();
  std::vector<LineSegment2d> segments;
  std::vector<std::vector<Eigen::Vector2d>> fitted_points;  // of each segment
  std::vector<bool> weak;                                   // of each segment: from a weak chain
  for (int c = 0; c < static_cast<int>(chains.size()); ++c) {
    const Chain& chain = chains[c];
    std::vector<Eigen::Vector2d> points;
    points.reserve(chain.pixels.size() + 1);
    for (const cv::Point& p : chain.pixels) {
      Eigen::Vector2d point(p.x, p.y);
      if (options.use_subpixel) {
        const cv::Vec2f offset = edges.subpixel_offset.at<cv::Vec2f>(p);
        point += Eigen::Vector2d(offset[0], offset[1]);
      }
      points.push_back(point);
    }
    if (static_cast<int>(points.size()) < options.min_pixels) continue;
    const int last_index = static_cast<int>(points.size()) - 1;

    const int first_segment_of_chain = static_cast<int>(segments.size());
    // Ranges still to fit, depth first so that segments come out in chain order.
    std::vector<std::pair<int, int>> pending;
    if (chain.closed) {
      // A loop has no chord: split first at the point farthest from its start, and close it.
      points.push_back(points.front());
      int farthest = 1;
      for (int i = 1; i <= last_index; ++i) {
        if ((points[i] - points[0]).squaredNorm() > (points[farthest] - points[0]).squaredNorm()) {
          farthest = i;
        }
      }
      pending = {{farthest, last_index + 1}, {0, farthest}};
    } else {
      pending = {{0, last_index}};
    }
    while (!pending.empty()) {
      auto [first, last] = pending.back();
      pending.pop_back();
      if (last - first + 1 < options.min_pixels) continue;
      const FittedLine line = FitLine(points, first, last);
      int worst = first;
      for (int i = first; i <= last; ++i) {
        if (line.Distance(points[i]) > line.Distance(points[worst])) worst = i;
      }
      if (line.Distance(points[worst]) > options.max_distance_px) {
        // Split where the chord is farthest (a corner), else where the fit is worst.
        int split = FarthestFromChord(points, first, last);
        if (split <= first || split >= last) split = worst;
        if (split <= first || split >= last) continue;
        pending.emplace_back(split, last);
        pending.emplace_back(first, split);
        continue;
      }
      // Drop end points bent away by corner rounding, refitting until the ends stay.
      FittedLine fit = line;
      for (int round = 0; round < 4; ++round) {
        const int old_first = first, old_last = last;
        while (last - first + 1 > options.min_pixels &&
               fit.Distance(points[first]) > options.trim_distance_px) {
          ++first;
        }
        while (last - first + 1 > options.min_pixels &&
               fit.Distance(points[last]) > options.trim_distance_px) {
          --last;
        }
        if (first == old_first && last == old_last) break;
        fit = FitLine(points, first, last);
      }
      LineSegment2d segment;
      segment.start_px =
          fit.centroid + fit.direction * fit.direction.dot(points[first] - fit.centroid);
      segment.end_px =
          fit.centroid + fit.direction * fit.direction.dot(points[last] - fit.centroid);
      if (segment.LengthPx() < options.min_length_px) continue;
      double sum_sq = 0.0;
      int bright_right = 0, bright_left = 0;
      for (int i = first; i <= last; ++i) {
        sum_sq += std::pow(fit.Distance(points[i]), 2);
        const cv::Point& pixel = chain.pixels[std::min(i, last_index)];
        const cv::Vec2f g = edges.gradient.at<cv::Vec2f>(pixel);
        const double cross = Cross(fit.direction, Eigen::Vector2d(g[0], g[1]));
        bright_right += cross > 0;
        bright_left += cross < 0;
      }
      segment.rms_px = std::sqrt(sum_sq / (last - first + 1));
      const int voters = bright_right + bright_left;
      if (voters > 0 && 4 * bright_right >= 3 * voters) segment.polarity = 1;
      if (voters > 0 && 4 * bright_left >= 3 * voters) segment.polarity = -1;
      segment.chain_index = c;
      segment.first_pixel = first;
      segment.last_pixel = std::min(last, last_index);
      segments.push_back(segment);
      fitted_points.emplace_back(points.begin() + first, points.begin() + last + 1);
      weak.push_back(chain.weak);
    }
    // Reach of the dropped corner points: the chain points between this segment and its
    // neighbours (or the chain's end), within a few pixels of the end point.
    const int chain_begin = first_segment_of_chain;
    const int total = last_index + 1;
    for (int k = chain_begin; k < static_cast<int>(segments.size()); ++k) {
      LineSegment2d& s = segments[k];
      const Eigen::Vector2d u = (s.end_px - s.start_px).normalized();
      const bool has_previous = k > chain_begin || chain.closed;
      const bool has_next = k + 1 < static_cast<int>(segments.size()) || chain.closed;
      const int previous_last = k > chain_begin
                                    ? segments[k - 1].last_pixel
                                    : (chain.closed ? segments.back().last_pixel - total : -1);
      const int next_first =
          k + 1 < static_cast<int>(segments.size())
              ? segments[k + 1].first_pixel
              : (chain.closed ? segments[chain_begin].first_pixel + total : total);
      constexpr double kNear = 8.0;
      for (int i = (has_previous ? previous_last + 1 : 0); i < s.first_pixel; ++i) {
        const Eigen::Vector2d& p = points[(i % total + total) % total];
        if ((p - s.start_px).norm() <= kNear) {
          s.start_reach_px = std::max(s.start_reach_px, u.dot(s.start_px - p));
        }
      }
      for (int i = s.last_pixel + 1; i < (has_next ? next_first : total); ++i) {
        const Eigen::Vector2d& p = points[i % total];
        if ((p - s.end_px).norm() <= kNear) {
          s.end_reach_px = std::max(s.end_reach_px, u.dot(p - s.end_px));
        }
      }
    }
  }
  if (options.merge_collinear) MergeCollinear(options, segments, fitted_points, weak);
  // Hysteresis (ChainOptions::weak_t1): a line of weak chains alone is dropped unless long and
  // straight (weak_min_length_px); merged with a strong one it has become part of it.
  std::vector<LineSegment2d> kept;
  kept.reserve(segments.size());
  for (size_t i = 0; i < segments.size(); ++i) {
    const bool long_and_straight = options.weak_min_length_px >= 0.0 &&
                                   segments[i].LengthPx() >= options.weak_min_length_px &&
                                   segments[i].rms_px <= options.weak_max_rms_px;
    if (!weak[i] || long_and_straight) kept.push_back(segments[i]);
  }
  return kept;
}

LineGraph2d BuildLineGraph(const LineGraphOptions& options,
                           const std::vector<LineSegment2d>& segments) {
  options.Check();
  const int n = static_cast<int>(segments.size());
  const double min_sin = std::sin(options.min_crossing_angle_rad);
  std::vector<Eigen::Vector2d> direction(n);
  for (int i = 0; i < n; ++i) {
    direction[i] = (segments[i].end_px - segments[i].start_px).normalized();
  }
  const auto end_point = [&](const SegmentEnd& e) {
    return e.end == 0 ? segments[e.segment].start_px : segments[e.segment].end_px;
  };
  const auto outward = [&](const SegmentEnd& e) {
    return e.end == 0 ? Eigen::Vector2d(-direction[e.segment]) : direction[e.segment];
  };
  const auto crossing_lines = [&](int i, int j) {
    return std::abs(Cross(direction[i], direction[j])) >= min_sin;
  };

  // Junctions in progress: their ends and (for T junctions) the segments they split.
  struct Building {
    Eigen::Vector2d position_px;
    std::vector<SegmentEnd> ends;
    std::vector<int> split;  // segments passing through, split here
  };
  std::vector<Building> building;
  std::vector<int> junction_of(2 * segments.size(), -1);  // index 2·segment + end
  const auto key = [](const SegmentEnd& e) { return 2 * e.segment + e.end; };
  // Least-squares point nearest to all lines of a junction.
  const auto locate = [&](const Building& b) {
    Eigen::Matrix2d normal_matrix = Eigen::Matrix2d::Zero();
    Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
    const auto add = [&](int s) {
      const Eigen::Vector2d normal(-direction[s].y(), direction[s].x());
      normal_matrix += normal * normal.transpose();
      rhs += normal * normal.dot(segments[s].start_px);
    };
    for (const SegmentEnd& e : b.ends) add(e.segment);
    for (int s : b.split) add(s);
    return Eigen::Vector2d(normal_matrix.ldlt().solve(rhs));
  };
  const auto fits_junction = [&](const Building& b, int s) {
    for (const SegmentEnd& e : b.ends) {
      if (e.segment == s || !crossing_lines(e.segment, s)) return false;
    }
    for (int t : b.split) {
      if (t == s || !crossing_lines(t, s)) return false;
    }
    return true;
  };

  // 1. End meets end: the crossing of two lines near both end points (corners, Fig. 4-8 top:
  // the rounded pixels were trimmed by FitLines, the crossing restores the corner).
  struct Pair {
    double cost;
    SegmentEnd a, b;
    Eigen::Vector2d crossing;
  };
  std::vector<Pair> pairs;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (!crossing_lines(i, j)) continue;
      const Eigen::Vector2d x =
          Crossing(segments[i].start_px, direction[i], segments[j].start_px, direction[j]);
      for (int ei = 0; ei < 2; ++ei) {
        for (int ej = 0; ej < 2; ++ej) {
          const SegmentEnd a{i, ei}, b{j, ej};
          const double da = (x - end_point(a)).norm();
          const double db = (x - end_point(b)).norm();
          if (da <= options.max_gap_px && db <= options.max_gap_px) {
            pairs.push_back({da + db, a, b, x});
          }
        }
      }
    }
  }
  std::stable_sort(
      pairs.begin(), pairs.end(), [](const Pair& p, const Pair& q) { return p.cost < q.cost; });
  for (const Pair& pair : pairs) {
    int ja = junction_of[key(pair.a)];
    int jb = junction_of[key(pair.b)];
    if (ja >= 0 && jb >= 0) continue;
    if (ja < 0 && jb < 0) {
      junction_of[key(pair.a)] = junction_of[key(pair.b)] = static_cast<int>(building.size());
      building.push_back({pair.crossing, {pair.a, pair.b}, {}});
      continue;
    }
    const SegmentEnd joining = ja >= 0 ? pair.b : pair.a;
    Building& junction = building[ja >= 0 ? ja : jb];
    if ((pair.crossing - junction.position_px).norm() > options.merge_radius_px ||
        !fits_junction(junction, joining.segment)) {
      continue;
    }
    junction.ends.push_back(joining);
    junction.position_px = locate(junction);
    junction_of[key(joining)] = ja >= 0 ? ja : jb;
  }

  // 2. End meets the interior of another line (a T): that line is split at the crossing. Two
  // parallel lines ending on a third give two T junctions, and the piece of the third line
  // between them is the short link of Fig. 4-8 (bottom).
  for (int i = 0; i < n; ++i) {
    for (int ei = 0; ei < 2; ++ei) {
      const SegmentEnd a{i, ei};
      if (junction_of[key(a)] >= 0) continue;
      int best = -1;
      double best_gap = options.max_gap_px;
      Eigen::Vector2d best_crossing;
      for (int j = 0; j < n; ++j) {
        if (j == i || !crossing_lines(i, j)) continue;
        const Eigen::Vector2d x =
            Crossing(segments[i].start_px, direction[i], segments[j].start_px, direction[j]);
        const double along = direction[j].dot(x - segments[j].start_px);
        if (along < options.merge_radius_px ||
            along > segments[j].LengthPx() - options.merge_radius_px) {
          continue;
        }
        const double gap = (x - end_point(a)).norm();
        if (gap <= best_gap) {
          best_gap = gap;
          best = j;
          best_crossing = x;
        }
      }
      if (best < 0) continue;
      // Join an existing T on the same line when close, else start one.
      int target = -1;
      for (int b = 0; b < static_cast<int>(building.size()); ++b) {
        if (std::find(building[b].split.begin(), building[b].split.end(), best) !=
                building[b].split.end() &&
            (building[b].position_px - best_crossing).norm() <= options.merge_radius_px &&
            fits_junction(building[b], i)) {
          target = b;
        }
      }
      if (target < 0) {
        target = static_cast<int>(building.size());
        building.push_back({best_crossing, {}, {best}});
      }
      building[target].ends.push_back(a);
      building[target].position_px = locate(building[target]);
      junction_of[key(a)] = target;
    }
  }

  // 3. Two parallel ends side by side with nothing crossing them: add the link (Fig. 4-8 bottom,
  // when the short side was lost to smoothing).
  std::vector<LineSegment2d> links;
  std::vector<std::pair<SegmentEnd, SegmentEnd>> linked_ends;
  for (int i = 0; i < n; ++i) {
    for (int ei = 0; ei < 2; ++ei) {
      const SegmentEnd a{i, ei};
      if (junction_of[key(a)] >= 0) continue;
      int best_j = -1, best_e = 0;
      double best_offset = options.max_link_px;
      for (int j = i + 1; j < n; ++j) {
        for (int ej = 0; ej < 2; ++ej) {
          const SegmentEnd b{j, ej};
          if (junction_of[key(b)] >= 0 || crossing_lines(i, j)) continue;
          if (outward(a).dot(outward(b)) <= 0.0) continue;
          const Eigen::Vector2d gap = end_point(b) - end_point(a);
          const double along = std::abs(outward(a).dot(gap));
          const double offset = std::abs(Cross(outward(a), gap));
          if (along <= options.max_gap_px && offset > options.merge_radius_px &&
              offset <= best_offset) {
            best_offset = offset;
            best_j = j;
            best_e = ej;
          }
        }
      }
      if (best_j < 0) continue;
      const SegmentEnd b{best_j, best_e};
      // The link stands across at the farther of the two ends.
      const Eigen::Vector2d out = outward(a);
      const auto reach_of = [&](const SegmentEnd& e) {
        const LineSegment2d& s = segments[e.segment];
        return out.dot(end_point(e)) + (e.end == 0 ? s.start_reach_px : s.end_reach_px);
      };
      const double reach = std::max(reach_of(a), reach_of(b));
      const Eigen::Vector2d on_a = end_point(a) + out * (reach - out.dot(end_point(a)));
      const Eigen::Vector2d on_b =
          end_point(b) + outward(b) * (reach - out.dot(end_point(b))) / outward(b).dot(out);
      LineSegment2d link;
      link.start_px = on_a;
      link.end_px = on_b;
      const int link_index = n + static_cast<int>(links.size());
      links.push_back(link);
      junction_of[key(a)] = static_cast<int>(building.size());
      building.push_back({on_a, {a, {link_index, 0}}, {}});
      junction_of[key(b)] = static_cast<int>(building.size());
      building.push_back({on_b, {b, {link_index, 1}}, {}});
      linked_ends.emplace_back(a, b);
    }
  }

  // 4. Two pieces of one line that end in two different junctions close together, facing each
  // other: the piece between is the short link of Fig. 4-8 (bottom) when two parallel lines
  // meet the third and the short stretch of the third between them left no chain of its own.
  const int links_before = static_cast<int>(links.size());
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j || crossing_lines(i, j)) continue;
      for (int ei = 0; ei < 2; ++ei) {
        for (int ej = 0; ej < 2; ++ej) {
          const SegmentEnd a{i, ei}, b{j, ej};
          const int ja = junction_of[key(a)], jb = junction_of[key(b)];
          if (ja < 0 || jb < 0 || ja >= jb) continue;  // each pair of junctions once
          const Eigen::Vector2d from = building[ja].position_px;
          const Eigen::Vector2d to = building[jb].position_px;
          const double length = (to - from).norm();
          if (length <= options.merge_radius_px || length > options.max_link_px) continue;
          const Eigen::Vector2d along = (to - from) / length;
          // Facing each other along their common line.
          if (outward(a).dot(along) < std::cos(options.min_crossing_angle_rad) ||
              outward(b).dot(-along) < std::cos(options.min_crossing_angle_rad)) {
            continue;
          }
          bool known = false;
          for (int k = links_before; k < static_cast<int>(links.size()); ++k) {
            known = known || ((links[k].start_px - from).norm() < 1e-9 &&
                              (links[k].end_px - to).norm() < 1e-9);
          }
          if (known) continue;
          LineSegment2d link;
          link.start_px = from;
          link.end_px = to;
          const int link_index = n + static_cast<int>(links.size());
          links.push_back(link);
          building[ja].ends.push_back({link_index, 0});
          building[jb].ends.push_back({link_index, 1});
        }
      }
    }
  }

  // Assemble: split the T-crossed segments, move the ends onto their junctions.
  std::vector<LineSegment2d> all = segments;
  all.insert(all.end(), links.begin(), links.end());
  std::vector<std::vector<std::pair<double, int>>> splits(all.size());  // (along, junction)
  for (int b = 0; b < static_cast<int>(building.size()); ++b) {
    for (int s : building[b].split) {
      splits[s].emplace_back(direction[s].dot(building[b].position_px - segments[s].start_px), b);
    }
  }
  LineGraph2d graph;
  graph.junctions.resize(building.size());
  for (int b = 0; b < static_cast<int>(building.size()); ++b) {
    graph.junctions[b].position_px = building[b].position_px;
  }
  for (int s = 0; s < static_cast<int>(all.size()); ++s) {
    LineSegment2d piece = all[s];
    for (int e = 0; e < 2; ++e) {
      const int j = s < n ? junction_of[2 * s + e] : -1;
      if (j >= 0) (e == 0 ? piece.start_px : piece.end_px) = building[j].position_px;
    }
    std::sort(splits[s].begin(), splits[s].end());
    const int first_index = static_cast<int>(graph.segments.size());
    Eigen::Vector2d start = piece.start_px;
    for (const auto& [along, j] : splits[s]) {
      LineSegment2d part = piece;
      part.start_px = start;
      part.end_px = building[j].position_px;
      const int index = static_cast<int>(graph.segments.size());
      graph.segments.push_back(part);
      graph.junctions[j].ends.push_back({index, 1});
      graph.junctions[j].ends.push_back({index + 1, 0});
      start = part.end_px;
    }
    piece.start_px = start;
    graph.segments.push_back(piece);
    const int last_index = static_cast<int>(graph.segments.size()) - 1;
    for (int e = 0; e < 2; ++e) {
      const int j = s < n ? junction_of[2 * s + e] : -1;
      if (j >= 0) graph.junctions[j].ends.push_back({e == 0 ? first_index : last_index, e});
    }
  }
  // Link ends were registered by index n + k before the splits renumbered the segments.
  std::map<int, int> renumbered;
  {
    int index = 0;
    for (int s = 0; s < static_cast<int>(all.size()); ++s) {
      renumbered[s] = index;
      index += static_cast<int>(splits[s].size()) + 1;
    }
  }
  for (int b = 0; b < static_cast<int>(building.size()); ++b) {
    for (const SegmentEnd& e : building[b].ends) {
      if (e.segment >= n) graph.junctions[b].ends.push_back({renumbered[e.segment], e.end});
    }
  }
  return graph;
}

std::ostream& operator<<(std::ostream& os, const LineSegment2d& segment) {
  return os << "LineSegment2d{(" << segment.start_px.x() << ", " << segment.start_px.y() << ") -> ("
            << segment.end_px.x() << ", " << segment.end_px.y() << "), rms " << segment.rms_px
            << " px, polarity " << segment.polarity << ", chain " << segment.chain_index << "}";
}

std::ostream& operator<<(std::ostream& os, const Junction2d& junction) {
  os << "Junction2d{(" << junction.position_px.x() << ", " << junction.position_px.y() << "),";
  for (const SegmentEnd& e : junction.ends) os << " " << e.segment << (e.end == 0 ? "s" : "e");
  return os << "}";
}

}  // namespace palletlab::recog
