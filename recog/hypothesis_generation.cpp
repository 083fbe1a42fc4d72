#include "recog/hypothesis_generation.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "recog/rigid_fit.h"
#include "recog/symmetric_pose.h"

namespace palletlab::recog {
namespace {

using Points = std::vector<Eigen::Vector3d>;

bool SimilarLength(const MatcherOptions& options, double observed_mm, double model_mm) {
  return std::abs(observed_mm - model_mm) <= options.max_relative_length_difference * model_mm;
}

// Four points spanning a frame at `origin` with the unit directions u and w (and their normal),
// `scale_mm` long: the feature points of a corner or a circle (§5.3).
Points FramePoints(const Eigen::Vector3d& origin,
                   const Eigen::Vector3d& u,
                   const Eigen::Vector3d& w,
                   double scale_mm) {
  const Eigen::Vector3d normal = u.cross(w).normalized();
  return {origin, origin + scale_mm * u, origin + scale_mm * w, origin + scale_mm * normal};
}

// The feature points of a pair of circles on one axis: the two centres, `half_mm` either side of
// `mid` along the unit `axis`, and two points `radius_mm` off the axis at an arbitrary turn
// about it.
Points AxisPoints(const Eigen::Vector3d& mid,
                  const Eigen::Vector3d& axis,
                  double half_mm,
                  double radius_mm) {
  const Eigen::Vector3d u = axis.unitOrthogonal();
  return {mid - half_mm * axis,
          mid + half_mm * axis,
          mid + radius_mm * u,
          mid + radius_mm * axis.cross(u)};
}

// Whether two model circles lie on one axis: both normals along the line through their centres
// (CAD circles, so within 1e-6 of the cosine).
bool OnOneAxis(const cad::Circle3d& a, const cad::Circle3d& b) {
  const Eigen::Vector3d axis = (b.centre_mm - a.centre_mm).normalized();
  return std::abs(a.normal.normalized().dot(axis)) > 1.0 - 1e-6 &&
         std::abs(b.normal.normalized().dot(axis)) > 1.0 - 1e-6;
}

// Collects the hypotheses of one start feature and one model (feature pairs of §5.3).
class PairCollector {
 public:
  PairCollector(const MatcherOptions& options,
                const ObservedWireframe& observed,
                const MatcherModel& model,
                int model_index,
                int start_feature,
                int budget,
                const std::optional<TablePlane>& table_in_cam)
      : options_(options),
        observed_(observed),
        model_(model),
        model_index_(model_index),
        start_feature_(start_feature),
        budget_(budget),
        table_in_cam_(table_in_cam) {}

  const std::vector<Hypothesis>& Hypotheses() const { return hypotheses_; }
  int OutsideTable() const { return outside_table_; }

  void Add(const Points& model_points, const Points& observed_points, int unresolved_circle = -1) {
    if (static_cast<int>(hypotheses_.size()) >= budget_) return;
    const std::optional<RigidFitResult> fit = FitRigidTransform(model_points, observed_points);
    if (!fit) return;
    // MatcherOptions::table_limits_in_generation; a pose from one circle is still to be rotated.
    if (options_.table_limits_in_generation && table_in_cam_ && unresolved_circle < 0 &&
        !WithinTableLimits(
            options_, LowestHeightAboveTable(model_, fit->target_from_source, *table_in_cam_))) {
      ++outside_table_;
      return;
    }
    hypotheses_.push_back({model_index_,
                           fit->target_from_source,
                           start_feature_,
                           unresolved_circle >= 0,
                           unresolved_circle});
  }

