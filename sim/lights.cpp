#include "sim/lights.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace palletlab::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double Luminance(const Eigen::Vector3d& rgb) {
  return 0.2126 * rgb.x() + 0.7152 * rgb.y() + 0.0722 * rgb.z();
}

// Orthonormal axes of a rectangle: edge directions of size.x and size.y. The stored lights'
// normal and axis are already unit and perpendicular (see the constructor).
void RectangleAxes(const scenes::Light& light, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  e1 = light.axis;
  e2 = light.normal.cross(e1);
}

// The light with unit normal and axis (a rectangle's axis made perpendicular to its normal), so
// that sampling and intersecting need not normalise them per ray.
scenes::Light Normalised(const scenes::Light& light) {
  scenes::Light l = light;
  if (l.normal.norm() > 0.0) l.normal.normalize();
  if (l.type == scenes::LightType::kRectangle) l.axis -= l.axis.dot(l.normal) * l.normal;
  if (l.axis.norm() > 0.0) l.axis.normalize();
  return l;
}

}  // namespace

LightSet::LightSet(const std::vector<scenes::Light>& lights) {
  Eigen::Vector3d ambient = Eigen::Vector3d::Zero();
  bool has_ambient = false;
  std::vector<double> weight;
  for (const scenes::Light& light : lights) {
    if (light.type == scenes::LightType::kAmbient) {
      ambient += light.radiance;
      has_ambient = true;
      continue;
    }
    if (light.type == scenes::LightType::kRectangle &&
        !(light.size_mm.minCoeff() > 0.0 && light.normal.norm() > 0.0 &&
          light.axis.cross(light.normal).norm() > 1e-9)) {
      throw std::invalid_argument(
          "LightSet: rectangle light needs positive size and axis ⟂ normal");
    }
    if (light.type == scenes::LightType::kTube &&
        !(light.radius_mm > 0.0 && light.length_mm > 0.0 && light.axis.norm() > 0.0)) {
      throw std::invalid_argument("LightSet: tube light needs positive radius, length and axis");
    }
    if (light.type == scenes::LightType::kPoint && !(light.radius_mm > 0.0)) {
      throw std::invalid_argument("LightSet: point light needs a positive sphere radius");
    }
    lights_.push_back(Normalised(light));
    radiance_.push_back(light.radiance.cast<float>().array());
    const double d2 = std::max(light.position_mm.squaredNorm(), 1.0);
    const double l = std::max(Luminance(light.radiance), 0.0);
    switch (light.type) {
      case scenes::LightType::kRectangle: {
        const double cos_l =
            std::abs(light.normal.normalized().dot(light.position_mm.normalized()));
        weight.push_back(l * light.size_mm.prod() * std::max(cos_l, 0.1) / d2);
        break;
      }
      case scenes::LightType::kTube:
        weight.push_back(l * 2.0 * light.radius_mm * light.length_mm / d2);
        break;
      default:
        weight.push_back(l * std::numbers::pi * light.radius_mm * light.radius_mm / d2);
        break;
    }
  }
  if (has_ambient) {
    scenes::Light environment;
    environment.type = scenes::LightType::kAmbient;
    environment.radiance = ambient;
    environment_ = static_cast<int>(lights_.size());
    lights_.push_back(environment);
    radiance_.push_back(ambient.cast<float>().array());
    weight.push_back(std::numbers::pi * std::max(Luminance(ambient), 0.0));
  }
  for (const scenes::Light& l : lights_) {
    TubeConstants tube;
    if (l.type == scenes::LightType::kTube) {
      tube.centre_mm = l.position_mm;
      tube.radius2_mm2 = l.radius_mm * l.radius_mm;
      tube.inv_two_radius = 1.0 / (2.0 * l.radius_mm);
    }
    tubes_.push_back(tube);
    Eigen::Vector3d low = Eigen::Vector3d::Constant(kInf);
    Eigen::Vector3d high = Eigen::Vector3d::Constant(-kInf);
    switch (l.type) {
      case scenes::LightType::kAmbient:
        break;
      case scenes::LightType::kRectangle: {
        Eigen::Vector3d e1, e2;
        RectangleAxes(l, e1, e2);
        for (const double sx : {-0.5, 0.5}) {
          for (const double sy : {-0.5, 0.5}) {
            const Eigen::Vector3d corner =
                l.position_mm + sx * l.size_mm.x() * e1 + sy * l.size_mm.y() * e2;
            low = low.cwiseMin(corner);
            high = high.cwiseMax(corner);
          }
        }
        break;
      }
      case scenes::LightType::kTube: {
        const Eigen::Vector3d half = 0.5 * l.length_mm * l.axis;
        low = (l.position_mm - half).cwiseMin(l.position_mm + half) -
              Eigen::Vector3d::Constant(l.radius_mm);
        high = (l.position_mm - half).cwiseMax(l.position_mm + half) +
               Eigen::Vector3d::Constant(l.radius_mm);
        break;
      }
      case scenes::LightType::kPoint:
        low = l.position_mm - Eigen::Vector3d::Constant(l.radius_mm);
        high = l.position_mm + Eigen::Vector3d::Constant(l.radius_mm);
        break;
    }
    bounds_low_.push_back((low - Eigen::Vector3d::Constant(1.0)).cast<float>());
    bounds_high_.push_back((high + Eigen::Vector3d::Constant(1.0)).cast<float>());
    all_low_ = all_low_.cwiseMin(bounds_low_.back());
    all_high_ = all_high_.cwiseMax(bounds_high_.back());
  }
  const int n = static_cast<int>(lights_.size());
  double total = 0.0;
  for (const double w : weight) total += w;
  pick_probability_.resize(n);
  for (int i = 0; i < n; ++i) {
    const double share = total > 0.0 ? weight[i] / total : 1.0 / n;
    pick_probability_[i] = static_cast<float>(0.9 * share + 0.1 / n);
  }
  float sum = 0.0f;
  for (int i = 0; i < n; ++i) {
    sum += pick_probability_[i];
    pick_cdf_.push_back(sum);
  }
  for (float& c : pick_cdf_) c /= sum;
  for (float& p : pick_probability_) p /= sum;
}

