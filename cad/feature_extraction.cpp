#include "cad/feature_extraction.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace palletlab::cad {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

void Require(bool condition,
             const std::string& field,
             const std::string& requirement,
             double value) {
  if (condition) return;
  std::ostringstream os;
  os << "FeatureExtractionOptions." << field << " must be " << requirement << ", got " << value
     << " (cad/feature_extraction.cpp)";
  throw std::invalid_argument(os.str());
}

// Maps every vertex to a representative within `tolerance_mm`, with a uniform grid hash (the
// 27 neighbouring cells are searched, so pairs across a cell boundary merge too).
std::vector<int> MergeVertices(const std::vector<Eigen::Vector3d>& vertices_mm,
                               double tolerance_mm,
                               std::vector<Eigen::Vector3d>& merged_mm) {
  const double cell_mm = std::max(tolerance_mm, 1e-12);
  struct CellHash {
    size_t operator()(const std::array<int64_t, 3>& c) const {
      return static_cast<size_t>(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
    }
  };
  std::unordered_map<std::array<int64_t, 3>, std::vector<int>, CellHash> grid;
  std::vector<int> representative(vertices_mm.size());
  merged_mm.clear();
  for (size_t i = 0; i < vertices_mm.size(); ++i) {
    const Eigen::Vector3d& p = vertices_mm[i];
    if (!p.allFinite()) {
      throw std::invalid_argument("ExtractWireframe: vertex " + std::to_string(i) +
                                  " is not finite (cad/feature_extraction.cpp)");
    }
    const std::array<int64_t, 3> cell{static_cast<int64_t>(std::floor(p.x() / cell_mm)),
                                      static_cast<int64_t>(std::floor(p.y() / cell_mm)),
                                      static_cast<int64_t>(std::floor(p.z() / cell_mm))};
    int found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx) {
      for (int dy = -1; dy <= 1 && found < 0; ++dy) {
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it = grid.find({cell[0] + dx, cell[1] + dy, cell[2] + dz});
          if (it == grid.end()) continue;
          for (int m : it->second) {
            if ((merged_mm[m] - p).norm() <= tolerance_mm) {
              found = m;
              break;
            }
          }
        }
      }
    }
    if (found < 0) {
      found = static_cast<int>(merged_mm.size());
      merged_mm.push_back(p);
      grid[cell].push_back(found);
    }
    representative[i] = found;
  }
  return representative;
}

uint64_t EdgeKey(int a, int b) {
  const auto lo = static_cast<uint64_t>(std::min(a, b));
  const auto hi = static_cast<uint64_t>(std::max(a, b));
  return (lo << 32) | hi;
}

struct CircleFit {
  Circle3d circle;
  double max_residual_mm = 0.0;
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();  // in-plane basis, with v = normal × u
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();
};

