#include "recog/ellipse_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "recog/ellipse_search.h"

namespace palletlab::recog {
namespace {

using Conic = Eigen::Matrix<double, 6, 1>;

double SampsonDistance(const Conic& q, const Eigen::Vector2d& p) {
  const double x = p.x(), y = p.y();
  const double value = q[0] * x * x + q[1] * x * y + q[2] * y * y + q[3] * x + q[4] * y + q[5];
  const double gx = 2 * q[0] * x + q[1] * y + q[3];
  const double gy = q[1] * x + 2 * q[2] * y + q[4];
  const double gradient = std::hypot(gx, gy);
  return gradient > 1e-300 ? std::abs(value) / gradient : std::abs(value);
}

Conic ConicFromParameters(const Eigen::Vector2d& centre, double a, double b, double angle) {
  const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
  const Eigen::Vector2d v(-u.y(), u.x());
  const Eigen::Matrix2d m = u * u.transpose() / (a * a) + v * v.transpose() / (b * b);
  const Eigen::Vector2d mc = m * centre;
  Conic q;
  q << m(0, 0), 2 * m(0, 1), m(1, 1), -2 * mc.x(), -2 * mc.y(), centre.dot(mc) - 1.0;
  return q.normalized();
}

std::optional<Ellipse2d> Finish(const std::vector<Eigen::Vector2d>& points,
                                std::optional<Ellipse2d> ellipse) {
  if (ellipse) EvaluateEllipse(points, *ellipse);
  return ellipse;
}

// Largest distance of the points from their least-squares line, pixels.
double LineDeviation(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(scatter);
  const Eigen::Vector2d normal = solver.eigenvectors().col(0);
  double deviation = 0.0;
  for (const auto& p : points) deviation = std::max(deviation, std::abs(normal.dot(p - mean)));
  return deviation;
}

// Length of the longest prefix of codes[begin..] obeying grammar (12) (sense −1, clockwise on
// screen) or (13) (sense +1). The direction, unwrapped, may step back by one code from its
// furthest value so far (two alternating codes) but never by two, may advance by one code at a
// time, and may not turn more than one revolution.
int GrammarPrefix(const std::string& codes, int begin, int sense) {
  int unwrapped = 0, furthest = 0, least = 0;
  int k = begin + 1;
  for (; k < static_cast<int>(codes.size()); ++k) {
    int turn = (codes[k] - codes[k - 1] + 8) % 8;  // 0..7
    if (turn > 4) turn -= 8;                       // −3..4
    if (turn == 4) break;                          // reversal
    unwrapped += turn;
    const int v = sense * unwrapped;
    if (v > furthest + 1 || v < furthest - 1) break;
    furthest = std::max(furthest, v);
    least = std::min(least, v);
    if (furthest - least > 8) break;
  }
  return k - begin;
}

// Cuts [first, last] at the local maxima of the turning angle above `max_angle`.
std::vector<std::pair<int, int>> CutAtCorners(
    const std::vector<cv::Point>& pixels, int first, int last, int arm, double max_angle) {
  std::vector<double> turn(last - first + 1, 0.0);
  for (int i = first + arm; i <= last - arm; ++i) {
    const cv::Point back = pixels[i] - pixels[i - arm];
    const cv::Point ahead = pixels[i + arm] - pixels[i];
    turn[i - first] = std::abs(
        std::atan2(static_cast<double>(back.cross(ahead)), static_cast<double>(back.dot(ahead))));
  }
  std::vector<std::pair<int, int>> pieces;
  int start = first;
  for (int i = first + arm; i <= last - arm; ++i) {
    const double t = turn[i - first];
    if (t > max_angle && t >= turn[i - 1 - first] && t > turn[i + 1 - first]) {
      pieces.emplace_back(start, i);
      start = i;
    }
  }
  pieces.emplace_back(start, last);
  return pieces;
}

// RMS Sampson distance of the points from the conic (EvaluateEllipse's rms_residual_px). Apart
// from the arc coverage: the merge's cheap proximity test reads only the residual, and the
// coverage's angle per point (atan2) was most of that test's time.
double RmsResidual(const std::vector<Eigen::Vector2d>& points_px, const Conic& conic) {
  double sum_sq = 0.0;
  for (const auto& p : points_px) sum_sq += std::pow(SampsonDistance(conic, p), 2);
  return points_px.empty() ? 0.0 : std::sqrt(sum_sq / static_cast<double>(points_px.size()));
}

// Ramanujan's approximation of the perimeter, pixels.
double Perimeter(const Ellipse2d& ellipse) {
  const double a = ellipse.semi_axes_px.x(), b = ellipse.semi_axes_px.y();
  return M_PI * (3 * (a + b) - std::sqrt((3 * a + b) * (a + 3 * b)));
}

}  // namespace

std::optional<Ellipse2d> EllipseFromConic(const Conic& conic_in) {
  Conic q = conic_in;
  if (!q.allFinite() || q.norm() == 0.0) return std::nullopt;
  q.normalize();
  if (q[0] + q[2] < 0) q = -q;
  const double a = q[0], b = q[1], c = q[2], d = q[3], e = q[4], f = q[5];
  const double det = a * c - b * b / 4.0;
  if (!(det > 1e-14 * (a * a + c * c))) return std::nullopt;
  Eigen::Matrix2d system;
  system << 2 * a, b, b, 2 * c;
  const Eigen::Vector2d centre = system.partialPivLu().solve(Eigen::Vector2d(-d, -e));
  const double at_centre = f + (d * centre.x() + e * centre.y()) / 2.0;
  if (!(at_centre < 0)) return std::nullopt;
  Eigen::Matrix2d m;
  m << a, b / 2, b / 2, c;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(m);
  const Eigen::Vector2d& lambda = solver.eigenvalues();  // ascending
  if (!(lambda[0] > 0)) return std::nullopt;
  Ellipse2d ellipse;
  ellipse.centre_px = centre;
  ellipse.semi_axes_px =
      Eigen::Vector2d(std::sqrt(-at_centre / lambda[0]), std::sqrt(-at_centre / lambda[1]));
  const Eigen::Vector2d major = solver.eigenvectors().col(0);
  double angle = std::atan2(major.y(), major.x());
  if (angle < 0) angle += M_PI;
  if (angle >= M_PI) angle -= M_PI;
  ellipse.angle_rad = angle;
  ellipse.conic = q;
  if (!ellipse.centre_px.allFinite() || !ellipse.semi_axes_px.allFinite()) return std::nullopt;
  return ellipse;
}

void EvaluateEllipse(const std::vector<Eigen::Vector2d>& points_px, Ellipse2d& ellipse) {
  std::array<bool, 36> sector{};
  const Eigen::Vector2d u(std::cos(ellipse.angle_rad), std::sin(ellipse.angle_rad));
  const Eigen::Vector2d v(-u.y(), u.x());
  for (const auto& p : points_px) {
    const Eigen::Vector2d d = p - ellipse.centre_px;
    const double phi =
        std::atan2(d.dot(v) / ellipse.semi_axes_px.y(), d.dot(u) / ellipse.semi_axes_px.x());
    const int bin = std::clamp(static_cast<int>((phi + M_PI) / (2 * M_PI) * 36.0), 0, 35);
    sector[bin] = true;
  }
  ellipse.point_count = static_cast<int>(points_px.size());
  ellipse.rms_residual_px = RmsResidual(points_px, ellipse.conic);
  ellipse.arc_coverage = static_cast<double>(std::count(sector.begin(), sector.end(), true)) / 36.0;
}

std::optional<Ellipse2d> FitEllipseAlgebraic(const std::vector<Eigen::Vector2d>& points_px) {
  const int n = static_cast<int>(points_px.size());
  if (n < 6) return std::nullopt;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points_px) mean += p;
  mean /= n;
  double spread = 0.0;
  for (const auto& p : points_px) spread += (p - mean).squaredNorm();
  const double scale = std::sqrt(spread / n);
  if (!(scale > 1e-9)) return std::nullopt;
  // Eq. (15) with the x² coefficient set to 1: linear least squares in (B, C, D, E, F). Normal
  // equations are fine at this size once the coordinates are normalised.
  Eigen::Matrix<double, 5, 5> normal = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> rhs = Eigen::Matrix<double, 5, 1>::Zero();
  for (const auto& p : points_px) {
    const Eigen::Vector2d q = (p - mean) / scale;
    Eigen::Matrix<double, 5, 1> row;
    row << q.x() * q.y(), q.y() * q.y(), q.x(), q.y(), 1.0;
    normal += row * row.transpose();
    rhs -= row * (q.x() * q.x());
  }
  const Eigen::Matrix<double, 5, 1> solution = normal.ldlt().solve(rhs);
  Eigen::Matrix3d normalised;
  normalised << 1.0, solution[0] / 2, solution[2] / 2, solution[0] / 2, solution[1],
      solution[3] / 2, solution[2] / 2, solution[3] / 2, solution[4];
  // Back to pixels: q = T p with T = [I/s, −mean/s; 0 1].
  Eigen::Matrix3d to_normalised = Eigen::Matrix3d::Identity() / scale;
  to_normalised(0, 2) = -mean.x() / scale;
  to_normalised(1, 2) = -mean.y() / scale;
  to_normalised(2, 2) = 1.0;
  const Eigen::Matrix3d pixel = to_normalised.transpose() * normalised * to_normalised;
  Conic conic;
  conic << pixel(0, 0), 2 * pixel(0, 1), pixel(1, 1), 2 * pixel(0, 2), 2 * pixel(1, 2), pixel(2, 2);
  return Finish(points_px, EllipseFromConic(conic));
}