std::optional<LightSample> LightSet::Sample(int light,
                                            const Eigen::Vector3d& point_mm,
                                            const Eigen::Vector3d& normal,
                                            const Eigen::Vector2f& u) const {
  const scenes::Light& l = lights_[light];
  LightSample sample;
  sample.radiance = radiance_[light];
  switch (l.type) {
    case scenes::LightType::kAmbient: {
      const ShadingFrame frame = MakeShadingFrame(normal.cast<float>(), Eigen::Vector3f::UnitX());
      const Eigen::Vector3f local = SampleCosineHemisphere(u);
      sample.wi = frame.ToWorld(local).cast<double>().normalized();
      sample.distance_mm = kInf;
      sample.pdf = local.z() / std::numbers::pi_v<float>;
      if (!(sample.pdf > 0.0f)) return std::nullopt;
      return sample;
    }
    case scenes::LightType::kRectangle: {
      Eigen::Vector3d e1, e2;
      RectangleAxes(l, e1, e2);
      const Eigen::Vector3d& n = l.normal;
      const Eigen::Vector3d q =
          l.position_mm + (u.x() - 0.5) * l.size_mm.x() * e1 + (u.y() - 0.5) * l.size_mm.y() * e2;
      const Eigen::Vector3d to_light = q - point_mm;
      const double d2 = to_light.squaredNorm();
      sample.distance_mm = std::sqrt(d2);
      sample.wi = to_light / sample.distance_mm;
      const double cos_l = -n.dot(sample.wi);
      if (!(cos_l > 0.0)) return std::nullopt;  // the point is behind the emitting side
      sample.pdf = static_cast<float>(d2 / (l.size_mm.prod() * cos_l));
      return sample;
    }
    case scenes::LightType::kTube: {
      // Area sampling of the surface facing the point, a product of two densities. Around the
      // axis: the arc of the cylinder that faces the point, with density ∝ cos φ over the arc (φ
      // the angle from the direction towards the point): seen from afar, the arc's projected
      // width, so every sample carries about the same radiance (a uniform φ makes samples near
      // the silhouette nearly worthless, a per-sample spread of about 50 %). Along the axis: the
      // axial coordinate s (relative to the point's foot on the axis) by the angle θ it subtends,
      // s = h tan θ, h = d⊥ sin β = √(d⊥² − r²) (the distance to the tube's tangent lines; any
      // h > 0 gives an exact density, this one is already at hand), with x = sin θ uniform
      // between the two tube ends: p(s) = h² / (Δx (h² + s²)^{3/2}). A strip ds of the tube
      // subtends 2 r cos θ ds / d² = 2 r h ds / (h² + s²)^{3/2} (the foreshortened strip over the
      // squared distance), so the samples are nearly uniform in solid angle; uniform s leaves the
      // 1 / d² falloff along the tube (samples far along a 1200 mm tube weigh several times
      // those above the point), uniform θ leaves a factor cos θ. Unlike θ itself, sin θ needs no
      // atan2 and sin/cos: x = s / √(h² + s²), s = h x / √(1 − x²).
      // Divisions and square roots are most of this function's time, and they sit on the path
      // vertex's dependency chain: the formulas are arranged so that they run in few rounds of
      // independent operations, with the per-light constants of tubes_. The geometry stays in
      // double: in float, samples at the silhouette would miss the exact ray–cylinder test.
      const TubeConstants& tube = tubes_[light];
      const Eigen::Vector3d& a = l.axis;
      const Eigen::Vector3d v = point_mm - tube.centre_mm;
      const double z_point = v.dot(a);
      const Eigen::Vector3d perp = v - z_point * a;
      const double d_perp2 = perp.squaredNorm();
      if (!(d_perp2 > tube.radius2_mm2)) return std::nullopt;
      // sin φ = w sin β with w uniform in [−1, 1); sin β = √(1 − r² / d⊥²).
      const double w = 2.0 * u.y() - 1.0;
      const double h2 = d_perp2 - tube.radius2_mm2;  // (d⊥ sin β)², > 0
      const double h = std::sqrt(h2);                // d⊥ sin β
      // d⊥ cos φ = √(d⊥² − (w d⊥ sin β)²), computed from d⊥² directly (not from h).
      const double c = std::sqrt(std::max(0.0, d_perp2 - w * w * h2));
      const double inv_d_perp2 = 1.0 / d_perp2;
      // The tube's ends at s0 and s1 = s0 + L, at sines x_i = s_i / R_i, R_i = √(h² + s_i²).
      // Without divisions on the way to s: with X = x R0 R1 = (1 − u) s0 R1 + u s1 R0 and
      // D = Δx R0 R1 = s1 R0 − s0 R1, cos² θ = 1 − x² = Q / P for P = (R0 R1)² and
      // Q = (R0 R1 − X)(R0 R1 + X), so s = h x / cos θ = h X / √Q.
      const double s0 = -0.5 * l.length_mm - z_point;
      const double s1 = s0 + l.length_mm;
      const double r0 = std::sqrt(h2 + s0 * s0);
      const double r1 = std::sqrt(h2 + s1 * s1);
      // nq = cos φ e1 + sin φ e2 with e1 = perp / d⊥, e2 = a × e1; it is ⟂ a.
      const Eigen::Vector3d nq = (c * perp + (w * h) * a.cross(perp)) * inv_d_perp2;
      // q − point = s a + b, with q = centre + (z_point + s) a + r nq and b = r nq − perp ⟂ a:
      // the part of the sample that does not depend on s.
      const Eigen::Vector3d b = l.radius_mm * nq - perp;
      // cos_l · distance = −nq · (s a + b) = −nq · b: known before s, the pdf needs no
      // 1 / distance.
      const double cos_l_distance = -nq.dot(b);
      if (!(cos_l_distance > 0.0) || !(c > 0.0)) return std::nullopt;
      const double m = b.squaredNorm();
      const double r01 = r0 * r1;
      const double big_x = (1.0 - u.x()) * (s0 * r1) + u.x() * (s1 * r0);
      const double big_d = s1 * r0 - s0 * r1;
      const double big_q = (r01 - big_x) * (r01 + big_x);  // > 0
      const double sqrt_q = std::sqrt(big_q);
      // s = h X / √Q is never formed: with d² = s² + m = N / Q for N = h² X² + m Q, the distance
      // is √N / √Q and wi = (s a + b) / distance = (h X a + √Q b) / √N, so √Q and √N run side by
      // side and s needs no division of its own. (X lies between s0 R1 and s1 R0, so s lies
      // between the tube's ends up to rounding, which only moves the shadow ray's end.)
      const double hx = h * big_x;
      const double big_n = hx * hx + m * big_q;
      const double sqrt_n = std::sqrt(big_n);
      // Solid angle density d² p(s) p(φ) / (r cos_l) with p(φ) = cos φ / (2 sin β) = c / (2 h),
      // cos_l = cos_l_distance / distance and p(s) = cos³ θ / (h Δx) = Q √Q / (P D h), P =
      // (R0 R1)²: with d² = N / Q and distance = √N / √Q it is N √N c / (2 r P D h²
      // cos_l_distance). The three reciprocals (1 / √N for wi, 1 / √Q for the distance, and the
      // pdf's denominator's) share one division (the product ∝ length¹⁵: about 1e45 at metre scale,
      // far from double's range).
      const double pdf_denominator = r01 * r01 * big_d * h2 * cos_l_distance;
      const double sqrt_nq = sqrt_n * sqrt_q;
      const double inv_all = 1.0 / (sqrt_nq * pdf_denominator);
      const double inv_sqrt_n = sqrt_q * pdf_denominator * inv_all;
      sample.distance_mm = sqrt_n * sqrt_n * pdf_denominator * inv_all;
      sample.wi = (hx * a + sqrt_q * b) * inv_sqrt_n;
      sample.pdf = static_cast<float>(big_n * c * tube.inv_two_radius * sqrt_nq * sqrt_n * inv_all);
      return sample;
    }
    case scenes::LightType::kPoint: {
      // Uniform in the cone of directions the sphere subtends.
      const Eigen::Vector3d to_centre = l.position_mm - point_mm;
      const double dc2 = to_centre.squaredNorm();
      const double r2 = l.radius_mm * l.radius_mm;
      if (!(dc2 > r2)) return std::nullopt;
      const double dc = std::sqrt(dc2);
      const double sin2_max = r2 / dc2;
      const double cos_max = std::sqrt(1.0 - sin2_max);
      const double one_minus_cos_max = sin2_max / (1.0 + cos_max);  // no cancellation
      const double one_minus_cos = u.x() * one_minus_cos_max;
      const double cos_theta = 1.0 - one_minus_cos;
      const double sin_theta = std::sqrt(std::max(0.0, one_minus_cos * (2.0 - one_minus_cos)));
      const double phi = 2.0 * std::numbers::pi * u.y();
      const ShadingFrame frame =
          MakeShadingFrame((to_centre / dc).cast<float>(), Eigen::Vector3f::UnitX());
      const Eigen::Vector3d w = to_centre / dc;
      const Eigen::Vector3d s = frame.s.cast<double>().normalized();
      const Eigen::Vector3d t = w.cross(s);
      sample.wi =
          (cos_theta * w + sin_theta * (std::cos(phi) * s + std::sin(phi) * t)).normalized();
      // Distance to the near intersection with the sphere.
      const double b = sample.wi.dot(to_centre);
      const double disc = std::max(0.0, b * b - (dc2 - r2));
      sample.distance_mm = b - std::sqrt(disc);
      sample.pdf = static_cast<float>(1.0 / (2.0 * std::numbers::pi * one_minus_cos_max));
      return sample;
    }
  }
  return std::nullopt;
}