// Least-squares 3-D circle through `points_mm`: plane by PCA, then the algebraic (Kåsa) circle in
// that plane refined by Gauss-Newton on the geometric distances. Hand-written because neither
// Eigen nor OpenCV fits a circle to 3-D points; nullopt when the points are (nearly) collinear.
std::optional<CircleFit> FitCircle(const std::vector<Eigen::Vector3d>& points_mm) {
  const int n = static_cast<int>(points_mm.size());
  if (n < 3) return std::nullopt;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points_mm) centroid += p;
  centroid /= n;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points_mm)
    covariance += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
  // Eigenvalues ascending: the smallest spread is the plane normal; a second one near zero means
  // the points lie on a line.
  if (eigen.eigenvalues()(1) <= 1e-12 * eigen.eigenvalues()(2) || eigen.eigenvalues()(2) <= 0.0) {
    return std::nullopt;
  }
  CircleFit fit;
  const Eigen::Vector3d normal = eigen.eigenvectors().col(0).normalized();
  fit.u = eigen.eigenvectors().col(2).normalized();
  fit.v = normal.cross(fit.u);
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  std::vector<Eigen::Vector2d> planar(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = points_mm[i] - centroid;
    planar[i] = Eigen::Vector2d(d.dot(fit.u), d.dot(fit.v));
    a.row(i) << planar[i].x(), planar[i].y(), 1.0;
    b(i) = -planar[i].squaredNorm();
  }
  const Eigen::Vector3d def = a.colPivHouseholderQr().solve(b);
  Eigen::Vector2d centre(-0.5 * def(0), -0.5 * def(1));
  const double r_squared = centre.squaredNorm() - def(2);
  if (!(r_squared > 0.0)) return std::nullopt;
  double radius = std::sqrt(r_squared);
  for (int iteration = 0; iteration < 20; ++iteration) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (const Eigen::Vector2d& q : planar) {
      const Eigen::Vector2d d = q - centre;
      const double distance = d.norm();
      if (distance <= 0.0) continue;
      const Eigen::Vector3d jacobian(-d.x() / distance, -d.y() / distance, -1.0);
      jtj += jacobian * jacobian.transpose();
      jtr += jacobian * (distance - radius);
    }
    const Eigen::Vector3d step = -jtj.ldlt().solve(jtr);
    if (!step.allFinite()) break;
    centre += step.head<2>();
    radius += step(2);
    if (step.norm() <= 1e-13 * std::max(1.0, radius)) break;
  }
  if (!(radius > 0.0) || !std::isfinite(radius)) return std::nullopt;
  fit.circle.centre_mm = centroid + centre.x() * fit.u + centre.y() * fit.v;
  fit.circle.normal = normal;
  fit.circle.radius_mm = radius;
  for (const Eigen::Vector3d& p : points_mm) {
    const Eigen::Vector3d d = p - fit.circle.centre_mm;
    const double height = d.dot(normal);
    const double radial = (d - height * normal).norm() - radius;
    fit.max_residual_mm = std::max(fit.max_residual_mm, std::hypot(height, radial));
  }
  return fit;
}

// Signed angles between consecutive points seen from the circle centre, rad.
std::vector<double> AngleSteps(const CircleFit& fit, const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> steps;
  for (size_t i = 1; i < points.size(); ++i) {
    const Eigen::Vector3d a = points[i - 1] - fit.circle.centre_mm;
    const Eigen::Vector3d b = points[i] - fit.circle.centre_mm;
    const Eigen::Vector2d pa(a.dot(fit.u), a.dot(fit.v));
    const Eigen::Vector2d pb(b.dot(fit.u), b.dot(fit.v));
    steps.push_back(std::atan2(pa.x() * pb.y() - pa.y() * pb.x(), pa.dot(pb)));
  }
  return steps;
}

// An arc of a fitted circle: every step turns the same way and by at most `max_step_rad` (a
// longer step is a straight edge whose end points happen to lie on the circle). Returns the span.
std::optional<double> ArcSpan(const CircleFit& fit,
                              const std::vector<Eigen::Vector3d>& points,
                              double max_step_rad) {
  const std::vector<double> steps = AngleSteps(fit, points);
  double span = 0.0;
  for (double s : steps) {
    if (std::abs(s) > max_step_rad || s * steps.front() <= 0.0) return std::nullopt;
    span += s;
  }
  return std::abs(span);
}

double TurningAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d d1 = b - a;
  const Eigen::Vector3d d2 = c - b;
  return std::atan2(d1.cross(d2).norm(), d1.dot(d2));
}

double DistanceToLine(const Eigen::Vector3d& p,
                      const Eigen::Vector3d& a,
                      const Eigen::Vector3d& b) {
  const Eigen::Vector3d direction = (b - a).normalized();
  const Eigen::Vector3d d = p - a;
  return (d - d.dot(direction) * direction).norm();
}

// The sign of a circle normal carries no meaning; fix it so equal circles compare equal.
Eigen::Vector3d CanonicalNormal(const Eigen::Vector3d& normal) {
  Eigen::Index largest = 0;
  normal.cwiseAbs().maxCoeff(&largest);
  return normal(largest) < 0.0 ? Eigen::Vector3d(-normal) : normal;
}

struct Arc {
  CircleFit fit;
  double span_rad = 0.0;
  std::vector<Eigen::Vector3d> points_mm;
};