std::optional<Ellipse2d> FitEllipseDirect(const std::vector<Eigen::Vector2d>& points_px) {
  if (points_px.size() < 6) return std::nullopt;
  std::vector<cv::Point2f> points;  // fitEllipseDirect takes float or int points only
  points.reserve(points_px.size());
  for (const auto& p : points_px) points.emplace_back(p.x(), p.y());
  const cv::RotatedRect box = cv::fitEllipseDirect(points);
  const double a = box.size.width / 2.0, b = box.size.height / 2.0;
  if (!(a > 0 && b > 0) || !std::isfinite(a) || !std::isfinite(b)) return std::nullopt;
  const Conic conic = ConicFromParameters(
      Eigen::Vector2d(box.center.x, box.center.y), a, b, box.angle * M_PI / 180.0);
  return Finish(points_px, EllipseFromConic(conic));
}

std::vector<std::pair<int, int>> SplitByDirectionGrammar(const std::string& freeman) {
  std::vector<std::pair<int, int>> pieces;
  const int n = static_cast<int>(freeman.size());
  int begin = 0;
  while (begin < n) {
    const int length =
        std::max(GrammarPrefix(freeman, begin, +1), GrammarPrefix(freeman, begin, -1));
    pieces.emplace_back(begin, begin + length);
    begin += length;
  }
  return pieces;
}