  void Corner(const StartFeature& feature) {
    const auto& v = observed_.vertices_mm;
    const ObservedEdge& a = observed_.edges[feature.first];
    const ObservedEdge& b = observed_.edges[feature.second];
    const Eigen::Vector3d corner = v[feature.shared_vertex];
    const Eigen::Vector3d a_end = v[a.start == feature.shared_vertex ? a.end : a.start];
    const Eigen::Vector3d b_end = v[b.start == feature.shared_vertex ? b.end : b.start];
    const double length_a = (a_end - corner).norm();
    const double length_b = (b_end - corner).norm();
    const Eigen::Vector3d ua = (a_end - corner).normalized();
    const Eigen::Vector3d ub = (b_end - corner).normalized();
    const double cosine = ua.dot(ub);
    if (std::abs(cosine) > 0.999) return;  // collinear edges fix no rotation
    for (const ModelCorner& model_corner : model_.corners) {
      const ModelLine& ma = model_.lines[model_corner.first];
      const ModelLine& mb = model_.lines[model_corner.second];
      if (!SimilarLength(options_, length_a, ma.length_mm) ||
          !SimilarLength(options_, length_b, mb.length_mm) ||
          std::abs(cosine - model_corner.cosine) > options_.max_cosine_difference ||
          std::abs(model_corner.cosine) > 0.999) {
        continue;
      }
      const Eigen::Vector3d& m_corner = model_.wireframe.vertices_mm[model_corner.vertex];
      const Eigen::Vector3d ma_end =
          ma.start_vertex == model_corner.vertex ? ma.end_mm : ma.start_mm;
      const Eigen::Vector3d mb_end =
          mb.start_vertex == model_corner.vertex ? mb.end_mm : mb.start_mm;
      const double scale = std::min(ma.length_mm, mb.length_mm);
      Add(FramePoints(
              m_corner, (ma_end - m_corner).normalized(), (mb_end - m_corner).normalized(), scale),
          FramePoints(corner, ua, ub, scale));
    }
  }

  void EdgePair(const StartFeature& feature) {
    const auto& v = observed_.vertices_mm;
    const ObservedEdge& a = observed_.edges[feature.first];
    const ObservedEdge& b = observed_.edges[feature.second];
    const Points observed_points = {v[a.start], v[a.end], v[b.start], v[b.end]};
    const double length_a = (v[a.end] - v[a.start]).norm();
    const double length_b = (v[b.end] - v[b.start]).norm();
    const Eigen::Vector3d da = (v[a.end] - v[a.start]).normalized();
    const Eigen::Vector3d db = (v[b.end] - v[b.start]).normalized();
    const double cosine = da.dot(db);
    // Not in the thesis: the distance of the edge midpoints must be similar too, which prunes
    // most of the O(E²) model pairs at no risk (it is invariant under the mapping).
    const double midpoint_distance =
        (0.5 * (v[a.start] + v[a.end]) - 0.5 * (v[b.start] + v[b.end])).norm();
    for (size_t i = 0; i < model_.lines.size(); ++i) {
      const ModelLine& ma = model_.lines[i];
      if (!SimilarLength(options_, length_a, ma.length_mm)) continue;
      for (size_t j = 0; j < model_.lines.size(); ++j) {
        const ModelLine& mb = model_.lines[j];
        if (i == j || !SimilarLength(options_, length_b, mb.length_mm)) continue;
        const double model_midpoint_distance =
            (0.5 * (ma.start_mm + ma.end_mm) - 0.5 * (mb.start_mm + mb.end_mm)).norm();
        const double tolerance =
            options_.max_relative_length_difference * std::max(ma.length_mm, mb.length_mm) +
            2.0 * options_.scale_mm;
        if (std::abs(midpoint_distance - model_midpoint_distance) > tolerance) continue;
        const Eigen::Vector3d mda = (ma.end_mm - ma.start_mm).normalized();
        const Eigen::Vector3d mdb = (mb.end_mm - mb.start_mm).normalized();
        // The end-point correspondence is unknown: both orientations of each edge (eq. 41 with
        // the directions as matched).
        for (int flip_a = 0; flip_a < 2; ++flip_a) {
          for (int flip_b = 0; flip_b < 2; ++flip_b) {
            const double model_cosine = (flip_a == flip_b ? 1.0 : -1.0) * mda.dot(mdb);
            if (std::abs(cosine - model_cosine) > options_.max_cosine_difference) continue;
            const Points model_points = {flip_a ? ma.end_mm : ma.start_mm,
                                         flip_a ? ma.start_mm : ma.end_mm,
                                         flip_b ? mb.end_mm : mb.start_mm,
                                         flip_b ? mb.start_mm : mb.end_mm};
            Add(model_points, observed_points);
          }
        }
      }
    }
  }

