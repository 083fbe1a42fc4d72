#include "cad/stable_poses.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "cad/convex_hull.h"

namespace palletlab::cad {

void StablePoseOptions::Check() const {
  if (!(min_probability >= 0.0 && min_probability <= 1.0)) {
    throw std::invalid_argument("StablePoseOptions::min_probability must lie in [0, 1]");
  }
  if (!(coplanar_tolerance_mm > 0.0) || !std::isfinite(coplanar_tolerance_mm)) {
    throw std::invalid_argument(
        "StablePoseOptions::coplanar_tolerance_mm must be positive and finite");
  }
  if (max_tipping_steps <= 0) {
    throw std::invalid_argument("StablePoseOptions::max_tipping_steps must be positive");
  }
}

double PolygonSolidAngle(const std::vector<Eigen::Vector3d>& corners, const Eigen::Vector3d& apex) {
  // Fan of spherical triangles, each by Van Oosterom & Strackee's formula.
  double solid_angle = 0.0;
  const Eigen::Vector3d a = corners.at(0) - apex;
  for (size_t k = 1; k + 1 < corners.size(); ++k) {
    const Eigen::Vector3d b = corners[k] - apex;
    const Eigen::Vector3d c = corners[k + 1] - apex;
    const double la = a.norm();
    const double lb = b.norm();
    const double lc = c.norm();
    const double numerator = std::abs(a.dot(b.cross(c)));
    const double denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    solid_angle += 2.0 * std::atan2(numerator, denominator);
  }
  return solid_angle;
}

namespace {

// Where the projected centre of mass lies relative to a face polygon.
struct FaceSupport {
  double margin_mm = 0.0;  // signed distance inside the polygon (negative outside)
  int nearest_edge = -1;   // outside: edge k = (corner k, corner k+1) holding the nearest point
  double nearest_edge_parameter = 0.0;  // position of the nearest point along that edge, [0, 1]
};

FaceSupport AnalyseFace(const ConvexHull& hull, int face_index, const Eigen::Vector3d& point) {
  const ConvexHullFace& face = hull.faces[face_index];
  const size_t n = face.vertex_indices.size();
  FaceSupport support;
  double inside = std::numeric_limits<double>::infinity();
  double nearest = std::numeric_limits<double>::infinity();
  bool outside = false;
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d& a = hull.vertices_mm[face.vertex_indices[k]];
    const Eigen::Vector3d& b = hull.vertices_mm[face.vertex_indices[(k + 1) % n]];
    const Eigen::Vector3d edge = b - a;
    // Inward direction in the face plane (corners are counter-clockwise about the normal).
    const Eigen::Vector3d inward = face.normal.cross(edge).normalized();
    const double line_distance = inward.dot(point - a);
    inside = std::min(inside, line_distance);
    if (line_distance < 0.0) outside = true;
    const double t = std::clamp((point - a).dot(edge) / edge.squaredNorm(), 0.0, 1.0);
    const double distance = (a + t * edge - point).norm();
    if (distance < nearest) {
      nearest = distance;
      support.nearest_edge = static_cast<int>(k);
      support.nearest_edge_parameter = t;
    }
  }
  support.margin_mm = outside ? -nearest : inside;
  return support;
}

// Follows the quasi-static tipping from unstable faces to the stable face each ends on. The
// state is the down direction d in the part frame and the set of hull features touching the
// plane (a face, an edge or a corner); the height of the centre of mass, max over the hull of
// (x - c)·d, decreases along every step.
class TippingGraph {
 public:
  TippingGraph(const ConvexHull& hull,
               const Eigen::Vector3d& com,
               double tolerance_mm,
               int max_steps)
      : hull_(hull), com_(com), tolerance_mm_(tolerance_mm), max_steps_(max_steps) {
    neighbours_.resize(hull.vertices_mm.size());
    for (int f = 0; f < static_cast<int>(hull.faces.size()); ++f) {
      const std::vector<int>& corners = hull.faces[f].vertex_indices;
      for (size_t k = 0; k < corners.size(); ++k) {
        const int a = corners[k];
        const int b = corners[(k + 1) % corners.size()];
        edge_face_[{a, b}] = f;
        neighbours_[a].push_back(b);
      }
    }
  }

