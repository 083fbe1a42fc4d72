#include "cad/symmetry_search.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace palletlab::cad {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// A line (two end points) or a circle (centre and the two points at ± radius along the normal,
// which any symmetry of the circle keeps), as the key points that a symmetry must map onto the
// key points of a feature of the same kind.
struct Feature {
  bool circle = false;
  double size_mm = 0.0;  // length or radius
  Eigen::Vector3d middle_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // line direction or circle normal, unit
  std::vector<Eigen::Vector3d> keys_mm;                  // in one orientation
  // Key points in orientation 0 or 1 (a line end for end, a circle's normal reversed).
  std::vector<Eigen::Vector3d> Keys(int orientation) const {
    if (orientation == 0) return keys_mm;
    return circle ? std::vector<Eigen::Vector3d>{keys_mm[0], keys_mm[2], keys_mm[1]}
                  : std::vector<Eigen::Vector3d>{keys_mm[1], keys_mm[0]};
  }
};

std::vector<Feature> Features(const WireframeModel& model) {
  std::vector<Feature> features;
  for (const WireframeEdge& e : model.edges) {
    if (e.seam) continue;
    const Eigen::Vector3d& p = model.vertices_mm.at(e.start);
    const Eigen::Vector3d& q = model.vertices_mm.at(e.end);
    Feature f;
    f.size_mm = (q - p).norm();
    f.middle_mm = 0.5 * (p + q);
    f.direction = (q - p).normalized();
    f.keys_mm = {p, q};
    features.push_back(f);
  }
  for (const Circle3d& c : model.circles) {
    Feature f;
    f.circle = true;
    f.size_mm = c.radius_mm;
    f.middle_mm = c.centre_mm;
    f.direction = c.normal.normalized();
    f.keys_mm = {c.centre_mm,
                 c.centre_mm + c.radius_mm * f.direction,
                 c.centre_mm - c.radius_mm * f.direction};
    features.push_back(f);
  }
  return features;
}

double DistanceToLine(const Eigen::Vector3d& p,
                      const Eigen::Vector3d& point_on_line,
                      const Eigen::Vector3d& direction) {
  const Eigen::Vector3d d = p - point_on_line;
  return (d - d.dot(direction) * direction).norm();
}

class SelfMatcher {
 public:
  SelfMatcher(const SymmetrySearchOptions& options, std::vector<Feature> features)
      : options_(options),
        features_(std::move(features)),
        cos_angle_(std::cos(options.angle_tolerance_deg * kDegToRad)) {
    for (const Feature& f : features_) centroid_mm_ += f.middle_mm;
    if (!features_.empty()) centroid_mm_ /= static_cast<double>(features_.size());
  }

  const std::vector<Feature>& Features() const { return features_; }

  bool Similar(const Feature& a, const Feature& b) const {
    return a.circle == b.circle &&
           std::abs(a.size_mm - b.size_mm) <= options_.distance_tolerance_mm;
  }

  // When every feature maps onto a feature of its kind, the least-squares pose over all the
  // matched key points (thesis §5.4.3); nullopt otherwise.
  std::optional<Eigen::Isometry3d> Verify(const Eigen::Isometry3d& s) const {
    const double tol = options_.distance_tolerance_mm;
    std::vector<Eigen::Vector3d> source, target;
    for (const Feature& f : features_) {
      const std::vector<Eigen::Vector3d> keys = f.keys_mm;
      bool matched = false;
      for (const Feature& g : features_) {
        if (!Similar(f, g)) continue;
        const Eigen::Vector3d direction = s.linear() * f.direction;
        if (f.circle) {
          const double cosine = direction.dot(g.direction);
          if ((s * f.middle_mm - g.middle_mm).norm() > tol || std::abs(cosine) < cos_angle_) {
            continue;
          }
          const std::vector<Eigen::Vector3d> g_keys = g.Keys(cosine > 0.0 ? 0 : 1);
          source.insert(source.end(), keys.begin(), keys.end());
          target.insert(target.end(), g_keys.begin(), g_keys.end());
          matched = true;
          break;
        }
        for (int orientation = 0; orientation < 2 && !matched; ++orientation) {
          const std::vector<Eigen::Vector3d> g_keys = g.Keys(orientation);
          if ((s * keys[0] - g_keys[0]).norm() <= tol && (s * keys[1] - g_keys[1]).norm() <= tol) {
            source.insert(source.end(), keys.begin(), keys.end());
            target.insert(target.end(), g_keys.begin(), g_keys.end());
            matched = true;
          }
        }
        if (matched) break;
      }
      if (!matched) return std::nullopt;
    }
    const std::optional<Eigen::Isometry3d> refined = FitPose(source, target);
    return refined ? refined : std::optional<Eigen::Isometry3d>(s);
  }