float LightSet::Pdf(int light,
                    const Eigen::Vector3d& point_mm,
                    const Eigen::Vector3d& normal,
                    const Eigen::Vector3d& wi,
                    double t_mm) const {
  const scenes::Light& l = lights_[light];
  switch (l.type) {
    case scenes::LightType::kAmbient:
      return static_cast<float>(std::max(0.0, normal.dot(wi)) / std::numbers::pi);
    case scenes::LightType::kRectangle: {
      const double cos_l = -l.normal.dot(wi);
      if (!(cos_l > 0.0)) return 0.0f;
      return static_cast<float>(t_mm * t_mm / (l.size_mm.prod() * cos_l));
    }
    case scenes::LightType::kTube: {
      // As Sample: no normalisation, one division.
      const TubeConstants& tube = tubes_[light];
      const Eigen::Vector3d& a = l.axis;
      const Eigen::Vector3d v = point_mm - tube.centre_mm;
      const double z_point = v.dot(a);
      const Eigen::Vector3d perp = v - z_point * a;
      const double d_perp2 = perp.squaredNorm();
      if (!(d_perp2 > tube.radius2_mm2)) return 0.0f;
      const Eigen::Vector3d q = v + t_mm * wi;
      const Eigen::Vector3d q_perp = q - q.dot(a) * a;
      // Unnormalised: cos_l = −q⊥ · wi / |q⊥|, cos φ = q⊥ · perp / (|q⊥| d⊥).
      const double cos_l_q = -q_perp.dot(wi);
      const double cos_phi_q_d = q_perp.dot(perp);
      if (!(cos_l_q > 0.0) || !(cos_phi_q_d > 0.0)) return 0.0f;
      // h = d⊥ sin β = √(d⊥² − r²); the hit's axial coordinate from the point's foot.
      const double h2 = std::max(0.0, d_perp2 - tube.radius2_mm2);
      const double h = std::sqrt(h2);
      const double s = t_mm * wi.dot(a);
      const double s0 = -0.5 * l.length_mm - z_point;
      const double s1 = s0 + l.length_mm;
      const double r0 = std::sqrt(h2 + s0 * s0);
      const double r1 = std::sqrt(h2 + s1 * s1);
      const double m = h2 + s * s;
      // t² p(s) p(φ) / (r cos_l) with p(s) = h² / (Δx m^{3/2}), m = h² + s², Δx = D / (R0 R1),
      // p(φ) = cos φ / (2 sin β): t² (q⊥ · perp) h R0 R1 / (2 r D m^{3/2} (−q⊥ · wi)).
      return static_cast<float>(t_mm * t_mm * cos_phi_q_d * h * r0 * r1 * tube.inv_two_radius /
                                ((s1 * r0 - s0 * r1) * m * std::sqrt(m) * cos_l_q));
    }
    case scenes::LightType::kPoint: {
      const double dc2 = (l.position_mm - point_mm).squaredNorm();
      const double r2 = l.radius_mm * l.radius_mm;
      if (!(dc2 > r2)) return 0.0f;
      const double sin2_max = r2 / dc2;
      const double one_minus_cos_max = sin2_max / (1.0 + std::sqrt(1.0 - sin2_max));
      return static_cast<float>(1.0 / (2.0 * std::numbers::pi * one_minus_cos_max));
    }
  }
  return 0.0f;
}