std::vector<std::pair<int, int>> SplitStraightEnds(const std::vector<Eigen::Vector2d>& points_px,
                                                   double tolerance_px,
                                                   int min_straight_points) {
  const int n = static_cast<int>(points_px.size());
  // Longest run from `from` in direction `step` whose points all lie within tolerance of the
  // chord from its first to its last point; returns the index of its last point. Grows until the
  // first failure (noise may end a run early; the search rejoins what is cut too short).
  const auto straight_run = [&](int from, int limit, int step) {
    int last = from;
    for (int j = from + 2 * step; step > 0 ? j <= limit : j >= limit; j += step) {
      const Eigen::Vector2d chord = points_px[j] - points_px[from];
      const double length = chord.norm();
      if (!(length > 1e-9)) break;
      bool ok = true;
      for (int k = from + step; k != j && ok; k += step) {
        const Eigen::Vector2d d = points_px[k] - points_px[from];
        ok = std::abs(chord.x() * d.y() - chord.y() * d.x()) / length <= tolerance_px;
      }
      if (!ok) break;
      last = j;
    }
    return last;
  };
  if (n < 2 * min_straight_points) return {{0, n - 1}};
  std::vector<std::pair<int, int>> parts;
  int begin = 0, end = n - 1;
  const int head = straight_run(0, n - 1, +1);
  if (head == n - 1) return {{0, n - 1}};  // all straight
  if (head + 1 >= min_straight_points && n - head - 1 >= min_straight_points) {
    parts.emplace_back(0, head);
    begin = head + 1;
  }
  const int tail = straight_run(n - 1, begin, -1);
  std::pair<int, int> tail_part{-1, -1};
  if (n - tail >= min_straight_points && tail - begin >= min_straight_points) {
    tail_part = {tail, n - 1};
    end = tail - 1;
  }
  parts.emplace_back(begin, end);
  if (tail_part.first >= 0) parts.push_back(tail_part);
  return parts;
}

namespace {

// The fit `options.method` names.
std::optional<Ellipse2d> FitByMethod(const EllipseOptions& options,
                                     const std::vector<Eigen::Vector2d>& points_px) {
  return options.method == EllipseFitMethod::kAlgebraic ? FitEllipseAlgebraic(points_px)
                                                        : FitEllipseDirect(points_px);
}

// Whether the ellipse's semi-axes lie in the options' range.
bool AxesInRange(const EllipseOptions& options, const Ellipse2d& ellipse) {
  return ellipse.semi_axes_px.y() >= options.min_semi_minor_px &&
         ellipse.semi_axes_px.x() <= options.max_semi_major_px;
}

// The point of a chain pixel that the fits use: its sub-pixel edge location when use_subpixel.
Eigen::Vector2d ChainPoint(const EllipseOptions& options,
                           const EdgeMap& edges,
                           const cv::Point& pixel) {
  Eigen::Vector2d point(pixel.x, pixel.y);
  if (options.use_subpixel) {
    const cv::Vec2f offset = edges.subpixel_offset.at<cv::Vec2f>(pixel);
    point += Eigen::Vector2d(offset[0], offset[1]);
  }
  return point;
}

// Seeds are predictions: two whose ellipses agree within this are one (DetectEllipses' results
// must agree within 1 px to be one, so that concentric ellipses a few pixels apart stay apart).
constexpr double kSeedTolerancePx = 2.0;

// A window of a chain whose fit seeds the guided completion (EllipseOptions::grow_chain_windows).
struct WindowSeed {
  Ellipse2d fit;
  std::vector<Eigen::Vector2d> points;
  int chain = 0;
};

// Windows of window_lengths points, half a window apart, along every strong chain, whatever the
// grammar and the corner cuts made of it: those that are not straight and whose fit is
// `plausible`, one per distinct fit (kSeedTolerancePx), at most window_max_seeds, in chain order.
// Why: near the tips of a thin ellipse the direction turns by nearly 180° within a few pixels,
// and the direction grammar and the corner cut break the chain there into pieces too short or
// too flat to fit an ellipse alone; a window across a tip holds the curvature of both sides.
template <typename Plausible>
std::vector<WindowSeed> ChainWindowSeeds(const EllipseOptions& options,
                                         const std::vector<Chain>& chains,
                                         const EdgeMap& edges,
                                         const Plausible& plausible) {
  std::vector<WindowSeed> seeds;
  for (int c = 0; c < static_cast<int>(chains.size()); ++c) {
    if (chains[c].weak) continue;
    std::vector<Eigen::Vector2d> points;
    for (const cv::Point& pixel : chains[c].pixels)
      points.push_back(ChainPoint(options, edges, pixel));
    const int n = static_cast<int>(points.size());
    for (const int length : options.window_lengths) {
      for (int first = 0; first + length <= n; first += std::max(1, length / 2)) {
        std::vector<Eigen::Vector2d> window(points.begin() + first,
                                            points.begin() + first + length);
        if (LineDeviation(window) < options.min_line_deviation_px) continue;
        std::optional<Ellipse2d> fit = FitByMethod(options, window);
        if (!fit || !plausible(*fit) ||
            std::any_of(seeds.begin(), seeds.end(), [&](const WindowSeed& seed) {
              return SimilarEllipses(seed.fit, *fit, kSeedTolerancePx);
            })) {
          continue;
        }
        seeds.push_back({*std::move(fit), std::move(window), c});
        if (static_cast<int>(seeds.size()) >= options.window_max_seeds) return seeds;
      }
    }
  }
  return seeds;
}

}  // namespace