  Eigen::Vector3d Projection(int face) const {
    const ConvexHullFace& f = hull_.faces[face];
    return com_ + (f.offset_mm - f.normal.dot(com_)) * f.normal;
  }

  bool IsStable(int face) const {
    return AnalyseFace(hull_, face, Projection(face)).margin_mm > tolerance_mm_;
  }

  // The stable face that face `start` ends on.
  int FinalFace(int start) const {
    int face = start;
    for (int step = 0; step < max_steps_; ++step) {
      const FaceSupport support = AnalyseFace(hull_, face, Projection(face));
      if (support.margin_mm > tolerance_mm_) return face;
      const ConvexHullFace& f = hull_.faces[face];
      const size_t n = f.vertex_indices.size();
      const double t = support.nearest_edge_parameter;
      const double edge_length =
          (hull_.vertices_mm[f.vertex_indices[(support.nearest_edge + 1) % n]] -
           hull_.vertices_mm[f.vertex_indices[support.nearest_edge]])
              .norm();
      if (t * edge_length > tolerance_mm_ && (1.0 - t) * edge_length > tolerance_mm_) {
        // Nearest point inside an edge: the part rolls about that edge onto its neighbour.
        face = f.neighbour_faces[support.nearest_edge];
        continue;
      }
      // Nearest point is a corner: the part pivots about it.
      const int corner =
          f.vertex_indices[t < 0.5 ? support.nearest_edge : (support.nearest_edge + 1) % n];
      face = FromCorner(corner, f.normal, max_steps_ - step);
    }
    throw std::runtime_error("ComputeStablePoses: tipping did not end on a stable face");
  }

 private:
  // Pivoting about `corner` with down direction `down`, until the part lies on a face.
  int FromCorner(int corner, Eigen::Vector3d down, int steps_left) const {
    for (int step = 0; step < steps_left; ++step) {
      // About a corner v the height (v - c)·d falls fastest when d turns away from v - c along
      // the great circle d ∝ d0 - s (v - c); it stops when a hull edge (v, w) becomes level.
      const Eigen::Vector3d& v = hull_.vertices_mm[corner];
      const Eigen::Vector3d lever = v - com_;
      int next = -1;
      double best_s = std::numeric_limits<double>::infinity();
      for (int w : neighbours_[corner]) {
        const Eigen::Vector3d along = v - hull_.vertices_mm[w];
        const double rate = along.dot(lever);
        if (rate <= 0.0) continue;
        const double s = std::max(along.dot(down), 0.0) / rate;
        if (s < best_s) {
          best_s = s;
          next = w;
        }
      }
      if (next < 0) break;
      down = (down - best_s * lever).normalized();
      // Rolling on the edge (corner, next): if c projects beyond its far end, pivot there.
      const Eigen::Vector3d& w = hull_.vertices_mm[next];
      const Eigen::Vector3d edge = w - v;
      const double u = (com_ - v).dot(edge) / edge.squaredNorm();
      if (u >= 1.0) {
        corner = next;
        continue;
      }
      // Otherwise it rolls about the edge, down hill, onto one of the two faces flanking it.
      const int left = edge_face_.at({corner, next});
      const int right = edge_face_.at({next, corner});
      const Eigen::Vector3d& n_left = hull_.faces[left].normal;
      const Eigen::Vector3d towards_left = n_left - n_left.dot(down) * down;
      const Eigen::Vector3d foot = v + u * edge;
      return (foot - com_).dot(towards_left) < 0.0 ? left : right;
    }
    throw std::runtime_error("ComputeStablePoses: pivoting about a corner did not end");
  }