class Extractor {
 public:
  Extractor(const FeatureExtractionOptions& options, std::vector<Eigen::Vector3d> vertices_mm)
      : options_(options), vertices_mm_(std::move(vertices_mm)) {}

  // Splits the crease polyline `chain` (vertex ids; closed when first == last) into lines and arcs.
  void AddChain(std::vector<int> chain) {
    const bool closed = chain.size() > 2 && chain.front() == chain.back();
    if (closed) {
      std::vector<int> loop(chain.begin(), chain.end() - 1);
      const int m = static_cast<int>(loop.size());
      // A corner-free closed loop that fits one circle is a full circle.
      if (auto fit = FitCircle(Points(loop));
          fit && FitsCircle(*fit) && m >= options_.min_circle_segments) {
        std::vector<Eigen::Vector3d> points = Points(loop);
        points.push_back(points.front());
        if (ArcSpan(*fit, points, options_.corner_angle_deg * kDegToRad)) {
          arcs_.push_back(Arc{*fit, 2.0 * std::numbers::pi, std::move(points)});
          return;
        }
      }
      // Otherwise open the loop at its sharpest vertex, a corner or a line-arc transition.
      int start = 0;
      double sharpest = -1.0;
      for (int i = 0; i < m; ++i) {
        const double turn = TurningAngle(vertices_mm_[loop[(i + m - 1) % m]],
                                         vertices_mm_[loop[i]],
                                         vertices_mm_[loop[(i + 1) % m]]);
        if (turn > sharpest) {
          sharpest = turn;
          start = i;
        }
      }
      std::rotate(loop.begin(), loop.begin() + start, loop.end());
      loop.push_back(loop.front());
      chain = std::move(loop);
    }
    // Split at corners.
    std::vector<int> piece{chain.front()};
    for (size_t i = 1; i < chain.size(); ++i) {
      piece.push_back(chain[i]);
      if (i + 1 < chain.size() &&
          TurningAngle(vertices_mm_[chain[i - 1]],
                       vertices_mm_[chain[i]],
                       vertices_mm_[chain[i + 1]]) > options_.corner_angle_deg * kDegToRad) {
        AddPiece(piece);
        piece = {chain[i]};
      }
    }
    AddPiece(piece);
  }

  std::vector<std::pair<int, int>>& Lines() { return lines_; }
  std::vector<Arc>& Arcs() { return arcs_; }
  int PolylineRunsRemoved() const { return polyline_runs_removed_; }

 private:
  std::vector<Eigen::Vector3d> Points(const std::vector<int>& ids,
                                      size_t first = 0,
                                      size_t last = std::string::npos) const {
    last = std::min(last, ids.size() - 1);
    std::vector<Eigen::Vector3d> points;
    for (size_t i = first; i <= last; ++i) points.push_back(vertices_mm_[ids[i]]);
    return points;
  }

  bool FitsCircle(const CircleFit& fit) const {
    return fit.max_residual_mm <=
           options_.circle_tolerance_mm + options_.circle_relative_tolerance * fit.circle.radius_mm;
  }

  // A corner-free open polyline: maximal straight runs first, then consecutive runs grouped
  // greedily into the longest arc that still fits a circle.
  void AddPiece(const std::vector<int>& piece) {
    std::vector<std::pair<size_t, size_t>> runs;  // [first, last] indices into piece
    for (size_t s = 0; s + 1 < piece.size();) {
      size_t e = s + 1;
      while (e + 1 < piece.size()) {
        bool straight = true;
        for (size_t k = s + 1; k <= e && straight; ++k) {
          straight = DistanceToLine(vertices_mm_[piece[k]],
                                    vertices_mm_[piece[s]],
                                    vertices_mm_[piece[e + 1]]) <= options_.line_tolerance_mm;
        }
        if (!straight) break;
        ++e;
      }
      runs.emplace_back(s, e);
      s = e;
    }
    const double max_step_rad = options_.corner_angle_deg * kDegToRad;
    for (size_t i = 0; i < runs.size();) {
      std::optional<Arc> best;
      size_t best_end = i;
      for (size_t j = i + 1; j < runs.size(); ++j) {
        std::vector<Eigen::Vector3d> points = Points(piece, runs[i].first, runs[j].second);
        const auto fit = FitCircle(points);
        const bool enough =
            static_cast<int>(runs[j].second - runs[i].first) >= options_.min_circle_segments;
        if (!fit || !FitsCircle(*fit)) break;
        const auto span = ArcSpan(*fit, points, max_step_rad);
        if (!span) break;
        if (enough) {
          best = Arc{*fit, *span, std::move(points)};
          best_end = j;
        }
      }
      if (best) {
        FlushPolyline();
        arcs_.push_back(std::move(*best));
        i = best_end + 1;
      } else {
        pending_lines_.emplace_back(piece[runs[i].first], piece[runs[i].second]);
        ++i;
      }
    }
    FlushPolyline();
  }