void EllipseOptions::Check() const {
  if (!(max_rms_px > 0.0)) throw std::invalid_argument("EllipseOptions.max_rms_px <= 0");
  if (min_points < 6) throw std::invalid_argument("EllipseOptions.min_points must be >= 6");
  if (!(min_semi_minor_px > 0.0 && max_semi_major_px > min_semi_minor_px)) {
    throw std::invalid_argument(
        "EllipseOptions.min_semi_minor_px/max_semi_major_px must satisfy 0 < min < max");
  }
  if (!(min_arc_coverage >= 0.0 && min_arc_coverage <= 1.0)) {
    throw std::invalid_argument("EllipseOptions.min_arc_coverage must be in [0, 1]");
  }
  if (!(corner_angle_rad > 0.0) || corner_arm_px < 1) {
    throw std::invalid_argument("EllipseOptions.corner_angle_rad/corner_arm_px must be > 0");
  }
  if (end_trim_points < 0) throw std::invalid_argument("EllipseOptions.end_trim_points < 0");
  if (min_segment_points < 5 || min_straight_points < 2) {
    throw std::invalid_argument(
        "EllipseOptions.min_segment_points must be >= 5 and min_straight_points >= 2");
  }
  if (!(straight_tolerance_px > 0.0)) {
    throw std::invalid_argument("EllipseOptions.straight_tolerance_px must be > 0");
  }
  if (search_budget_tests < 1 || !(search_budget_ratio > 0.0 && search_budget_ratio < 1.0) ||
      !(search_quantisation_px > 0.0) || !(search_max_gap_px >= 0.0)) {
    throw std::invalid_argument(
        "EllipseOptions.search_*: budget >= 1, ratio in (0, 1), quantisation > 0, gap >= 0");
  }
  if (!(min_support_fraction >= 0.0)) {
    throw std::invalid_argument("EllipseOptions.min_support_fraction < 0");
  }
  if (!(min_line_deviation_px >= 0.0)) {
    throw std::invalid_argument("EllipseOptions.min_line_deviation_px < 0");
  }
  if (!(grow_band_px > 0.0) || !(grow_max_angle_rad > 0.0 && grow_max_angle_rad < M_PI / 2) ||
      grow_iterations < 1 || grow_extend_sectors < 0 || grow_max_seeds < 0 ||
      !(grow_inlier_px > 0.0) || !(grow_max_rms_px > 0.0)) {
    throw std::invalid_argument(
        "EllipseOptions.grow_*: band > 0, angle in (0, pi/2), iterations >= 1");
  }
  if (window_max_seeds < 0 || std::any_of(window_lengths.begin(),
                                          window_lengths.end(),
                                          [&](int length) { return length < min_points; })) {
    throw std::invalid_argument(
        "EllipseOptions.window_lengths must each be >= min_points and window_max_seeds >= 0");
  }
  if (!(run_inlier_px > 0.0))
    throw std::invalid_argument("EllipseOptions.run_inlier_px must be > 0");
  if (!(min_normal_agreement >= 0.0 && min_normal_agreement <= 1.0) ||
      !(normal_max_angle_rad > 0.0 && normal_max_angle_rad < M_PI / 2)) {
    throw std::invalid_argument(
        "EllipseOptions.min_normal_agreement must be in [0, 1] and normal_max_angle_rad in (0, "
        "pi/2)");
  }
}