  // Least-squares rigid motion (proper rotation) mapping `source` onto `target` (Eigen's Umeyama);
  // nullopt when a point misses its target by more than the distance tolerance.
  std::optional<Eigen::Isometry3d> FitPose(const std::vector<Eigen::Vector3d>& source,
                                           const std::vector<Eigen::Vector3d>& target) const {
    Eigen::Matrix3Xd src(3, source.size()), dst(3, target.size());
    for (size_t i = 0; i < source.size(); ++i) {
      src.col(static_cast<Eigen::Index>(i)) = source[i];
      dst.col(static_cast<Eigen::Index>(i)) = target[i];
    }
    Eigen::Isometry3d pose(Eigen::umeyama(src, dst, false));
    for (size_t i = 0; i < source.size(); ++i) {
      if ((pose * source[i] - target[i]).norm() > options_.distance_tolerance_mm) {
        return std::nullopt;
      }
    }
    return pose;
  }

  bool Same(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) const {
    const double angle = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
    return angle <= options_.angle_tolerance_deg * kDegToRad &&
           (a * centroid_mm_ - b * centroid_mm_).norm() <= options_.distance_tolerance_mm;
  }

 private:
  const SymmetrySearchOptions& options_;
  std::vector<Feature> features_;
  double cos_angle_;
  Eigen::Vector3d centroid_mm_ = Eigen::Vector3d::Zero();
};

// Every circle on one axis and every line on it too: a solid of revolution.
std::optional<SymmetryGroup> ContinuousGroup(const SymmetrySearchOptions& options,
                                             const SelfMatcher& matcher) {
  const std::vector<Feature>& features = matcher.Features();
  const double tol = options.distance_tolerance_mm;
  const double cos_angle = std::cos(options.angle_tolerance_deg * kDegToRad);
  const auto first_circle =
      std::find_if(features.begin(), features.end(), [](const Feature& f) { return f.circle; });
  const Feature& reference = first_circle != features.end() ? *first_circle : features.front();
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();
  for (const Feature& f : features) {
    if (std::abs(f.direction.dot(reference.direction)) < cos_angle) return std::nullopt;
    for (const Eigen::Vector3d& key : f.keys_mm) {
      if (DistanceToLine(key, reference.middle_mm, reference.direction) > tol) return std::nullopt;
    }
    axis +=
        f.direction.dot(reference.direction) > 0.0 ? f.direction : Eigen::Vector3d(-f.direction);
    point_mm += f.middle_mm;
  }
  axis.normalize();
  point_mm /= static_cast<double>(features.size());
  // The flip, if any, turns the axis end for end about the middle of the features along it.
  double low = std::numeric_limits<double>::infinity();
  double high = -low;
  for (const Feature& f : features) {
    for (const Eigen::Vector3d& key : f.keys_mm) {
      low = std::min(low, (key - point_mm).dot(axis));
      high = std::max(high, (key - point_mm).dot(axis));
    }
  }
  const Eigen::Vector3d centre_mm = point_mm + 0.5 * (low + high) * axis;
  SymmetryGroup group;
  group.continuous.push_back(ContinuousSymmetry{.axis = axis, .offset_mm = centre_mm});
  const Eigen::Isometry3d flip = Eigen::Translation3d(centre_mm) *
                                 Eigen::AngleAxisd(std::numbers::pi, axis.unitOrthogonal()) *
                                 Eigen::Translation3d(-centre_mm);
  if (matcher.Verify(flip)) group.discrete.push_back(flip);
  return group;
}

}  // namespace