  // Consecutive straight runs joined without a corner are kept as lines, unless there are at
  // least `min_polyline_runs` of them: then they tessellate a curve that is not a circle, and are
  // removed as the PDM's polylines are (thesis §7.2.3).
  void FlushPolyline() {
    if (options_.min_polyline_runs > 0 &&
        static_cast<int>(pending_lines_.size()) >= options_.min_polyline_runs) {
      polyline_runs_removed_ += static_cast<int>(pending_lines_.size());
    } else {
      lines_.insert(lines_.end(), pending_lines_.begin(), pending_lines_.end());
    }
    pending_lines_.clear();
  }

  const FeatureExtractionOptions& options_;
  std::vector<Eigen::Vector3d> vertices_mm_;
  std::vector<std::pair<int, int>> lines_;
  std::vector<std::pair<int, int>> pending_lines_;  // straight runs since the last arc or corner
  std::vector<Arc> arcs_;
  int polyline_runs_removed_ = 0;
};

}  // namespace

void FeatureExtractionOptions::Check() const {
  Require(crease_angle_deg > 0.0 && crease_angle_deg < 180.0,
          "crease_angle_deg",
          "in (0, 180)",
          crease_angle_deg);
  Require(vertex_merge_tolerance_mm >= 0.0,
          "vertex_merge_tolerance_mm",
          ">= 0",
          vertex_merge_tolerance_mm);
  Require(corner_angle_deg > 0.0 && corner_angle_deg < 180.0,
          "corner_angle_deg",
          "in (0, 180)",
          corner_angle_deg);
  Require(line_tolerance_mm > 0.0, "line_tolerance_mm", "> 0", line_tolerance_mm);
  Require(circle_tolerance_mm >= 0.0, "circle_tolerance_mm", ">= 0", circle_tolerance_mm);
  Require(circle_relative_tolerance >= 0.0,
          "circle_relative_tolerance",
          ">= 0",
          circle_relative_tolerance);
  Require(circle_tolerance_mm > 0.0 || circle_relative_tolerance > 0.0,
          "circle_tolerance_mm",
          "> 0 when circle_relative_tolerance is 0",
          circle_tolerance_mm);
  Require(min_circle_segments >= 3, "min_circle_segments", ">= 3", min_circle_segments);
  Require(min_polyline_runs >= 0, "min_polyline_runs", ">= 0", min_polyline_runs);
  Require(min_arc_span_deg >= 0.0 && min_arc_span_deg <= 360.0,
          "min_arc_span_deg",
          "in [0, 360]",
          min_arc_span_deg);
  Require(min_feature_length_mm >= 0.0, "min_feature_length_mm", ">= 0", min_feature_length_mm);
}