  void Circle(const StartFeature& feature) {
    const cad::Circle3d& circle = observed_.circles[feature.first].circle;
    const Eigen::Vector3d n = circle.normal.normalized();
    for (size_t m = 0; m < model_.wireframe.circles.size(); ++m) {
      const cad::Circle3d& model_circle = model_.wireframe.circles[m];
      if (!SimilarLength(options_, circle.radius_mm, model_circle.radius_mm)) continue;
      const Eigen::Vector3d mn = model_circle.normal.normalized();
      const Eigen::Vector3d mu = mn.unitOrthogonal();
      // Two hypotheses, one per sign of the normal; the rotation about it stays unresolved.
      for (const double sign : {1.0, -1.0}) {
        const Eigen::Vector3d on = sign * n;
        const Eigen::Vector3d ou = on.unitOrthogonal();
        Add(FramePoints(model_circle.centre_mm, mn, mu, model_circle.radius_mm),
            FramePoints(circle.centre_mm, on, ou, model_circle.radius_mm),
            static_cast<int>(m));
      }
    }
  }

  // s4: two circles on one axis (start_features.h), onto every ordered pair of model circles on
  // one axis whose radii are similar and whose centres are as far apart, within 2 r, as the
  // observed ones. The axis comes from the two centres, not from the circles' normals; the
  // rotation about it stays unresolved, as for one circle (s3).
  void CirclePair(const StartFeature& feature) {
    const cad::Circle3d& a = observed_.circles[feature.first].circle;
    const cad::Circle3d& b = observed_.circles[feature.second].circle;
    const Eigen::Vector3d observed_mid = 0.5 * (a.centre_mm + b.centre_mm);
    const Eigen::Vector3d observed_axis = (b.centre_mm - a.centre_mm).normalized();
    const double distance = (b.centre_mm - a.centre_mm).norm();
    const auto& circles = model_.wireframe.circles;
    for (size_t m = 0; m < circles.size(); ++m) {
      if (!SimilarLength(options_, a.radius_mm, circles[m].radius_mm)) continue;
      for (size_t n = 0; n < circles.size(); ++n) {
        if (n == m || !SimilarLength(options_, b.radius_mm, circles[n].radius_mm)) continue;
        const Eigen::Vector3d model_baseline = circles[n].centre_mm - circles[m].centre_mm;
        const double model_distance = model_baseline.norm();
        if (!(model_distance > 0.0) ||
            std::abs(model_distance - distance) > 2.0 * options_.scale_mm ||
            !OnOneAxis(circles[m], circles[n])) {
          continue;
        }
        const Eigen::Vector3d model_axis = model_baseline / model_distance;
        const Eigen::Vector3d model_mid = 0.5 * (circles[m].centre_mm + circles[n].centre_mm);
        const double half = 0.5 * model_distance;
        const double radius = 0.5 * (circles[m].radius_mm + circles[n].radius_mm);
        Add(AxisPoints(model_mid, model_axis, half, radius),
            AxisPoints(observed_mid, observed_axis, half, radius),
            static_cast<int>(m));
      }
    }
  }

