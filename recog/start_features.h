// Start features of hypothesis generation (thesis §5.3): observed features chosen by preference
// functions — s1 two edges sharing an end point (eq. 39), s2 two edges without a common end point
// weighted by connectivity (eq. 40), s3 one circle (eq. 42), s4 two circles on one axis and s5 a
// straight line and a circle (eq. 44; both left unimplemented by the thesis) — ranked by
// preference (mm²).
#pragma once

#include <ostream>
#include <vector>

#include "recog/matcher_options.h"
#include "recog/observed_wireframe.h"

namespace palletlab::recog {

enum class StartFeatureKind {
  kCorner,      // s1: edges `first` and `second` share vertex `shared_vertex`
  kEdgePair,    // s2: edges `first` and `second` without a common vertex
  kCircle,      // s3: circle `first`
  kCirclePair,  // s4: circles `first` and `second` on one axis
  kLineCircle,  // s5: edge `first` and circle `second`
};

struct StartFeature {
  StartFeatureKind kind = StartFeatureKind::kCorner;
  // Index into ObservedWireframe::edges, or ::circles for kCircle and kCirclePair.
  int first = -1;
  // Index into ::edges (kCorner, kEdgePair) or ::circles (kCirclePair, kLineCircle).
  int second = -1;
  int shared_vertex = -1;  // kCorner only: index into ObservedWireframe::vertices_mm
  double preference_mm2 = 0.0;
};

// The observed features of the enabled preference functions with a positive preference, highest
// first (ties in the order found), at most options.max_start_features. s3's preference is the
// squared radius, so that every preference has the dimension length² (§5.3.1). s4's, for which
// the thesis gives none on one axis (its eq. 43, |n1 × n2|, is 0 there), is the distance of the
// centres times the mean radius: the longer the pair's lever on the axis, the better its
// direction is known. s5's is eq. 44
// with |n × (a1 − a2)| plus |n| ρ |cos| for a line parallel to the axis at distance ρ from it,
// the exception of Fig. 5-4 that eq. 44 misses. `pairs_without_common_vertex` selects s2 instead
// of s1 (s2 is the fallback when s1 gives nothing, §5.9.3).
std::vector<StartFeature> SelectStartFeatures(const MatcherOptions& options,
                                              const ObservedWireframe& observed,
                                              bool pairs_without_common_vertex);

std::ostream& operator<<(std::ostream& os, StartFeatureKind kind);
std::ostream& operator<<(std::ostream& os, const StartFeature& feature);

}  // namespace palletlab::recog