FeatureExtractionResult ExtractWireframe(const FeatureExtractionOptions& options,
                                         const TriangleMesh& mesh) {
  options.Check();
  FeatureExtractionResult result;

  // 1. One vertex per position, degenerate triangles dropped.
  std::vector<Eigen::Vector3d> vertices_mm;
  const std::vector<int> representative =
      MergeVertices(mesh.vertices_mm, options.vertex_merge_tolerance_mm, vertices_mm);
  const int vertex_count = static_cast<int>(mesh.vertices_mm.size());
  std::vector<Eigen::Vector3i> triangles;
  std::vector<Eigen::Vector3d> normals;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    Eigen::Vector3i tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri(k) < 0 || tri(k) >= vertex_count) {
        throw std::invalid_argument("ExtractWireframe: triangle " + std::to_string(t) +
                                    " has vertex index " + std::to_string(tri(k)) +
                                    " out of range (cad/feature_extraction.cpp)");
      }
      tri(k) = representative[tri(k)];
    }
    if (tri(0) == tri(1) || tri(1) == tri(2) || tri(2) == tri(0)) continue;
    const Eigen::Vector3d n = (vertices_mm[tri(1)] - vertices_mm[tri(0)])
                                  .cross(vertices_mm[tri(2)] - vertices_mm[tri(0)]);
    if (!(n.norm() > 0.0)) continue;
    triangles.push_back(tri);
    normals.push_back(n.normalized());
  }

  // 2. Creases: boundary and non-manifold edges, and edges whose two triangles' normals differ by
  // more than the crease angle. Triangles wound inconsistently (both traverse the edge the same
  // way) have one normal reversed.
  struct EdgeUse {
    int triangle;
    bool forward;  // traversed from the lower to the higher vertex id
  };
  std::unordered_map<uint64_t, std::vector<EdgeUse>> edge_uses;
  edge_uses.reserve(triangles.size() * 2);
  for (size_t t = 0; t < triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[t](k);
      const int b = triangles[t]((k + 1) % 3);
      edge_uses[EdgeKey(a, b)].push_back(EdgeUse{static_cast<int>(t), a < b});
    }
  }
  const double cos_crease = std::cos(options.crease_angle_deg * kDegToRad);
  std::vector<std::vector<int>> neighbours(vertices_mm.size());
  for (const auto& [key, uses] : edge_uses) {
    bool crease = uses.size() != 2;
    if (!crease) {
      const double sign = uses[0].forward == uses[1].forward ? -1.0 : 1.0;
      crease = sign * normals[uses[0].triangle].dot(normals[uses[1].triangle]) < cos_crease;
    }
    if (!crease) continue;
    const int a = static_cast<int>(key >> 32);
    const int b = static_cast<int>(key & 0xffffffffULL);
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
    ++result.crease_edges;
  }
  // Deterministic walks whatever the hash order.
  for (std::vector<int>& n : neighbours) std::sort(n.begin(), n.end());

  // 3. Chains between vertices of degree ≠ 2, then the closed loops that remain.
  std::unordered_map<uint64_t, bool> visited;
  Extractor extractor(options, vertices_mm);
  auto walk = [&](int start, int next) {
    std::vector<int> chain{start};
    int previous = start;
    int current = next;
    visited[EdgeKey(previous, current)] = true;
    while (true) {
      chain.push_back(current);
      if (current == start || neighbours[current].size() != 2) break;
      const int following =
          neighbours[current][0] == previous ? neighbours[current][1] : neighbours[current][0];
      if (visited[EdgeKey(current, following)]) break;
      previous = current;
      current = following;
      visited[EdgeKey(previous, current)] = true;
    }
    ++result.chains;
    extractor.AddChain(std::move(chain));
  };
  for (int v = 0; v < static_cast<int>(vertices_mm.size()); ++v) {
    if (neighbours[v].empty() || neighbours[v].size() == 2) continue;
    for (int w : neighbours[v]) {
      if (!visited[EdgeKey(v, w)]) walk(v, w);
    }
  }
  for (int v = 0; v < static_cast<int>(vertices_mm.size()); ++v) {
    for (int w : neighbours[v]) {
      if (!visited[EdgeKey(v, w)]) walk(v, w);
    }
  }

  // 4. Arcs of one circle merged; a circle kept when its arcs span enough of it.
  std::vector<Arc>& arcs = extractor.Arcs();
  std::vector<bool> grouped(arcs.size(), false);
  std::vector<Circle3d> circles;
  for (size_t i = 0; i < arcs.size(); ++i) {
    if (grouped[i]) continue;
    const Circle3d& reference = arcs[i].fit.circle;
    const double tolerance_mm =
        options.circle_tolerance_mm + options.circle_relative_tolerance * reference.radius_mm;
    std::vector<Eigen::Vector3d> points;
    double span_rad = 0.0;
    for (size_t j = i; j < arcs.size(); ++j) {
      const Circle3d& other = arcs[j].fit.circle;
      if (grouped[j] || (other.centre_mm - reference.centre_mm).norm() > tolerance_mm ||
          std::abs(other.radius_mm - reference.radius_mm) > tolerance_mm ||
          std::abs(other.normal.dot(reference.normal)) <
              std::cos(options.corner_angle_deg * kDegToRad / 10.0)) {
        continue;
      }
      grouped[j] = true;
      span_rad += arcs[j].span_rad;
      points.insert(points.end(), arcs[j].points_mm.begin(), arcs[j].points_mm.end());
    }
    if (span_rad < options.min_arc_span_deg * kDegToRad - 1e-9) {
      ++result.arcs_dropped;
      continue;
    }
    const auto fit = FitCircle(points);
    Circle3d circle = fit ? fit->circle : reference;
    circle.normal = CanonicalNormal(circle.normal);
    if (2.0 * circle.radius_mm < options.min_feature_length_mm) {
      ++result.short_features_removed;
      continue;
    }
    circles.push_back(circle);
  }

  // 5. Lines: collinear lines meeting at a vertex no other line uses become one; short lines go.
  std::vector<std::pair<int, int>> lines = extractor.Lines();
  bool merged = true;
  while (merged) {
    merged = false;
    std::map<int, std::vector<int>> incident;  // ordered: deterministic merges
    for (int e = 0; e < static_cast<int>(lines.size()); ++e) {
      incident[lines[e].first].push_back(e);
      incident[lines[e].second].push_back(e);
    }
    for (const auto& [v, edges] : incident) {
      if (edges.size() != 2) continue;
      const std::pair<int, int>& l0 = lines[edges[0]];
      const std::pair<int, int>& l1 = lines[edges[1]];
      const int a = l0.first == v ? l0.second : l0.first;
      const int b = l1.first == v ? l1.second : l1.first;
      if (a == b || DistanceToLine(vertices_mm[v], vertices_mm[a], vertices_mm[b]) >
                        options.line_tolerance_mm) {
        continue;
      }
      // Both directions from v must point apart (v between a and b).
      if ((vertices_mm[a] - vertices_mm[v]).dot(vertices_mm[b] - vertices_mm[v]) >= 0.0) continue;
      lines[edges[0]] = {a, b};
      lines.erase(lines.begin() + edges[1]);
      merged = true;
      break;
    }
  }
  std::vector<int> model_index(vertices_mm.size(), -1);
  WireframeModel& model = result.model;
  for (const auto& [a, b] : lines) {
    if ((vertices_mm[a] - vertices_mm[b]).norm() < options.min_feature_length_mm) {
      ++result.short_features_removed;
      continue;
    }
    for (int v : {a, b}) {
      if (model_index[v] < 0) {
        model_index[v] = static_cast<int>(model.vertices_mm.size());
        model.vertices_mm.push_back(vertices_mm[v]);
      }
    }
    model.edges.push_back(WireframeEdge{.start = model_index[a], .end = model_index[b]});
  }
  model.circles = std::move(circles);
  result.polyline_runs_removed = extractor.PolylineRunsRemoved();
  result.lines = static_cast<int>(model.edges.size());
  result.circles = static_cast<int>(model.circles.size());
  return result;
}

std::ostream& operator<<(std::ostream& os, const FeatureExtractionResult& result) {
  return os << "FeatureExtractionResult{" << result.model
            << ", crease_edges=" << result.crease_edges << ", chains=" << result.chains
            << ", lines=" << result.lines << ", circles=" << result.circles
            << ", arcs_dropped=" << result.arcs_dropped
            << ", polyline_runs_removed=" << result.polyline_runs_removed
            << ", short_features_removed=" << result.short_features_removed << "}";
}

}  // namespace palletlab::cad