  // s5: a line and a circle. Invariants under the mapping: the angle between line and circle
  // axis and the distance ρ of the centre from the line; the pose comes from the centre, the
  // normal, the foot of the perpendicular from the centre onto the line and the line direction,
  // all independent of where the observed edge is cut off.
  void LineCircle(const StartFeature& feature) {
    const auto& v = observed_.vertices_mm;
    const ObservedEdge& edge = observed_.edges[feature.first];
    const cad::Circle3d& circle = observed_.circles[feature.second].circle;
    const Eigen::Vector3d a1 = v[edge.start];
    const Eigen::Vector3d d = (v[edge.end] - a1).normalized();
    const double length = (v[edge.end] - a1).norm();
    const Eigen::Vector3d n = circle.normal.normalized();
    const Eigen::Vector3d foot = a1 + (circle.centre_mm - a1).dot(d) * d;
    const double rho = (circle.centre_mm - foot).norm();
    const double cosine = n.dot(d);
    for (const cad::Circle3d& model_circle : model_.wireframe.circles) {
      if (!SimilarLength(options_, circle.radius_mm, model_circle.radius_mm)) continue;
      const Eigen::Vector3d mn = model_circle.normal.normalized();
      for (const ModelLine& line : model_.lines) {
        if (!SimilarLength(options_, length, line.length_mm)) continue;
        const Eigen::Vector3d md = (line.end_mm - line.start_mm).normalized();
        const Eigen::Vector3d m_foot =
            line.start_mm + (model_circle.centre_mm - line.start_mm).dot(md) * md;
        const double m_rho = (model_circle.centre_mm - m_foot).norm();
        const double model_cosine = mn.dot(md);
        if (std::abs(std::abs(cosine) - std::abs(model_cosine)) > options_.max_cosine_difference ||
            std::abs(rho - m_rho) > 2.0 * options_.scale_mm) {
          continue;
        }
        // Both orientations of the observed edge; the normal's sign follows from the angle,
        // unless the line is nearly perpendicular to the axis, where both signs are tried.
        for (const double line_sign : {1.0, -1.0}) {
          for (const double normal_sign : {1.0, -1.0}) {
            const double signed_cosine = line_sign * normal_sign * cosine;
            if (std::abs(signed_cosine - model_cosine) > options_.max_cosine_difference) continue;
            const double scale = model_circle.radius_mm;
            const Points model_points = {model_circle.centre_mm,
                                         model_circle.centre_mm + scale * mn,
                                         m_foot,
                                         m_foot + scale * md};
            const Points observed_points = {circle.centre_mm,
                                            circle.centre_mm + scale * normal_sign * n,
                                            foot,
                                            foot + scale * line_sign * d};
            Add(model_points, observed_points);
          }
        }
      }
    }
  }

