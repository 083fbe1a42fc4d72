#include "recog/hypothesis_testing.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

namespace palletlab::recog {
namespace {

// Signed distance of `point` to the torus of thickness r around `circle` (eq. 72–76).
double TorusDistance(const cad::Circle3d& circle,
                     const Eigen::Vector3d& unit_normal,
                     const Eigen::Vector3d& point,
                     double r) {
  const Eigen::Vector3d offset = point - circle.centre_mm;
  const double d1 = unit_normal.dot(offset);             // to the plane
  const double d2 = (offset - d1 * unit_normal).norm();  // to the axis
  const double d3 = d2 - circle.radius_mm;               // to the cylinder
  return std::sqrt(d1 * d1 + d3 * d3) - r;               // d4 − r
}

// How far the middle of an observed straight edge may lie from a model circle it is to be a
// chord of, as a fraction of r (MatchEdgeToCircles).
constexpr double kChordMiddleFraction = 0.6;

// The point of `circle` nearest `point`.
Eigen::Vector3d NearestOnCircle(const cad::Circle3d& circle,
                                const Eigen::Vector3d& unit_normal,
                                const Eigen::Vector3d& point) {
  const Eigen::Vector3d offset = point - circle.centre_mm;
  const Eigen::Vector3d radial = offset - unit_normal.dot(offset) * unit_normal;
  const Eigen::Vector3d u = radial.isZero() ? unit_normal.unitOrthogonal() : radial.normalized();
  return circle.centre_mm + circle.radius_mm * u;
}

// MatcherOptions::edges_on_circles: an observed straight edge (part frame, a → b) as a chord of
// a model circle, when its end points lie inside the torus of thickness r (eq. 72–76) and its
// middle within kChordMiddleFraction · r of the circle (a chord of length L is L²/8R off it
// there): the 20 mm sides of a hexagon inscribed in a Ø40 circle, 2.7 mm off it, are no rim of
// a Ø40 sleeve. Its distance (as the sum of two end-point distances of a straight match) counts
// the middle twice, so that where a model edge fits as well the closer fit decides (eq. 84's
// tie-break). Replaces the best match so far (overlap, distance, model points paired with a
// and b) when it explains more of the edge, or as much at a smaller distance; returns whether
// it did.
bool MatchEdgeToCircles(const MatcherModel& model,
                        const Eigen::Vector3d& a_obs,
                        const Eigen::Vector3d& b_obs,
                        double r,
                        double& best_overlap,
                        double& best_distance,
                        Eigen::Vector3d& best_a,
                        Eigen::Vector3d& best_b) {
  const double length = (b_obs - a_obs).norm();
  bool replaced = false;
  for (const cad::Circle3d& circle : model.wireframe.circles) {
    const Eigen::Vector3d n = circle.normal.normalized();
    const double da = TorusDistance(circle, n, a_obs, r);
    const double db = TorusDistance(circle, n, b_obs, r);
    const double dm = TorusDistance(circle, n, 0.5 * (a_obs + b_obs), kChordMiddleFraction * r);
    if (da >= 0.0 || db >= 0.0 || dm >= 0.0) continue;
    const double distance = (da + r) + (db + r) + 2.0 * (dm + kChordMiddleFraction * r);
    if (length > best_overlap + 1e-9 ||
        (length > best_overlap - 1e-9 && length > 0.0 && distance < best_distance)) {
      best_overlap = length;
      best_distance = distance;
      best_a = NearestOnCircle(circle, n, a_obs);
      best_b = NearestOnCircle(circle, n, b_obs);
      replaced = true;
    }
  }
  return replaced;
}

// A ball (part frame) that holds every point an observed edge's end point may lie at to be matched
// by `lines` (model edges and silhouette lines) or the model's circles, less r: the points of each
// line between the end-point limits (eq. 69–70 allow the projection to run from −lower to upper
// of the line's length) and the circles. An observed edge with an end point farther than
// radius + r from the centre matches nothing (eq. 67–68 ask both ends within r of the line, and a
// chord's ends lie in the torus of thickness r): skipping it changes no result, and on a
// cluttered pallet most of a scene's edges lie elsewhere.
struct MatchReach {
  Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();
  double radius_mm = 0.0;
};

template <typename ForEachLine>
MatchReach ReachOf(const MatcherOptions& options,
                   const MatcherModel& model,
                   const ForEachLine& for_each_line) {
  // Points with a radius each: extended line ends (0) and circles (their radius).
  std::vector<std::pair<Eigen::Vector3d, double>> balls;
  for_each_line([&](const ModelLine& line) {
    const Eigen::Vector3d along = line.end_mm - line.start_mm;
    balls.emplace_back(line.start_mm - options.lower_end_point_limit * along, 0.0);
    balls.emplace_back(line.start_mm + options.upper_end_point_limit * along, 0.0);
  });
  for (const cad::Circle3d& circle : model.wireframe.circles)
    balls.emplace_back(circle.centre_mm, circle.radius_mm);
  MatchReach reach;
  if (balls.empty()) return reach;
  Eigen::AlignedBox3d box;
  for (const auto& [point, radius] : balls) {
    box.extend(point - Eigen::Vector3d::Constant(radius));
    box.extend(point + Eigen::Vector3d::Constant(radius));
  }
  reach.centre_mm = box.center();
  for (const auto& [point, radius] : balls)
    reach.radius_mm = std::max(reach.radius_mm, (point - reach.centre_mm).norm() + radius);
  return reach;
}

}  // namespace

PreparedObservation PrepareObservation(const MatcherOptions& options,
                                       const ObservedWireframe& observed,
                                       const Eigen::Vector3d& viewpoint_mm) {
  options.Check();
  PreparedObservation prepared;
  prepared.viewpoint_mm = viewpoint_mm;
  for (const ObservedEdge& edge : observed.edges) {
    const Eigen::Vector3d a = observed.vertices_mm.at(edge.start);
    const Eigen::Vector3d b = observed.vertices_mm.at(edge.end);
    prepared.edge_starts_mm.push_back(a);
    prepared.edge_ends_mm.push_back(b);
    prepared.feature_lengths_mm.push_back((b - a).norm());
  }
  for (const ObservedCircle& observed_circle : observed.circles) {
    const cad::Circle3d& circle = observed_circle.circle;
    const Eigen::Vector3d n = circle.normal.normalized();
    const Eigen::Vector3d u = n.unitOrthogonal();
    const Eigen::Vector3d w = n.cross(u);
    std::vector<Eigen::Vector3d> points;
    for (int k = 0; k <= options.circle_segments; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / options.circle_segments;
      points.push_back(circle.centre_mm +
                       circle.radius_mm * (std::cos(angle) * u + std::sin(angle) * w));
    }
    prepared.circle_points_mm.push_back(std::move(points));
    prepared.circle_radii_mm.push_back(circle.radius_mm);
    prepared.circle_centres_mm.push_back(circle.centre_mm);
    prepared.circle_normals.push_back(n);
    prepared.feature_lengths_mm.push_back(2.0 * std::numbers::pi * circle.radius_mm);
  }
  for (const double length : prepared.feature_lengths_mm) prepared.total_length_mm += length;
  return prepared;
}

double LowestHeightAboveTable(const MatcherModel& model,
                              const Eigen::Isometry3d& cam_from_part,
                              const TablePlane& table_in_cam) {
  const Eigen::Isometry3d part_from_cam = cam_from_part.inverse();
  const Eigen::Vector3d up_in_part = part_from_cam.linear() * table_in_cam.normal();
  const Eigen::Vector3d table_point_in_part =
      part_from_cam * (-table_in_cam.offset() * table_in_cam.normal());
  return LowestHeight(model, up_in_part, table_point_in_part);
}

bool WithinTableLimits(const MatcherOptions& options, double lowest_height_mm) {
  return lowest_height_mm > -options.table_below_factor * options.scale_mm &&
         lowest_height_mm < options.table_above_factor * options.scale_mm;
}

HypothesisMatch TestHypothesis(const MatcherOptions& options,
                               const PreparedObservation& observation,
                               const MatcherModel& model,
                               const Eigen::Isometry3d& cam_from_part,
                               const std::optional<TablePlane>& table_in_cam) {
  const Eigen::Isometry3d part_from_cam = cam_from_part.inverse();
  const double r = options.scale_mm;
  const size_t edge_count = observation.edge_starts_mm.size();
  HypothesisMatch match;
  match.evidence_mm.assign(observation.feature_lengths_mm.size(), 0.0);

  double distance_sum = 0.0;  // Σ mean distance × matched length

  // The model's straight edges and, not in the thesis, the silhouette lines of its cylinders at
  // this pose (a lying cylinder shows two straight edges no wireframe edge stands for).
  std::vector<ModelLine> limbs;
  if (options.use_silhouettes && !model.cylinders.empty())
    limbs = LimbLines(model, part_from_cam * observation.viewpoint_mm);
  const auto for_each_line = [&](const auto& body) {
    for (const ModelLine& line : model.lines) body(line);
    for (const ModelLine& line : limbs) body(line);
  };

  // Straight edges (§5.5.2): the best model edge for each observed edge.
  const MatchReach reach = ReachOf(options, model, for_each_line);
  // The margin covers rounding (a micrometre; features are millimetres apart).
  const double max_reach = reach.radius_mm + r + 1e-3;
  for (size_t e = 0; e < edge_count; ++e) {
    const Eigen::Vector3d a_obs = part_from_cam * observation.edge_starts_mm[e];
    const Eigen::Vector3d b_obs = part_from_cam * observation.edge_ends_mm[e];
    if ((a_obs - reach.centre_mm).norm() >= max_reach ||
        (b_obs - reach.centre_mm).norm() >= max_reach) {
      continue;
    }
    double best_overlap = 0.0;
    double best_distance = 0.0;
    Eigen::Vector3d best_a = Eigen::Vector3d::Zero();
    Eigen::Vector3d best_b = Eigen::Vector3d::Zero();
    bool best_is_limb = false;
    for_each_line([&](const ModelLine& line) {
      const Eigen::Vector3d v = (line.end_mm - line.start_mm) / line.length_mm;  // eq. 64
      const double lambda_a = (a_obs - line.start_mm).dot(v);                    // eq. 65
      const double lambda_b = (b_obs - line.start_mm).dot(v);
      const Eigen::Vector3d a_proj = line.start_mm + lambda_a * v;  // eq. 66
      const Eigen::Vector3d b_proj = line.start_mm + lambda_b * v;
      if ((a_obs - a_proj).norm() >= r || (b_obs - b_proj).norm() >= r) return;  // eq. 67–68
      const double t_low = std::min(lambda_a, lambda_b) / line.length_mm;
      const double t_high = std::max(lambda_a, lambda_b) / line.length_mm;
      if (t_low <= -options.lower_end_point_limit || t_high >= options.upper_end_point_limit) {
        return;  // eq. 69–70
      }
      // eq. 71, limited to the model edge so that support never exceeds the model length.
      const double overlap = (std::min(t_high, 1.0) - std::max(t_low, 0.0)) * line.length_mm;
      // Ties (parallel model edges both containing the observed one, e.g. at a chamfer) go to
      // the nearer edge.
      const double distance = (a_obs - a_proj).norm() + (b_obs - b_proj).norm();
      if (overlap > best_overlap + 1e-9 ||
          (overlap > best_overlap - 1e-9 && overlap > 0.0 && distance < best_distance)) {
        best_overlap = overlap;
        best_distance = distance;
        best_is_limb = line.edge < 0;
        // An end point near a model vertex is paired with the vertex itself (a corner fixes
        // the position along the edge too); otherwise with its projection (eq. 66). A
        // silhouette line ends at no corner.
        const double snap = line.edge >= 0 ? options.vertex_pair_distance_mm : 0.0;
        best_a = (a_obs - line.start_mm).norm() < snap ? line.start_mm
                 : (a_obs - line.end_mm).norm() < snap ? line.end_mm
                                                       : a_proj;
        best_b = (b_obs - line.start_mm).norm() < snap ? line.start_mm
                 : (b_obs - line.end_mm).norm() < snap ? line.end_mm
                                                       : b_proj;
      }
    });
    if (options.edges_on_circles &&
        MatchEdgeToCircles(model, a_obs, b_obs, r, best_overlap, best_distance, best_a, best_b)) {
      best_is_limb = false;
    }
    if (best_overlap <= 0.0) continue;
    ++match.matched_edges;
    match.support_mm += best_overlap;
    if (best_is_limb) match.limb_support_mm += best_overlap;
    match.evidence_mm[e] = best_overlap;
    distance_sum += 0.5 * best_distance * best_overlap;
    match.model_points_mm.push_back(best_a);
    match.observed_points_mm.push_back(observation.edge_starts_mm[e]);
    match.model_points_mm.push_back(best_b);
    match.observed_points_mm.push_back(observation.edge_ends_mm[e]);
    match.weights.push_back(0.5 * best_overlap);
    match.weights.push_back(0.5 * best_overlap);
  }

  // Circles (§5.5.3): the best model circle for each observed circle.
  for (size_t c = 0; c < observation.circle_points_mm.size(); ++c) {
    std::vector<Eigen::Vector3d> points;
    points.reserve(observation.circle_points_mm[c].size());
    for (const Eigen::Vector3d& p : observation.circle_points_mm[c])
      points.push_back(part_from_cam * p);
    const double observed_radius = observation.circle_radii_mm[c];
    double best_length = 0.0;
    double best_distance = 0.0;
    int best_circle = -1;
    for (size_t m = 0; m < model.wireframe.circles.size(); ++m) {
      const cad::Circle3d& circle = model.wireframe.circles[m];
      const double ratio = circle.radius_mm / observed_radius;  // eq. 77
      if (!(ratio > 1.0 / options.max_radius_ratio && ratio < options.max_radius_ratio)) continue;
      const Eigen::Vector3d n = circle.normal.normalized();
      double length = 0.0;
      // Σ distance to the circle × segment length: breaks ties between concentric circles.
      double distance = 0.0;
      double previous_distance = TorusDistance(circle, n, points.front(), r);
      for (size_t k = 1; k < points.size(); ++k) {
        const double d = TorusDistance(circle, n, points[k], r);
        if (d < 0.0 && previous_distance < 0.0) {
          const double segment = (points[k] - points[k - 1]).norm();
          length += segment;  // eq. 78
          distance += (d + r) * segment;
        }
        previous_distance = d;
      }
      if (length > best_length + 1e-9 ||
          (length > best_length - 1e-9 && length > 0.0 && distance < best_distance)) {
        best_length = length;
        best_distance = distance;
        best_circle = static_cast<int>(m);
      }
    }
    if (best_circle < 0) continue;
    ++match.matched_circles;
    match.support_mm += best_length;
    match.evidence_mm[edge_count + c] = best_length;
    distance_sum += best_distance;
    // Point pairs (§5.8), differing from the thesis's segment end points: the centre and the
    // axis point c + R n, which fix the circle's position and tilt in one step, and one point on
    // the circle at the current rotation with a small weight, so that a single circle still
    // gives three points. Closest points on the circle would resist every rotation about the
    // circle's axis (their pairing is fixed during a fit) and converge slowly.
    const cad::Circle3d& circle = model.wireframe.circles[best_circle];
    const Eigen::Vector3d n = circle.normal.normalized();
    const double sign =
        (cam_from_part.linear() * n).dot(observation.circle_normals[c]) >= 0.0 ? 1.0 : -1.0;
    const Eigen::Vector3d u = n.unitOrthogonal();
    match.model_points_mm.push_back(circle.centre_mm);
    match.observed_points_mm.push_back(observation.circle_centres_mm[c]);
    match.weights.push_back(0.5 * best_length);
    match.model_points_mm.push_back(circle.centre_mm + circle.radius_mm * sign * n);
    match.observed_points_mm.push_back(observation.circle_centres_mm[c] +
                                       circle.radius_mm * observation.circle_normals[c]);
    match.weights.push_back(0.5 * best_length);
    match.model_points_mm.push_back(circle.centre_mm + circle.radius_mm * u);
    match.observed_points_mm.push_back(observation.circle_centres_mm[c] +
                                       circle.radius_mm * (cam_from_part.linear() * u));
    match.weights.push_back(1e-4 * best_length);
  }

  if (match.support_mm > 0.0) match.mean_distance_mm = distance_sum / match.support_mm;

  // World information (§5.7.2): the lowest model point relative to the table.
  if (table_in_cam) {
    const double lowest = LowestHeightAboveTable(model, cam_from_part, *table_in_cam);
    match.lowest_height_mm = lowest;
    match.within_table_limits = WithinTableLimits(options, lowest);
    // eq. 87 for the lowest point, the one that decides whether the part rests on the table.
    match.table_score = lowest < 0.0 ? options.table_weight_below * lowest * lowest
                                     : options.table_weight_above * lowest * lowest;
  }
  return match;
}

std::ostream& operator<<(std::ostream& os, const HypothesisMatch& match) {
  os << "HypothesisMatch{support " << match.support_mm << " mm, mean distance "
     << match.mean_distance_mm << " mm, " << match.matched_edges << " edges, "
     << match.matched_circles << " circles (" << match.limb_support_mm
     << " mm on silhouette lines), " << match.weights.size() << " pairs";
  if (match.lowest_height_mm) {
    os << ", lowest " << *match.lowest_height_mm << " mm"
       << (match.within_table_limits ? "" : " (outside table limits)") << ", table score "
       << match.table_score;
  }
  return os << "}";
}

}  // namespace palletlab::recog