std::optional<std::pair<int, int>> FindEllipticRun(const EllipseOptions& options,
                                                   const std::vector<Eigen::Vector2d>& points_px) {
  const int n = static_cast<int>(points_px.size());
  if (n < options.min_points) return std::nullopt;
  // The longest run of points within run_inlier_px of `ellipse`, bridging gaps of two points.
  const auto longest_run = [&](const Ellipse2d& ellipse) {
    std::pair<int, int> best{0, -1};
    int start = -1, last_inlier = -1;
    for (int i = 0; i <= n; ++i) {
      const bool inlier =
          i < n && SampsonDistance(ellipse.conic, points_px[i]) <= options.run_inlier_px;
      if (inlier) {
        if (start < 0 || i - last_inlier > 3) start = i;
        last_inlier = i;
      }
      if (start >= 0 && (i == n || (!inlier && i - last_inlier >= 3))) {
        if (last_inlier - start > best.second - best.first) best = {start, last_inlier};
        start = -1;
      }
    }
    return best;
  };
  std::optional<std::pair<int, int>> best;
  const auto consider = [&](int first, int last) {
    const std::vector<Eigen::Vector2d> window(points_px.begin() + first,
                                              points_px.begin() + last + 1);
    const std::optional<Ellipse2d> guess = FitByMethod(options, window);
    if (!guess) return;
    std::pair<int, int> run = longest_run(*guess);
    // Refits to the run until it stops growing, so that a window fitted to part of the arc
    // extends to the rest.
    for (int pass = 0;; ++pass) {
      const int length = run.second - run.first + 1;
      if (length < options.min_points) return;
      const std::vector<Eigen::Vector2d> points(points_px.begin() + run.first,
                                                points_px.begin() + run.second + 1);
      const std::optional<Ellipse2d> refit = FitByMethod(options, points);
      if (!refit || !AxesInRange(options, *refit)) {
        return;
      }
      const std::pair<int, int> next = longest_run(*refit);
      if (pass < 3 && next.second - next.first > run.second - run.first) {
        run = next;
        continue;
      }
      if (refit->rms_residual_px <= options.max_rms_px &&
          LineDeviation(points) >= options.min_line_deviation_px &&
          (!best || length > best->second - best->first + 1)) {
        best = run;
      }
      return;
    }
  };
  consider(0, n - 1);
  for (const double fraction : {0.75, 0.5, 1.0 / 3.0}) {
    const int width = std::max(options.min_points, static_cast<int>(fraction * n));
    if (width >= n) continue;
    constexpr int kPositions = 5;
    for (int k = 0; k < kPositions; ++k) {
      const int first = (n - width) * k / (kPositions - 1);
      consider(first, first + width - 1);
    }
  }
  return best;
}

std::optional<Ellipse2d> GrowEllipse(const EllipseOptions& options,
                                     const EdgeMap& edges,
                                     const Ellipse2d& seed,
                                     const std::vector<Eigen::Vector2d>& seed_points_px) {
  const double min_cos = std::cos(options.grow_max_angle_rad);
  const cv::Size size = edges.skeleton.size();
  std::optional<Ellipse2d> current = seed;
  std::vector<Eigen::Vector2d> support = seed_points_px;
  constexpr int kSectors = 36;
  for (int iteration = 0; iteration < options.grow_iterations; ++iteration) {
    const double a = current->semi_axes_px.x(), b = current->semi_axes_px.y();
    if (!(a <= options.max_semi_major_px)) return std::nullopt;
    const Eigen::Vector2d u(std::cos(current->angle_rad), std::sin(current->angle_rad));
    const Eigen::Vector2d v(-u.y(), u.x());
    // The ten-degree sectors (of the eccentric angle) the support covers, widened by
    // grow_extend_sectors on either side: the arc grows step by step, since a fit to a short arc
    // predicts its neighbourhood well but the far side of the ellipse poorly.
    const auto sector_of = [](double phi) {
      return std::clamp(static_cast<int>((phi + M_PI) / (2 * M_PI) * kSectors), 0, kSectors - 1);
    };
    std::array<bool, kSectors> covered{};
    for (const Eigen::Vector2d& p : support) {
      const Eigen::Vector2d d = p - current->centre_px;
      covered[sector_of(std::atan2(d.dot(v) / b, d.dot(u) / a))] = true;
    }
    std::array<bool, kSectors> allowed{};
    for (int k = 0; k < kSectors; ++k) {
      for (int j = -options.grow_extend_sectors; j <= options.grow_extend_sectors && !allowed[k];
           ++j) {
        allowed[k] = covered[(k + j + kSectors) % kSectors];
      }
    }
    // Samples about 0.5 px apart along the outline; at each, the skeleton pixel nearest the
    // prediction along the normal (offsets in steps of 0.5 px) whose gradient is parallel to
    // the normal. A pixel is taken once.
    std::vector<int> taken;
    std::vector<Eigen::Vector2d> points;
    const double step = 0.5 / a;
    for (double t = -M_PI; t < M_PI; t += step) {
      if (!allowed[sector_of(t)]) continue;
      const Eigen::Vector2d p = current->centre_px + a * std::cos(t) * u + b * std::sin(t) * v;
      const Eigen::Vector2d n = (std::cos(t) / a * u + std::sin(t) / b * v).normalized();
      for (double s = 0.0; s <= options.grow_band_px + 1e-9; s += 0.5) {
        bool hit = false;
        for (const double sign : {1.0, -1.0}) {
          if (s == 0.0 && sign < 0) continue;
          const Eigen::Vector2d q = p + sign * s * n;
          const cv::Point pixel(static_cast<int>(std::lround(q.x())),
                                static_cast<int>(std::lround(q.y())));
          if (pixel.x < 0 || pixel.y < 0 || pixel.x >= size.width || pixel.y >= size.height ||
              edges.skeleton.at<std::uint8_t>(pixel) == 0) {
            continue;
          }
          const cv::Vec2f g = edges.gradient.at<cv::Vec2f>(pixel);
          const double norm = std::hypot(g[0], g[1]);
          if (!(norm > 0) || std::abs(g[0] * n.x() + g[1] * n.y()) < min_cos * norm) continue;
          hit = true;
          const int index = pixel.y * size.width + pixel.x;
          if (std::find(taken.end() - std::min<std::ptrdiff_t>(taken.size(), 8),
                        taken.end(),
                        index) != taken.end()) {
            break;  // the same pixel as a recent sample
          }
          taken.push_back(index);
          Eigen::Vector2d point(pixel.x, pixel.y);
          if (options.use_subpixel) {
            const cv::Vec2f offset = edges.subpixel_offset.at<cv::Vec2f>(pixel);
            point += Eigen::Vector2d(offset[0], offset[1]);
          }
          points.push_back(point);
          break;
        }
        if (hit) break;
      }
    }
    if (static_cast<int>(points.size()) < options.min_points) return std::nullopt;
    current = FitByMethod(options, points);
    if (!current) return std::nullopt;
    // Noise zero crossings inside the band: keep the points within grow_inlier_px of the fit and
    // refit (one trimming step of an iteratively reweighted fit).
    std::vector<Eigen::Vector2d> inliers;
    for (const Eigen::Vector2d& point : points) {
      if (SampsonDistance(current->conic, point) <= options.grow_inlier_px) {
        inliers.push_back(point);
      }
    }
    if (static_cast<int>(inliers.size()) < options.min_points) return std::nullopt;
    current = FitByMethod(options, inliers);
    if (!current || !AxesInRange(options, *current) ||
        current->rms_residual_px > options.grow_max_rms_px) {
      return std::nullopt;
    }
    const bool grew = inliers.size() > support.size();
    support = std::move(inliers);
    if (!grew && iteration > 0) break;  // converged
  }
  return current;
}