 private:
  const MatcherOptions& options_;
  const ObservedWireframe& observed_;
  const MatcherModel& model_;
  int model_index_;
  int start_feature_;
  int budget_;
  const std::optional<TablePlane>& table_in_cam_;
  std::vector<Hypothesis> hypotheses_;
  int outside_table_ = 0;
};

bool SameUpToSymmetry(const MatcherOptions& options,
                      const MatcherModel& model,
                      const Hypothesis& a,
                      const Hypothesis& b) {
  static const cad::SymmetryGroup kIdentityOnly;
  const PoseDifference difference =
      MinimalPoseDifference(options.use_symmetries ? model.wireframe.symmetries : kIdentityOnly,
                            a.cam_from_part,
                            b.cam_from_part);
  return difference.rotation_rad <= options.symmetry_max_angle_rad &&
         difference.translation_mm <= options.symmetry_max_translation_mm;
}

// Appends `hypothesis` unless an earlier one of the same model (and the same resolution of the
// rotation about a symmetry axis) is the same pose up to the model's symmetries; counts those.
void AddUnlessSymmetricDuplicate(const MatcherOptions& options,
                                 const MatcherModel& model,
                                 const Hypothesis& hypothesis,
                                 GenerationResult& result) {
  for (const Hypothesis& earlier : result.hypotheses) {
    if (earlier.model == hypothesis.model &&
        earlier.rotation_unresolved == hypothesis.rotation_unresolved &&
        SameUpToSymmetry(options, model, earlier, hypothesis)) {
      ++result.stats.symmetric_duplicates;
      return;
    }
  }
  result.hypotheses.push_back(hypothesis);
}

// Runs the start features in preference order until options.used_start_features of them found
// feature pairs or options.max_start_features were considered; one whose pairs all fall outside
// the table limits is passed over (MatcherOptions::max_start_features_outside_table). Appends to
// `result`.
void GenerateFrom(const MatcherOptions& options,
                  const ObservedWireframe& observed,
                  const std::vector<MatcherModel>& models,
                  const std::vector<StartFeature>& start_features,
                  const std::optional<TablePlane>& table_in_cam,
                  std::vector<int>& pairs_per_model,
                  GenerationResult& result) {
  int considered = 0;
  int passed_over = 0;
  for (const StartFeature& feature : start_features) {
    if (result.stats.used_start_features >= options.used_start_features ||
        considered >= options.max_start_features) {
      break;
    }
    const int feature_index = static_cast<int>(result.start_features.size());
    result.start_features.push_back(feature);
    ++result.stats.start_features;
    bool used = false;
    int outside_table = 0;
    for (size_t m = 0; m < models.size(); ++m) {
      const int budget = options.max_feature_pairs_per_model - pairs_per_model[m];
      if (budget <= 0) continue;
      PairCollector collector(
          options, observed, models[m], static_cast<int>(m), feature_index, budget, table_in_cam);
      switch (feature.kind) {
        case StartFeatureKind::kCorner:
          collector.Corner(feature);
          break;
        case StartFeatureKind::kEdgePair:
          collector.EdgePair(feature);
          break;
        case StartFeatureKind::kCircle:
          collector.Circle(feature);
          break;
        case StartFeatureKind::kCirclePair:
          collector.CirclePair(feature);
          break;
        case StartFeatureKind::kLineCircle:
          collector.LineCircle(feature);
          break;
      }
      pairs_per_model[m] += static_cast<int>(collector.Hypotheses().size());
      result.stats.feature_pairs += static_cast<int>(collector.Hypotheses().size());
      result.stats.outside_table += collector.OutsideTable();
      outside_table += collector.OutsideTable();
      used = used || !collector.Hypotheses().empty();
      // Symmetry removal right after estimation (§5.1, §5.6.1): compare with every earlier
      // hypothesis of the same model.
      for (const Hypothesis& hypothesis : collector.Hypotheses()) {
        AddUnlessSymmetricDuplicate(options, models[m], hypothesis, result);
      }
    }
    if (used) ++result.stats.used_start_features;
    if (!used && outside_table > 0 && passed_over < options.max_start_features_outside_table) {
      ++passed_over;
      ++result.stats.passed_over_start_features;
    } else {
      ++considered;
    }
  }
}

// The hypotheses of a solid of revolution whose cylinder `cylinder` has its axis along the unit
// `k` through `axis_origin` (camera frame), from observed line(s) spanning [low, high] along k
// from there: the cylinder centred on them, or its one end or the other put at theirs, each
// with the axis either way round. The rotation about the axis is free (the model is a solid of
// revolution). Appended to `result` within the table limits, counted in `pairs_per_model`.
void AddCylinderHypotheses(const MatcherOptions& options,
                           const std::vector<MatcherModel>& models,
                           int model_index,
                           const ModelCylinder& cylinder,
                           const Eigen::Vector3d& axis_origin,
                           const Eigen::Vector3d& k,
                           double low,
                           double high,
                           const std::optional<TablePlane>& table_in_cam,
                           std::vector<int>& pairs_per_model,
                           GenerationResult& result) {
  const MatcherModel& model = models[model_index];
  std::vector<double> starts = {0.5 * (low + high) - 0.5 * cylinder.length_mm};
  if (high - low < cylinder.length_mm - options.scale_mm) {
    starts.push_back(low);
    starts.push_back(high - cylinder.length_mm);
  }
  for (const double direction : {1.0, -1.0}) {
    const Eigen::Vector3d axis_in_cam = direction * k;
    const Eigen::Matrix3d rotation =
        Eigen::Quaterniond::FromTwoVectors(cylinder.axis, axis_in_cam).toRotationMatrix();
    for (const double start : starts) {
      // The cylinder's first circle at `start` (k = 1) or its mirror (k = −1).
      const double first = direction > 0.0 ? start : start + cylinder.length_mm;
      Hypothesis hypothesis;
      hypothesis.model = model_index;
      hypothesis.start_feature = -1;
      hypothesis.cam_from_part.linear() = rotation;
      hypothesis.cam_from_part.translation() =
          axis_origin + first * k - rotation * cylinder.start_mm;
      // MatcherOptions::table_limits_in_generation (the lowest point of a solid of
      // revolution does not depend on the free rotation about its axis).
      if (options.table_limits_in_generation && table_in_cam &&
          !WithinTableLimits(
              options, LowestHeightAboveTable(model, hypothesis.cam_from_part, *table_in_cam))) {
        ++result.stats.outside_table;
        continue;
      }
      ++pairs_per_model[model_index];
      ++result.stats.feature_pairs;
      AddUnlessSymmetricDuplicate(options, model, hypothesis, result);
    }
  }
}

// Not in the thesis: hypotheses of a solid of revolution from two observed lines that may be the
// silhouette (limb) lines of one of its cylinders — parallel within
// options.silhouette_max_angle_rad, as far apart as the diameter (within Δl), overlapping along
// their direction and no longer than the cylinder (the upper end-point limit). The axis runs
// midway between them (AddCylinderHypotheses). A lying pin or shaft shows no circle, only these
// lines, and s1–s3 then give no hypothesis of it.
void GenerateFromSilhouettes(const MatcherOptions& options,
                             const ObservedWireframe& observed,
                             const std::vector<MatcherModel>& models,
                             const std::optional<TablePlane>& table_in_cam,
                             std::vector<int>& pairs_per_model,
                             GenerationResult& result) {
  const double min_cosine = std::cos(options.silhouette_max_angle_rad);
  for (size_t m = 0; m < models.size(); ++m) {
    const MatcherModel& model = models[m];
    for (const ModelCylinder& cylinder : model.cylinders) {
      for (size_t i = 0; i < observed.edges.size(); ++i) {
        for (size_t j = i + 1; j < observed.edges.size(); ++j) {
          if (pairs_per_model[m] >= options.max_feature_pairs_per_model) break;
          const Eigen::Vector3d ai = observed.vertices_mm.at(observed.edges[i].start);
          const Eigen::Vector3d bi = observed.vertices_mm.at(observed.edges[i].end);
          Eigen::Vector3d aj = observed.vertices_mm.at(observed.edges[j].start);
          Eigen::Vector3d bj = observed.vertices_mm.at(observed.edges[j].end);
          const double li = (bi - ai).norm();
          const double lj = (bj - aj).norm();
          if (li <= 0.0 || lj <= 0.0) continue;
          const Eigen::Vector3d di = (bi - ai) / li;
          Eigen::Vector3d dj = (bj - aj) / lj;
          if (std::abs(di.dot(dj)) < min_cosine) continue;
          if (di.dot(dj) < 0.0) {
            std::swap(aj, bj);
            dj = -dj;
          }
          const Eigen::Vector3d k = (di + dj).normalized();
          const Eigen::Vector3d mi = 0.5 * (ai + bi);
          const Eigen::Vector3d mj = 0.5 * (aj + bj);
          const Eigen::Vector3d gap = (mj - mi) - (mj - mi).dot(k) * k;
          if (!SimilarLength(options, gap.norm(), 2.0 * cylinder.radius_mm)) continue;
          // Intervals along k from mi.
          const double i0 = (ai - mi).dot(k), i1 = (bi - mi).dot(k);
          const double j0 = (aj - mi).dot(k), j1 = (bj - mi).dot(k);
          const double overlap = std::min(i1, j1) - std::max(i0, j0);
          if (overlap < 0.5 * std::min(li, lj)) continue;
          const double low = std::min(i0, j0);
          const double high = std::max(i1, j1);
          if (high - low >= options.upper_end_point_limit * cylinder.length_mm) continue;
          AddCylinderHypotheses(options,
                                models,
                                static_cast<int>(m),
                                cylinder,
                                mi + 0.5 * gap,
                                k,
                                low,
                                high,
                                table_in_cam,
                                pairs_per_model,
                                result);
        }
      }
    }
  }
}

// The largest distance of the model's vertices and circles from the axis of `cylinder`, mm: the
// height of that axis above the table when the solid of revolution lies on its widest circles.
double LargestRadiusAbout(const MatcherModel& model, const ModelCylinder& cylinder) {
  const auto from_axis = [&](const Eigen::Vector3d& point) {
    const Eigen::Vector3d offset = point - cylinder.start_mm;
    return (offset - offset.dot(cylinder.axis) * cylinder.axis).norm();
  };
  double largest = cylinder.radius_mm;
  for (const Eigen::Vector3d& vertex : model.wireframe.vertices_mm)
    largest = std::max(largest, from_axis(vertex));
  for (const cad::Circle3d& circle : model.wireframe.circles)
    largest = std::max(largest, from_axis(circle.centre_mm) + circle.radius_mm);
  return largest;
}

// MatcherOptions::single_limb_hypotheses (see there): hypotheses of a lying solid of revolution
// from one observed line that may be a silhouette line of one of its cylinders.
void GenerateFromSingleLimbs(const MatcherOptions& options,
                             const ObservedWireframe& observed,
                             const std::vector<MatcherModel>& models,
                             const TablePlane& table_in_cam,
                             const Eigen::Vector3d& viewpoint_in_cam,
                             std::vector<int>& pairs_per_model,
                             GenerationResult& result) {
  const Eigen::Vector3d up = table_in_cam.normal().normalized();
  const double max_tilt_sine = std::sin(options.single_limb_max_tilt_rad);
  for (size_t m = 0; m < models.size(); ++m) {
    const MatcherModel& model = models[m];
    for (const ModelCylinder& cylinder : model.cylinders) {
      const double axis_height = LargestRadiusAbout(model, cylinder);
      for (const ObservedEdge& edge : observed.edges) {
        if (pairs_per_model[m] >= options.max_feature_pairs_per_model) break;
        const Eigen::Vector3d a = observed.vertices_mm.at(edge.start);
        const Eigen::Vector3d b = observed.vertices_mm.at(edge.end);
        const double length = (b - a).norm();
        if (length <= 0.0 || length >= options.upper_end_point_limit * cylinder.length_mm ||
            length < options.single_limb_min_length_fraction * cylinder.length_mm) {
          continue;
        }
        const Eigen::Vector3d d = (b - a) / length;
        if (std::abs(d.dot(up)) > max_tilt_sine) continue;
        // The axis is parallel to the table: the line direction projected onto it.
        const Eigen::Vector3d k = (d - d.dot(up) * up).normalized();
        const Eigen::Vector3d mid = 0.5 * (a + b);
        // Unit normal of the plane through the viewpoint and the line (the tangent plane), and
        // the direction in it across the line.
        const Eigen::Vector3d tangent_normal = k.cross(mid - viewpoint_in_cam).normalized();
        const Eigen::Vector3d across = k.cross(tangent_normal);
        const double across_up = across.dot(up);
        if (!tangent_normal.allFinite() || std::abs(across_up) < 0.1) continue;  // grazing view
        const double mid_height = table_in_cam.signedDistance(mid);
        for (const double side : {1.0, -1.0}) {
          // axis point = mid + side·r·tangent_normal + β·across at height axis_height.
          const double alpha = side * cylinder.radius_mm;
          const double beta =
              (axis_height - mid_height - alpha * tangent_normal.dot(up)) / across_up;
          // β is how far the observed line is off the predicted silhouette line (in its plane).
          if (std::abs(beta) > options.single_limb_max_depth_offset_mm) continue;
          const Eigen::Vector3d axis_point = mid + alpha * tangent_normal + beta * across;
          const double low = (a - mid).dot(k);
          const double high = (b - mid).dot(k);
          AddCylinderHypotheses(options,
                                models,
                                static_cast<int>(m),
                                cylinder,
                                axis_point,
                                k,
                                std::min(low, high),
                                std::max(low, high),
                                table_in_cam,
                                pairs_per_model,
                                result);
        }
      }
    }
  }
}

}  // namespace

GenerationResult GenerateHypotheses(const MatcherOptions& options,
                                    const ObservedWireframe& observed,
                                    const std::vector<MatcherModel>& models,
                                    const std::optional<TablePlane>& table_in_cam,
                                    const Eigen::Vector3d& viewpoint_in_cam) {
  options.Check();
  GenerationResult result;
  std::vector<int> pairs_per_model(models.size(), 0);
  // Start features past max_start_features, for those passed over for the table limits.
  const auto select = [&](MatcherOptions select_options, bool pairs_without_common_vertex) {
    if (options.table_limits_in_generation && table_in_cam)
      select_options.max_start_features += options.max_start_features_outside_table;
    return SelectStartFeatures(select_options, observed, pairs_without_common_vertex);
  };
  GenerateFrom(options,
               observed,
               models,
               select(options, /*pairs_without_common_vertex=*/false),
               table_in_cam,
               pairs_per_model,
               result);
  // s2 only when s1 gives no feature pair (§5.9.3).
  const bool s1_used = [&] {
    for (const Hypothesis& h : result.hypotheses) {
      if (h.start_feature >= 0 &&
          result.start_features[h.start_feature].kind == StartFeatureKind::kCorner) {
        return true;
      }
    }
    return false;
  }();
  if (options.use_s2 && !s1_used && observed.edges.size() >= 2) {
    MatcherOptions s2_options = options;
    s2_options.use_s3 = false;
    s2_options.use_s4 = false;
    s2_options.use_s5 = false;
    // The s2 features get their own quota of used start features.
    GenerationResult s2_result;
    s2_result.start_features = result.start_features;
    GenerateFrom(s2_options,
                 observed,
                 models,
                 select(s2_options, /*pairs_without_common_vertex=*/true),
                 table_in_cam,
                 pairs_per_model,
                 s2_result);
    s2_result.hypotheses.insert(
        s2_result.hypotheses.begin(), result.hypotheses.begin(), result.hypotheses.end());
    s2_result.stats.start_features += result.stats.start_features;
    s2_result.stats.used_start_features += result.stats.used_start_features;
    s2_result.stats.feature_pairs += result.stats.feature_pairs;
    s2_result.stats.outside_table += result.stats.outside_table;
    s2_result.stats.passed_over_start_features += result.stats.passed_over_start_features;
    s2_result.stats.symmetric_duplicates += result.stats.symmetric_duplicates;
    s2_result.stats.used_s2 = true;
    result = std::move(s2_result);
  }
  if (options.use_silhouettes) {
    GenerateFromSilhouettes(options, observed, models, table_in_cam, pairs_per_model, result);
    if (options.single_limb_hypotheses && table_in_cam) {
      GenerateFromSingleLimbs(
          options, observed, models, *table_in_cam, viewpoint_in_cam, pairs_per_model, result);
    }
  }
  return result;
}

std::ostream& operator<<(std::ostream& os, const Hypothesis& hypothesis) {
  const Eigen::AngleAxisd rotation(hypothesis.cam_from_part.linear());
  return os << "Hypothesis{model " << hypothesis.model << ", t=("
            << hypothesis.cam_from_part.translation().transpose() << ") mm, R=" << rotation.angle()
            << " rad about (" << rotation.axis().transpose() << "), start "
            << hypothesis.start_feature << (hypothesis.rotation_unresolved ? ", unresolved" : "")
            << "}";
}

std::ostream& operator<<(std::ostream& os, const GenerationStats& stats) {
  return os << "GenerationStats{start features " << stats.start_features << " (used "
            << stats.used_start_features << (stats.used_s2 ? ", s2" : "") << "), feature pairs "
            << stats.feature_pairs << ", outside table " << stats.outside_table
            << " (start features passed over " << stats.passed_over_start_features << ")"
            << ", symmetric duplicates " << stats.symmetric_duplicates << "}";
}

}  // namespace palletlab::recog