  const ConvexHull& hull_;
  const Eigen::Vector3d com_;
  const double tolerance_mm_;
  const int max_steps_;
  std::map<std::pair<int, int>, int> edge_face_;  // directed edge -> face on its left
  std::vector<std::vector<int>> neighbours_;      // hull corner -> corners joined by an edge
};

// Signed distance of the origin inside a polygon that is counter-clockwise in x-y.
double OriginMargin(const std::vector<Eigen::Vector3d>& polygon) {
  double inside = std::numeric_limits<double>::infinity();
  double nearest = std::numeric_limits<double>::infinity();
  bool outside = false;
  for (size_t k = 0; k < polygon.size(); ++k) {
    const Eigen::Vector2d a = polygon[k].head<2>();
    const Eigen::Vector2d b = polygon[(k + 1) % polygon.size()].head<2>();
    const Eigen::Vector2d edge = b - a;
    const Eigen::Vector2d inward(-edge.y(), edge.x());
    const double line_distance = inward.normalized().dot(-a);
    inside = std::min(inside, line_distance);
    if (line_distance < 0.0) outside = true;
    const double t = std::clamp((-a).dot(edge) / edge.squaredNorm(), 0.0, 1.0);
    nearest = std::min(nearest, (a + t * edge).norm());
  }
  return outside ? -nearest : inside;
}

}  // namespace

std::vector<StablePose> ComputeStablePoses(const StablePoseOptions& options,
                                           const TriangleMesh& mesh) {
  options.Check();
  const Eigen::Vector3d com = CentreOfMass(mesh);
  const ConvexHull hull = ComputeConvexHull(
      ConvexHullOptions{.coplanar_tolerance_mm = options.coplanar_tolerance_mm}, mesh.vertices_mm);
  const TippingGraph graph(hull, com, options.coplanar_tolerance_mm, options.max_tipping_steps);

  // Solid angle of every face seen from the centre of mass, gathered on the face it ends on.
  std::map<int, double> gathered;
  for (int f = 0; f < static_cast<int>(hull.faces.size()); ++f) {
    std::vector<Eigen::Vector3d> corners;
    for (int v : hull.faces[f].vertex_indices) corners.push_back(hull.vertices_mm[v]);
    gathered[graph.FinalFace(f)] += PolygonSolidAngle(corners, com);
  }

  std::vector<StablePose> poses;
  for (const auto& [face_index, solid_angle] : gathered) {
    const ConvexHullFace& face = hull.faces[face_index];
    StablePose pose;
    pose.probability = solid_angle / (4.0 * std::numbers::pi);
    if (pose.probability < options.min_probability) continue;
    pose.hull_face_index = face_index;
    pose.face_normal_in_part = face.normal;
    // Rotate the outward normal onto -z, then lift the lowest mesh vertex to z = 0 and move the
    // centre of mass over the origin.
    const Eigen::Matrix3d rest_R_part =
        Eigen::Quaterniond::FromTwoVectors(face.normal, -Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    double support_mm = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& v : mesh.vertices_mm) {
      support_mm = std::max(support_mm, face.normal.dot(v));
    }
    const Eigen::Vector3d rotated_com = rest_R_part * com;
    pose.rest_from_part.linear() = rest_R_part;
    pose.rest_from_part.translation() =
        Eigen::Vector3d(-rotated_com.x(), -rotated_com.y(), support_mm);
    pose.com_height_mm = support_mm - face.normal.dot(com);
    // The face is counter-clockwise seen from outside, i.e. from below once at rest.
    for (auto it = face.vertex_indices.rbegin(); it != face.vertex_indices.rend(); ++it) {
      pose.contact_polygon_mm.push_back(pose.rest_from_part * hull.vertices_mm[*it]);
    }
    pose.stability_margin_mm =
        AnalyseFace(hull, face_index, graph.Projection(face_index)).margin_mm;
    const StablePoseVerification check =
        VerifyStablePose(mesh, pose, 10.0 * options.coplanar_tolerance_mm);
    if (!check.valid) {
      throw std::runtime_error("ComputeStablePoses: pose on hull face " +
                               std::to_string(face_index) + " fails verification");
    }
    poses.push_back(std::move(pose));
  }
  std::stable_sort(poses.begin(), poses.end(), [](const StablePose& a, const StablePose& b) {
    return a.probability > b.probability;
  });
  return poses;
}

