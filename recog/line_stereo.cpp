#include "recog/line_stereo.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>

#include "recog/linear_assignment.h"

namespace palletlab::recog {
namespace {

// Two partners of one segment may share at most this fraction of the shorter's part of it.
constexpr double kMaxSharedFraction = 0.2;
// Segments of one junction closer than this to collinear make it a T-junction, radians (15°,
// LineGraphOptions' angle below which lines are never crossed into a corner).
constexpr double kTAngleRad = 0.2618;

// What a segment contributes to every pair it is part of, computed once per image.
struct SegmentGeometry {
  Eigen::Vector2d start_px;
  Eigen::Vector2d end_px;
  EpipolarCoordinates start_epipolar;
  EpipolarCoordinates end_epipolar;
  double row_min = 0.0;  // extent of its epipolar band, radians
  double row_max = 0.0;
  double epipolar_angle_rad = 0.0;
  Eigen::Vector4d plane;  // back-projected plane (eq. 18), left camera frame
  Eigen::Vector3d start_ray;
  Eigen::Vector3d end_ray;
  int polarity = 0;
  double length_px = 0.0;
};

SegmentGeometry GeometryOf(const StereoCameras& cameras,
                           StereoSide side,
                           const LineSegment2d& segment) {
  SegmentGeometry g;
  g.start_px = segment.start_px;
  g.end_px = segment.end_px;
  g.start_epipolar = EpipolarCoordinatesOf(cameras, side, segment.start_px);
  g.end_epipolar = EpipolarCoordinatesOf(cameras, side, segment.end_px);
  g.row_min = std::min(g.start_epipolar.row, g.end_epipolar.row);
  g.row_max = std::max(g.start_epipolar.row, g.end_epipolar.row);
  g.epipolar_angle_rad = EpipolarAngleRad(cameras, side, segment.start_px, segment.end_px);
  g.plane = BackProjectedPlane(cameras, side, segment.start_px, segment.end_px);
  g.start_ray = RayDirection(cameras, side, segment.start_px);
  g.end_ray = RayDirection(cameras, side, segment.end_px);
  g.polarity = segment.polarity;
  g.length_px = (segment.end_px - segment.start_px).norm();
  return g;
}

// Whether a segment runs against the common orientation of a pair: increasing epipolar row for
// general lines, decreasing epipolar column for near-epipolar ones (both conventions agree in
// the two views for a true correspondence, see EpipolarCoordinates).
bool Reversed(const SegmentGeometry& g, bool near_epipolar) {
  return near_epipolar ? g.end_epipolar.column > g.start_epipolar.column
                       : g.end_epipolar.row < g.start_epipolar.row;
}

struct PairReconstruction {
  Eigen::Vector3d start_mm;  // corresponds to the oriented left start
  Eigen::Vector3d end_mm;
  double e = 0.0;
  double overlap = 1.0;  // fraction of the shorter projection the two share (plane crossing)
  // Fractions along the ORIENTED segments that the end points came from.
  Eigen::Vector2d left_interval = Eigen::Vector2d(0, 1);
  Eigen::Vector2d right_interval = Eigen::Vector2d(0, 1);
};

// Plane crossing (§4.4.3, Fig. 4-9, 4-10): the 3-D line is where the back-projected planes cross;
// each image end point is projected onto it along its viewing ray; the 3-D end points are the
// midpoints of corresponding projections, and E (eq. 19) measures their disagreement relative to
// the left segment's length along the line.
std::optional<PairReconstruction> CrossPlanes(const LineStereoOptions& options,
                                              const StereoCameras& cameras,
                                              const SegmentGeometry& left,
                                              bool left_reversed,
                                              const SegmentGeometry& right,
                                              bool right_reversed) {
  const Eigen::Vector3d nl = left.plane.head<3>(), nr = right.plane.head<3>();
  const Eigen::Vector3d direction = nl.cross(nr);
  if (direction.norm() < 1e-9) return std::nullopt;
  Eigen::Matrix3d system;
  system.row(0) = nl.transpose();
  system.row(1) = nr.transpose();
  system.row(2) = direction.transpose();
  const Eigen::Vector3d origin =
      system.partialPivLu().solve(Eigen::Vector3d(-left.plane[3], -right.plane[3], 0.0));
  const Eigen::Vector3d u = direction.normalized();
  // Parameter along the 3-D line of the point an end-point ray meets; nothing when the ray runs
  // parallel to the line or meets it behind the camera.
  const auto along = [&](const Eigen::Vector3d& centre,
                         const Eigen::Vector3d& ray) -> std::optional<double> {
    const auto closest = ClosestPointsOfLines(origin, u, centre, ray);
    if (!closest || closest->t <= 0.0) return std::nullopt;
    return closest->s;
  };
  const Eigen::Vector3d cl = cameras.Centre(StereoSide::kLeft);
  const Eigen::Vector3d cr = cameras.Centre(StereoSide::kRight);
  const auto l1 = along(cl, left_reversed ? left.end_ray : left.start_ray);
  const auto l2 = along(cl, left_reversed ? left.start_ray : left.end_ray);
  const auto r1 = along(cr, right_reversed ? right.end_ray : right.start_ray);
  const auto r2 = along(cr, right_reversed ? right.start_ray : right.end_ray);
  if (!l1 || !l2 || !r1 || !r2) return std::nullopt;
  const double left_length = *l2 - *l1;
  // Oriented alike, corresponding segments run the same way along the 3-D line.
  if (std::abs(left_length) < 1e-9 || left_length * (*r2 - *r1) <= 0.0) return std::nullopt;
  PairReconstruction pair;
  pair.e = std::pow((*r1 - *l1) / left_length, 2) + std::pow((*r2 - *l2) / left_length, 2);
  // The overlap along the line, measured in the left segment's direction.
  const double sign = left_length > 0 ? 1.0 : -1.0;
  const double lo = std::max(sign * *l1, sign * *r1), hi = std::min(sign * *l2, sign * *r2);
  const double right_length = sign * (*r2 - *r1);
  pair.overlap = std::max(0.0, hi - lo) / std::min(sign * left_length, right_length);
  if (options.end_points == LineStereoOptions::EndPoints::kAverage) {
    pair.start_mm = origin + 0.5 * (*l1 + *r1) * u;
    pair.end_mm = origin + 0.5 * (*l2 + *r2) * u;
  } else {
    pair.start_mm = origin + sign * lo * u;
    pair.end_mm = origin + sign * hi * u;
    pair.left_interval = Eigen::Vector2d((lo - sign * *l1) / (sign * left_length),
                                         (hi - sign * *l1) / (sign * left_length));
    pair.right_interval =
        Eigen::Vector2d((lo - sign * *r1) / right_length, (hi - sign * *r1) / right_length);
  }
  return pair;
}

// End-point rays (§4.4.4, Fig. 4-12): each 3-D end point is the midpoint of the shortest link
// between the two corresponding end-point rays; E_p = (d1² + d2²) / l² (eq. 20).
std::optional<PairReconstruction> CrossEndPointRays(const StereoCameras& cameras,
                                                    const SegmentGeometry& left,
                                                    bool left_reversed,
                                                    const SegmentGeometry& right,
                                                    bool right_reversed) {
  const Eigen::Vector3d cl = cameras.Centre(StereoSide::kLeft);
  const Eigen::Vector3d cr = cameras.Centre(StereoSide::kRight);
  const auto meet = [&](const Eigen::Vector3d& left_ray,
                        const Eigen::Vector3d& right_ray) -> std::optional<ClosestPoints> {
    const auto closest = ClosestPointsOfLines(cl, left_ray, cr, right_ray);
    if (!closest || closest->s <= 0.0 || closest->t <= 0.0) return std::nullopt;
    return closest;
  };
  const Eigen::Vector3d& ls = left_reversed ? left.end_ray : left.start_ray;
  const Eigen::Vector3d& le = left_reversed ? left.start_ray : left.end_ray;
  const Eigen::Vector3d& rs = right_reversed ? right.end_ray : right.start_ray;
  const Eigen::Vector3d& re = right_reversed ? right.start_ray : right.end_ray;
  const auto first = meet(ls, rs);
  const auto second = meet(le, re);
  if (!first || !second) return std::nullopt;
  PairReconstruction pair;
  pair.start_mm = 0.5 * ((cl + first->s * ls) + (cr + first->t * rs));
  pair.end_mm = 0.5 * ((cl + second->s * le) + (cr + second->t * re));
  const double length = (pair.end_mm - pair.start_mm).norm();
  if (length < 1e-9) return std::nullopt;
  pair.e = (first->gap * first->gap + second->gap * second->gap) / (length * length);
  return pair;
}

std::optional<StereoLine> ReconstructPair(const LineStereoOptions& options,
                                          const RegionOfInterest& region,
                                          const StereoCameras& cameras,
                                          const SegmentGeometry& left,
                                          const SegmentGeometry& right) {
  if (left.length_px < options.min_length_px || right.length_px < options.min_length_px) {
    return std::nullopt;
  }
  // Epipolar constraint: the bands overlap (margin converted at the left focal length).
  const double margin_rad = options.epipolar_margin_px / cameras.rig.left.intrinsics.fx;
  if (std::max(left.row_min, right.row_min) > std::min(left.row_max, right.row_max) + margin_rad) {
    return std::nullopt;
  }
  const bool near_epipolar =
      std::min(left.epipolar_angle_rad, right.epipolar_angle_rad) < options.near_epipolar_angle_rad;
  const bool left_reversed = Reversed(left, near_epipolar);
  const bool right_reversed = Reversed(right, near_epipolar);
  // Sign constraint, on the polarities re-expressed for the common orientation.
  if (options.use_polarity && left.polarity != 0 && right.polarity != 0 &&
      (left_reversed ? -left.polarity : left.polarity) !=
          (right_reversed ? -right.polarity : right.polarity)) {
    return std::nullopt;
  }
  if (near_epipolar) {
    const double ll = (left.end_px - left.start_px).norm(),
                 lr = (right.end_px - right.start_px).norm();
    if (std::abs(ll - lr) > options.max_endpoint_length_difference * std::max(ll, lr)) {
      return std::nullopt;
    }
  }
  const std::optional<PairReconstruction> pair =
      near_epipolar ? CrossEndPointRays(cameras, left, left_reversed, right, right_reversed)
                    : CrossPlanes(options, cameras, left, left_reversed, right, right_reversed);
  if (!pair) return std::nullopt;
  const bool by_overlap =
      !near_epipolar && options.end_points == LineStereoOptions::EndPoints::kOverlap;
  const double max_e = near_epipolar ? options.max_endpoint_e : options.max_plane_e;
  if (by_overlap ? !(pair->overlap >= options.min_overlap) : !(pair->e <= max_e)) {
    return std::nullopt;
  }
  if (!region.Contains(pair->start_mm) || !region.Contains(pair->end_mm)) return std::nullopt;
  StereoLine line;
  // The start of the result corresponds to the left segment's start_px.
  line.start_mm = left_reversed ? pair->end_mm : pair->start_mm;
  line.end_mm = left_reversed ? pair->start_mm : pair->end_mm;
  line.e = pair->e;
  line.confidence = by_overlap ? std::min(1.0, pair->overlap) : 1.0 - pair->e / max_e;
  // Intervals along the segments as given (not as oriented).
  const auto as_given = [](const Eigen::Vector2d& interval, bool reversed) {
    return reversed ? Eigen::Vector2d(1.0 - interval[1], 1.0 - interval[0]) : interval;
  };
  line.left_interval = as_given(pair->left_interval, left_reversed);
  line.right_interval = as_given(pair->right_interval, right_reversed);
  line.near_epipolar = near_epipolar;
  line.epipolar_angle_rad = left.epipolar_angle_rad;
  line.right_reversed = left_reversed != right_reversed;
  return line;
}

// Union–find over line end points (2 k + 0 start, 2 k + 1 end of line k).
class EndPointGroups {
 public:
  explicit EndPointGroups(int lines) : parent_(2 * static_cast<std::size_t>(lines)) {
    std::iota(parent_.begin(), parent_.end(), 0);
    members_.resize(parent_.size());
    for (size_t i = 0; i < parent_.size(); ++i) members_[i] = {static_cast<int>(i)};
  }
  int Find(int i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  // Joins the groups of a and b unless that would put both ends of one line in one group.
  bool Join(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return false;
    std::set<int> lines;
    for (const int m : members_[a]) lines.insert(m / 2);
    for (const int m : members_[b]) {
      if (lines.count(m / 2)) return false;
    }
    if (members_[a].size() < members_[b].size()) std::swap(a, b);
    parent_[b] = a;
    members_[a].insert(members_[a].end(), members_[b].begin(), members_[b].end());
    members_[b].clear();
    return true;
  }
  const std::vector<int>& Members(int root) const { return members_[root]; }

 private:
  std::vector<int> parent_;
  std::vector<std::vector<int>> members_;
};

// junction index of every segment end of a graph: key segment * 2 + end.
std::map<int, int> JunctionOfEnds(const LineGraph2d& graph) {
  std::map<int, int> junction_of;
  for (size_t j = 0; j < graph.junctions.size(); ++j) {
    for (const SegmentEnd& end : graph.junctions[j].ends) {
      junction_of[end.segment * 2 + end.end] = static_cast<int>(j);
    }
  }
  return junction_of;
}

// The vertex of a group of end points: the point nearest (weighted least squares) to all their
// 3-D lines when those are well apart in direction — the corner the lines meet in — else the
// mean of the end points. A line's weight is sin² of its angle to the epipolar lines, as a plane
// crossing's error grows with 1 / sin of that angle (end-point lines get the floor weight). Falls
// back to the mean when the corner lies farther than `max_shift_mm` from it.
Eigen::Vector3d GroupVertex(const std::vector<int>& members,
                            const std::vector<StereoLine>& lines,
                            double max_shift_mm) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d unweighted = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const int m : members) {
    const StereoLine& line = lines[m / 2];
    const Eigen::Vector3d point = m % 2 == 0 ? line.start_mm : line.end_mm;
    mean += point;
    const Eigen::Vector3d u = (line.end_mm - line.start_mm).normalized();
    const Eigen::Matrix3d projector = Eigen::Matrix3d::Identity() - u * u.transpose();
    const double weight =
        line.near_epipolar ? 0.01 : std::max(0.01, std::pow(std::sin(line.epipolar_angle_rad), 2));
    normal += weight * projector;
    unweighted += projector;
    rhs += weight * projector * point;
  }
  mean /= static_cast<double>(members.size());
  if (members.size() < 2) return mean;
  // The smallest eigenvalue is about sin² of the angle between two lines (0.1: 18°).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(unweighted);
  if (solver.eigenvalues()[0] < 0.1) return mean;
  const Eigen::Vector3d corner = normal.ldlt().solve(rhs);
  return (corner - mean).norm() <= max_shift_mm ? corner : mean;
}

// Uniqueness by assignment (LineStereoOptions::Uniqueness::kAssignment): the candidates of the
// maximum-weight one-to-one pairing, and those whose swap into it costs at most `tie`.
std::vector<int> AssignedPairs(const std::vector<StereoLine>& candidates, double tie) {
  // Dense indices of the segments that have candidates.
  std::map<int, int> row_of_left, column_of_right;
  for (const StereoLine& c : candidates) {
    row_of_left.emplace(c.left_segment, static_cast<int>(row_of_left.size()));
    column_of_right.emplace(c.right_segment, static_cast<int>(column_of_right.size()));
  }
  // A confidence of 0 would read as "no pair": a floor keeps every candidate assignable.
  constexpr double kFloor = 1e-6;
  Eigen::MatrixXd weight = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(row_of_left.size()),
                                                 static_cast<Eigen::Index>(column_of_right.size()));
  Eigen::MatrixXi index = Eigen::MatrixXi::Constant(weight.rows(), weight.cols(), -1);
  for (size_t k = 0; k < candidates.size(); ++k) {
    const int r = row_of_left.at(candidates[k].left_segment);
    const int c = column_of_right.at(candidates[k].right_segment);
    const double w = std::max(kFloor, candidates[k].confidence);
    if (w > weight(r, c)) {
      weight(r, c) = w;
      index(r, c) = static_cast<int>(k);
    }
  }
  const std::vector<int> column_of_row = MaxWeightAssignment(weight);
  std::vector<int> row_of_column(weight.cols(), -1);
  for (int r = 0; r < weight.rows(); ++r) {
    if (column_of_row[r] >= 0) row_of_column[column_of_row[r]] = r;
  }
  std::vector<int> kept;
  for (int r = 0; r < weight.rows(); ++r) {
    for (int c = 0; c < weight.cols(); ++c) {
      if (index(r, c) < 0) continue;
      const int assigned_c = column_of_row[r], assigned_r = row_of_column[c];
      bool keep = assigned_c == c;
      if (!keep) {
        // Swap (r, c) in: lose both segments' assigned pairs, pair their partners instead.
        double loss = -weight(r, c);
        if (assigned_c >= 0) loss += weight(r, assigned_c);
        if (assigned_r >= 0) loss += weight(assigned_r, c);
        if (assigned_c >= 0 && assigned_r >= 0) loss -= weight(assigned_r, assigned_c);
        keep = loss <= tie;
      }
      if (keep) kept.push_back(index(r, c));
    }
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

}  // namespace

void LineStereoOptions::Check() const {
  if (!(epipolar_margin_px >= 0.0)) {
    throw std::invalid_argument("LineStereoOptions.epipolar_margin_px must be >= 0");
  }
  if (!(min_length_px >= 0.0)) {
    throw std::invalid_argument("LineStereoOptions.min_length_px must be >= 0");
  }
  if (!(near_epipolar_angle_rad >= 0.0 && near_epipolar_angle_rad <= M_PI / 2)) {
    throw std::invalid_argument("LineStereoOptions.near_epipolar_angle_rad must be in [0, π/2]");
  }
  if (!(max_plane_e > 0.0)) throw std::invalid_argument("LineStereoOptions.max_plane_e <= 0");
  if (!(max_endpoint_e > 0.0)) {
    throw std::invalid_argument("LineStereoOptions.max_endpoint_e <= 0");
  }
  if (!(unique_tie_confidence >= 0.0 && unique_tie_confidence <= 1.0)) {
    throw std::invalid_argument("LineStereoOptions.unique_tie_confidence must be in [0, 1]");
  }
  if (!(max_gap_mm >= 0.0 && max_gap_one_view_mm >= 0.0)) {
    throw std::invalid_argument("LineStereoOptions.max_gap_mm/max_gap_one_view_mm must be >= 0");
  }
}

std::optional<StereoLine> ReconstructLinePair(const LineStereoOptions& options,
                                              const RegionOfInterest& region,
                                              const StereoCameras& cameras,
                                              const LineSegment2d& left,
                                              const LineSegment2d& right) {
  options.Check();
  region.Check();
  return ReconstructPair(options,
                         region,
                         cameras,
                         GeometryOf(cameras, StereoSide::kLeft, left),
                         GeometryOf(cameras, StereoSide::kRight, right));
}

LineStereoResult ReconstructLines(const LineStereoOptions& options,
                                  const RegionOfInterest& region,
                                  const StereoCameras& cameras,
                                  const LineGraph2d& left,
                                  const LineGraph2d& right) {
  options.Check();
  region.Check();
  LineStereoResult result;
  std::vector<SegmentGeometry> left_geometry, right_geometry;
  for (const LineSegment2d& s : left.segments) {
    left_geometry.push_back(GeometryOf(cameras, StereoSide::kLeft, s));
  }
  for (const LineSegment2d& s : right.segments) {
    right_geometry.push_back(GeometryOf(cameras, StereoSide::kRight, s));
  }
  // Right segments sorted by the bottom of their band, so each left segment scans only the right
  // segments whose band can overlap its own.
  std::vector<int> by_row(right_geometry.size());
  std::iota(by_row.begin(), by_row.end(), 0);
  std::sort(by_row.begin(), by_row.end(), [&](int a, int b) {
    return right_geometry[a].row_min < right_geometry[b].row_min;
  });
  const double margin_rad = options.epipolar_margin_px / cameras.rig.left.intrinsics.fx;

  std::vector<StereoLine> candidates;
  for (size_t i = 0; i < left_geometry.size(); ++i) {
    const SegmentGeometry& l = left_geometry[i];
    for (const int j : by_row) {
      const SegmentGeometry& r = right_geometry[j];
      if (r.row_min > l.row_max + margin_rad) break;
      if (r.row_max < l.row_min - margin_rad) continue;
      ++result.candidate_pairs;
      std::optional<StereoLine> line = ReconstructPair(options, region, cameras, l, r);
      if (!line) continue;
      line->left_segment = static_cast<int>(i);
      line->right_segment = j;
      candidates.push_back(*line);
    }
  }
  if (options.near_epipolar_needs_corners) {
    // The other segments at the junction of each segment end, per image.
    // A T-junction — two of its segments within kTAngleRad of collinear, the pieces of a line
    // split where another ends at it — is no corner: the line ending there is occluded (or, for
    // the split line, has no end there at all), at a point that differs between the views.
    const auto partners_of_ends = [](const LineGraph2d& graph) {
      std::vector<std::vector<int>> partners(2 * graph.segments.size());
      const auto collinear = [&](int a, int b) {
        const Eigen::Vector2d u = graph.segments[a].end_px - graph.segments[a].start_px;
        const Eigen::Vector2d v = graph.segments[b].end_px - graph.segments[b].start_px;
        return std::abs(u.normalized().dot(v.normalized())) > std::cos(kTAngleRad);
      };
      for (const Junction2d& junction : graph.junctions) {
        bool t_junction = false;
        for (size_t x = 0; x < junction.ends.size(); ++x) {
          for (size_t y = x + 1; y < junction.ends.size(); ++y) {
            const int a = junction.ends[x].segment, b = junction.ends[y].segment;
            t_junction = t_junction || (a != b && collinear(a, b));
          }
        }
        if (t_junction) continue;
        for (const SegmentEnd& a : junction.ends) {
          for (const SegmentEnd& b : junction.ends) {
            if (a.segment != b.segment) partners[2 * a.segment + a.end].push_back(b.segment);
          }
        }
      }
      return partners;
    };
    const std::vector<std::vector<int>> left_partners = partners_of_ends(left);
    const std::vector<std::vector<int>> right_partners = partners_of_ends(right);
    std::map<std::pair<int, int>, bool>
        plane_pair;  // (left, right) segment → a plane-crossing pair
    // The partners only have to show that the corner is the same in both views, not give a
    // well-determined line of their own: no length limit for them.
    LineStereoOptions partner_options = options;
    partner_options.min_length_px = 0.0;
    partner_options.end_points = LineStereoOptions::EndPoints::kOverlap;
    const auto is_plane_pair = [&](int l, int r) {
      const auto [it, inserted] = plane_pair.emplace(std::pair{l, r}, false);
      if (inserted) {
        const std::optional<StereoLine> line =
            ReconstructPair(partner_options, region, cameras, left_geometry[l], right_geometry[r]);
        it->second = line && !line->near_epipolar;
      }
      return it->second;
    };
    const auto at_corner = [&](const StereoLine& line, int e) {
      for (const int l : left_partners[2 * line.left_segment + e]) {
        const int right_end = line.right_reversed ? 1 - e : e;
        for (const int r : right_partners[2 * line.right_segment + right_end]) {
          if (is_plane_pair(l, r)) return true;
        }
      }
      return false;
    };
    std::vector<StereoLine> cornered;
    for (const StereoLine& line : candidates) {
      if (!line.near_epipolar || (at_corner(line, 0) && at_corner(line, 1))) {
        cornered.push_back(line);
      } else {
        ++result.uncornered_pairs;
      }
    }
    candidates = std::move(cornered);
  }
  result.reconstructed_pairs = static_cast<int>(candidates.size());

  // Uniqueness: the best partner both ways, by confidence; with kOverlap, greedily by E, a
  // segment's partners on disjoint parts of it.
  if (!options.unique) {
    result.lines = candidates;
  } else if (options.end_points == LineStereoOptions::EndPoints::kAverage &&
             options.uniqueness == LineStereoOptions::Uniqueness::kAssignment) {
    for (const int k : AssignedPairs(candidates, options.unique_tie_confidence)) {
      result.lines.push_back(candidates[k]);
    }
  } else if (options.end_points == LineStereoOptions::EndPoints::kAverage) {
    std::vector<int> best_of_left(left.segments.size(), -1);
    std::vector<int> best_of_right(right.segments.size(), -1);
    for (size_t k = 0; k < candidates.size(); ++k) {
      const StereoLine& c = candidates[k];
      int& bl = best_of_left[c.left_segment];
      if (bl < 0 || c.confidence > candidates[bl].confidence) bl = static_cast<int>(k);
      int& br = best_of_right[c.right_segment];
      if (br < 0 || c.confidence > candidates[br].confidence) br = static_cast<int>(k);
    }
    for (size_t k = 0; k < candidates.size(); ++k) {
      const StereoLine& c = candidates[k];
      const double tie = options.unique_tie_confidence;
      if (c.confidence >= candidates[best_of_left[c.left_segment]].confidence - tie &&
          c.confidence >= candidates[best_of_right[c.right_segment]].confidence - tie) {
        result.lines.push_back(c);
      }
    }
  } else {
    std::vector<int> order(candidates.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return candidates[a].e < candidates[b].e;
    });
    std::vector<std::vector<Eigen::Vector2d>> used_left(left.segments.size());
    std::vector<std::vector<Eigen::Vector2d>> used_right(right.segments.size());
    const auto conflicts = [](const std::vector<Eigen::Vector2d>& used,
                              const Eigen::Vector2d& interval) {
      const double lo = std::min(interval[0], interval[1]), hi = std::max(interval[0], interval[1]);
      for (const Eigen::Vector2d& u : used) {
        const double shared = std::min(hi, u[1]) - std::max(lo, u[0]);
        if (shared > kMaxSharedFraction * std::min(hi - lo, u[1] - u[0])) return true;
      }
      return false;
    };
    std::vector<int> kept;
    for (const int k : order) {
      const StereoLine& c = candidates[k];
      if (conflicts(used_left[c.left_segment], c.left_interval) ||
          conflicts(used_right[c.right_segment], c.right_interval)) {
        continue;
      }
      const auto sorted = [](const Eigen::Vector2d& i) {
        return Eigen::Vector2d(std::min(i[0], i[1]), std::max(i[0], i[1]));
      };
      used_left[c.left_segment].push_back(sorted(c.left_interval));
      used_right[c.right_segment].push_back(sorted(c.right_interval));
      kept.push_back(k);
    }
    std::sort(kept.begin(), kept.end());
    for (const int k : kept) result.lines.push_back(candidates[k]);
  }