std::optional<EmitterHit> LightSet::IntersectEmitters(const Ray& ray, double t_max) const {
  std::optional<EmitterHit> best;
  const Eigen::Vector3d& o = ray.origin_mm;
  const Eigen::Vector3d& d = ray.direction;
  const auto consider = [&](int light, double t, bool emitting) {
    if (!(t > ray.t_near && t < t_max && t < ray.t_far)) return;
    if (best && t >= best->t) return;
    best = EmitterHit{light, t, emitting ? radiance_[light] : Rgb::Zero()};
  };
  // Whether the ray's parameter interval [t_near, min(t_max, t_far)) crosses light i's box
  // (slab test); cheaper than most exact tests and false for most rays. Undecided (NaN) cases
  // count as crossing.
  // In float (the boxes are padded by 1 mm, far more than float's rounding at scene scale).
  const Eigen::Vector3f o_f = o.cast<float>();
  const Eigen::Vector3f d_f = d.cast<float>();
  // Most rays miss all emitters: first, without divisions, the rays that start outside the box
  // around all of them and move away from it (or parallel to it) along an axis. The slab test
  // below rejects exactly these too (t_near >= 0); NaN components fall through to it.
  for (int k = 0; k < 3; ++k) {
    if ((o_f[k] < all_low_[k] && d_f[k] <= 0.0f) || (o_f[k] > all_high_[k] && d_f[k] >= 0.0f))
      return best;
  }
  const float t_near = static_cast<float>(ray.t_near);
  const float t_end = static_cast<float>(std::min(t_max, ray.t_far));
  // 1 / d once per ray, not per light and axis (divisions dominate the slab test).
  const Eigen::Vector3f inv_d(d_f.x() != 0.0f ? 1.0f / d_f.x() : 0.0f,
                              d_f.y() != 0.0f ? 1.0f / d_f.y() : 0.0f,
                              d_f.z() != 0.0f ? 1.0f / d_f.z() : 0.0f);
  const auto crosses = [&](const Eigen::Vector3f& low, const Eigen::Vector3f& high) {
    float t0 = t_near, t1 = t_end;
    for (int k = 0; k < 3; ++k) {
      if (d_f[k] == 0.0f) {
        if (o_f[k] < low[k] || o_f[k] > high[k]) return false;
        continue;
      }
      float a = (low[k] - o_f[k]) * inv_d[k];
      float b = (high[k] - o_f[k]) * inv_d[k];
      if (a > b) std::swap(a, b);
      if (a > t0) t0 = a;
      if (b < t1) t1 = b;
      if (t0 > t1) return false;
    }
    return true;
  };
  const auto crosses_box = [&](int i) { return crosses(bounds_low_[i], bounds_high_[i]); };
  // Most rays miss all emitters: one test against the box around all of them first.
  if (!crosses(all_low_, all_high_)) return best;
  for (int i = 0; i < Size(); ++i) {
    const scenes::Light& l = lights_[i];
    if (l.type != scenes::LightType::kAmbient && !crosses_box(i)) continue;
    switch (l.type) {
      case scenes::LightType::kAmbient:
        break;
      case scenes::LightType::kRectangle: {
        const Eigen::Vector3d& n = l.normal;
        const double denom = n.dot(d);
        if (denom == 0.0) break;
        const double t = n.dot(l.position_mm - o) / denom;
        Eigen::Vector3d e1, e2;
        RectangleAxes(l, e1, e2);
        const Eigen::Vector3d q = o + t * d - l.position_mm;
        if (std::abs(q.dot(e1)) <= 0.5 * l.size_mm.x() &&
            std::abs(q.dot(e2)) <= 0.5 * l.size_mm.y()) {
          consider(i, t, denom < 0.0);
        }
        break;
      }
      case scenes::LightType::kTube: {
        // |(o + t d − c)⊥|² = r², the near root from outside; the caps do not emit.
        const Eigen::Vector3d& a = l.axis;
        const Eigen::Vector3d oc = o - l.position_mm;
        const Eigen::Vector3d op = oc - oc.dot(a) * a;
        const Eigen::Vector3d dp = d - d.dot(a) * a;
        const double qa = dp.squaredNorm();
        if (qa == 0.0) break;
        const double qb = op.dot(dp);
        const double qc = op.squaredNorm() - l.radius_mm * l.radius_mm;
        const double disc = qb * qb - qa * qc;
        if (disc < 0.0 || qc <= 0.0) break;
        const double t = (-qb - std::sqrt(disc)) / qa;
        if (std::abs((oc + t * d).dot(a)) <= 0.5 * l.length_mm) consider(i, t, true);
        break;
      }
      case scenes::LightType::kPoint: {
        const Eigen::Vector3d oc = o - l.position_mm;
        const double qa = d.squaredNorm();
        const double qb = oc.dot(d);
        const double qc = oc.squaredNorm() - l.radius_mm * l.radius_mm;
        const double disc = qb * qb - qa * qc;
        if (disc < 0.0 || qc <= 0.0) break;
        consider(i, (-qb - std::sqrt(disc)) / qa, true);
        break;
      }
    }
  }
  return best;
}

}  // namespace palletlab::sim