StablePoseVerification VerifyStablePose(const TriangleMesh& mesh,
                                        const StablePose& pose,
                                        double tolerance_mm) {
  StablePoseVerification check;
  check.min_vertex_z_mm = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& v : mesh.vertices_mm) {
    check.min_vertex_z_mm = std::min(check.min_vertex_z_mm, (pose.rest_from_part * v).z());
  }
  for (const Eigen::Vector3d& corner : pose.contact_polygon_mm) {
    check.max_contact_abs_z_mm = std::max(check.max_contact_abs_z_mm, std::abs(corner.z()));
  }
  const Eigen::Vector3d com_in_rest = pose.rest_from_part * CentreOfMass(mesh);
  check.com_offset_xy_mm = com_in_rest.head<2>().norm();
  check.com_inside_margin_mm = pose.contact_polygon_mm.size() >= 3
                                   ? OriginMargin(pose.contact_polygon_mm)
                                   : -std::numeric_limits<double>::infinity();
  // The margin is measured about the origin; shift it by the centre's actual offset.
  check.com_inside_margin_mm -= check.com_offset_xy_mm;
  check.valid = std::abs(check.min_vertex_z_mm) <= tolerance_mm &&
                check.max_contact_abs_z_mm <= tolerance_mm &&
                check.com_offset_xy_mm <= tolerance_mm && check.com_inside_margin_mm > 0.0;
  return check;
}

std::ostream& operator<<(std::ostream& os, const StablePose& pose) {
  return os << "StablePose{face " << pose.hull_face_index << ", probability=" << pose.probability
            << ", normal_in_part=(" << pose.face_normal_in_part.transpose()
            << "), contact corners=" << pose.contact_polygon_mm.size()
            << ", com_height_mm=" << pose.com_height_mm
            << ", stability_margin_mm=" << pose.stability_margin_mm << "}";
}

std::ostream& operator<<(std::ostream& os, const StablePoseVerification& verification) {
  return os << "StablePoseVerification{min_vertex_z_mm=" << verification.min_vertex_z_mm
            << ", max_contact_abs_z_mm=" << verification.max_contact_abs_z_mm
            << ", com_offset_xy_mm=" << verification.com_offset_xy_mm
            << ", com_inside_margin_mm=" << verification.com_inside_margin_mm
            << ", valid=" << (verification.valid ? "true" : "false") << "}";
}

std::vector<StablePosition> GroupStablePositions(const std::vector<StablePose>& poses,
                                                 const SymmetryGroup& symmetries) {
  constexpr double kTolerance = 1e-6;
  auto equivalent = [&](const StablePose& a, const StablePose& b) {
    if (std::abs(a.com_height_mm - b.com_height_mm) > kTolerance) return false;
    for (const Eigen::Isometry3d& g : symmetries.discrete) {
      const Eigen::Vector3d mapped = g.linear() * a.face_normal_in_part;
      if ((mapped - b.face_normal_in_part).norm() <= kTolerance) return true;
      for (const ContinuousSymmetry& c : symmetries.continuous) {
        if (std::abs(mapped.dot(c.axis) - b.face_normal_in_part.dot(c.axis)) <= kTolerance) {
          return true;
        }
      }
    }
    return false;
  };
  std::vector<StablePosition> positions;
  for (size_t i = 0; i < poses.size(); ++i) {
    bool joined = false;
    for (StablePosition& position : positions) {
      if (equivalent(poses[position.poses.front()], poses[i])) {
        position.poses.push_back(static_cast<int>(i));
        position.probability += poses[i].probability;
        joined = true;
        break;
      }
    }
    if (!joined) positions.push_back({{static_cast<int>(i)}, poses[i].probability});
  }
  std::stable_sort(
      positions.begin(), positions.end(), [](const StablePosition& a, const StablePosition& b) {
        return a.probability > b.probability;
      });
  return positions;
}

}  // namespace palletlab::cad