  // Continuity: end points of lines whose image segments meet in junctions become one vertex.
  const int n = static_cast<int>(result.lines.size());
  EndPointGroups groups(n);
  if (options.restore_continuity && n > 1) {
    const std::map<int, int> left_junction = JunctionOfEnds(left);
    const std::map<int, int> right_junction = JunctionOfEnds(right);
    const auto junction = [](const std::map<int, int>& of, int key) {
      const auto it = of.find(key);
      return it == of.end() ? -1 : it->second;
    };
    struct Link {
      double gap_mm;
      int a, b;
    };
    std::vector<Link> links;
    // End point p = 2 k + e of line k: its left segment end is e (the start corresponds to the
    // left start), its right segment end is e or 1 − e.
    const auto left_key = [&](int p) { return result.lines[p / 2].left_segment * 2 + p % 2; };
    const auto right_key = [&](int p) {
      const StereoLine& line = result.lines[p / 2];
      return line.right_segment * 2 + (line.right_reversed ? 1 - p % 2 : p % 2);
    };
    const auto point = [&](int p) {
      return p % 2 == 0 ? result.lines[p / 2].start_mm : result.lines[p / 2].end_mm;
    };
    std::map<int, std::vector<int>> by_left_junction, by_right_junction;
    for (int p = 0; p < 2 * n; ++p) {
      if (const int jl = junction(left_junction, left_key(p)); jl >= 0) {
        by_left_junction[jl].push_back(p);
      }
      if (const int jr = junction(right_junction, right_key(p)); jr >= 0) {
        by_right_junction[jr].push_back(p);
      }
    }
    const auto collect = [&](const std::map<int, std::vector<int>>& by_junction, bool left_side) {
      for (const auto& [j, ends] : by_junction) {
        for (size_t x = 0; x < ends.size(); ++x) {
          for (size_t y = x + 1; y < ends.size(); ++y) {
            const int a = ends[x], b = ends[y];
            if (a / 2 == b / 2) continue;
            const int other_a = left_side ? junction(right_junction, right_key(a))
                                          : junction(left_junction, left_key(a));
            const int other_b = left_side ? junction(right_junction, right_key(b))
                                          : junction(left_junction, left_key(b));
            const bool both = other_a >= 0 && other_a == other_b;
            // A pair joined in both images is collected once, from the left.
            if (both && !left_side) continue;
            const double gap = (point(a) - point(b)).norm();
            if (gap <= (both ? options.max_gap_mm : options.max_gap_one_view_mm)) {
              links.push_back({gap, a, b});
            }
          }
        }
      }
    };
    collect(by_left_junction, true);
    collect(by_right_junction, false);
    std::sort(links.begin(), links.end(), [](const Link& x, const Link& y) {
      return x.gap_mm < y.gap_mm;
    });
    for (const Link& link : links) {
      if (groups.Join(link.a, link.b)) ++result.joined_ends;
    }
  }
  std::map<int, int> vertex_of_root;
  std::vector<int> vertex_of_end(2 * static_cast<std::size_t>(n));
  for (int p = 0; p < 2 * n; ++p) {
    const int root = groups.Find(p);
    auto [it, inserted] = vertex_of_root.emplace(root, static_cast<int>(result.vertices_mm.size()));
    if (inserted) {
      result.vertices_mm.push_back(
          GroupVertex(groups.Members(root), result.lines, options.max_gap_mm));
    }
    vertex_of_end[p] = it->second;
  }
  for (int k = 0; k < n; ++k) {
    const StereoLine& line = result.lines[k];
    ObservedEdge edge;
    edge.start = vertex_of_end[2 * static_cast<std::size_t>(k)];
    edge.end = vertex_of_end[2 * k + 1];
    edge.confidence = line.confidence;
    edge.near_epipolar = line.near_epipolar;
    edge.polarity = left.segments[line.left_segment].polarity;
    edge.left_segment = line.left_segment;
    edge.right_segment = line.right_segment;
    result.edges.push_back(edge);
  }
  return result;
}