std::vector<EllipseSegment> SegmentChainsForEllipses(const EllipseOptions& options,
                                                     const std::vector<Chain>& chains,
                                                     const EdgeMap& edges) {
  options.Check();
  std::vector<EllipseSegment> segments;
  for (int c = 0; c < static_cast<int>(chains.size()); ++c) {
    const Chain& chain = chains[c];
    std::vector<std::pair<int, int>> pieces;
    for (const auto& [begin, end] : SplitByDirectionGrammar(chain.freeman)) {
      for (const auto& piece : CutAtCorners(
               chain.pixels, begin, end, options.corner_arm_px, options.corner_angle_rad)) {
        pieces.push_back(piece);
      }
    }
    for (const auto& [piece_first, piece_last] : pieces) {
      // Near a junction or an end the smoothed edge bends towards the other contour: drop
      // end_trim_points there (not at the ends of a closed chain's single piece).
      const bool whole_loop = chain.closed && pieces.size() == 1;
      const int trim = whole_loop || piece_last - piece_first + 1 <
                                         options.min_segment_points + 2 * options.end_trim_points
                           ? 0
                           : options.end_trim_points;
      const int first = piece_first + trim, last = piece_last - trim;
      if (last - first + 1 < options.min_segment_points) continue;
      std::vector<Eigen::Vector2d> points;
      for (int i = first; i <= last; ++i)
        points.push_back(ChainPoint(options, edges, chain.pixels[i]));
      const std::vector<std::pair<int, int>> parts =
          options.split_straight_ends
              ? SplitStraightEnds(
                    points, options.straight_tolerance_px, options.min_straight_points)
              : std::vector<std::pair<int, int>>{{0, static_cast<int>(points.size()) - 1}};
      for (const auto& [from, to] : parts) {
        if (to - from + 1 < options.min_segment_points) continue;
        EllipseSegment segment;
        segment.chain = c;
        segment.points_px.assign(points.begin() + from, points.begin() + to + 1);
        segment.straight = LineDeviation(segment.points_px) < options.min_line_deviation_px;
        segments.push_back(std::move(segment));
      }
    }
  }
  return segments;
}

bool SimilarEllipses(const Ellipse2d& a, const Ellipse2d& b, double tolerance_px) {
  return (a.centre_px - b.centre_px).norm() <= tolerance_px &&
         (a.semi_axes_px - b.semi_axes_px).cwiseAbs().maxCoeff() <= tolerance_px;
}

bool AcceptsGrownEllipse(const EllipseOptions& options, const Ellipse2d& ellipse) {
  return ellipse.arc_coverage >=
             std::max(options.min_arc_coverage, options.grow_min_arc_coverage) &&
         ellipse.point_count >= options.min_support_fraction * Perimeter(ellipse);
}