void SymmetrySearchOptions::Check() const {
  auto require =
      [](bool condition, const std::string& field, const std::string& requirement, double value) {
        if (condition) return;
        std::ostringstream os;
        os << "SymmetrySearchOptions." << field << " must be " << requirement << ", got " << value
           << " (cad/symmetry_search.cpp)";
        throw std::invalid_argument(os.str());
      };
  require(distance_tolerance_mm > 0.0, "distance_tolerance_mm", "> 0", distance_tolerance_mm);
  require(angle_tolerance_deg > 0.0 && angle_tolerance_deg < 90.0,
          "angle_tolerance_deg",
          "in (0, 90)",
          angle_tolerance_deg);
}

SymmetryGroup FindSymmetries(const SymmetrySearchOptions& options, const WireframeModel& model) {
  options.Check();
  const SelfMatcher matcher(options, Features(model));
  const std::vector<Feature>& features = matcher.Features();
  if (features.empty()) return SymmetryGroup{};
  if (std::optional<SymmetryGroup> continuous = ContinuousGroup(options, matcher)) {
    return *continuous;
  }

  // Hypotheses from a reference pair of features (A, B) that fixes a pose: every symmetry maps
  // them onto some similar pair (A', B'), so trying all such pairs finds every symmetry. A is the
  // feature with the fewest similar ones; B the one, off A's line or axis, with the fewest.
  auto similar_count = [&](const Feature& f) {
    return std::count_if(
        features.begin(), features.end(), [&](const Feature& g) { return matcher.Similar(f, g); });
  };
  const double off_line_mm = 10.0 * options.distance_tolerance_mm;
  size_t a = 0;
  for (size_t i = 1; i < features.size(); ++i) {
    if (similar_count(features[i]) < similar_count(features[a])) a = i;
  }
  std::optional<size_t> b;
  for (size_t i = 0; i < features.size(); ++i) {
    if (i == a) continue;
    const bool off_line = std::any_of(
        features[i].keys_mm.begin(), features[i].keys_mm.end(), [&](const Eigen::Vector3d& key) {
          return DistanceToLine(key, features[a].middle_mm, features[a].direction) > off_line_mm;
        });
    if (!off_line) continue;
    if (!b || similar_count(features[i]) < similar_count(features[*b]) ||
        (similar_count(features[i]) == similar_count(features[*b]) &&
         (features[i].middle_mm - features[a].middle_mm).norm() <
             (features[*b].middle_mm - features[a].middle_mm).norm())) {
      b = i;
    }
  }
  if (!b) return SymmetryGroup{};  // cannot happen: all on one line is the continuous case
  const Feature& fa = features[a];
  const Feature& fb = features[*b];
  const double separation_mm = (fa.middle_mm - fb.middle_mm).norm();

  std::vector<Eigen::Isometry3d> found;
  auto add = [&](const Eigen::Isometry3d& s) {
    for (const Eigen::Isometry3d& t : found) {
      if (matcher.Same(s, t)) return false;
    }
    found.push_back(s);
    return true;
  };
  for (size_t i = 0; i < features.size(); ++i) {
    if (!matcher.Similar(fa, features[i])) continue;
    for (size_t j = 0; j < features.size(); ++j) {
      if (j == i || !matcher.Similar(fb, features[j])) continue;
      if (std::abs((features[i].middle_mm - features[j].middle_mm).norm() - separation_mm) >
          2.0 * options.distance_tolerance_mm) {
        continue;
      }
      for (int oa = 0; oa < 2; ++oa) {
        for (int ob = 0; ob < 2; ++ob) {
          std::vector<Eigen::Vector3d> source = fa.keys_mm;
          source.insert(source.end(), fb.keys_mm.begin(), fb.keys_mm.end());
          std::vector<Eigen::Vector3d> target = features[i].Keys(oa);
          const std::vector<Eigen::Vector3d> target_b = features[j].Keys(ob);
          target.insert(target.end(), target_b.begin(), target_b.end());
          const std::optional<Eigen::Isometry3d> hypothesis = matcher.FitPose(source, target);
          if (!hypothesis) continue;
          if (const std::optional<Eigen::Isometry3d> symmetry = matcher.Verify(*hypothesis)) {
            add(*symmetry);
          }
        }
      }
    }
  }

  // Closure under composition: a missing product is verified and added (it can only be missed
  // through tolerances); one that does not verify means the tolerances are inconsistent.
  for (bool grown = true; grown;) {
    grown = false;
    for (size_t i = 0; i < found.size() && !grown; ++i) {
      for (size_t j = 0; j < found.size() && !grown; ++j) {
        const Eigen::Isometry3d product = found[i] * found[j];
        if (std::any_of(found.begin(), found.end(), [&](const Eigen::Isometry3d& s) {
              return matcher.Same(product, s);
            })) {
          continue;
        }
        if (const std::optional<Eigen::Isometry3d> symmetry = matcher.Verify(product)) {
          grown = add(*symmetry);
        } else {
          spdlog::warn(
              "FindSymmetries: the product of symmetries {} and {} does not map the model "
              "onto itself; the group is not closed",
              i,
              j);
        }
      }
    }
  }

  SymmetryGroup group;  // identity first, exactly
  for (const Eigen::Isometry3d& s : found) {
    if (!matcher.Same(s, Eigen::Isometry3d::Identity())) group.discrete.push_back(s);
  }
  return group;
}