std::ostream& operator<<(std::ostream& os, LineStereoOptions::Uniqueness uniqueness) {
  return os << (uniqueness == LineStereoOptions::Uniqueness::kAssignment ? "assignment"
                                                                         : "mutual-best");
}

std::ostream& operator<<(std::ostream& os, const LineStereoOptions& options) {
  return os << "LineStereoOptions{epipolar_margin_px=" << options.epipolar_margin_px
            << ", min_length_px=" << options.min_length_px
            << ", near_epipolar_angle_rad=" << options.near_epipolar_angle_rad
            << ", max_plane_e=" << options.max_plane_e
            << ", max_endpoint_e=" << options.max_endpoint_e
            << ", use_polarity=" << options.use_polarity << ", unique=" << options.unique
            << ", unique_tie_confidence=" << options.unique_tie_confidence
            << ", uniqueness=" << options.uniqueness
            << ", near_epipolar_needs_corners=" << options.near_epipolar_needs_corners
            << ", restore_continuity=" << options.restore_continuity
            << ", max_gap_mm=" << options.max_gap_mm
            << ", max_gap_one_view_mm=" << options.max_gap_one_view_mm << "}";
}

std::ostream& operator<<(std::ostream& os, const StereoLine& line) {
  return os << "StereoLine{(" << line.start_mm.transpose() << ") → (" << line.end_mm.transpose()
            << ") mm, E=" << line.e << ", confidence " << line.confidence
            << (line.near_epipolar ? ", near-epipolar" : "") << ", segments " << line.left_segment
            << "/" << line.right_segment << (line.right_reversed ? " reversed" : "") << "}";
}

}  // namespace palletlab::recog