std::vector<Ellipse2d> DetectEllipses(const EllipseOptions& options,
                                      const std::vector<Chain>& chains,
                                      const EdgeMap& edges) {
  options.Check();
  const auto plausible = [&](const Ellipse2d& e) {
    return AxesInRange(options, e) && e.rms_residual_px <= options.max_rms_px;
  };

  // Arcs: the segments with their points and (when plausible) fit. Straight segments seed
  // nothing but may join an ellipse (a flank of a thin ellipse is straight within a pixel).
  struct Arc {
    std::vector<Eigen::Vector2d> points;
    std::vector<int> chains;
    std::optional<Ellipse2d> ellipse;
    bool absorbed = false;
    bool straight = false;
  };
  std::vector<Arc> segments;
  for (EllipseSegment& segment : SegmentChainsForEllipses(options, chains, edges)) {
    const int n = static_cast<int>(segment.points_px.size());
    if (options.split_elliptic_runs && !segment.straight && n >= options.min_points) {
      const std::optional<Ellipse2d> whole = FitByMethod(options, segment.points_px);
      if (!whole || !plausible(*whole)) {
        if (const auto run = FindEllipticRun(options, segment.points_px)) {
          // The run and what lies either side of it, each a piece of its own.
          for (const auto& [first, last] : {std::pair<int, int>{0, run->first - 1},
                                            *run,
                                            std::pair<int, int>{run->second + 1, n - 1}}) {
            if (last - first + 1 < options.min_segment_points) continue;
            std::vector<Eigen::Vector2d> part(segment.points_px.begin() + first,
                                              segment.points_px.begin() + last + 1);
            const bool straight = LineDeviation(part) < options.min_line_deviation_px;
            segments.push_back({std::move(part), {segment.chain}, {}, false, straight});
          }
          continue;
        }
      }
    }
    segments.push_back(
        {std::move(segment.points_px), {segment.chain}, {}, false, segment.straight});
  }

  std::vector<Arc> arcs;
  std::vector<Arc> search_seeds;  // groups of the search that failed max_rms_px only
  std::vector<bool> grouped(segments.size(), false);
  if (options.search) {
    // Takahashi's search (§2.1–2.2) groups segments of one ellipse across chains; each maximal
    // set is refitted with `method` and must pass the acceptance test.
    EllipseSearchOptions search;
    search.top_level_budget_tests = options.search_budget_tests;
    search.budget_ratio = options.search_budget_ratio;
    search.quantisation_px = options.search_quantisation_px;
    search.min_segment_points = options.min_segment_points;
    search.min_semi_minor_px = options.min_semi_minor_px;
    search.max_semi_major_px = options.max_semi_major_px;
    search.max_gap_px = options.search_max_gap_px;
    search.seed_any_segment = options.search_seed_any_segment;
    std::vector<std::vector<Eigen::Vector2d>> points;
    for (const Arc& segment : segments) points.push_back(segment.points);
    for (const EllipseCandidate& candidate : SearchEllipses(search, points).ellipses) {
      // A set of one straight segment is a line. Several straight ones may well be an ellipse:
      // on a small circle the pieces between noise-induced cuts are straight within a pixel.
      if (candidate.segments.size() == 1 && segments[candidate.segments[0]].straight) continue;
      int set_points = 0;
      for (const int s : candidate.segments) {
        set_points += static_cast<int>(segments[s].points.size());
      }
      if (set_points < options.min_points) continue;
      Arc arc;
      for (const int s : candidate.segments) {
        arc.points.insert(arc.points.end(), segments[s].points.begin(), segments[s].points.end());
        arc.chains.insert(arc.chains.end(), segments[s].chains.begin(), segments[s].chains.end());
      }
      arc.ellipse = FitByMethod(options, arc.points);
      if (!arc.ellipse) continue;
      if (!plausible(*arc.ellipse)) {
        // Too loose for max_rms_px but maybe a good prediction: a seed of guided completion.
        if (options.grow && static_cast<int>(search_seeds.size()) < options.grow_max_seeds &&
            arc.ellipse->rms_residual_px <= options.grow_max_rms_px &&
            AxesInRange(options, *arc.ellipse)) {
          search_seeds.push_back(std::move(arc));
        }
        continue;
      }
      for (const int s : candidate.segments) grouped[s] = true;
      arcs.push_back(std::move(arc));
    }
  }
  for (size_t s = 0; s < segments.size(); ++s) {
    if (grouped[s]) continue;
    Arc& arc = segments[s];
    if (!arc.straight && static_cast<int>(arc.points.size()) >= options.min_points) {
      arc.ellipse = FitByMethod(options, arc.points);
      if (arc.ellipse && !plausible(*arc.ellipse)) arc.ellipse.reset();
    }
    arcs.push_back(std::move(arc));
  }
  // Largest first, so that merging grows from the best-supported ellipses.
  std::stable_sort(arcs.begin(), arcs.end(), [](const Arc& a, const Arc& b) {
    return a.points.size() > b.points.size();
  });

  if (options.merge) {
    for (size_t i = 0; i < arcs.size(); ++i) {
      if (arcs[i].absorbed || !arcs[i].ellipse) continue;
      bool grew = true;
      while (grew) {
        grew = false;
        for (size_t j = 0; j < arcs.size(); ++j) {
          if (j == i || arcs[j].absorbed) continue;
          // Cheap test first: the other arc's points near this ellipse, or the other way round.
          bool near =
              RmsResidual(arcs[j].points, arcs[i].ellipse->conic) <= 3.0 * options.max_rms_px;
          if (!near && arcs[j].ellipse) {
            near = RmsResidual(arcs[i].points, arcs[j].ellipse->conic) <= 3.0 * options.max_rms_px;
          }
          if (!near) continue;
          std::vector<Eigen::Vector2d> united = arcs[i].points;
          united.insert(united.end(), arcs[j].points.begin(), arcs[j].points.end());
          const std::optional<Ellipse2d> merged = FitByMethod(options, united);
          if (!merged || !plausible(*merged)) continue;
          arcs[i].points = std::move(united);
          arcs[i].ellipse = merged;
          arcs[i].chains.insert(arcs[i].chains.end(), arcs[j].chains.begin(), arcs[j].chains.end());
          arcs[j].absorbed = true;
          grew = true;
        }
      }
    }
  }

  const auto accepted = [&](const Ellipse2d& e) {
    return e.arc_coverage >= options.min_arc_coverage &&
           e.point_count >= options.min_support_fraction * Perimeter(e);
  };
  // The fraction of the points whose image gradient lies within normal_max_angle_rad of the
  // ellipse's normal there.
  const double min_normal_cos = std::cos(options.normal_max_angle_rad);
  const auto normals_agree = [&](const Ellipse2d& e, const std::vector<Eigen::Vector2d>& points) {
    if (!(options.min_normal_agreement > 0.0) || points.empty()) return true;
    const Conic& q = e.conic;
    int agreeing = 0;
    for (const Eigen::Vector2d& p : points) {
      const cv::Point pixel(static_cast<int>(std::lround(p.x())),
                            static_cast<int>(std::lround(p.y())));
      if (pixel.x < 0 || pixel.y < 0 || pixel.x >= edges.gradient.cols ||
          pixel.y >= edges.gradient.rows) {
        continue;
      }
      const cv::Vec2f g = edges.gradient.at<cv::Vec2f>(pixel);
      const Eigen::Vector2d normal(2 * q[0] * p.x() + q[1] * p.y() + q[3],
                                   q[1] * p.x() + 2 * q[2] * p.y() + q[4]);
      const double norms = std::hypot(g[0], g[1]) * normal.norm();
      if (norms > 0 && std::abs(g[0] * normal.x() + g[1] * normal.y()) >= min_normal_cos * norms) {
        ++agreeing;
      }
    }
    return agreeing >= options.min_normal_agreement * static_cast<double>(points.size());
  };
  // Two ellipses are the same when centres and both semi-axes agree within a pixel (concentric
  // ellipses a few pixels apart stay apart).
  const auto same = [](const Ellipse2d& a, const Ellipse2d& b) {
    return SimilarEllipses(a, b, 1.0);
  };
  std::vector<Ellipse2d> ellipses;
  std::vector<Arc*> to_grow;
  for (Arc& arc : arcs) {
    if (arc.absorbed || !arc.ellipse) continue;
    if (!accepted(*arc.ellipse) || !normals_agree(*arc.ellipse, arc.points)) {
      if (options.grow) to_grow.push_back(&arc);
      continue;
    }
    std::sort(arc.chains.begin(), arc.chains.end());
    arc.chains.erase(std::unique(arc.chains.begin(), arc.chains.end()), arc.chains.end());
    arc.ellipse->chains = arc.chains;
    ellipses.push_back(*arc.ellipse);
  }
  // Guided completion of the arcs too short to be accepted, largest first, then of the search's
  // loose groups.
  // ... and last, of the chain windows (fits the ones above already explain are not grown).
  const auto grow = [&](const Ellipse2d& seed,
                        const std::vector<Eigen::Vector2d>& points,
                        std::vector<int> seed_chains) {
    std::optional<Ellipse2d> grown = GrowEllipse(options, edges, seed, points);
    if (!grown || !AcceptsGrownEllipse(options, *grown) ||
        std::any_of(ellipses.begin(), ellipses.end(), [&](const Ellipse2d& e) {
          return same(e, *grown);
        })) {
      return;
    }
    std::sort(seed_chains.begin(), seed_chains.end());
    seed_chains.erase(std::unique(seed_chains.begin(), seed_chains.end()), seed_chains.end());
    grown->chains = std::move(seed_chains);
    ellipses.push_back(*std::move(grown));
  };
  for (Arc& arc : search_seeds) to_grow.push_back(&arc);
  for (Arc* arc : to_grow) grow(*arc->ellipse, arc->points, arc->chains);
  if (options.grow && options.grow_chain_windows) {
    for (const WindowSeed& seed : ChainWindowSeeds(options, chains, edges, plausible)) {
      if (std::none_of(ellipses.begin(), ellipses.end(), [&](const Ellipse2d& e) {
            return SimilarEllipses(e, seed.fit, kSeedTolerancePx);
          })) {
        grow(seed.fit, seed.points, {seed.chain});
      }
    }
  }
  return ellipses;
}

std::ostream& operator<<(std::ostream& os, const Ellipse2d& ellipse) {
  return os << "Ellipse2d{centre (" << ellipse.centre_px.x() << ", " << ellipse.centre_px.y()
            << "), axes (" << ellipse.semi_axes_px.x() << ", " << ellipse.semi_axes_px.y()
            << ") px, angle " << ellipse.angle_rad << " rad, rms " << ellipse.rms_residual_px
            << " px, coverage " << ellipse.arc_coverage << ", " << ellipse.point_count
            << " points}";
}

}  // namespace palletlab::recog