bool AreEquivalent(const SymmetryGroup& a,
                   const SymmetryGroup& b,
                   double max_angle_rad,
                   double max_distance_mm) {
  if (a.continuous.size() != b.continuous.size() || a.discrete.size() != b.discrete.size()) {
    return false;
  }
  const double cos_angle = std::cos(max_angle_rad);
  for (const ContinuousSymmetry& ca : a.continuous) {
    const bool matched =
        std::any_of(b.continuous.begin(), b.continuous.end(), [&](const ContinuousSymmetry& cb) {
          return std::abs(ca.axis.dot(cb.axis)) >= cos_angle &&
                 DistanceToLine(cb.offset_mm, ca.offset_mm, ca.axis.normalized()) <=
                     max_distance_mm;
        });
    if (!matched) return false;
  }
  // x and y are the same symmetry when x⁻¹ y is the identity, or with a continuous axis, any
  // rotation about that axis (it keeps the axis' direction and its points).
  auto same = [&](const Eigen::Isometry3d& x, const Eigen::Isometry3d& y) {
    const Eigen::Isometry3d delta = x.inverse() * y;
    if (a.continuous.empty()) {
      return Eigen::AngleAxisd(delta.linear()).angle() <= max_angle_rad &&
             delta.translation().norm() <= max_distance_mm;
    }
    const Eigen::Vector3d axis = a.continuous.front().axis.normalized();
    const Eigen::Vector3d point = a.continuous.front().offset_mm;
    return (delta.linear() * axis).dot(axis) >= cos_angle &&
           (delta * point - point).norm() <= max_distance_mm;
  };
  std::vector<bool> used(b.discrete.size(), false);
  for (const Eigen::Isometry3d& x : a.discrete) {
    bool matched = false;
    for (size_t j = 0; j < b.discrete.size() && !matched; ++j) {
      if (!used[j] && same(x, b.discrete[j])) matched = used[j] = true;
    }
    if (!matched) return false;
  }
  return true;
}

std::ostream& operator<<(std::ostream& os, const SymmetryGroup& group) {
  os << "SymmetryGroup{" << group.discrete.size() << " discrete:";
  for (const Eigen::Isometry3d& s : group.discrete) {
    const Eigen::AngleAxisd rotation(s.linear());
    os << " [" << rotation.angle() * 180.0 / std::numbers::pi << " deg about ("
       << rotation.axis().transpose() << "), t=(" << s.translation().transpose() << ")]";
  }
  os << ", " << group.continuous.size() << " continuous:";
  for (const ContinuousSymmetry& c : group.continuous) os << " " << c;
  return os << "}";
}

}  // namespace palletlab::cad
